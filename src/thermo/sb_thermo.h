/* Thermophysical properties of the gas (N2 + water vapour) and of the liquid.
 *
 * Ideal-gas mixture at a given thermodynamic pressure p (low-Mach model):
 *   1/M = y/M_H2O + (1-y)/M_N2,   rho = p M/(R T)
 * Heat capacity per species from the 4th-order NASA polynomials (GRI-Mech 3.0,
 * low-temperature range 200/300-1000 K), cp_i = R/M_i (a1 + a2 T + a3 T^2 + a4 T^3 + a5 T^4),
 * mixed by mass fraction: cp = y cp_H2O + (1-y) cp_N2.  Enthalpy is the sensible part,
 * h = int_{298.15 K}^{T} cp dT (no heat of formation; latent heat enters separately).
 * Viscosity per species by Sutherland, mu_i = mu_ref (T/T_ref)^1.5 (T_ref+S)/(T+S); mixed
 * with Wilke's rule.  Conductivity per species with the same Sutherland form, mixed with
 * Wilke's rule (Mason-Saxena, A = 1).  Diffusivity of water vapour in N2 by Fuller,
 * Schettler and Giddings, D ~ T^1.75/p.
 * Saturation: Antoine (the paper's (21)) log10(p_sat/bar) = A - B/(T + C), A = 4.6543,
 * B = 1435.264 K, C = -64.848 K (NIST/Stull, 255.9-373 K); saturation mass fraction
 * y* = p_sat M_H2O/(rho_g R T_s) (DESIGN 3: the printed (21) puts M below).
 * Assumptions: ideal gas, dilute-gas transport properties (no pressure dependence of mu, k).
 * Sources of every coefficient: docs/closures.md.  All quantities SI.
 */
#pragma once
#include <stddef.h>

#define SB_R_GAS 8.314462618 /* J/(mol K) */
#define SB_M_N2  0.0280134   /* kg/mol */
#define SB_M_H2O 0.01801528  /* kg/mol (the paper: 0.01802) */
#define SB_T_REF 298.15      /* K, reference temperature of the enthalpy */

typedef struct {
  double T, p, y; /* K, Pa, vapour mass fraction */
} SbGasState;

typedef struct {
  double rho, mu, k, cp, D_vap, p_sat, y_sat; /* SI; p_sat and y_sat at the gas temperature */
} SbGasProps;

/* Every property of the gas at one state (y_sat at T_s = T and the mixture density). */
void sb_thermo_gas_props(const SbGasState *s, SbGasProps *out);
/* Molar mass of the mixture, kg/mol. */
double sb_thermo_molar_mass(double y);
/* Mole fraction of vapour from its mass fraction. */
double sb_thermo_mole_fraction(double y);
/* Ideal-gas mixture density, kg/m3. */
double sb_thermo_density(double T, double p, double y);
/* Isobaric heat capacities, J/(kg K). */
double sb_thermo_cp(double T, double y);
double sb_thermo_cp_n2(double T);
double sb_thermo_cp_h2o(double T);
/* Sensible enthalpies, J/kg, zero at SB_T_REF; d h/dT = cp exactly. */
double sb_thermo_enthalpy(double T, double y);
double sb_thermo_enthalpy_n2(double T);
double sb_thermo_enthalpy_h2o(double T);
/* Dynamic viscosities, Pa s. */
double sb_thermo_viscosity(double T, double y);
double sb_thermo_viscosity_n2(double T);
double sb_thermo_viscosity_h2o(double T);
/* Thermal conductivities, W/(m K). */
double sb_thermo_conductivity(double T, double y);
double sb_thermo_conductivity_n2(double T);
double sb_thermo_conductivity_h2o(double T);
/* Binary diffusion coefficient of water vapour in N2, m2/s. */
double sb_thermo_diffusivity(double T, double p);
/* Saturation pressure of water by the paper's Antoine equation (21), Pa. */
double sb_thermo_psat(double T);
/* Its logarithmic slope d ln p_sat/dT, 1/K: ln(10) B/(T - C)^2 of (21). */
double sb_thermo_psat_dlog(double T);
/* Saturation pressure of water by the IAPWS saturation equation (Wagner and Pruss 2002),
 * Pa, 273.16-647.096 K: the reference the Antoine fit is checked against. */
double sb_thermo_psat_iapws(double T);
/* Saturation vapour mass fraction y* = p_sat(T_s) M_H2O/(rho_g R T_s), DESIGN 3. */
double sb_thermo_ysat(double T_s, double rho_g);
/* y* at a liquid surface at T_s in gas of density rho_g at T_g: the gas density at the
 * surface is rho_g T_g/T_s (same pressure, composition change neglected), so
 * y* = p_sat(T_s) M_H2O/(rho_g R T_g) (droplets and films, docs/model.md). */
double sb_thermo_ysat_surface(double T_s, double T_g, double rho_g);

/* Liquid (water or solution) on particles and in droplets: constants, case inputs. */
typedef struct {
  double rho;   /* kg/m3 */
  double cp;    /* J/(kg K) */
  double dh_lv; /* J/kg, heat of evaporation of the water */
} SbLiquidProps;

/* The paper's Table 4: rho_l = 1000 kg/m3, C_v,l = 4186 J/(kg K), dh_LV = 2.25e6 J/kg. */
SbLiquidProps sb_thermo_liquid_default(void);
#define SB_LIQUID_RHO   1000.0
#define SB_LIQUID_CP    4186.0
#define SB_LIQUID_DH_LV 2.25e6
