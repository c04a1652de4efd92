#include "closure/sb_closure.h"
#include <math.h>

#define SB_PI 3.14159265358979323846

/* Gunn (1978), Int. J. Heat Mass Transf. 21, 467; the paper's (5), exponents as printed:
 * Nu = (7 - 10 eps + 5 eps^2)(1 + 0.7 Re^0.2 Pr^0.33) + (1.33 - 2.4 eps + 1.2 eps^2) Re^0.7 Pr^0.33
 */
double sb_closure_gunn_nu(double eps_g, double re, double pr) {
  double e = eps_g, pr3 = pow(pr, 0.33);
  double lr = log(re); /* Re^a = exp(a ln Re): one logarithm for both powers (Re = 0: 0) */
  return (7.0 - 10.0 * e + 5.0 * e * e) * (1.0 + 0.7 * exp(0.2 * lr) * pr3) +
         (1.33 - 2.4 * e + 1.2 * e * e) * exp(0.7 * lr) * pr3;
}

/* Corrected (5)-(6): alpha = Nu k_g / d. */
double sb_closure_heat_coeff(double nu, double k_g, double d) {
  return nu * k_g / d;
}

/* Ranz and Marshall (1952), Chem. Eng. Prog. 48, 141. */
double sb_closure_ranz_marshall_nu(double re, double pr) {
  return 2.0 + 0.6 * sqrt(re) * cbrt(pr);
}

/* Corrected (7): beta = Sh D / d. */
double sb_closure_mass_coeff(double sh, double D, double d) {
  return sh * D / d;
}

/* (10): N = M_s / (rho_l pi d_d^3 / 6). */
double sb_closure_wet_impacts(double m_s, double d_d, double rho_l) {
  return m_s / (rho_l * SB_PI * d_d * d_d * d_d / 6.0);
}

/* (9), Kariuki et al. (2013): phi = 1 - (1 - f)^N, f = (d_d/(2 d_p))^2, evaluated as
 * -expm1(N log1p(-f)) so that phi ~ N f stays exact for small N f. */
double sb_closure_wet_fraction(double m_s, double d_d, double d_p, double rho_l) {
  double n = sb_closure_wet_impacts(m_s, d_d, rho_l);
  double r = d_d / (2.0 * d_p), f = r * r;
  if (n <= 0.0) return 0.0;
  if (f >= 1.0) return 1.0;
  return -expm1(n * log1p(-f));
}

/* Corrected (8): M' = beta pi d_p^2 phi_wet rho_g (y* - y). */
double sb_closure_film_evap_rate(const SbFilmInput *in) {
  return in->beta * SB_PI * in->d_p * in->d_p * in->phi_wet * in->rho_g * (in->y_sat - in->y);
}
