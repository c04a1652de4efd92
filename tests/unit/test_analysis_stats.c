/* `stats` on a run directory of hand-made events (two rank files) written with the
 * tracker: moments (22)-(24), skewness, percentiles, histograms and windows against
 * values worked out by hand below; the summary path equals the event path; stats.csv.
 *
 * Run with `--write DIR` it only writes that run directory (tests/cli/stats.sh uses it).
 *
 * Run end 10 s, t_evap window 4 s -> [6, 10], impact window 2 s -> [8, 10].
 * Impacts (t, x_s, v): rank 0 (1, 0.9, 9) (8, 0.3, 2) (9, 0.4, 4);
 *                      rank 1 (8.5, 0.5, 6) (10, 0.8, 8) (7.9, 0.1, 1).
 *   x_s in window {0.3, 0.4, 0.5, 0.8}: mu0 0.5, deviations -0.2 -0.1 0 0.3,
 *     mu1 0.14/4 = 0.035, mu2 0.018/4 = 0.0045, skewness 0.0045/0.035^1.5 = 0.68724319;
 *     p10 (h = 0.3) 0.33, p50 (h = 1.5) 0.45, p90 (h = 2.7) 0.71.
 *   v in window {2, 4, 6, 8}: mu0 5, mu1 20/4 = 5, mu2 0, skewness 0; p10 2.6 p50 5 p90 7.4.
 * Dry-outs (particle, t_wet, t_dry, t_evap): rank 0 (1, 0.5, 2, 1.5) (1, 6.5, 7, 0.5)
 *   (2, 3, 6, 3); rank 1 (3, 8, 9, 1) (4, 8, 10, 2).
 *   t_evap in window {0.5, 3, 1, 2}: mu0 1.625, deviations -1.125 1.375 -0.625 0.375,
 *     mu1 3.6875/4 = 0.921875, mu2 0.984375/4 = 0.24609375, skewness 0.27803056;
 *     p10 0.65, p50 1.5, p90 2.7.
 * Every event, window 0:10: x_s {0.9, 0.3, 0.4, 0.5, 0.8, 0.1}: mu0 0.5, deviations
 *   0.4 -0.2 -0.1 0 0.3 -0.4: mu1 0.46/6, mu2 (0.064 - 0.008 - 0.001 + 0.027 - 0.064)/6
 *   = 0.018/6 = 0.003.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <hdf5.h>
#include "analysis/sb_stats.h"
#include "core/sb_csv.h"
#include "core/sb_error.h"
#include "track/sb_tracker.h"

static char dir[80];

static int write_run(const char *d) {
  SbTrackOptions opt;
  SbCase c;
  if (sb_case_create_explain(&c) || sb_track_read_options(c, &opt) || sb_case_destroy(&c))
    return -1;
  opt.t_evap_window = 4;
  opt.impact_window = 2;
  opt.record_windows = PETSC_FALSE; /* every event in the files: stats --window over them all */
  const SbImpact imp[2][3] = {
      {{.t = 1, .particle = 1, .x_s = 0.9, .v = 9, .mass = 1e-12, .wetting = 1},
       {.t = 8, .particle = 2, .x_s = 0.3, .v = 2, .mass = 1e-12},
       {.t = 9, .particle = 1, .x_s = 0.4, .v = 4, .mass = 1e-12}},
      {{.t = 8.5, .particle = 3, .x_s = 0.5, .v = 6, .mass = 1e-12},
       {.t = 10, .particle = 4, .x_s = 0.8, .v = 8, .mass = 1e-12},
       {.t = 7.9, .particle = 3, .x_s = 0.1, .v = 1, .mass = 1e-12}},
  };
  const SbDryout dry[2][3] = {
      {{1, 0.5, 2, 1.5, 1e-12, 1}, {1, 6.5, 7, 0.5, 1e-12, 1}, {2, 3, 6, 3, 1e-12, 1}},
      {{3, 8, 9, 1, 1e-12, 1}, {4, 8, 10, 2, 1e-12, 1}},
  };
  const int ndry[2] = {3, 2};
  for (int r = 0; r < 2; r++) {
    SbTrackerSetup su = {
        .rundir = d, .rank = r, .nranks = 2, .options = &opt, .t_end = 10, .n_droplet = 100};
    SbTracker tr;
    if (sb_tracker_create(&su, &tr)) return -1;
    for (int i = 0; i < 3; i++)
      if (sb_tracker_impact(tr, &imp[r][i])) return -1;
    for (int i = 0; i < ndry[r]; i++)
      if (sb_tracker_dryout(tr, &dry[r][i])) return -1;
    if (sb_tracker_destroy(&tr)) return -1;
  }
  return 0;
}

