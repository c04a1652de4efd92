/* The tracker's HDF5 files: a small synthetic spray (particles wetted by random impacts,
 * films evaporating exponentially) is written through the tracker with a small buffer,
 * read back record by record, its summaries compared with moments computed here in
 * extended precision, the mass balance and film checks passed and failed on purpose,
 * and damaged files rejected with one-line user errors. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>
#include <hdf5.h>
#include "core/sb_error.h"
#include "track/sb_track_check.h"
#include "track/sb_track_read.h"
#include "track/sb_tracker.h"

#define NP    40
#define NMAX  200000
#define DT    1e-3
#define T_END 3.0

/* the value a single-precision field of the file holds */
#define F(x) ((double)(float)(x))

static uint64_t rng = 12345;
static double uniform(void) {
  rng ^= rng << 13;
  rng ^= rng >> 7;
  rng ^= rng << 17;
  return (double)(rng >> 11) / 9007199254740992.0;
}

typedef struct {
  SbImpact *imp;
  SbDryout *dry;
  size_t nimp, ndry;
  double water, solids; /* deposited, summed as the particle store would */
  long long open;
  SbOpenFilm opened[NP]; /* the films open at the end, as handed to the tracker */
} Synthetic;

static char dir[64];
static SbTrackOptions opt;
static Synthetic syn[2]; /* two ranks */

/* Rank r owns the particles with id % 2 == r. */
static int write_rank(int r, Synthetic *s) {
  SbTrackerSetup su = {.rundir = dir,
                       .rank = r,
                       .nranks = 2,
                       .options = &opt,
                       .t_start = 0,
                       .t_end = T_END,
                       .n_droplet = 1000,
                       .threshold = 2e-10};
  SbTracker tr;
  if (sb_tracker_create(&su, &tr)) return -1;
  SbFilmState film[NP];
  double ms[NP];
  for (int p = 0; p < NP; p++) {
    sb_track_film_init(&film[p]);
    ms[p] = 0;
  }
  s->imp = malloc(sizeof *s->imp * NMAX);
  s->dry = malloc(sizeof *s->dry * NMAX);
  int nsteps = (int)lround(T_END / DT);
  for (int k = 1; k <= nsteps; k++) {
    double t = k * DT;
    for (int p = r; p < NP; p += 2) {
      if (uniform() < 0.02) {
        SbImpact e = {.t = t,
                      .particle = 1000 + p,
                      .x_s = 0.3 + 0.5 * uniform(),
                      .v = 2 + 8 * uniform(),
                      .mass = 1e-12 * (1 + uniform()),
                      .x = {uniform(), uniform(), t}};
        double m = su.n_droplet * e.mass;
        s->water += m * (1 - e.x_s);
        s->solids += m * e.x_s;
        ms[p] += m * (1 - e.x_s);
        e.wetting = sb_track_film_deposit(&film[p], t, m * (1 - e.x_s));
        if (sb_tracker_impact(tr, &e)) return -1;
        s->imp[s->nimp++] = e;
      }
      ms[p] *= exp(-DT / 0.05);
      SbDryout d;
      if (sb_track_film_update(&film[p], 1000 + p, t, ms[p], su.threshold, &d)) {
        if (sb_tracker_dryout(tr, &d)) return -1;
        s->dry[s->ndry++] = d;
        ms[p] = 0;
      }
    }
  }
  for (int p = r; p < NP; p += 2)
    if (sb_track_film_is_wet(&film[p])) {
      SbOpenFilm f = {1000 + p, film[p].t_wet, film[p].water, film[p].impacts};
      if (sb_tracker_open_film(tr, &f)) return -1;
      s->opened[s->open++] = f;
    }
  return sb_tracker_destroy(&tr) ? -1 : 0;
}

