/* Gas and liquid properties (src/thermo) against their formulas and published values. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include "thermo/sb_thermo.h"

static double rel(double a, double b) {
  return fabs(a / b - 1.0);
}

static void check_rel(const char *what, double got, double ref, double tol) {
  double e = rel(got, ref);
  printf("  %-44s %.6g vs %.6g  rel. error %.2e (tol %.1e)\n", what, got, ref, e, tol);
  assert_true(e <= tol);
}

/* Ideal gas: rho = p M/(R T) with M from the mole fractions, computed independently. */
static void test_density(void **state) {
  const double p = 101325.0, T = 358.15;
  check_rel("rho(N2, 85 degC, 1 atm)", sb_thermo_density(T, p, 0.0),
            p * 0.0280134 / (8.314462618 * T), 1e-14);
  check_rel("rho(H2O, 85 degC, 1 atm)", sb_thermo_density(T, p, 1.0),
            p * 0.01801528 / (8.314462618 * T), 1e-14);
  /* y = 0.05: moles per kg 0.05/M_v + 0.95/M_N2, x = n_v/n, M = x M_v + (1-x) M_N2 */
  double nv = 0.05 / 0.01801528, nn = 0.95 / 0.0280134, x = nv / (nv + nn);
  double M = x * 0.01801528 + (1.0 - x) * 0.0280134;
  check_rel("mole fraction of y = 0.05", sb_thermo_mole_fraction(0.05), x, 1e-14);
  check_rel("rho(y = 0.05)", sb_thermo_density(T, p, 0.05), p * M / (8.314462618 * T), 1e-14);
}

/* NIST-JANAF Thermochemical Tables (Chase 1998), ideal gas, J/(mol K):
 * N2 29.125 (300 K), 29.249 (400 K); H2O 33.596 (300 K), 34.262 (400 K). */
static void test_cp(void **state) {
  check_rel("cp N2 300 K [J/(mol K)]", sb_thermo_cp_n2(300.0) * SB_M_N2, 29.125, 0.01);
  check_rel("cp N2 400 K", sb_thermo_cp_n2(400.0) * SB_M_N2, 29.249, 0.01);
  check_rel("cp H2O 300 K", sb_thermo_cp_h2o(300.0) * SB_M_H2O, 33.596, 0.01);
  check_rel("cp H2O 400 K", sb_thermo_cp_h2o(400.0) * SB_M_H2O, 34.262, 0.01);
  double T = 350.0, y = 0.2;
  check_rel("cp mixed by mass", sb_thermo_cp(T, y),
            0.2 * sb_thermo_cp_h2o(T) + 0.8 * sb_thermo_cp_n2(T), 1e-14);
}

/* h(298.15 K) = 0 and dh/dT = cp (central difference, truncation ~1e-10). */
static void test_enthalpy(void **state) {
  assert_true(fabs(sb_thermo_enthalpy(SB_T_REF, 0.3)) < 1e-9);
  for (double T = 280.0; T <= 480.0; T += 50.0) {
    const double y = 0.1, h = 0.01;
    double dh = (sb_thermo_enthalpy(T + h, y) - sb_thermo_enthalpy(T - h, y)) / (2 * h);
    double e = rel(dh, sb_thermo_cp(T, y));
    printf("  dh/dT vs cp at %.0f K: rel. error %.2e\n", T, e);
    assert_true(e < 1e-7);
  }
  /* N2 from 298.15 to 400 K: JANAF H - H(298.15) = 2.971 kJ/mol */
  check_rel("h N2(400 K) [J/mol]", sb_thermo_enthalpy_n2(400.0) * SB_M_N2, 2971.0, 0.01);
}

/* Lemmon and Jacobsen (2004), Int. J. Thermophys. 25, 21: dilute-gas viscosity of N2,
 * eta0 = 0.0266958 sqrt(M T)/(sigma^2 Omega) uPa s, Omega = exp(sum b_i (ln T*)^i). */
