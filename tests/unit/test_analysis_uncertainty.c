/* Uncertainty numerics (analysis/sb_uncertainty.h): the blocking standard error of the
 * mean of an AR(1) series against the analytic sigma^2 (1 + phi) / (n (1 - phi)); of
 * independent values against sigma^2 / n; Kaplan-Meier against a hand-computed example;
 * the restricted mean of censored exponential lifetimes against the truth; the parts of
 * a prediction interval combined (Welch-Satterthwaite) against hand values. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "analysis/sb_model.h"
#include "analysis/sb_uncertainty.h"
#include <gsl/gsl_cdf.h>
#include "core/sb_error.h"

static unsigned long long rng_state;
static double urand(void) {
  unsigned long long z = (rng_state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return ((z >> 11) + 0.5) / 9007199254740992.0;
}
static double nrand(void) {
  return sqrt(-2 * log(urand())) * cos(2 * M_PI * urand());
}

/* x_t = phi x_{t-1} + e_t, e ~ N(0, 1), started from the stationary law: marginal
 * variance 1 / (1 - phi^2); Var(mean) = sigma^2 (1 + phi) / (n (1 - phi)) up to
 * O(1/n^2) (the exact finite-n term is included below). */
static void test_blocking_ar1(void **state) {
  (void)state;
  const double phi = 0.9;
  const size_t n = (size_t)1 << 21;
  double *x = malloc(sizeof *x * n);
  assert_non_null(x);
  rng_state = 20260118;
  double s2 = 1 / (1 - phi * phi);
  x[0] = sqrt(s2) * nrand();
  for (size_t i = 1; i < n; i++)
    x[i] = phi * x[i - 1] + nrand();
  SbBlocking b;
  assert_int_equal(sb_blocking(x, n, &b), 0);
  double dn = (double)n;
  double exact =
      s2 / dn *
      ((1 + phi) / (1 - phi) - 2 * phi * (1 - pow(phi, dn)) / (dn * (1 - phi) * (1 - phi)));
  double rel = b.var_mean / exact - 1;
  printf("AR(1) phi 0.9, n %zu: blocking var(mean) %.6g, analytic %.6g (%+.2f %%), level %d "
         "(blocks of %d), n_eff %.0f (analytic %.0f)\n",
         n, b.var_mean, exact, 100 * rel, b.level, 1 << b.level, b.n_eff, s2 / exact);
  assert_true(b.converged);
  assert_true(fabs(rel) < 0.05);
  /* the plain SE (level 0) is far too small: by the factor (1 + phi) / (1 - phi) = 19 */
  assert_true(b.level >= 5);
  assert_true(fabs(b.var / s2 - 1) < 0.05);
  free(x);
}

static void test_blocking_iid(void **state) {
  (void)state;
  const size_t n = 100000;
  double *x = malloc(sizeof *x * n);
  assert_non_null(x);
  rng_state = 7;
  for (size_t i = 0; i < n; i++)
    x[i] = 3 + 2 * nrand();
  SbBlocking b;
  assert_int_equal(sb_blocking(x, n, &b), 0);
  double exact = 4.0 / (double)n;
  printf("iid: var(mean) %.6g, analytic %.6g, level %d\n", b.var_mean, exact, b.level);
  assert_true(b.converged);
  /* the level-k estimate has relative SD about sqrt(2 / n_k); the test passes level 0
   * with 99 % probability, so allow 4 such SDs at level 3 */
  assert_true(fabs(b.var_mean / exact - 1) < 4 * sqrt(2.0 / (double)(n >> 3)));
  assert_true(fabs(b.mean - 3) < 4 * sqrt(exact));
  /* too short: NaN, not converged */
  assert_int_equal(sb_blocking(x, 3, &b), 0);
  assert_true(isnan(b.se) && !b.converged);
  free(x);
}

/* Lifetimes (1, e) (2, e) (2, c) (3, e) (4, c) (5, e), e observed, c censored:
 *   t = 1: 6 at risk, 1 event: S = 5/6
 *   t = 2: 5 at risk, 1 event (the censoring at 2 after it): S = 5/6 * 4/5 = 2/3
 *   t = 3: 3 at risk, 1 event: S = 2/3 * 2/3 = 4/9
 *   t = 5: 1 at risk, 1 event: S = 0
 * median 3 (first S <= 0.5); restricted mean to tau = 5:
 *   1 + 5/6 + 2/3 + 2 * 4/9 = 61/18;
 * variance: A(1) = 43/18, A(2) = 14/9, A(3) = 8/9 (the last event, n = d, left out):
 *   (43/18)^2 / (6 * 5) + (14/9)^2 / (5 * 4) + (8/9)^2 / (3 * 2). */