static int setup(void **state) {
  strcpy(dir, "/tmp/sb_track_writerXXXXXX");
  if (!mkdtemp(dir)) return -1;
  SbCase c;
  if (sb_case_create_explain(&c) || sb_track_read_options(c, &opt) || sb_case_destroy(&c))
    return -1;
  opt.buffer = 16;                  /* many appends */
  opt.record_windows = PETSC_FALSE; /* every event in the files: compared one by one */
  opt.t_evap_window = 1.0;
  opt.impact_window = 0.5;
  opt.hist_bins = 20;
  opt.hist_v_imp_max = 10;
  opt.hist_t_evap_max = 0.5;
  for (int r = 0; r < 2; r++)
    if (write_rank(r, &syn[r])) return -1;
  printf("  synthetic run in %s: %zu + %zu impacts, %zu + %zu dry-outs, %lld + %lld open films\n",
         dir, syn[0].nimp, syn[1].nimp, syn[0].ndry, syn[1].ndry, syn[0].open, syn[1].open);
  return 0;
}

static int teardown(void **state) {
  char cmd[128];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
  for (int r = 0; r < 2; r++) {
    free(syn[r].imp);
    free(syn[r].dry);
  }
  return system(cmd);
}

typedef struct {
  size_t k[2]; /* read so far, per rank file */
  int file, bad;
} ReadCtx;

static PetscErrorCode check_impacts(void *vctx, const SbImpact *e, size_t n) {
  ReadCtx *c = vctx;
  for (size_t i = 0; i < n; i++) {
    int r = (int)(e[i].particle % 2);
    const SbImpact *w = &syn[r].imp[c->k[r]++];
    /* t exact, the single-precision fields as the nearest float */
    if (e[i].t != w->t || e[i].particle != w->particle || e[i].x_s != w->x_s || e[i].v != w->v ||
        e[i].mass != F(w->mass) || e[i].x[0] != F(w->x[0]) || e[i].x[1] != F(w->x[1]) ||
        e[i].x[2] != F(w->x[2]) || e[i].wetting != w->wetting)
      c->bad++;
    if (fabs(e[i].mass - w->mass) > 0x1p-24 * w->mass) c->bad++; /* half an ulp of float */
  }
  return 0;
}

static PetscErrorCode check_dryouts(void *vctx, const SbDryout *e, size_t n) {
  ReadCtx *c = vctx;
  for (size_t i = 0; i < n; i++) {
    int r = (int)(e[i].particle % 2);
    const SbDryout *w = &syn[r].dry[c->k[r]++];
    if (e[i].particle != w->particle || e[i].t_wet != w->t_wet || e[i].t_dry != w->t_dry ||
        e[i].t_evap != w->t_evap || e[i].water != F(w->water) || e[i].impacts != w->impacts)
      c->bad++;
  }
  return 0;
}

static void test_round_trip(void **state) {
  SbTrackRun run;
  assert_int_equal(sb_track_run_open(dir, &run), 0);
  assert_int_equal(sb_track_run_nfiles(run), 2);
  assert_non_null(strstr(sb_track_run_file(run, 1), "track_0001.h5"));
  assert_true(sb_track_run_complete(run));
  long long ni, nd;
  assert_int_equal(sb_track_run_counts(run, &ni, &nd), 0);
  assert_true(ni == (long long)(syn[0].nimp + syn[1].nimp) &&
              nd == (long long)(syn[0].ndry + syn[1].ndry));
  assert_true(syn[0].ndry > 50 && syn[1].nimp > 500); /* the sample means something */
  ReadCtx c = {{0, 0}, 0, 0};
  assert_int_equal(sb_track_run_impacts(run, check_impacts, &c), 0);
  assert_true(c.k[0] == syn[0].nimp && c.k[1] == syn[1].nimp);
  assert_int_equal(c.bad, 0);
  ReadCtx d = {{0, 0}, 0, 0};
  assert_int_equal(sb_track_run_dryouts(run, check_dryouts, &d), 0);
  assert_true(d.k[0] == syn[0].ndry && d.k[1] == syn[1].ndry);
  assert_int_equal(d.bad, 0);
  double ndrop;
  assert_int_equal(sb_track_run_n_droplet(run, &ndrop), 0);
  assert_true(ndrop == 1000);
  assert_int_equal(sb_track_run_close(&run), 0);
  assert_null(run);
}

