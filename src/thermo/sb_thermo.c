#include "thermo/sb_thermo.h"
#include <math.h>

/* NASA 7-coefficient polynomials, low-temperature range (GRI-Mech 3.0 thermo30.dat):
 * cp/R = a1 + a2 T + a3 T^2 + a4 T^3 + a5 T^4.  N2 300-1000 K, H2O 200-1000 K. */
static const double sb_nasa_n2[5] = {3.298677, 1.4082404e-3, -3.963222e-6, 5.641515e-9,
                                     -2.444854e-12};
static const double sb_nasa_h2o[5] = {4.19864056, -2.0364341e-3, 6.52040211e-6, -5.48797062e-9,
                                      1.77197817e-12};

static double sb_poly_cp(const double *a, double T) {
  return a[0] + T * (a[1] + T * (a[2] + T * (a[3] + T * a[4])));
}

/* h/R = int cp/R dT = a1 T + a2 T^2/2 + a3 T^3/3 + a4 T^4/4 + a5 T^5/5 */
static double sb_poly_h(const double *a, double T) {
  return T * (a[0] + T * (a[1] / 2 + T * (a[2] / 3 + T * (a[3] / 4 + T * a[4] / 5))));
}

double sb_thermo_molar_mass(double y) {
  return 1.0 / (y / SB_M_H2O + (1.0 - y) / SB_M_N2);
}

double sb_thermo_mole_fraction(double y) {
  return y / SB_M_H2O * sb_thermo_molar_mass(y);
}

double sb_thermo_density(double T, double p, double y) {
  return p * sb_thermo_molar_mass(y) / (SB_R_GAS * T);
}

double sb_thermo_cp_n2(double T) {
  return SB_R_GAS / SB_M_N2 * sb_poly_cp(sb_nasa_n2, T);
}

double sb_thermo_cp_h2o(double T) {
  return SB_R_GAS / SB_M_H2O * sb_poly_cp(sb_nasa_h2o, T);
}

double sb_thermo_cp(double T, double y) {
  return y * sb_thermo_cp_h2o(T) + (1.0 - y) * sb_thermo_cp_n2(T);
}

double sb_thermo_enthalpy_n2(double T) {
  return SB_R_GAS / SB_M_N2 * (sb_poly_h(sb_nasa_n2, T) - sb_poly_h(sb_nasa_n2, SB_T_REF));
}

double sb_thermo_enthalpy_h2o(double T) {
  return SB_R_GAS / SB_M_H2O * (sb_poly_h(sb_nasa_h2o, T) - sb_poly_h(sb_nasa_h2o, SB_T_REF));
}

double sb_thermo_enthalpy(double T, double y) {
  return y * sb_thermo_enthalpy_h2o(T) + (1.0 - y) * sb_thermo_enthalpy_n2(T);
}

/* Sutherland (1893): q = q_ref (T/T_ref)^1.5 (T_ref + S)/(T + S). */
static double sb_sutherland(double q_ref, double T_ref, double S, double T) {
  double x = T / T_ref; /* x^1.5 as x sqrt(x): the same value, a fifth of pow's cost */
  return q_ref * x * sqrt(x) * (T_ref + S) / (T + S);
}

/* N2: White, Viscous Fluid Flow (1991), Tables 1-2 and 1-3. */
double sb_thermo_viscosity_n2(double T) {
  return sb_sutherland(1.663e-5, 273.0, 107.0, T);
}

double sb_thermo_conductivity_n2(double T) {
  return sb_sutherland(0.0242, 273.0, 150.0, T);
}

/* H2O vapour: Sutherland constants fitted (minimax relative error, 280-450 K) to the
 * dilute-gas limits of IAPWS 2008 (viscosity) and IAPWS 2011 (conductivity); max
 * deviation 1.1 % and 1.2 % over that range (docs/closures.md). */
double sb_thermo_viscosity_h2o(double T) {
  return sb_sutherland(1.5124e-6 * pow(300.0, 1.5) / (300.0 + 503.0), 300.0, 503.0, T);
}

double sb_thermo_conductivity_h2o(double T) {
  return sb_sutherland(4.6406e-3 * pow(300.0, 1.5) / (300.0 + 998.0), 300.0, 998.0, T);
}

/* Wilke (1950): q = sum_i x_i q_i / sum_j x_j phi_ij,
 * phi_ij = [1 + (mu_i/mu_j)^0.5 (M_j/M_i)^0.25]^2 / [8 (1 + M_i/M_j)]^0.5.
 * For conductivity the same phi_ij (from the viscosities) are used (Mason and Saxena). */
