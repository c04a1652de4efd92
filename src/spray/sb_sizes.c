#include "spray/sb_sizes.h"
#include "closure/sb_closure.h"
#include <math.h>

void sb_spray_sizes_init(SbSizeTable *t, double d50, double n) {
  double lo = sb_closure_rosin_rammler_d(0.005, d50, n);
  double hi = sb_closure_rosin_rammler_d(0.995, d50, n);
  double q_prev = 0;
  for (int k = 0; k < SB_SIZE_POINTS; k++) {
    double d = lo * pow(hi / lo, (double)k / (SB_SIZE_POINTS - 1));
    double r = d / d50, q3 = M_LN2 * n / d50 * pow(r, n - 1) * exp(-M_LN2 * pow(r, n));
    double q0 = q3 / (d * d); /* q3/d^3 per unit d, times d: per unit ln d */
    t->d[k] = d;
    t->cdf[k] = k ? t->cdf[k - 1] + 0.5 * (q0 + q_prev) * log(d / t->d[k - 1]) : 0;
    q_prev = q0;
  }
  for (int k = 0; k < SB_SIZE_POINTS; k++)
    t->cdf[k] /= t->cdf[SB_SIZE_POINTS - 1];
}

double sb_spray_sizes_draw(const SbSizeTable *t, double u) {
  int lo = 0, hi = SB_SIZE_POINTS - 1;
  while (hi - lo > 1) {
    int m = (lo + hi) / 2;
    if (t->cdf[m] <= u)
      lo = m;
    else
      hi = m;
  }
  double w = (u - t->cdf[lo]) / (t->cdf[hi] - t->cdf[lo]);
  return exp(log(t->d[lo]) + w * log(t->d[hi] / t->d[lo]));
}