static int setup(void **state) {
  strcpy(dir, "/tmp/sb_statsXXXXXX");
  if (!mkdtemp(dir)) return -1;
  strcat(dir, "/runA");
  char cmd[128];
  snprintf(cmd, sizeof cmd, "mkdir -p '%s'", dir);
  if (system(cmd)) return -1;
  return write_run(dir);
}

static int teardown(void **state) {
  char cmd[128];
  snprintf(cmd, sizeof cmd, "rm -rf '%.*s'", (int)(strlen(dir) - 5), dir);
  return system(cmd);
}

static void near(const char *what, double got, double want, double tol) {
  double e = fabs(got - want);
  printf("  %-22s %.17g  (hand %.17g, error %.1e)\n", what, got, want, e);
  assert_true(e <= tol);
}

static const double want[SB_TRACK_NQ][5] = {
    /* n, mu0, mu1, mu2, skewness */
    {4, 1.625, 0.921875, 0.24609375, 0.27803055565396284},
    {4, 0.5, 0.035, 0.0045, 0.6872431934890911},
    {4, 5, 5, 0, 0},
};
static const double want_pct[SB_TRACK_NQ][3] = {
    {0.65, 1.5, 2.7}, {0.33, 0.45, 0.71}, {2.6, 5, 7.4}};

static void check_moments(const SbRunStats *s, double tol) {
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    const SbMoments *m = &s->q[q].m;
    char what[64];
    assert_true(m->n == want[q][0]);
    snprintf(what, sizeof what, "mu0 %s", sb_track_quantity_name(q));
    near(what, sb_moments_mu0(m), want[q][1], tol * fabs(want[q][1]));
    snprintf(what, sizeof what, "mu1 %s", sb_track_quantity_name(q));
    near(what, sb_moments_mu1(m), want[q][2], tol * fabs(want[q][2]));
    snprintf(what, sizeof what, "mu2 %s", sb_track_quantity_name(q));
    /* mu2 of v is 0: the scale is mu1^1.5 */
    near(what, sb_moments_mu2(m), want[q][3], tol * pow(want[q][2], 1.5));
    snprintf(what, sizeof what, "skewness %s", sb_track_quantity_name(q));
    near(what, sb_moments_skewness(m), want[q][4], tol);
  }
}

static void test_default_windows(void **state) {
  SbStatsOptions o;
  SbRunStats s;
  sb_stats_options_default(&o);
  assert_int_equal(sb_stats_compute(dir, &o, &s), 0);
  assert_string_equal(s.id, "runA");
  assert_true(s.nfiles == 2 && s.complete && s.impacts == 6 && s.dryouts == 5);
  for (int q = 0; q < SB_TRACK_NQ; q++)
    assert_true(s.q[q].from_summary);
  assert_true(s.q[SB_TRACK_T_EVAP].window[0] == 6 && s.q[SB_TRACK_T_EVAP].window[1] == 10);
  assert_true(s.q[SB_TRACK_V_IMP].window[0] == 8 && s.q[SB_TRACK_V_IMP].window[1] == 10);
  printf(" from the summaries:\n");
  check_moments(&s, 1e-14);
  sb_stats_free(&s);
}