static double sb_wilke(double x1, double q1, double q2, double mu1, double mu2) {
  const double M1 = SB_M_H2O, M2 = SB_M_N2, x2 = 1.0 - x1;
  if (x1 <= 0.0) return q2;
  if (x2 <= 0.0) return q1;
  double a12 = 1.0 + sqrt(mu1 / mu2) * pow(M2 / M1, 0.25);
  double a21 = 1.0 + sqrt(mu2 / mu1) * pow(M1 / M2, 0.25);
  double phi12 = a12 * a12 / sqrt(8.0 * (1.0 + M1 / M2));
  double phi21 = a21 * a21 / sqrt(8.0 * (1.0 + M2 / M1));
  return x1 * q1 / (x1 + x2 * phi12) + x2 * q2 / (x2 + x1 * phi21);
}

double sb_thermo_viscosity(double T, double y) {
  double mu1 = sb_thermo_viscosity_h2o(T), mu2 = sb_thermo_viscosity_n2(T);
  return sb_wilke(sb_thermo_mole_fraction(y), mu1, mu2, mu1, mu2);
}

double sb_thermo_conductivity(double T, double y) {
  double mu1 = sb_thermo_viscosity_h2o(T), mu2 = sb_thermo_viscosity_n2(T);
  return sb_wilke(sb_thermo_mole_fraction(y), sb_thermo_conductivity_h2o(T),
                  sb_thermo_conductivity_n2(T), mu1, mu2);
}

/* Fuller, Schettler and Giddings (1966), Poling, Prausnitz and O'Connell (2001) eq. 11-4.4:
 * D [cm2/s] = 0.00143 T^1.75 / (p[bar] M_AB^0.5 (V_A^(1/3) + V_B^(1/3))^2),
 * M_AB = 2/(1/M_A + 1/M_B) in g/mol, diffusion volumes V_H2O = 13.1, V_N2 = 18.5. */
double sb_thermo_diffusivity(double T, double p) {
  const double MA = SB_M_H2O * 1e3, MB = SB_M_N2 * 1e3;
  const double MAB = 2.0 / (1.0 / MA + 1.0 / MB);
  const double s = cbrt(13.1) + cbrt(18.5);
  return 1.43e-7 * pow(T, 1.75) / (p * 1e-5 * sqrt(MAB) * s * s);
}

/* The paper's (21), coefficients of NIST/Stull (1947), bar -> Pa. */
double sb_thermo_psat(double T) {
  return 1e5 * pow(10.0, 4.6543 - 1435.264 / (T - 64.848));
}

double sb_thermo_psat_dlog(double T) {
  return M_LN10 * 1435.264 / ((T - 64.848) * (T - 64.848));
}

/* Wagner and Pruss (2002), J. Phys. Chem. Ref. Data 31, 387, eq. 2.5 (IAPWS). */
double sb_thermo_psat_iapws(double T) {
  const double Tc = 647.096, pc = 22.064e6;
  const double a[6] = {-7.85951783, 1.84408259, -11.7866497, 22.6807411, -15.9618719, 1.80122502};
  double t = 1.0 - T / Tc;
  double s = a[0] * t + a[1] * pow(t, 1.5) + a[2] * pow(t, 3.0) + a[3] * pow(t, 3.5) +
             a[4] * pow(t, 4.0) + a[5] * pow(t, 7.5);
  return pc * exp(Tc / T * s);
}

double sb_thermo_ysat(double T_s, double rho_g) {
  return sb_thermo_psat(T_s) * SB_M_H2O / (rho_g * SB_R_GAS * T_s);
}

void sb_thermo_gas_props(const SbGasState *s, SbGasProps *out) {
  out->rho = sb_thermo_density(s->T, s->p, s->y);
  out->mu = sb_thermo_viscosity(s->T, s->y);
  out->k = sb_thermo_conductivity(s->T, s->y);
  out->cp = sb_thermo_cp(s->T, s->y);
  out->D_vap = sb_thermo_diffusivity(s->T, s->p);
  out->p_sat = sb_thermo_psat(s->T);
  out->y_sat = sb_thermo_ysat(s->T, out->rho);
}

SbLiquidProps sb_thermo_liquid_default(void) {
  return (SbLiquidProps){.rho = SB_LIQUID_RHO, .cp = SB_LIQUID_CP, .dh_lv = SB_LIQUID_DH_LV};
}

double sb_thermo_ysat_surface(double T_s, double T_g, double rho_g) {
  return sb_thermo_ysat(T_s, rho_g * T_g / T_s);
}
