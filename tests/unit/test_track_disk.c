/* What the tracker writes to disk (docs/tracking.md "Disk"):
 * - thinning: a stream of known distribution (x_s = U^2, v = -ln U, U uniform) thinned
 *   by track.impact_stride k keeps every k-th impact; the moments of the thinned records
 *   lie within 4 standard errors of the exact ones (estimated from n/k records), the
 *   summaries still count every impact; over 20 independent streams the squared
 *   z-scores of the thinned means average to 1 (the standard errors are honest);
 * - windows: with track.record = windows only the events of the sampling windows are
 *   written, the summaries equal those of a run writing everything bit for bit, the
 *   totals attributes count every event, the run's checks pass (the deposits to 1e-12)
 *   and a statistics window before the recorded events is refused. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "core/sb_error.h"
#include "track/sb_track_check.h"
#include "track/sb_track_read.h"
#include "track/sb_tracker.h"

static char base[64];
static uint64_t rng;
static double uniform(void) { /* in (0, 1) */
  rng ^= rng << 13;
  rng ^= rng >> 7;
  rng ^= rng << 17;
  return ((double)(rng >> 11) + 0.5) / 9007199254740992.0;
}

/* Central moments mu_2..mu_6 of x_s = U^2 (raw moments 1/(2k+1)) and of v = Exp(1). */
static void central_xs(double c[7]) {
  double raw[7];
  for (int k = 0; k <= 6; k++)
    raw[k] = 1.0 / (2 * k + 1);
  double m = raw[1];
  for (int p = 0; p <= 6; p++) {
    double s = 0, binom = 1;
    for (int j = 0; j <= p; j++) {
      s += binom * raw[j] * pow(-m, p - j);
      binom = binom * (p - j) / (j + 1);
    }
    c[p] = s;
  }
  c[1] = m; /* the mean in c[1] */
}
static const double central_v[7] = {1, 1, 1, 2, 9, 44, 265}; /* c[1]: the mean */

/* Standard errors of the mean, population variance and third central moment of n values
 * with central moments c (c[1] the mean). */
static void standard_errors(const double c[7], double n, double se[3]) {
  se[0] = sqrt(c[2] / n);
  se[1] = sqrt((c[4] - c[2] * c[2]) / n);
  se[2] = sqrt((c[6] - c[3] * c[3] - 6 * c[4] * c[2] + 9 * c[2] * c[2] * c[2]) / n);
}

typedef struct {
  SbMoments xs, v;
  long long n;
  double t_last;
  int stride_bad;
  double k, dt;
} Thin;

static PetscErrorCode on_thin(void *vctx, const SbImpact *e, size_t n) {
  Thin *c = vctx;
  for (size_t i = 0; i < n; i++) {
    sb_moments_add(&c->xs, e[i].x_s);
    sb_moments_add(&c->v, e[i].v);
    /* record j is impact j k (t = (j k + 1) dt) */
    if (fabs(e[i].t - (c->n * c->k + 1) * c->dt) > 1e-9 * c->dt) c->stride_bad++;
    c->n++;
  }
  return 0;
}

/* n impacts of the known distribution through a tracker with stride k; the thinned
 * records' moments in *th, the summaries' (every impact) in *all. */