static void test_events_percentiles_histogram(void **state) {
  SbStatsOptions o;
  SbRunStats s;
  sb_stats_options_default(&o);
  assert_int_equal(sb_stats_parse_percentiles("10,50,90", "--percentiles", &o), 0);
  o.nbins = 2;
  assert_int_equal(sb_stats_compute(dir, &o, &s), 0);
  for (int q = 0; q < SB_TRACK_NQ; q++)
    assert_false(s.q[q].from_summary);
  printf(" from the events:\n");
  check_moments(&s, 1e-14);
  for (int q = 0; q < SB_TRACK_NQ; q++)
    for (int k = 0; k < 3; k++) {
      char what[64];
      snprintf(what, sizeof what, "p%g %s", o.pct[k], sb_track_quantity_name(q));
      near(what, s.q[q].pct_value[k], want_pct[q][k], 1e-14 * want_pct[q][k]);
    }
  /* v {2, 4, 6, 8} in [2, 5) [5, 8]; x_s {0.3, 0.4, 0.5, 0.8} in [0.3, 0.55) [0.55, 0.8];
   * t_evap {0.5, 1, 2, 3} in [0.5, 1.75) [1.75, 3] */
  const SbQuantityStats *v = &s.q[SB_TRACK_V_IMP], *x = &s.q[SB_TRACK_X_S_IMP],
                        *t = &s.q[SB_TRACK_T_EVAP];
  assert_true(v->nbins == 2 && v->lo == 2 && v->hi == 8 && v->count[0] == 2 && v->count[1] == 2);
  assert_true(x->nbins == 2 && x->lo == 0.3 && x->hi == 0.8 && x->count[0] == 3 &&
              x->count[1] == 1);
  assert_true(t->count[0] == 2 && t->count[1] == 2);
  sb_stats_free(&s);
}

/* The run's own histograms (default bins: 100 over [0, 30 s], [0, 1], [0, 50 m/s]):
 * t_evap {0.5, 3, 1, 2} in bins 1, 10, 3, 6 (width 0.3 s); x_s {0.3, 0.4, 0.5, 0.8} in
 * 30, 40, 50, 80; v {2, 4, 6, 8} in 4, 8, 12, 16 (width 0.5 m/s). */
static void test_fixed_histograms(void **state) {
  SbStatsOptions o;
  SbRunStats s;
  sb_stats_options_default(&o);
  o.hist_fixed = PETSC_TRUE;
  assert_int_equal(sb_stats_compute(dir, &o, &s), 0);
  const int bins[SB_TRACK_NQ][4] = {{1, 10, 3, 6}, {30, 40, 50, 80}, {4, 8, 12, 16}};
  const double hi[SB_TRACK_NQ] = {30, 1, 50};
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    const SbQuantityStats *qs = &s.q[q];
    assert_true(qs->from_summary);
    assert_true(qs->nbins == 100 && qs->lo == 0 && qs->hi == hi[q]);
    assert_true(qs->underflow == 0 && qs->overflow == 0);
    uint64_t total = 0;
    for (int k = 0; k < 100; k++)
      total += qs->count[k];
    assert_true(total == 4);
    for (int i = 0; i < 4; i++)
      assert_true(qs->count[bins[q][i]] == 1);
  }
  sb_stats_free(&s);
  /* with --window there is no fixed histogram of that window */
  o.window_set = PETSC_TRUE;
  o.window[0] = 0;
  o.window[1] = 1;
  sb_error_clear();
  assert_int_equal(sb_stats_compute(dir, &o, &s), SB_ERR_USER);
  printf("  --hist fixed with --window: %s\n", sb_error_message());
  sb_error_clear();
}

