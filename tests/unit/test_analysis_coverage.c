/* Coverage of predict's intervals on synthetic campaigns (issue 22; docs/mapping.md
 * "Uncertainty of a prediction").
 *
 * Each trial is a campaign with a known linear truth
 *   Sa = b0 + b1 mu0(x_s_imp) + b2 mu1(v_imp),  b = (1, 10, 0.8),
 * K = 15 calibration runs and one run to predict.  A run is a track file written by the
 * tracker: impacts evenly spaced in time whose x_s and v are AR(1) streams in event
 * order (phi = 0.9, so neighbouring impacts are strongly correlated, as the same bubble
 * and the same wet parcels make them); the true moments of run i are its x_s mean
 * m_i ~ U(0.3, 0.6) (marginal SD 0.15) and its v variance s_i ~ U(1, 4) m2/s2 (mean
 * 5 m/s).  Calibration runs have 4000 impacts over 2 s, the predicted run 2000 over 1 s
 * (its sampling is twice theirs).  Each calibration point has one measurement, the truth
 * plus N(0, 0.15^2) um; the target of a prediction is a new measurement of its point.
 * The pipeline is predict's: statistics from the track files (sb_stats_compute), OLS on
 * them (sb_regression_ols), the calibration runs' mean sampling variance of the fitted
 * predictor, the predicted run's sampling (sb_stats_linear_se) and the parts combined
 * (sb_interval_combine).  Checked:
 *   combined  the 95 % interval of the fitted model covers the new measurement;
 *   run only  with the true coefficients (a published model without covariance), the
 *             run's 95 % sampling interval covers the truth at the run's point.
 *   Lasso     a third candidate, mu0(v_imp), with no part in the truth; the whole fit
 *             as fit --method lasso makes it (5-fold CV, lambda_min) and its pairs
 *             bootstrap (sb_regression_bootstrap, BOOTS resamples); the model's part is
 *             g' C_boot g over every candidate plus the Lasso's residual RSS/(n - nnz - 1)
 *             less the calibration sampling, with n - nnz - 1 degrees of freedom; the
 *             combined interval covers the new measurement.
 * Each must cover in a binomial band about 0.95: the acceptance band of issue 22 is
 * 93-97 % for 1000 trials, +-2.9 binomial SDs; the same 2.9 SDs for T trials:
 * 0.95 +- 2.9 sqrt(0.95 0.05 / T) (200 trials: 90.5-99.5 %).
 *
 * Usage: test_analysis_coverage [TRIALS [BOOTS]] (default 200 and 50, 40 trials in the
 * AddressSanitizer build; scripts/validate-uncertainty.sh runs 1000 and 1000);
 * test_analysis_coverage --write DIR N T M S SEED writes one such run, with films (every 4th impact
 * wets a particle that dries after an exponential lifetime of mean 0.3 T, or is still wet at T),
 * for tests/cli/fit_predict.sh.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <limits.h>
#include <hdf5.h>
#include "analysis/sb_model.h"
#include "analysis/sb_regression.h"
#include "analysis/sb_stats.h"
#include "core/sb_case.h"
#include "core/sb_error.h"
#include "track/sb_track_read.h"
#include "track/sb_tracker.h"

static int trials = 200, boots = 50;
static char dir[80];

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

#define K 15
static const double B[3] = {1, 10, 0.8}, PHI = 0.9, SD_X = 0.15, V_MEAN = 5, SD_M = 0.15;

/* writes a run of n impacts over [0, T] with x_s mean m and v variance s; films: with
 * `films`, every 4th impact wets particle i of its own, dry after an exponential life of
 * mean 0.3 T (open at T when later); its stats when st != NULL */