static void test_km_hand(void **state) {
  (void)state;
  const double t[] = {2, 1, 4, 2, 5, 3};
  const int e[] = {0, 1, 0, 1, 1, 1};
  SbKaplanMeier km;
  assert_int_equal(sb_km(t, e, 6, 0, &km), 0);
  assert_int_equal(km.n, 6);
  assert_int_equal(km.events, 4);
  assert_int_equal(km.censored, 2);
  assert_int_equal(km.nt, 4);
  const double tt[] = {1, 2, 3, 5}, ss[] = {5.0 / 6, 2.0 / 3, 4.0 / 9, 0};
  for (int j = 0; j < 4; j++) {
    assert_true(km.t[j] == tt[j]);
    assert_true(fabs(km.s[j] - ss[j]) < 1e-15);
  }
  assert_true(km.tau == 5);
  assert_true(fabs(km.rmean - 61.0 / 18) < 1e-14);
  double var = pow(43.0 / 18, 2) / 30 + pow(14.0 / 9, 2) / 20 + pow(8.0 / 9, 2) / 6;
  assert_true(fabs(km.rmean_se - sqrt(var)) < 1e-14);
  assert_true(km.median == 3);
  sb_km_free(&km);
  /* restricted to tau = 2.5: 1 + 5/6 + 0.5 * 2/3 */
  assert_int_equal(sb_km(t, e, 6, 2.5, &km), 0);
  assert_true(fabs(km.rmean - (1 + 5.0 / 6 + 1.0 / 3)) < 1e-14);
  sb_km_free(&km);
  /* nothing observed: S stays 1, no median */
  const int none[] = {0, 0, 0, 0, 0, 0};
  assert_int_equal(sb_km(t, none, 6, 0, &km), 0);
  assert_true(isnan(km.median) && km.nt == 0 && fabs(km.rmean - 5) < 1e-15);
  sb_km_free(&km);
}

/* Exponential lifetimes (rate 1) from films wetted uniformly over a window of 3 s,
 * censored at the window's end: the censoring a run's end makes.  The restricted mean
 * to tau = 2 is 1 - exp(-2).  A single sample lies within its own SE of the truth with
 * probability 0.68, so the test is on 400 samples: the fraction within one SE, and the
 * mean of (estimate - truth) / SE (no bias), each in its 3.29-SD (0.1 %) band. */
static void km_exponential(size_t n, SbKaplanMeier *km, double *mean_observed) {
  double *t = malloc(sizeof *t * n);
  int *e = malloc(sizeof *e * n);
  assert_non_null(t);
  assert_non_null(e);
  double so = 0;
  size_t no = 0;
  for (size_t i = 0; i < n; i++) {
    double life = -log(urand()), c = 3 * urand();
    e[i] = life <= c;
    t[i] = e[i] ? life : c;
    if (e[i]) {
      so += life;
      no++;
    }
  }
  assert_int_equal(sb_km(t, e, n, 2, km), 0);
  *mean_observed = so / (double)no;
  free(t);
  free(e);
}