static double ref_mu_n2(double T) {
  const double b[5] = {0.431, -0.4623, 0.08406, 0.005341, -0.00331};
  double l = log(T / 98.94), s = 0.0, lp = 1.0;
  for (int i = 0; i < 5; i++, lp *= l)
    s += b[i] * lp;
  return 0.0266958 * sqrt(28.01348 * T) / (0.3656 * 0.3656 * exp(s)) * 1e-6;
}

/* IAPWS 2008 (Huber et al. 2009, J. Phys. Chem. Ref. Data 38, 101), dilute-gas limit. */
static double ref_mu_h2o(double T) {
  const double H[4] = {1.67752, 2.20462, 0.6366564, -0.241605};
  double t = T / 647.096, s = 0.0;
  for (int i = 0; i < 4; i++)
    s += H[i] / pow(t, i);
  return 100.0 * sqrt(t) / s * 1e-6;
}

/* IAPWS 2011 (Huber et al. 2012, J. Phys. Chem. Ref. Data 41, 033102), dilute-gas limit. */
static double ref_k_h2o(double T) {
  const double L[5] = {2.443221e-3, 1.323095e-2, 6.770357e-3, -3.454586e-3, 4.096266e-4};
  double t = T / 647.096, s = 0.0;
  for (int i = 0; i < 5; i++)
    s += L[i] / pow(t, i);
  return sqrt(t) / s * 1e-3;
}

static void test_viscosity(void **state) {
  check_rel("mu N2 300 K (Lemmon-Jacobsen)", sb_thermo_viscosity_n2(300.0), ref_mu_n2(300.0), 0.01);
  check_rel("mu N2 400 K (Lemmon-Jacobsen)", sb_thermo_viscosity_n2(400.0), ref_mu_n2(400.0), 0.01);
  check_rel("mu N2 300 K (Incropera A.4: 178.2e-7)", sb_thermo_viscosity_n2(300.0), 178.2e-7, 0.01);
  check_rel("mu N2 400 K (Incropera A.4: 220.4e-7)", sb_thermo_viscosity_n2(400.0), 220.4e-7, 0.01);
  check_rel("mu H2O 300 K (IAPWS 2008)", sb_thermo_viscosity_h2o(300.0), ref_mu_h2o(300.0), 0.01);
  check_rel("mu H2O 400 K (IAPWS 2008)", sb_thermo_viscosity_h2o(400.0), ref_mu_h2o(400.0), 0.01);
  double worst = 0.0;
  for (double T = 280.0; T <= 450.0; T += 5.0) {
    double e = rel(sb_thermo_viscosity_h2o(T), ref_mu_h2o(T));
    if (e > worst) worst = e;
  }
  printf("  mu H2O vs IAPWS 2008, 280-450 K: worst rel. error %.2e\n", worst);
  assert_true(worst < 0.012);
}

static void test_conductivity(void **state) {
  check_rel("k N2 300 K (Incropera A.4: 25.9e-3)", sb_thermo_conductivity_n2(300.0), 25.9e-3,
            0.015);
  check_rel("k N2 400 K (Incropera A.4: 32.7e-3)", sb_thermo_conductivity_n2(400.0), 32.7e-3,
            0.015);
  check_rel("k H2O 300 K (IAPWS 2011)", sb_thermo_conductivity_h2o(300.0), ref_k_h2o(300.0), 0.01);
  check_rel("k H2O 400 K (IAPWS 2011)", sb_thermo_conductivity_h2o(400.0), ref_k_h2o(400.0), 0.01);
  double worst = 0.0;
  for (double T = 280.0; T <= 450.0; T += 5.0) {
    double e = rel(sb_thermo_conductivity_h2o(T), ref_k_h2o(T));
    if (e > worst) worst = e;
  }
  printf("  k H2O vs IAPWS 2011, 280-450 K: worst rel. error %.2e\n", worst);
  assert_true(worst < 0.013);
}