static void test_window_option(void **state) {
  SbStatsOptions o;
  SbRunStats s;
  sb_stats_options_default(&o);
  o.window_set = PETSC_TRUE;
  o.window[0] = 0;
  o.window[1] = 10;
  assert_int_equal(sb_stats_compute(dir, &o, &s), 0);
  const SbMoments *m = &s.q[SB_TRACK_X_S_IMP].m;
  printf(" window 0:10:\n");
  assert_true(m->n == 6 && s.q[SB_TRACK_T_EVAP].m.n == 5);
  near("mu0 x_s_imp", sb_moments_mu0(m), 0.5, 1e-15);
  near("mu1 x_s_imp", sb_moments_mu1(m), 0.46 / 6, 1e-15);
  near("mu2 x_s_imp", sb_moments_mu2(m), 0.003, 1e-15);
  /* an empty window: n 0, NaN moments */
  o.window[0] = 20;
  o.window[1] = 30;
  assert_int_equal(sb_stats_compute(dir, &o, &s), 0);
  assert_true(s.q[SB_TRACK_V_IMP].m.n == 0 && isnan(sb_moments_mu0(&s.q[SB_TRACK_V_IMP].m)));
  sb_stats_free(&s);
}

static void test_run_csv(void **state) {
  assert_int_equal(sb_stats_write_run_csv(dir), 0);
  char path[160];
  snprintf(path, sizeof path, "%s/stats.csv", dir);
  SbCsv *csv;
  assert_int_equal(sb_csv_read(path, 1, &csv), 0);
  assert_int_equal(csv->nrow, 1);
  assert_int_equal(csv->ncol, 13);
  assert_string_equal(sb_csv_cell(csv, 0, sb_csv_column(csv, "id")), "runA");
  const char *names[] = {"t_evap", "x_s_imp", "v_imp"};
  for (int q = 0; q < 3; q++) {
    const char *prefix[] = {"n", "mu0", "mu1", "mu2"};
    for (int k = 0; k < 4; k++) {
      char col[32];
      double v;
      snprintf(col, sizeof col, "%s_%s", prefix[k], names[q]);
      int c = sb_csv_column(csv, col);
      assert_true(c > 0);
      assert_int_equal(sb_csv_number(csv, 0, c, &v), 0);
      double tol = k == 3 ? 1e-14 * pow(want[q][2], 1.5) : 1e-14 * fabs(want[q][k]);
      assert_true(fabs(v - want[q][k]) <= tol);
    }
  }
  assert_int_equal(sb_csv_destroy(&csv), 0);
}

/* A file its tracker never closed (complete = 0): no summary, no windows -> every event. */
static void test_incomplete(void **state) {
  char path[160];
  snprintf(path, sizeof path, "%s/track_0001.h5", dir);
  hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
  assert_true(f >= 0);
  hid_t a = H5Aopen(f, "complete", H5P_DEFAULT);
  long long zero = 0;
  assert_true(H5Awrite(a, H5T_NATIVE_LLONG, &zero) >= 0);
  H5Aclose(a);
  H5Fclose(f);
  SbStatsOptions o;
  SbRunStats s;
  sb_stats_options_default(&o);
  assert_int_equal(sb_stats_compute(dir, &o, &s), 0);
  assert_false(s.complete);
  assert_true(isinf(s.q[SB_TRACK_X_S_IMP].window[0]) && s.q[SB_TRACK_X_S_IMP].m.n == 6);
  assert_false(s.q[SB_TRACK_X_S_IMP].from_summary);
  near("mu2 x_s_imp (all)", sb_moments_mu2(&s.q[SB_TRACK_X_S_IMP].m), 0.003, 1e-15);
  f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
  a = H5Aopen(f, "complete", H5P_DEFAULT);
  long long one = 1;
  H5Awrite(a, H5T_NATIVE_LLONG, &one);
  H5Aclose(a);
  H5Fclose(f);
}