/* Two-pass moments of quantity q over the window, from the events kept here. */
static void direct(SbTrackQuantity q, const double w[2], long double m[4], double lo, double hi,
                   int nb, uint64_t *hist) {
  long double s = 0, n = 0;
  for (int pass = 0; pass < 2; pass++) {
    for (int r = 0; r < 2; r++) {
      size_t ne = q == SB_TRACK_T_EVAP ? syn[r].ndry : syn[r].nimp;
      for (size_t i = 0; i < ne; i++) {
        double t = q == SB_TRACK_T_EVAP ? syn[r].dry[i].t_dry : syn[r].imp[i].t;
        double x = q == SB_TRACK_T_EVAP    ? syn[r].dry[i].t_evap
                   : q == SB_TRACK_X_S_IMP ? syn[r].imp[i].x_s
                                           : syn[r].imp[i].v;
        if (!(t >= w[0] && t <= w[1])) continue;
        if (pass == 0) {
          s += x;
          n += 1;
          if (x >= lo && x <= hi) {
            int k = (int)((x - lo) / (hi - lo) * nb);
            hist[k < nb ? k : nb - 1]++;
          }
        } else {
          long double dd = x - m[1];
          m[2] += dd * dd;
          m[3] += dd * dd * dd;
        }
      }
    }
    if (pass == 0) {
      m[0] = n;
      m[1] = s / n;
      m[2] = m[3] = 0;
    }
  }
  m[2] /= m[0];
  m[3] /= m[0];
}

static void test_summary(void **state) {
  SbTrackRun run;
  assert_int_equal(sb_track_run_open(dir, &run), 0);
  const double want_w[SB_TRACK_NQ][2] = {{2.0, 3.0}, {2.5, 3.0}, {2.5, 3.0}};
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    double w[2];
    PetscBool found;
    assert_int_equal(sb_track_run_window(run, q, w, &found), 0);
    assert_true(found && w[0] == want_w[q][0] && w[1] == want_w[q][1]);
    SbMoments mw, ma;
    SbHistogram h;
    assert_int_equal(sb_track_run_summary(run, q, &mw, &ma, &h, &found), 0);
    assert_true(found);
    long double m[4] = {0, 0, 0, 0};
    uint64_t hist[20] = {0};
    direct(q, w, m, h.lo, h.hi, h.nbins, hist);
    double e0 = fabs((double)((sb_moments_mu0(&mw) - m[1]) / m[1]));
    double e1 = fabs((double)((sb_moments_mu1(&mw) - m[2]) / m[2]));
    double e2 = fabs((double)((sb_moments_mu2(&mw) - m[3]) / m[3]));
    printf("  %-7s window [%g, %g]: n %g (direct %Lg), rel. errors mu0 %.1e mu1 %.1e mu2 %.1e\n",
           sb_track_quantity_name(q), w[0], w[1], mw.n, m[0], e0, e1, e2);
    assert_true(mw.n == (double)m[0] && mw.n > 20);
    assert_true(e0 < 1e-12 && e1 < 1e-12 && e2 < 1e-11);
    assert_int_equal(h.nbins, 20);
    uint64_t inside = 0;
    for (int k = 0; k < 20; k++) {
      assert_true(h.count[k] == hist[k]);
      inside += h.count[k];
    }
    assert_true((double)(inside + h.underflow + h.overflow) == mw.n);
    size_t nall = q == SB_TRACK_T_EVAP ? syn[0].ndry + syn[1].ndry : syn[0].nimp + syn[1].nimp;
    assert_true(ma.n == (double)nall);
    sb_histogram_free(&h);
  }
  long long wet, open;
  PetscBool found;
  assert_int_equal(sb_track_run_films(run, &wet, &open, &found), 0);
  assert_true(found && open == syn[0].open + syn[1].open);
  assert_int_equal(sb_track_run_close(&run), 0);
}