/* Wilke's rule by hand for x_v = 0.3 (mole fraction) at 350 K; the limits y = 0, 1. */
static void test_mixing(void **state) {
  const double T = 350.0, M1 = 0.01801528, M2 = 0.0280134;
  double mu1 = sb_thermo_viscosity_h2o(T), mu2 = sb_thermo_viscosity_n2(T);
  double k1 = sb_thermo_conductivity_h2o(T), k2 = sb_thermo_conductivity_n2(T);
  double x1 = 0.3, x2 = 0.7, y = x1 * M1 / (x1 * M1 + x2 * M2);
  double p12 = pow(1 + pow(mu1 / mu2, 0.5) * pow(M2 / M1, 0.25), 2) / pow(8 * (1 + M1 / M2), 0.5);
  double p21 = pow(1 + pow(mu2 / mu1, 0.5) * pow(M1 / M2, 0.25), 2) / pow(8 * (1 + M2 / M1), 0.5);
  double mu = x1 * mu1 / (x1 * 1 + x2 * p12) + x2 * mu2 / (x1 * p21 + x2 * 1);
  double k = x1 * k1 / (x1 * 1 + x2 * p12) + x2 * k2 / (x1 * p21 + x2 * 1);
  check_rel("Wilke viscosity, x_v = 0.3", sb_thermo_viscosity(T, y), mu, 1e-13);
  check_rel("Wilke conductivity, x_v = 0.3", sb_thermo_conductivity(T, y), k, 1e-13);
  check_rel("mixture viscosity y = 0 is N2", sb_thermo_viscosity(T, 0.0), mu2, 1e-15);
  check_rel("mixture viscosity y = 1 is H2O", sb_thermo_viscosity(T, 1.0), mu1, 1e-15);
  check_rel("mixture conductivity y = 1 is H2O", sb_thermo_conductivity(T, 1.0), k1, 1e-15);
}

/* Fuller et al. by hand at 298.15 K, 1 atm: 0.00143 T^1.75/(p M^0.5 (13.1^(1/3)+18.5^(1/3))^2)
 * cm2/s with M_AB = 21.929 g/mol: 0.25767 cm2/s.  Massman (1998), Atmos. Environ. 32, 1111:
 * H2O in air at 273.15 K, 1 atm: 0.2178 cm2/s.  Scaling T^1.75 / p exact. */
static void test_diffusivity(void **state) {
  double MAB = 2.0 / (1.0 / 18.01528 + 1.0 / 28.0134);
  double s = cbrt(13.1) + cbrt(18.5);
  double hand = 0.00143 * pow(298.15, 1.75) / (1.01325 * sqrt(MAB) * s * s) * 1e-4;
  check_rel("D_vap(298.15 K, 1 atm), Fuller by hand", sb_thermo_diffusivity(298.15, 101325.0), hand,
            1e-12);
  check_rel("D_vap(273.15 K, 1 atm) vs Massman (air)", sb_thermo_diffusivity(273.15, 101325.0),
            0.2178e-4, 0.03);
  check_rel("D_vap ~ T^1.75", sb_thermo_diffusivity(400.0, 1e5) / sb_thermo_diffusivity(300.0, 1e5),
            pow(4.0 / 3.0, 1.75), 1e-13);
  check_rel("D_vap ~ 1/p", sb_thermo_diffusivity(350.0, 2e5) / sb_thermo_diffusivity(350.0, 1e5),
            0.5, 1e-13);
}

/* Antoine (21) against its formula; the IAPWS saturation line against the normal boiling
 * point; the Antoine fit against IAPWS over its range (Stull's fit deviates by up to 2.2 %
 * there, and gives 99751 Pa at 373.15 K, -1.55 % from 101325 Pa: docs/closures.md). */