static void thinned_stream(const char *dir, uint64_t seed, long long n, int k, Thin *th,
                           SbMoments all[2]) {
  SbTrackOptions o = {0};
  o.buffer = 4096;
  o.hist_bins = 10;
  o.hist_t_evap_max = 1;
  o.hist_v_imp_max = 10;
  o.impact_stride = k;
  o.deflate = 1;
  const double dt = 1e-5;
  SbTrackerSetup su = {.rundir = dir, .options = &o, .t_end = (double)(n + 1) * dt, .n_droplet = 1};
  SbTracker tr;
  assert_int_equal(sb_tracker_create(&su, &tr), 0);
  rng = seed;
  for (long long i = 0; i < n; i++) {
    double u = uniform(), w = uniform();
    SbImpact e = {.t = (double)(i + 1) * dt,
                  .particle = i % 1000,
                  .x_s = u * u,
                  .v = -log(w),
                  .mass = 1e-12,
                  .x = {0, 0, 0}};
    assert_int_equal(sb_tracker_impact(tr, &e), 0);
  }
  assert_int_equal(sb_tracker_destroy(&tr), 0);
  memset(th, 0, sizeof *th);
  sb_moments_init(&th->xs);
  sb_moments_init(&th->v);
  th->k = k;
  th->dt = dt;
  SbTrackRun run;
  assert_int_equal(sb_track_run_open(dir, &run), 0);
  assert_int_equal(sb_track_run_impacts(run, on_thin, th), 0);
  PetscBool found;
  assert_int_equal(sb_track_run_summary(run, SB_TRACK_X_S_IMP, NULL, &all[0], NULL, &found), 0);
  assert_true(found);
  assert_int_equal(sb_track_run_summary(run, SB_TRACK_V_IMP, NULL, &all[1], NULL, &found), 0);
  SbTrackRecording rec;
  assert_int_equal(sb_track_run_recording(run, &rec), 0);
  assert_true(rec.stride == k && rec.all == (k == 1));
  SbTrackTotals tot;
  assert_int_equal(sb_track_run_totals(run, &tot, &found), 0);
  assert_true(found && tot.impacts == n);
  assert_int_equal(sb_track_run_close(&run), 0);
}

static void within(const char *what, const SbMoments *m, const double c[7], double *z) {
  double se[3], est[3] = {sb_moments_mu0(m), sb_moments_mu1(m), sb_moments_mu2(m)};
  double exact[3] = {c[1], c[2], c[3]};
  standard_errors(c, m->n, se);
  for (int j = 0; j < 3; j++) {
    z[j] = (est[j] - exact[j]) / se[j];
    printf("  %-26s mu%d %.6f (exact %.6f, se %.2e): z %+.2f\n", what, j, est[j], exact[j], se[j],
           z[j]);
    assert_true(fabs(z[j]) < 4);
  }
}

static void test_stride_unbiased(void **state) {
  (void)state;
  char dir[96], cmd[160];
  snprintf(dir, sizeof dir, "%s/thin", base);
  snprintf(cmd, sizeof cmd, "mkdir -p '%s'", dir);
  assert_int_equal(system(cmd), 0);
  double cx[7], z[3];
  central_xs(cx);
  const long long n = 400000;
  const int k = 8;
  Thin th;
  SbMoments all[2];
  thinned_stream(dir, 88172645463325252ull, n, k, &th, all);
  printf("  %lld impacts, stride %d: %lld records\n", n, k, th.n);
  assert_true(th.n == (n + k - 1) / k && th.stride_bad == 0);
  assert_true(all[0].n == (double)n && all[1].n == (double)n); /* the summaries: every one */
  within("x_s = U^2, thinned", &th.xs, cx, z);
  within("v = Exp(1), thinned", &th.v, central_v, z);
  within("x_s = U^2, every impact", &all[0], cx, z);
  within("v = Exp(1), every impact", &all[1], central_v, z);
  /* honest standard errors: 20 streams, the thinned mean's z-score with the standard error
   * estimated from the records themselves, sqrt(mu1 / n_records) */
  double z2 = 0;
  const int streams = 20;
  for (int s = 0; s < streams; s++) {
    thinned_stream(dir, 0x9E3779B97F4A7C15ull * (uint64_t)(s + 1), 20000, k, &th, all);
    double zs = (sb_moments_mu0(&th.v) - 1) / sqrt(sb_moments_mu1(&th.v) / th.v.n);
    z2 += zs * zs / streams;
  }
  printf("  20 streams of 20000 thinned by %d: mean z^2 of the thinned v mean %.3f (chi2_20/20: "
         "99.9 %% within [0.37, 2.35])\n",
         k, z2);
  assert_true(z2 > 0.37 && z2 < 2.35);
}

typedef struct {
  double tmin_imp, tmin_dry;
  long long nimp, ndry;
} Span;

static PetscErrorCode span_imp(void *vctx, const SbImpact *e, size_t n) {
  Span *s = vctx;
  for (size_t i = 0; i < n; i++)
    s->tmin_imp = fmin(s->tmin_imp, e[i].t);
  s->nimp += (long long)n;
  return 0;
}