/* The open-film table read back: rank 0's rows, then rank 1's, as handed over. */
typedef struct {
  long long n;
  int bad;
} OpenRead;

static PetscErrorCode on_open(void *ctx, const SbOpenFilm *f, size_t n) {
  OpenRead *r = ctx;
  for (size_t i = 0; i < n; i++, r->n++) {
    long long k = r->n;
    const Synthetic *s = k < syn[0].open ? &syn[0] : &syn[1];
    const SbOpenFilm *w = &s->opened[k < syn[0].open ? k : k - syn[0].open];
    if (k >= syn[0].open + syn[1].open || f[i].particle != w->particle || f[i].t_wet != w->t_wet ||
        f[i].water != F(w->water) || f[i].impacts != w->impacts || !(f[i].water > 0))
      r->bad = 1;
  }
  return 0;
}

static void test_open_films(void **state) {
  (void)state;
  SbTrackRun run;
  assert_int_equal(sb_track_run_open(dir, &run), 0);
  OpenRead r = {0, 0};
  PetscBool found = PETSC_FALSE;
  assert_int_equal(sb_track_run_open_films(run, on_open, &r, &found), 0);
  printf("  open films read back: %lld (written %lld + %lld)\n", r.n, syn[0].open, syn[1].open);
  assert_true(found && !r.bad && r.n == syn[0].open + syn[1].open && r.n > 0);
  long long wet, open;
  assert_int_equal(sb_track_run_films(run, &wet, &open, &found), 0);
  assert_true(found && open == r.n); /* the attribute counts the rows */
  assert_int_equal(sb_track_run_close(&run), 0);
  /* the table's units, as the other tables carry them */
  char path[128];
  snprintf(path, sizeof path, "%s/track_0000.h5", dir);
  hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  assert_true(f >= 0);
  hid_t d = H5Dopen2(f, "open_films", H5P_DEFAULT);
  assert_true(d >= 0);
  assert_true(H5Aexists(d, "units") > 0);
  hid_t t = H5Dget_type(d);
  assert_int_equal((int)H5Tget_size(t), 20);
  H5Tclose(t);
  H5Dclose(d);
  H5Fclose(f);
}

static void test_balance(void **state) {
  double water = syn[0].water + syn[1].water, solids = syn[0].solids + syn[1].solids;
  SbTrackBalance b;
  PetscBool ok;
  char why[256];
  assert_int_equal(sb_track_check_run(dir, water, solids, 1e-12, &b, &ok, why, sizeof why), 0);
  printf("  balance: water %.17g kg (deposited %.17g), solids %.17g kg (deposited %.17g)\n",
         b.water, water, b.solids, solids);
  printf("  films: %lld wettings, %lld dry-outs, %lld open; %lld particles; %s\n", b.wettings,
         b.dryouts, b.open_films, b.particles, ok ? "ok" : why);
  assert_true(ok);
  assert_true(b.particles == NP && b.dryouts <= b.wettings && b.unmatched == 0 &&
              b.overlapping == 0);
  assert_true(fabs(b.water - water) <= 1e-13 * (water + solids));
  /* a deposit the records do not carry: 0.1 % more water */
  assert_int_equal(
      sb_track_check_run(dir, water * 1.001, solids, 1e-12, NULL, &ok, why, sizeof why), 0);
  printf("  with 0.1 %% more water: %s\n", why);
  assert_false(ok);
  assert_non_null(strstr(why, "water"));
  assert_int_equal(
      sb_track_check_run(dir, water, solids * 0.999, 1e-12, NULL, &ok, why, sizeof why), 0);
  assert_false(ok);
  assert_non_null(strstr(why, "solids"));
}