static void test_km_exponential(void **state) {
  (void)state;
  const double truth = 1 - exp(-2);
  SbKaplanMeier km;
  double mo;
  rng_state = 11;
  km_exponential(5000, &km, &mo);
  printf("exponential, 5000 films, %zu censored: restricted mean %.5f +- %.5f, truth %.5f; "
         "mean of the observed %.4f (true mean 1)\n",
         km.censored, km.rmean, km.rmean_se, truth, mo);
  assert_true(km.censored > 1000);
  /* one sample is within one SE of the truth with probability 0.68 only (here z = 1.8):
   * the check that means something is the fraction over many samples, below */
  assert_true(fabs(km.rmean - truth) < 3.29 * km.rmean_se);
  assert_true(fabs(km.median - log(2)) < 0.05);
  /* the mean of the observed lifetimes is biased short, as mu0 of a short run */
  assert_true(mo < 0.8);
  sb_km_free(&km);
  /* its standard error is honest: over 400 samples of 500 films the truth is within one
   * SE in a fraction whose binomial band (p = 0.6827, 3.29 SD: 0.1 % two-sided) holds */
  const int R = 400;
  int within = 0;
  double zsum = 0;
  for (int r = 0; r < R; r++) {
    km_exponential(500, &km, &mo);
    within += fabs(km.rmean - truth) < km.rmean_se;
    zsum += (km.rmean - truth) / km.rmean_se;
    sb_km_free(&km);
  }
  /* no bias: the mean z of R samples has SD 1 / sqrt(R) */
  printf("mean z %.3f (SD %.3f)\n", zsum / R, 1 / sqrt(R));
  assert_true(fabs(zsum / R) < 3.29 / sqrt(R));
  double p = 0.682689, sd = sqrt(p * (1 - p) / R), f = (double)within / R;
  printf("within one SE: %d of %d (%.3f; band %.3f..%.3f)\n", within, R, f, p - 3.29 * sd,
         p + 3.29 * sd);
  assert_true(fabs(f - p) < 3.29 * sd);
}

/* The interval's parts (sb_model.h): Welch-Satterthwaite by hand.
 *   model 4 (dof 10) + run 1 (normal): V = 5, nu = 25 / (16 / 10) = 15.625;
 *   with seeds 2 (k = 3, dof 2) > run 1: the seeds stand for the sampling,
 *   V = 6, nu = 36 / (16 / 10 + 4 / 2) = 10;  seeds 0.5 < run 1: the run's part. */
static void test_interval_combine(void **state) {
  (void)state;
  SbIntervalParts ip = {.level = 0.95,
                        .value = 10,
                        .has_model = 1,
                        .var_model = 4,
                        .dof_model = 10,
                        .has_run = 1,
                        .var_run = 1};
  sb_interval_combine(&ip);
  assert_true(fabs(ip.dof - 15.625) < 1e-12);
  assert_true(fabs(ip.half - gsl_cdf_tdist_Pinv(0.975, 15.625) * sqrt(5)) < 1e-12);
  assert_true(fabs(ip.half_model - gsl_cdf_tdist_Pinv(0.975, 10) * 2) < 1e-12);
  assert_true(fabs(ip.half_run - gsl_cdf_ugaussian_Pinv(0.975)) < 1e-12);
  assert_true(fabs(ip.lower - (10 - ip.half)) < 1e-12 && fabs(ip.upper - (10 + ip.half)) < 1e-12);
  ip.has_seeds = 1;
  ip.nseeds = 3;
  ip.var_seeds = 2;
  sb_interval_combine(&ip);
  assert_true(ip.seeds_used && fabs(ip.dof - 10) < 1e-12);
  assert_true(fabs(ip.half - gsl_cdf_tdist_Pinv(0.975, 10) * sqrt(6)) < 1e-12);
  assert_true(fabs(ip.half_seeds - gsl_cdf_tdist_Pinv(0.975, 2) * sqrt(2)) < 1e-12);
  ip.var_seeds = 0.5;
  sb_interval_combine(&ip);
  assert_true(!ip.seeds_used && fabs(ip.dof - 15.625) < 1e-12);
  /* the run's part alone (a published model), with the blocking's degrees of freedom */
  SbIntervalParts ir = {.level = 0.9, .value = 1, .has_run = 1, .var_run = 0.25, .dof_run = 30};
  sb_interval_combine(&ir);
  assert_true(fabs(ir.half - gsl_cdf_tdist_Pinv(0.95, 30) * 0.5) < 1e-12 &&
              fabs(ir.dof - 30) < 1e-9);
  /* nothing known: no interval */
  SbIntervalParts none = {.level = 0.95, .value = 1};
  sb_interval_combine(&none);
  assert_true(isnan(none.half) && isnan(none.lower));
}

int main(void) {
  if (PetscInitializeNoArguments()) return 1;
  if (sb_error_install()) return 1;
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_blocking_ar1),     cmocka_unit_test(test_blocking_iid),
      cmocka_unit_test(test_km_hand),          cmocka_unit_test(test_km_exponential),
      cmocka_unit_test(test_interval_combine),
  };
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  PetscFinalize();
  return rc;
}