static PetscErrorCode span_dry(void *vctx, const SbDryout *e, size_t n) {
  Span *s = vctx;
  for (size_t i = 0; i < n; i++)
    s->tmin_dry = fmin(s->tmin_dry, e[i].t_dry);
  s->ndry += (long long)n;
  return 0;
}

/* A synthetic spray of 40 particles over [0, 3] s (the film state machine of the run). */
static void spray(const char *dir, PetscBool windows, double *water, double *solids) {
  SbTrackOptions o = {0};
  o.buffer = 64;
  o.t_evap_window = 1.0;
  o.impact_window = 0.5;
  o.hist_bins = 20;
  o.hist_t_evap_max = 0.5;
  o.hist_v_imp_max = 10;
  o.record_windows = windows;
  o.deflate = 1;
  SbTrackerSetup su = {
      .rundir = dir, .options = &o, .t_end = 3, .n_droplet = 1000, .threshold = 2e-10};
  SbTracker tr;
  assert_int_equal(sb_tracker_create(&su, &tr), 0);
  SbFilmState film[40];
  double ms[40] = {0};
  for (int p = 0; p < 40; p++)
    sb_track_film_init(&film[p]);
  rng = 12345;
  *water = *solids = 0;
  long long open = 0;
  for (int k = 1; k <= 3000; k++) {
    double t = k * 1e-3;
    for (int p = 0; p < 40; p++) {
      if (uniform() < 0.02) {
        SbImpact e = {.t = t,
                      .particle = p,
                      .x_s = 0.3 + 0.5 * uniform(),
                      .v = 2 + 8 * uniform(),
                      .mass = 1e-12 * (1 + uniform()),
                      .x = {uniform(), uniform(), t}};
        double m = 1000 * e.mass;
        *water += m * (1 - e.x_s);
        *solids += m * e.x_s;
        ms[p] += m * (1 - e.x_s);
        e.wetting = sb_track_film_deposit(&film[p], t, m * (1 - e.x_s));
        assert_int_equal(sb_tracker_impact(tr, &e), 0);
      }
      ms[p] *= exp(-1e-3 / 0.05);
      SbDryout d;
      if (sb_track_film_update(&film[p], p, t, ms[p], su.threshold, &d)) {
        assert_int_equal(sb_tracker_dryout(tr, &d), 0);
        ms[p] = 0;
      }
    }
  }
  for (int p = 0; p < 40; p++)
    if (sb_track_film_is_wet(&film[p])) {
      SbOpenFilm f = {p, film[p].t_wet, film[p].water, film[p].impacts};
      assert_int_equal(sb_tracker_open_film(tr, &f), 0);
      open++;
    }
  assert_int_equal(sb_tracker_destroy(&tr), 0);
}