/* A run whose rank file claims a dry-out its particle was never wetted for. */
static void test_bad_films(void **state) {
  char d2[64];
  strcpy(d2, "/tmp/sb_track_badXXXXXX");
  assert_non_null(mkdtemp(d2));
  SbTrackerSetup su = {.rundir = d2, .rank = 0, .options = &opt, .t_end = 1, .n_droplet = 10};
  SbTracker tr;
  assert_int_equal(sb_tracker_create(&su, &tr), 0);
  SbImpact e = {.t = 0.1, .particle = 5, .x_s = 0.5, .v = 1, .mass = 1e-12, .wetting = 1};
  assert_int_equal(sb_tracker_impact(tr, &e), 0);
  SbDryout d = {
      .particle = 5, .t_wet = 0.1, .t_dry = 0.2, .t_evap = 0.1, .water = 5e-12, .impacts = 1};
  assert_int_equal(sb_tracker_dryout(tr, &d), 0);
  d.t_wet = 0.3; /* no wetting of particle 5 at 0.3 s */
  d.t_dry = 0.4;
  assert_int_equal(sb_tracker_dryout(tr, &d), 0);
  assert_int_equal(sb_tracker_destroy(&tr), 0);
  PetscBool ok;
  char why[256];
  SbTrackBalance b;
  assert_int_equal(sb_track_check_run(d2, 5e-12, 5e-12, 1e-12, &b, &ok, why, sizeof why), 0);
  printf("  two dry-outs after one wetting: %s\n", why);
  assert_false(ok);
  assert_true(b.dryouts == 2 && b.wettings == 1);
  /* one wetting, one dry-out, but the open film was not declared: wettings = dry-outs + open */
  assert_int_equal(sb_tracker_create(&su, &tr), 0);
  SbImpact nan_imp = e;
  nan_imp.x_s = NAN;
  sb_error_clear();
  assert_int_equal(sb_tracker_impact(tr, &nan_imp), PETSC_ERR_FP); /* refused, not recorded */
  printf("  NaN x_s: %s\n", sb_error_message());
  sb_error_clear();
  assert_int_equal(sb_tracker_impact(tr, &e), 0);
  e.t = 0.5;
  assert_int_equal(sb_tracker_impact(tr, &e), 0);
  d.t_wet = 0.1;
  d.t_dry = 0.2;
  assert_int_equal(sb_tracker_dryout(tr, &d), 0);
  assert_int_equal(sb_tracker_destroy(&tr), 0);
  assert_int_equal(sb_track_check_run(d2, 10e-12, 10e-12, 1e-12, NULL, &ok, why, sizeof why), 0);
  printf("  open film not declared: %s\n", why);
  assert_false(ok);
  assert_non_null(strstr(why, "open films"));
  char cmd[128];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", d2);
  assert_int_equal(system(cmd), 0);
}

static void expect_user_error(const char *d, const char *what) {
  sb_error_clear();
  SbTrackBalance b;
  PetscErrorCode ierr = sb_track_balance(d, &b);
  printf("  %s: %s\n", what, sb_error_message());
  assert_int_equal(ierr, SB_ERR_USER);
  assert_null(strchr(sb_error_message(), '\n'));
  sb_error_clear();
}