/* Standard errors and censoring of the hand-made run.  The grid has 64 bins (the
 * minimum) over [6, 10]; every event has a bin of its own, so at blocking level 0
 * SE^2 = (64/63) sum psi^2 / N^2 and n_eff = N 63/64.  t_evap deviations -1.125 1.375
 * -0.625 0.375: sum psi0^2 = 3.6875; psi1 = d^2 - mu1 = 0.34375 0.96875 -0.53125
 * -0.78125, sum psi1^2 = 1.94921875.  The t_evap cohort: films wetted in [6, 10] are
 * the three dry-outs with t_wet 6.5, 8, 8 (lifetimes 0.5, 1, 2), none open: KM
 * restricted mean to 2 s = 0.5 + 0.5 (2/3) + 1 (1/3) = 7/6, median 1 s. */
static void test_uncertainty(void **state) {
  SbStatsOptions o;
  SbRunStats s;
  sb_stats_options_default(&o);
  o.uncertainty = PETSC_TRUE;
  assert_int_equal(sb_stats_compute(dir, &o, &s), 0);
  check_moments(&s, 1e-14);
  assert_true(s.nbin == 64 && s.grid[0] == 6 && s.grid[1] == 10);
  const SbQuantityStats *t = &s.q[SB_TRACK_T_EVAP];
  assert_true(t->has_se && t->level[0] == 0 && t->level[1] == 0);
  near("SE mu0 t_evap", t->se[0], sqrt(64.0 / 63 * 3.6875 / 16), 1e-14);
  near("SE mu1 t_evap", t->se[1], sqrt(64.0 / 63 * 1.94921875 / 16), 1e-14);
  near("n_eff mu0 t_evap", t->n_eff[0], 4 * 63.0 / 64, 1e-13);
  assert_true(s.has_km && s.open_known && s.open_films == 0);
  assert_true(s.cohort == 3 && s.cohort_dry == 3 && s.km.censored == 0);
  near("KM restricted mean", s.km.rmean, 7.0 / 6, 1e-15);
  assert_true(s.km.median == 1 && s.km.tau == 2);
  /* a linear combination: the SE of mu0 alone, and 2 mu0 twice it */
  double c[SB_TRACK_NQ][3] = {{1, 0, 0}, {0, 0, 0}, {0, 0, 0}}, se;
  assert_int_equal(sb_stats_linear_se(&s, c, &se, NULL), 0);
  near("linear SE mu0", se, t->se[0], 1e-14);
  c[0][0] = 2;
  assert_int_equal(sb_stats_linear_se(&s, c, &se, NULL), 0);
  near("linear SE 2 mu0", se, 2 * t->se[0], 1e-14);
  sb_stats_free(&s);
}

static void test_bad_percentiles(void **state) {
  SbStatsOptions o;
  sb_stats_options_default(&o);
  const char *bad[] = {"10,,90", "abc", "101", "-1", "50,"};
  for (int i = 0; i < 5; i++) {
    sb_error_clear();
    assert_int_equal(sb_stats_parse_percentiles(bad[i], "--percentiles", &o), SB_ERR_USER);
    printf("  '%s': %s\n", bad[i], sb_error_message());
  }
  sb_error_clear();
  assert_int_equal(sb_stats_parse_percentiles("2.5, 97.5", "--percentiles", &o), 0);
  assert_true(o.npct == 2 && o.pct[0] == 2.5 && o.pct[1] == 97.5);
}

int main(int argc, char **argv) {
  PetscInitializeNoArguments();
  sb_error_install();
  int rc;
  if (argc == 3 && !strcmp(argv[1], "--write")) {
    rc = write_run(argv[2]) ? 1 : 0;
  } else {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_default_windows), cmocka_unit_test(test_events_percentiles_histogram),
        cmocka_unit_test(test_window_option),   cmocka_unit_test(test_fixed_histograms),
        cmocka_unit_test(test_run_csv),         cmocka_unit_test(test_incomplete),
        cmocka_unit_test(test_bad_percentiles), cmocka_unit_test(test_uncertainty),
    };
    rc = cmocka_run_group_tests(tests, setup, teardown);
  }
  PetscFinalize();
  return rc;
}