static void test_windows(void **state) {
  (void)state;
  char da[96], dw[96], cmd[256];
  snprintf(da, sizeof da, "%s/all", base);
  snprintf(dw, sizeof dw, "%s/win", base);
  snprintf(cmd, sizeof cmd, "mkdir -p '%s' '%s'", da, dw);
  assert_int_equal(system(cmd), 0);
  double water, solids, w2, s2;
  spray(da, PETSC_FALSE, &water, &solids);
  spray(dw, PETSC_TRUE, &w2, &s2);
  assert_true(water == w2 && solids == s2);
  SbTrackRun ra, rw;
  assert_int_equal(sb_track_run_open(da, &ra), 0);
  assert_int_equal(sb_track_run_open(dw, &rw), 0);
  Span sa = {INFINITY, INFINITY, 0, 0}, sw = {INFINITY, INFINITY, 0, 0};
  assert_int_equal(sb_track_run_impacts(ra, span_imp, &sa), 0);
  assert_int_equal(sb_track_run_dryouts(ra, span_dry, &sa), 0);
  assert_int_equal(sb_track_run_impacts(rw, span_imp, &sw), 0);
  assert_int_equal(sb_track_run_dryouts(rw, span_dry, &sw), 0);
  printf("  everything: %lld impacts from %g s, %lld dry-outs from %g s\n", sa.nimp, sa.tmin_imp,
         sa.ndry, sa.tmin_dry);
  printf("  windows:    %lld impacts from %g s, %lld dry-outs from %g s\n", sw.nimp, sw.tmin_imp,
         sw.ndry, sw.tmin_dry);
  assert_true(sw.tmin_imp >= 2.5 && sw.tmin_dry >= 2.0 && sw.nimp > 100 && sw.ndry > 20);
  assert_true(sw.nimp < sa.nimp / 4 && sw.ndry < sa.ndry);
  SbTrackRecording rec;
  assert_int_equal(sb_track_run_recording(rw, &rec), 0);
  assert_true(rec.impacts[0] == 2.5 && rec.dryouts[0] == 2.0 && rec.impacts[1] == 3 && !rec.all);
  SbTrackTotals tot;
  PetscBool found;
  assert_int_equal(sb_track_run_totals(rw, &tot, &found), 0);
  assert_true(found && tot.impacts == sa.nimp && tot.dryouts == sa.ndry);
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    SbMoments ma, mw, aa, aw;
    PetscBool f1, f2;
    assert_int_equal(sb_track_run_summary(ra, q, &ma, &aa, NULL, &f1), 0);
    assert_int_equal(sb_track_run_summary(rw, q, &mw, &aw, NULL, &f2), 0);
    assert_true(f1 && f2 && ma.n > 20);
    assert_memory_equal(&ma, &mw, sizeof ma); /* the statistics do not change */
    assert_memory_equal(&aa, &aw, sizeof aa);
  }
  /* a window of x_s_imp before 2.5 s is refused, one inside is fine */
  assert_int_equal(sb_track_run_check_window(rw, SB_TRACK_X_S_IMP, (double[]){0, 3}), SB_ERR_USER);
  printf("  window [0, 3] s: %s\n", sb_error_message());
  assert_null(strchr(sb_error_message(), '\n'));
  sb_error_clear();
  assert_int_equal(sb_track_run_check_window(rw, SB_TRACK_X_S_IMP, (double[]){2.6, 3}), 0);
  assert_int_equal(sb_track_run_check_window(rw, SB_TRACK_T_EVAP, (double[]){2.0, INFINITY}), 0);
  assert_int_equal(sb_track_run_check_window(ra, SB_TRACK_X_S_IMP, (double[]){-INFINITY, 3}), 0);
  assert_int_equal(sb_track_run_close(&ra), 0);
  assert_int_equal(sb_track_run_close(&rw), 0);
  /* the run's checks pass on both: the deposits from the totals, the films matched where
   * the wettings are held */
  SbTrackBalance b;
  PetscBool ok;
  char why[256];
  assert_int_equal(sb_track_check_run(dw, water, solids, 1e-12, &b, &ok, why, sizeof why), 0);
  printf("  windows: %s; %lld dry-outs checked against their wetting, %lld not (wetting before "
         "2.5 s)\n",
         ok ? "ok" : why, b.dryouts_recorded - b.unchecked, b.unchecked);
  assert_true(ok && b.unchecked > 0 && b.unmatched == 0 && b.dryouts_recorded > b.unchecked);
  assert_true(b.impacts == sa.nimp && b.impacts_recorded == sw.nimp);
  assert_int_equal(sb_track_check_run(dw, water * 1.001, solids, 1e-12, &b, &ok, why, sizeof why),
                   0);
  assert_false(ok);
  assert_int_equal(sb_track_check_run(da, water, solids, 1e-12, &b, &ok, why, sizeof why), 0);
  assert_true(ok && b.unchecked == 0 && b.impacts_recorded == b.impacts);
}

int main(void) {
  PetscInitializeNoArguments();
  sb_error_install();
  snprintf(base, sizeof base, "/tmp/sb-track-disk-XXXXXX");
  if (!mkdtemp(base)) return 1;
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_stride_unbiased),
                                     cmocka_unit_test(test_windows)};
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  char cmd[128];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", base);
  if (system(cmd)) rc = 1;
  PetscFinalize();
  return rc;
}