static void test_psat(void **state) {
  check_rel("p_sat Antoine(358.15 K) by hand", sb_thermo_psat(358.15),
            1e5 * pow(10.0, 4.6543 - 1435.264 / (358.15 - 64.848)), 1e-14);
  for (double T = 293.15; T <= 373.15; T += 20.0) { /* the slope against a central difference */
    const double h = 1e-3, fd = (log(sb_thermo_psat(T + h)) - log(sb_thermo_psat(T - h))) / (2 * h);
    check_rel("d ln p_sat/dT vs central difference", sb_thermo_psat_dlog(T), fd, 1e-9);
  }
  check_rel("p_sat IAPWS(373.15 K) vs 101325 Pa", sb_thermo_psat_iapws(373.15), 101325.0, 0.005);
  check_rel("p_sat IAPWS(373.124 K) vs 101325 Pa", sb_thermo_psat_iapws(373.124), 101325.0, 2e-4);
  check_rel("p_sat IAPWS(298.15 K) vs 3169.9 Pa", sb_thermo_psat_iapws(298.15), 3169.9, 2e-4);
  printf("  p_sat Antoine(373.15 K) = %.1f Pa: %+.2f %% from 101325 Pa\n", sb_thermo_psat(373.15),
         100.0 * (sb_thermo_psat(373.15) / 101325.0 - 1.0));
  check_rel("p_sat Antoine(373.15 K) vs 101325 Pa", sb_thermo_psat(373.15), 101325.0, 0.02);
  check_rel("p_sat Antoine(358.15 K) vs IAPWS", sb_thermo_psat(358.15),
            sb_thermo_psat_iapws(358.15), 0.005);
  double worst = 0.0;
  for (double T = 283.15; T <= 373.15; T += 1.0) {
    double e = rel(sb_thermo_psat(T), sb_thermo_psat_iapws(T));
    if (e > worst) worst = e;
  }
  printf("  Antoine vs IAPWS, 283-373 K: worst rel. error %.2e\n", worst);
  assert_true(worst < 0.025);
}

/* y* = p_sat M_v/(rho_g R T_s), DESIGN 3. */
static void test_ysat(void **state) {
  double T = 313.15, rho = sb_thermo_density(T, 101325.0, 0.0);
  double ys = sb_thermo_ysat(T, rho);
  check_rel("y* by hand", ys, sb_thermo_psat(T) * 0.01801528 / (rho * 8.314462618 * T), 1e-14);
  /* dry gas: y* = (p_sat/p)(M_v/M_N2) */
  check_rel("y* = p_sat M_v/(p M_N2) for dry N2", ys,
            sb_thermo_psat(T) / 101325.0 * 0.01801528 / 0.0280134, 1e-13);
}

static void test_props_struct(void **state) {
  SbGasState s = {.T = 358.15, .p = 101325.0, .y = 0.02};
  SbGasProps g;
  sb_thermo_gas_props(&s, &g);
  assert_true(g.rho == sb_thermo_density(s.T, s.p, s.y));
  assert_true(g.mu == sb_thermo_viscosity(s.T, s.y));
  assert_true(g.k == sb_thermo_conductivity(s.T, s.y));
  assert_true(g.cp == sb_thermo_cp(s.T, s.y));
  assert_true(g.D_vap == sb_thermo_diffusivity(s.T, s.p));
  assert_true(g.p_sat == sb_thermo_psat(s.T));
  assert_true(g.y_sat == sb_thermo_ysat(s.T, g.rho));
  SbLiquidProps l = sb_thermo_liquid_default();
  assert_true(l.rho == 1000.0 && l.cp == 4186.0 && l.dh_lv == 2.25e6);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_density),      cmocka_unit_test(test_cp),
      cmocka_unit_test(test_enthalpy),     cmocka_unit_test(test_viscosity),
      cmocka_unit_test(test_conductivity), cmocka_unit_test(test_mixing),
      cmocka_unit_test(test_diffusivity),  cmocka_unit_test(test_psat),
      cmocka_unit_test(test_ysat),         cmocka_unit_test(test_props_struct),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