static void run_films(const char *d, int n, double T, double m, double s, int films,
                      SbRunStats *st) {
  static SbTrackOptions opt;
  static int have;
  if (!have) {
    SbCase c;
    assert_int_equal(sb_case_create_explain(&c), 0);
    assert_int_equal(sb_track_read_options(c, &opt), 0);
    assert_int_equal(sb_case_destroy(&c), 0);
    have = 1;
  }
  opt.t_evap_window = 0;
  opt.impact_window = 0;
  SbTrackerSetup su = {
      .rundir = d, .rank = 0, .nranks = 1, .options = &opt, .t_end = T, .n_droplet = 1};
  SbTracker tr;
  assert_int_equal(sb_tracker_create(&su, &tr), 0);
  double a = nrand(), b = nrand(), c = sqrt(1 - PHI * PHI);
  for (int i = 0; i < n; i++) {
    a = PHI * a + c * nrand();
    b = PHI * b + c * nrand();
    SbImpact e = {.t = (i + 0.5) * T / n,
                  .particle = (int64_t)(urand() * 1000),
                  .x_s = m + SD_X * a,
                  .v = V_MEAN + sqrt(s) * b,
                  .mass = 1e-12};
    if (films && i % 4 == 0) {
      e.particle = 100000 + i;
      e.wetting = 1;
      double life = -0.3 * T * log(urand());
      if (e.t + life <= T) {
        SbDryout dr = {.particle = e.particle,
                       .t_wet = e.t,
                       .t_dry = e.t + life,
                       .t_evap = life,
                       .water = 1e-12,
                       .impacts = 1};
        assert_int_equal(sb_tracker_dryout(tr, &dr), 0);
      } else {
        SbOpenFilm f = {e.particle, e.t, 1e-12, 1}; /* still wet at T */
        assert_int_equal(sb_tracker_open_film(tr, &f), 0);
      }
    }
    assert_int_equal(sb_tracker_impact(tr, &e), 0);
  }
  assert_int_equal(sb_tracker_destroy(&tr), 0);
  if (!st) return;
  SbStatsOptions o;
  sb_stats_options_default(&o);
  o.uncertainty = PETSC_TRUE;
  assert_int_equal(sb_stats_compute(d, &o, st), 0);
}

static void run(const char *d, int n, double T, double m, double s, SbRunStats *st) {
  run_films(d, n, T, m, s, 0, st);
}

static void features(const SbRunStats *st, double *x) {
  x[0] = sb_moments_mu0(&st->q[SB_TRACK_X_S_IMP].m);
  x[1] = sb_moments_mu1(&st->q[SB_TRACK_V_IMP].m);
}

static double run_se3(const SbRunStats *st, double b1, double b2, double b3, double *dof) {
  double c[SB_TRACK_NQ][3] = {{0}}, se;
  SbBlocking b;
  c[SB_TRACK_X_S_IMP][0] = b1;
  c[SB_TRACK_V_IMP][1] = b2;
  c[SB_TRACK_V_IMP][0] = b3;
  assert_int_equal(sb_stats_linear_se(st, c, &se, &b), 0);
  if (dof) *dof = b.dof;
  return se;
}

static double run_se(const SbRunStats *st, double b1, double b2, double *dof) {
  return run_se3(st, b1, b2, 0, dof);
}

