#include "closure/sb_closure.h"
#include <math.h>

/* Schiller and Naumann (1933); Cd = 0.44 above Re = 1000. */
double sb_closure_schiller_naumann_f(double re) {
  if (re <= 1000) return 1.0 + 0.15 * pow(re, 0.687);
  return 0.44 * re / 24.0;
}

/* d^2-law: t = rho_l d0^2 / (4 Sh D rho_g dy). */
double sb_closure_d2_lifetime(double d0, double rho_l, double rho_g, double D, double dy,
                              double sh) {
  return rho_l * d0 * d0 / (4.0 * sh * D * rho_g * dy);
}

/* Rosin and Rammler (1933) with the mass median: Q3 = 1 - exp(-ln 2 (d/d50)^n). */
double sb_closure_rosin_rammler_q3(double d, double d50, double n) {
  return 1.0 - exp(-M_LN2 * pow(d / d50, n));
}

double sb_closure_rosin_rammler_d(double q, double d50, double n) {
  return d50 * pow(-log1p(-q) / M_LN2, 1.0 / n);
}