static void test_damaged(void **state) {
  char d2[64], cmd[1024], f[128];
  strcpy(d2, "/tmp/sb_track_damXXXXXX");
  assert_non_null(mkdtemp(d2));
  expect_user_error(d2, "empty directory");
  expect_user_error("/nonexistent/run", "missing directory");
  snprintf(f, sizeof f, "%s/track_0000.h5", d2);
  FILE *fp = fopen(f, "w");
  fputs("not hdf5 at all\n", fp);
  fclose(fp);
  expect_user_error(d2, "text file");
  /* an HDF5 file that is not a track file */
  hid_t h = H5Fcreate(f, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  assert_true(h >= 0);
  H5Fclose(h);
  expect_user_error(d2, "foreign HDF5 file");
  /* a real track file cut at several lengths */
  char src[128];
  snprintf(src, sizeof src, "%s/track_0000.h5", dir);
  FILE *in = fopen(src, "rb");
  fseek(in, 0, SEEK_END);
  long size = ftell(in);
  fclose(in);
  const double cut[] = {0.01, 0.2, 0.5, 0.9, 0.99};
  for (int i = 0; i < 5; i++) {
    snprintf(cmd, sizeof cmd, "head -c %ld '%s' > '%s'", (long)(cut[i] * size), src, f);
    assert_int_equal(system(cmd), 0);
    char what[64];
    snprintf(what, sizeof what, "cut at %.0f %%", 100 * cut[i]);
    expect_user_error(d2, what);
  }
  /* complete files whose summary lost a piece: the second file's histogram, the
   * moments of the first */
  char src1[128], f1[128];
  snprintf(src1, sizeof src1, "%s/track_0001.h5", dir);
  snprintf(f1, sizeof f1, "%s/track_0001.h5", d2);
  const char *what[2] = {"summary/v_imp/hist", "moments"};
  for (int k = 0; k < 2; k++) {
    snprintf(cmd, sizeof cmd, "cp '%s' '%s' && cp '%s' '%s'", src, f, src1, f1);
    assert_int_equal(system(cmd), 0);
    hid_t h = H5Fopen(k ? f : f1, H5F_ACC_RDWR, H5P_DEFAULT);
    assert_true(h >= 0);
    if (k == 0)
      assert_true(H5Ldelete(h, what[0], H5P_DEFAULT) >= 0);
    else
      assert_true(H5Adelete_by_name(h, "summary/v_imp", what[1], H5P_DEFAULT) >= 0);
    H5Fclose(h);
    SbTrackRun run;
    assert_int_equal(sb_track_run_open(d2, &run), 0);
    SbMoments m;
    SbHistogram hist;
    PetscBool found;
    sb_error_clear();
    assert_int_equal(sb_track_run_summary(run, SB_TRACK_V_IMP, &m, NULL, &hist, &found),
                     SB_ERR_USER);
    printf("  summary without %s: %s\n", what[k], sb_error_message());
    assert_null(hist.count);
    sb_error_clear();
    assert_int_equal(sb_track_run_close(&run), 0);
  }
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", d2);
  assert_int_equal(system(cmd), 0);
}

typedef struct {
  long long n, bad;
} CrashCtx;

static PetscErrorCode crash_impacts(void *vctx, const SbImpact *e, size_t n) {
  CrashCtx *c = vctx;
  for (size_t i = 0; i < n; i++, c->n++)
    if (e[i].particle != c->n || e[i].t != 0.01 * (double)c->n) c->bad++;
  return 0;
}

/* A run that dies (the writer's process ends without destroying its tracker): the file
 * holds every record appended before, and says it is incomplete. */
static void test_crash(void **state) {
  char d2[64];
  strcpy(d2, "/tmp/sb_track_crashXXXXXX");
  assert_non_null(mkdtemp(d2));
  pid_t pid = fork();
  assert_true(pid >= 0);
  if (pid == 0) {
    SbTrackOptions o = opt;
    o.buffer = 16;
    SbTrackerSetup su = {.rundir = d2, .options = &o, .t_end = 10, .n_droplet = 1};
    SbTracker tr;
    if (sb_tracker_create(&su, &tr)) _exit(3);
    for (int i = 0; i < 1000; i++) {
      SbImpact e = {.t = 0.01 * i, .particle = i, .x_s = 0.5, .v = 1, .mass = 1e-12};
      if (sb_tracker_impact(tr, &e)) _exit(4);
    }
    _exit(0); /* no destroy: 1000 = 62 x 16 + 8 records, the last 8 still buffered */
  }
  int status;
  assert_int_equal(waitpid(pid, &status, 0), pid);
  assert_true(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  SbTrackRun run;
  assert_int_equal(sb_track_run_open(d2, &run), 0);
  assert_false(sb_track_run_complete(run));
  CrashCtx c = {0, 0};
  assert_int_equal(sb_track_run_impacts(run, crash_impacts, &c), 0);
  printf("  after a crash: %lld of 1000 impacts readable, %lld wrong\n", c.n, c.bad);
  assert_true(c.n == 992 && c.bad == 0);
  PetscBool found;
  double w[2];
  assert_int_equal(sb_track_run_window(run, SB_TRACK_V_IMP, w, &found), 0);
  assert_false(found);
  assert_int_equal(sb_track_run_close(&run), 0);
  char cmd[128];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", d2);
  assert_int_equal(system(cmd), 0);
}

/* A run still writing: the reader sees what was appended (and flushed) so far. */
static void test_live(void **state) {
  char d2[64];
  strcpy(d2, "/tmp/sb_track_liveXXXXXX");
  assert_non_null(mkdtemp(d2));
  int go[2], done[2];
  assert_int_equal(pipe(go), 0);
  assert_int_equal(pipe(done), 0);
  pid_t pid = fork();
  assert_true(pid >= 0);
  if (pid == 0) {
    SbTrackOptions o = opt;
    o.buffer = 16;
    SbTrackerSetup su = {.rundir = d2, .options = &o, .t_end = 10, .n_droplet = 1};
    SbTracker tr;
    char ch = 'x';
    close(go[0]);
    close(done[1]); /* EOF on done[0] if the test gives up */
    if (sb_tracker_create(&su, &tr)) _exit(3);
    for (int i = 0; i < 100; i++) {
      SbImpact e = {.t = 0.01 * i, .particle = i, .x_s = 0.5, .v = 1, .mass = 1e-12};
      if (sb_tracker_impact(tr, &e)) _exit(4);
    }
    if (write(go[1], &ch, 1) != 1 || read(done[0], &ch, 1) != 1) _exit(5);
    _exit(sb_tracker_destroy(&tr) ? 6 : 0);
  }
  char ch = 0;
  close(go[1]);
  close(done[0]);
  assert_int_equal(read(go[0], &ch, 1), 1); /* the writer has appended 6 x 16 records */
  SbTrackRun run;
  assert_int_equal(sb_track_run_open(d2, &run), 0);
  assert_false(sb_track_run_complete(run));
  CrashCtx c = {0, 0};
  assert_int_equal(sb_track_run_impacts(run, crash_impacts, &c), 0);
  assert_int_equal(sb_track_run_close(&run), 0);
  printf("  while the run writes: %lld of 100 impacts readable, %lld wrong\n", c.n, c.bad);
  assert_true(c.n == 96 && c.bad == 0);
  assert_int_equal(write(done[1], &ch, 1), 1);
  int status;
  assert_int_equal(waitpid(pid, &status, 0), pid);
  assert_true(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  assert_int_equal(sb_track_run_open(d2, &run), 0);
  assert_true(sb_track_run_complete(run));
  c = (CrashCtx){0, 0};
  assert_int_equal(sb_track_run_impacts(run, crash_impacts, &c), 0);
  assert_true(c.n == 100 && c.bad == 0);
  assert_int_equal(sb_track_run_close(&run), 0);
  close(go[0]);
  close(done[1]);
  char cmd[128];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", d2);
  assert_int_equal(system(cmd), 0);
}

int main(void) {
  PetscInitializeNoArguments();
  sb_error_install();
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_round_trip), cmocka_unit_test(test_summary),
      cmocka_unit_test(test_open_films), cmocka_unit_test(test_balance),
      cmocka_unit_test(test_bad_films),  cmocka_unit_test(test_damaged),
      cmocka_unit_test(test_crash),      cmocka_unit_test(test_live),
  };
  int rc = cmocka_run_group_tests(tests, setup, teardown);
  PetscFinalize();
  return rc;
}