static void test_coverage(void **state) {
  (void)state;
  const char *names[2] = {"mu0_x_s_imp", "mu1_v_imp"};
  const char *names3[3] = {"mu0_x_s_imp", "mu1_v_imp", "mu0_v_imp"};
  int cover = 0, cover_run = 0, cover_lasso = 0;
  double w_model = 0, w_run = 0, w_seen = 0, w_lasso = 0, sel_null = 0;
  static SbRunStats cal[K];
  rng_state = 22;
  for (int tr = 0; tr < trials; tr++) {
    double X[K * 2], X3[K * 3], y[K], x[2];
    for (int i = 0; i < K; i++) {
      double m = 0.3 + 0.3 * urand(), s = 1 + 3 * urand();
      run(dir, 4000, 2, m, s, &cal[i]);
      features(&cal[i], X + 2 * i);
      X3[3 * i] = X[2 * i];
      X3[3 * i + 1] = X[2 * i + 1];
      X3[3 * i + 2] = sb_moments_mu0(&cal[i].q[SB_TRACK_V_IMP].m);
      y[i] = B[0] + B[1] * m + B[2] * s + SD_M * nrand();
    }
    SbRegProblem *P;
    SbRegFit *f;
    assert_int_equal(sb_regression_problem_create(K, 2, X, y, names, &P), 0);
    assert_int_equal(sb_regression_fit_create(2, &f), 0);
    assert_int_equal(sb_regression_ols(P, NULL, 1, f), 0);
    /* the Lasso variant: a third candidate, mu0(v_imp), with no part in the truth; the
     * whole fit (5-fold CV, lambda_min) and its pairs bootstrap, as fit --method lasso */
    SbRegProblem *P3;
    SbRegFit *f3;
    SbBootstrap bs;
    assert_int_equal(sb_regression_problem_create(K, 3, X3, y, names3, &P3), 0);
    assert_int_equal(sb_regression_fit_create(3, &f3), 0);
    SbLassoSpec spec = {
        .intercept = 1, .cv = {.folds = 5, .nlambda = 100, .ratio = 1e-3}, .eliminate = -1};
    assert_int_equal(sb_regression_lasso_whole(P3, &spec, f3, NULL, NULL, NULL, NULL, NULL, NULL),
                     0);
    assert_int_equal(sb_regression_bootstrap(P3, &spec, boots, 1000 + tr, &bs), 0);
    sel_null += bs.selected[2] / trials;
    /* the calibration runs' mean sampling variance of the fitted predictor */
    double vcal = 0, vcal3 = 0;
    for (int i = 0; i < K; i++) {
      double se = run_se(&cal[i], f->b[0], f->b[1], NULL);
      vcal += se * se / K;
      se = run_se3(&cal[i], f3->b[0], f3->b[1], f3->b[2], NULL);
      vcal3 += se * se / K;
    }
    for (int i = 0; i < K; i++)
      sb_stats_free(&cal[i]);
    /* the run to predict and its new measurement */
    double m = 0.3 + 0.3 * urand(), s = 1 + 3 * urand();
    double truth = B[0] + B[1] * m + B[2] * s, meas = truth + SD_M * nrand();
    SbRunStats st;
    run(dir, 2000, 1, m, s, &st);
    features(&st, x);
    double yhat = sb_regression_predict(f, x), g[3] = {1, 0, 0}, vfit = 0;
    for (int j = 0; j < 2; j++)
      g[j + 1] = (x[j] - P->mean[j]) / P->sd[j];
    for (int r = 0; r < 3; r++)
      for (int c = 0; c < 3; c++)
        vfit += g[r] * f->cov[r * 3 + c] * g[c];
    double dof_run, se_run = run_se(&st, f->b[0], f->b[1], &dof_run);
    SbIntervalParts ip = {.level = 0.95, .value = yhat, .has_model = 1, .has_run = 1};
    ip.var_model = vfit + (f->sigma2 > vcal ? f->sigma2 - vcal : 0);
    ip.dof_model = f->dof;
    ip.var_run = se_run * se_run;
    ip.dof_run = dof_run;
    sb_interval_combine(&ip);
    cover += ip.lower <= meas && meas <= ip.upper;
    { /* the Lasso's combined interval: bootstrap covariance, residual with dof n - nnz - 1 */
      double x3[3] = {x[0], x[1], sb_moments_mu0(&st.q[SB_TRACK_V_IMP].m)}, g3[4] = {1, 0, 0, 0};
      double v3 = 0, rss = 0;
      for (int j = 0; j < 3; j++)
        g3[j + 1] = (x3[j] - P3->mean[j]) / P3->sd[j];
      for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++)
          v3 += g3[r] * bs.cov[r * 4 + c] * g3[c];
      for (int i = 0; i < K; i++) {
        double e = y[i] - sb_regression_predict(f3, X3 + 3 * i);
        rss += e * e;
      }
      int dof3 = K - f3->nactive - 1;
      double s2 = rss / dof3, d3, se3 = run_se3(&st, f3->b[0], f3->b[1], f3->b[2], &d3);
      SbIntervalParts il = {
          .level = 0.95, .value = sb_regression_predict(f3, x3), .has_model = 1, .has_run = 1};
      il.var_model = v3 + (s2 > vcal3 ? s2 - vcal3 : 0);
      il.dof_model = dof3;
      il.var_run = se3 * se3;
      il.dof_run = d3;
      sb_interval_combine(&il);
      cover_lasso += il.lower <= meas && meas <= il.upper;
      w_lasso += il.half_model / trials;
    }
    sb_regression_bootstrap_free(&bs);
    sb_regression_fit_destroy(&f3);
    sb_regression_problem_destroy(&P3);
    w_model += ip.half_model / trials;
    w_run += ip.half_run / trials;
    /* the true coefficients, the run's part alone, against the truth */
    double y0 = B[0] + B[1] * x[0] + B[2] * x[1];
    SbIntervalParts ir = {.level = 0.95, .value = y0, .has_run = 1};
    double dof0, se0 = run_se(&st, B[1], B[2], &dof0);
    ir.var_run = se0 * se0;
    ir.dof_run = dof0;
    sb_interval_combine(&ir);
    cover_run += ir.lower <= truth && truth <= ir.upper;
    /* the plain (independent-events) SE would be about sqrt(19) times too small */
    w_seen += se0 / trials;
    sb_stats_free(&st);
    sb_regression_fit_destroy(&f);
    sb_regression_problem_destroy(&P);
  }
  double p = 0.95, band = 2.9 * sqrt(p * (1 - p) / trials);
  double fc = (double)cover / trials, fr = (double)cover_run / trials;
  printf("%d trials: combined interval covers the new measurement in %.1f %% (mean half-widths: "
         "model %.3f, run %.3f um); the run's interval alone covers the truth in %.1f %% (mean "
         "SE %.3f um); band %.1f-%.1f %%\n",
         trials, 100 * fc, w_model, w_run, 100 * fr, w_seen, 100 * (p - band), 100 * (p + band));
  double fl = (double)cover_lasso / trials;
  printf("Lasso (3 candidates, mu0_v_imp not in the truth; %d bootstrap resamples): the combined "
         "interval covers the new measurement in %.1f %% (mean model half-width %.3f um); the "
         "null feature kept in %.0f %% of the resamples\n",
         boots, 100 * fl, w_lasso, 100 * sel_null);
  assert_true(fabs(fc - p) <= band);
  assert_true(fabs(fr - p) <= band);
  /* fewer than 1000 resamples (make test: 50, to keep the test at ~23 s of CPU): the
   * bootstrap variance's own noise (relative SD sqrt(2/(B-1)) on about half of the
   * variance) lowers the expected coverage by 0.14 % at B = 50 (0.07 % at 100); the band
   * is widened by 0.5 % for it on the low side only (the noise lowers the coverage, it
   * does not raise it) */
  assert_true(fl >= p - band - (boots < 1000 ? 0.005 : 0));
  assert_true(fl <= p + band);
}

/* The t_evap cohort of a run with films (every impact recorded: windows 0) from the
 * open_films table, and, with the table removed (a file of an older spraybed), from the
 * wetting impacts: the same cohort and KM restricted mean, exactly; censored = the films
 * open at the end (the window is the whole run). */
static PetscErrorCode count_open(void *ctx, const SbOpenFilm *f, size_t n) {
  (void)f;
  *(size_t *)ctx += n;
  return 0;
}

static void test_open_table(void **state) {
  (void)state;
  SbRunStats a, b;
  rng_state = 7;
  run_films(dir, 4000, 2, 0.45, 2, 1, &a);
  printf("  open_films table: %lld films, %lld dried, %lld censored (%lld open), KM mean %.17g s\n",
         a.cohort, a.cohort_dry, a.cohort - a.cohort_dry, a.open_films, a.km.rmean);
  assert_true(a.has_km && a.cohort_table && a.cohort_exact && a.open_known);
  assert_true(a.cohort == 1000 && a.cohort_dry > 0 && a.open_films > 0);
  assert_true(a.cohort - a.cohort_dry == a.open_films);
  char path[PATH_MAX];
  snprintf(path, sizeof path, "%s/track_0000.h5", dir);
  hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
  assert_true(f >= 0);
  assert_true(H5Ldelete(f, "open_films", H5P_DEFAULT) >= 0);
  H5Fclose(f);
  SbTrackRun run;
  PetscBool found = PETSC_TRUE;
  assert_int_equal(sb_track_run_open(dir, &run), 0);
  size_t rows = 0;
  assert_int_equal(sb_track_run_open_films(run, count_open, &rows, &found), 0);
  assert_int_equal(sb_track_run_close(&run), 0);
  assert_false(found);
  assert_true(rows == 0);
  SbStatsOptions o;
  sb_stats_options_default(&o);
  o.uncertainty = PETSC_TRUE;
  assert_int_equal(sb_stats_compute(dir, &o, &b), 0);
  printf("  wetting impacts: %lld films, %lld dried, KM mean %.17g s\n", b.cohort, b.cohort_dry,
         b.km.rmean);
  assert_true(b.has_km && !b.cohort_table && b.cohort_exact);
  assert_true(b.cohort == a.cohort && b.cohort_dry == a.cohort_dry && b.km.rmean == a.km.rmean);
  sb_stats_free(&a);
  sb_stats_free(&b);
}

int main(int argc, char **argv) {
  /* --write DIR N T M S SEED: one synthetic run with films (tests/cli/fit_predict.sh) */
  if (argc == 8 && !strcmp(argv[1], "--write")) {
    PetscInitializeNoArguments();
    sb_error_install();
    rng_state = strtoull(argv[7], NULL, 10);
    run_films(argv[2], atoi(argv[3]), atof(argv[4]), atof(argv[5]), atof(argv[6]), 1, NULL);
    PetscFinalize();
    return 0;
  }
  if (argc > 1) trials = atoi(argv[1]);
  if (argc > 2) boots = atoi(argv[2]);
#ifdef __SANITIZE_ADDRESS__
  /* the sanitizer build checks the same code for memory errors on fewer trials (its band
   * is wider accordingly); the 200-trial study runs in the plain build */
  else
    trials = 40;
#endif
  if (trials < 1) trials = 200;
  PetscInitializeNoArguments();
  sb_error_install();
  /* memory-backed when there is one: 3200 small track files */
  strcpy(dir, access("/dev/shm", W_OK) ? "/tmp/sb_coverageXXXXXX" : "/dev/shm/sb_coverageXXXXXX");
  if (!mkdtemp(dir)) return 1;
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_open_table),
                                     cmocka_unit_test(test_coverage)};
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  char cmd[128];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
  if (system(cmd)) rc = 1;
  PetscFinalize();
  return rc;
}
