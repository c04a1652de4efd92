#include "analysis/sb_stats.h"
#include "core/sb_path.h"
#include "core/sb_csv.h"
#include "track/sb_track_read.h"
#include <math.h>
#include <unistd.h>
#include <stdlib.h>
#include <string.h>

void sb_stats_options_default(SbStatsOptions *o) {
  memset(o, 0, sizeof *o);
  o->window[0] = -INFINITY;
  o->window[1] = INFINITY;
}

PetscErrorCode sb_stats_parse_percentiles(const char *text, const char *what, SbStatsOptions *o) {
  PetscFunctionBegin;
  o->npct = 0;
  const char *p = text;
  while (1) {
    const char *c = strchr(p, ',');
    size_t len = c ? (size_t)(c - p) : strlen(p);
    char buf[64];
    double v;
    SB_USER_CHECK(len < sizeof buf, "%s: '%s' is not a list of percentiles; give e.g. 10,50,90",
                  what, text);
    memcpy(buf, p, len);
    buf[len] = 0;
    SB_USER_CHECK(sb_parse_double(buf, &v) && v >= 0 && v <= 100,
                  "%s: '%s' is not a percentile between 0 and 100; give e.g. 10,50,90", what, buf);
    SB_USER_CHECK(o->npct < SB_STATS_MAX_PCT, "%s: more than %d percentiles; ask for fewer", what,
                  SB_STATS_MAX_PCT);
    o->pct[o->npct++] = v;
    if (!c) break;
    p = c + 1;
  }
  PetscFunctionReturn(0);
}

typedef struct {
  double *v;
  size_t n, cap;
} SbValues;

typedef struct {
  int64_t particle;
  double t;
} SbWet;

typedef struct {
  int64_t particle;
  double t_wet, t_dry, t_evap;
} SbDry;

typedef struct {
  const double *window[SB_TRACK_NQ];
  SbMomentsStream m[SB_TRACK_NQ];
  SbValues v[SB_TRACK_NQ];
  int keep, oom;
  /* uncertainty: nbin bins over [g0, g1], per quantity n, S1, S2, S3 about shift */
  int nbin;
  double g0, g1;
  double shift[SB_TRACK_NQ];
  int shifted[SB_TRACK_NQ];
  double *bin[SB_TRACK_NQ];  /* 4 * nbin */
  double pw[SB_TRACK_NQ][7]; /* sum (x - shift)^j, j = 0..6 */
  /* censoring: films wetted in the t_evap window, open at the end (the open_films table,
     else the wetting impacts) and dried (the dry-outs) */
  int films;
  SbWet *wet;
  size_t nwet, capwet;
  SbDry *dry;
  size_t ndry, capdry;
  /* time range of the events (first pass, open windows) */
  double tmin, tmax;
} SbCollect;

static void bin_add(SbCollect *c, int q, double x, double t) {
  if (!c->shifted[q]) {
    c->shift[q] = x;
    c->shifted[q] = 1;
  }
  double u = x - c->shift[q], p = 1;
  for (int j = 0; j <= 6; j++, p *= u)
    c->pw[q][j] += p;
  double f = (t - c->g0) / (c->g1 - c->g0) * c->nbin;
  int b = f > 0 ? (int)f : 0;
  if (b >= c->nbin) b = c->nbin - 1;
  double *B = c->bin[q] + 4 * (size_t)b;
  B[0] += 1;
  B[1] += u;
  B[2] += u * u;
  B[3] += u * u * u;
}

static void keep(SbCollect *c, int q, double x, double t) {
  sb_moments_stream_add(&c->m[q], x);
  if (c->nbin) bin_add(c, q, x, t);
  if (!c->keep) return;
  SbValues *v = &c->v[q];
  if (v->n == v->cap) {
    size_t cap = v->cap ? 2 * v->cap : 4096;
    double *t = realloc(v->v, sizeof *t * cap);
    if (!t) {
      c->oom = 1;
      return;
    }
    v->v = t;
    v->cap = cap;
  }
  v->v[v->n++] = x;
}

/* push one record of `size` bytes onto a growing array */
static int push(void **a, size_t *n, size_t *cap, const void *rec, size_t size) {
  if (*n == *cap) {
    size_t nc = *cap ? 2 * *cap : 1024;
    void *t = realloc(*a, size * nc);
    if (!t) return -1;
    *a = t;
    *cap = nc;
  }
  memcpy((char *)*a + size * *n, rec, size);
  (*n)++;
  return 0;
}

static int inside(const double *w, double t) {
  return t >= w[0] && t <= w[1];
}

static PetscErrorCode on_impacts(void *vctx, const SbImpact *e, size_t n) {
  PetscFunctionBegin;
  SbCollect *c = vctx;
  for (size_t i = 0; i < n; i++) {
    if (inside(c->window[SB_TRACK_X_S_IMP], e[i].t)) keep(c, SB_TRACK_X_S_IMP, e[i].x_s, e[i].t);
    if (inside(c->window[SB_TRACK_V_IMP], e[i].t)) keep(c, SB_TRACK_V_IMP, e[i].v, e[i].t);
    if (c->films && e[i].wetting && inside(c->window[SB_TRACK_T_EVAP], e[i].t)) {
      SbWet w = {e[i].particle, e[i].t};
      if (push((void **)&c->wet, &c->nwet, &c->capwet, &w, sizeof w)) c->oom = 1;
    }
  }
  PetscCheck(!c->oom, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory collecting impact values");
  PetscFunctionReturn(0);
}

static PetscErrorCode on_dryouts(void *vctx, const SbDryout *e, size_t n) {
  PetscFunctionBegin;
  SbCollect *c = vctx;
  for (size_t i = 0; i < n; i++) {
    if (inside(c->window[SB_TRACK_T_EVAP], e[i].t_dry))
      keep(c, SB_TRACK_T_EVAP, e[i].t_evap, e[i].t_dry);
    if (c->films && inside(c->window[SB_TRACK_T_EVAP], e[i].t_wet)) {
      SbDry d = {e[i].particle, e[i].t_wet, e[i].t_dry, e[i].t_evap};
      if (push((void **)&c->dry, &c->ndry, &c->capdry, &d, sizeof d)) c->oom = 1;
    }
  }
  PetscCheck(!c->oom, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory collecting dry-out values");
  PetscFunctionReturn(0);
}

static PetscErrorCode range_impacts(void *vctx, const SbImpact *e, size_t n) {
  SbCollect *c = vctx;
  for (size_t i = 0; i < n; i++) {
    if (e[i].t < c->tmin) c->tmin = e[i].t;
    if (e[i].t > c->tmax) c->tmax = e[i].t;
  }
  return 0;
}

static PetscErrorCode range_dryouts(void *vctx, const SbDryout *e, size_t n) {
  SbCollect *c = vctx;
  for (size_t i = 0; i < n; i++) {
    if (e[i].t_wet < c->tmin) c->tmin = e[i].t_wet;
    if (e[i].t_dry > c->tmax) c->tmax = e[i].t_dry;
  }
  return 0;
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static double percentile(const double *x, size_t n, double p) {
  if (!n) return NAN;
  double h = (double)(n - 1) * p / 100;
  size_t k = (size_t)floor(h);
  if (k >= n - 1) return x[n - 1];
  return x[k] + (h - (double)k) * (x[k + 1] - x[k]);
}

static PetscErrorCode finish_quantity(SbQuantityStats *qs, SbValues *v, const SbStatsOptions *o) {
  PetscFunctionBegin;
  for (int k = 0; k < o->npct; k++)
    qs->pct_value[k] = NAN;
  if (!v->n) PetscFunctionReturn(0);
  qsort(v->v, v->n, sizeof *v->v, cmp_double);
  for (int k = 0; k < o->npct; k++)
    qs->pct_value[k] = percentile(v->v, v->n, o->pct[k]);
  if (o->nbins > 0 && !o->hist_fixed) {
    SbHistogram h;
    double lo = v->v[0], hi = v->v[v->n - 1];
    if (!(hi > lo)) {
      lo -= 0.5;
      hi += 0.5;
    }
    PetscCheck(!sb_histogram_init(&h, o->nbins, lo, hi), PETSC_COMM_SELF, PETSC_ERR_MEM,
               "cannot allocate a histogram of %d bins", o->nbins);
    for (size_t i = 0; i < v->n; i++)
      sb_histogram_add(&h, v->v[i]);
    qs->nbins = h.nbins;
    qs->lo = lo;
    qs->hi = hi;
    qs->count = h.count;
  }
  PetscFunctionReturn(0);
}

/* The grid of the influence sums over the union of the windows (open ends: the events'
 * time range, from a first pass over the events). */
static PetscErrorCode setup_grid(SbTrackRun run, SbRunStats *s, SbCollect *c,
                                 double weff[SB_TRACK_NQ][2]) {
  PetscFunctionBegin;
  int open = 0;
  for (int q = 0; q < SB_TRACK_NQ; q++)
    open |= isinf(s->q[q].window[0]) || isinf(s->q[q].window[1]);
  c->tmin = INFINITY;
  c->tmax = -INFINITY;
  if (open) {
    PetscCall(sb_track_run_impacts(run, range_impacts, c));
    PetscCall(sb_track_run_dryouts(run, range_dryouts, c));
  }
  double g0 = INFINITY, g1 = -INFINITY;
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    weff[q][0] = isinf(s->q[q].window[0]) ? c->tmin : s->q[q].window[0];
    weff[q][1] = isinf(s->q[q].window[1]) ? c->tmax : s->q[q].window[1];
    if (weff[q][0] < g0) g0 = weff[q][0];
    if (weff[q][1] > g1) g1 = weff[q][1];
  }
  c->films = 1;
  if (!(g1 > g0) || !isfinite(g0) || !isfinite(g1)) PetscFunctionReturn(0); /* no grid */
  long long most = s->impacts > s->dryouts ? s->impacts : s->dryouts;
  int d = 6;
  while (d < 16 && (1LL << d) < most)
    d++;
  c->nbin = 1 << d;
  c->g0 = g0;
  c->g1 = g1;
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    c->bin[q] = calloc(4 * (size_t)c->nbin, sizeof(double));
    PetscCheck(c->bin[q], PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory: %d time bins", c->nbin);
  }
  PetscFunctionReturn(0);
}

static double binom(int n, int k) {
  double r = 1;
  for (int j = 1; j <= k; j++)
    r = r * (n - k + j) / j;
  return r;
}

/* sum (x - mu0)^k from the power sums about the shift (d = shift - mu0) */
static double central(const double *S, int k, double d) {
  double r = 0;
  for (int j = 0; j <= k; j++)
    r += binom(k, j) * pow(d, k - j) * S[j];
  return r;
}

static PetscErrorCode finish_se(SbRunStats *s, SbCollect *c, double weff[SB_TRACK_NQ][2]) {
  PetscFunctionBegin;
  if (!c->nbin) PetscFunctionReturn(0);
  int nb = c->nbin;
  s->nbin = nb;
  s->grid[0] = c->g0;
  s->grid[1] = c->g1;
  s->bin_width = (c->g1 - c->g0) / nb;
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    SbQuantityStats *qs = &s->q[q];
    double N = qs->m.n;
    s->infl[q] = calloc(3 * (size_t)nb, sizeof(double));
    PetscCheck(s->infl[q], PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory: %d time bins", nb);
    double f0 = (weff[q][0] - c->g0) / (c->g1 - c->g0) * nb,
           f1 = (weff[q][1] - c->g0) / (c->g1 - c->g0) * nb;
    qs->b0 = f0 > 0 ? (int)f0 : 0;
    qs->b1 = f1 > 0 ? (int)f1 + 1 : 1;
    if (qs->b1 > nb) qs->b1 = nb;
    if (qs->b0 >= qs->b1) qs->b0 = qs->b1 - 1;
    for (int k = 0; k < 3; k++) {
      qs->se[k] = qs->n_eff[k] = NAN;
      qs->level[k] = 0;
      qs->converged[k] = PETSC_FALSE;
    }
    qs->has_se = PETSC_TRUE;
    if (N < 2) continue;
    double mu0 = sb_moments_mu0(&qs->m), mu1 = sb_moments_mu1(&qs->m), mu2 = sb_moments_mu2(&qs->m);
    double d = c->shift[q] - mu0;
    for (int b = 0; b < nb; b++) {
      const double *B = c->bin[q] + 4 * (size_t)b;
      if (B[0] == 0) continue;
      double p1 = central(B, 1, d), p2 = central(B, 2, d), p3 = central(B, 3, d);
      s->infl[q][b] = p1;
      s->infl[q][nb + b] = p2 - B[0] * mu1;
      s->infl[q][2 * nb + b] = p3 - B[0] * mu2 - 3 * mu1 * p1;
    }
    /* sum psi_k^2 over the events */
    const double *S = c->pw[q];
    double P[7];
    for (int k = 0; k <= 6; k++)
      P[k] = central(S, k, d);
    double ss[3] = {P[2], P[4] - 2 * mu1 * P[2] + N * mu1 * mu1,
                    P[6] + N * mu2 * mu2 + 9 * mu1 * mu1 * P[2] - 2 * mu2 * P[3] - 6 * mu1 * P[4] +
                        6 * mu1 * mu2 * P[1]};
    int nq = qs->b1 - qs->b0;
    for (int k = 0; k < 3; k++) {
      SbBlocking bl;
      PetscCall(sb_blocking(s->infl[q] + (size_t)k * nb + qs->b0, (size_t)nq, &bl));
      double var = (double)nq * nq * bl.var_mean / (N * N);
      qs->se[k] = sqrt(var);
      qs->n_eff[k] = var > 0 ? ss[k] / N / var : NAN;
      qs->level[k] = bl.level;
      qs->converged[k] = bl.converged ? PETSC_TRUE : PETSC_FALSE;
    }
  }
  PetscFunctionReturn(0);
}

static int cmp_wet(const void *a, const void *b) {
  const SbWet *x = a, *y = b;
  if (x->particle != y->particle) return (x->particle > y->particle) - (x->particle < y->particle);
  return (x->t > y->t) - (x->t < y->t);
}

static int cmp_dry(const void *a, const void *b) {
  const SbDry *x = a, *y = b;
  if (x->particle != y->particle) return (x->particle > y->particle) - (x->particle < y->particle);
  return (x->t_wet > y->t_wet) - (x->t_wet < y->t_wet);
}

static PetscErrorCode on_open_films(void *vctx, const SbOpenFilm *f, size_t n) {
  PetscFunctionBegin;
  SbCollect *c = vctx;
  for (size_t i = 0; i < n; i++)
    if (inside(c->window[SB_TRACK_T_EVAP], f[i].t_wet)) {
      SbWet w = {f[i].particle, f[i].t_wet};
      if (push((void **)&c->wet, &c->nwet, &c->capwet, &w, sizeof w)) c->oom = 1;
    }
  PetscCheck(!c->oom, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory collecting open films");
  PetscFunctionReturn(0);
}

/* The cohort of films wetted in the t_evap window: the dry-outs with t_wet in it
 * (observed when dry by t1, else censored at t1 - t_wet) and the films open at the run's
 * end with t_wet in it (censored at t1 - t_wet), from the files' open_films table, else
 * from the recorded wetting impacts not followed by a dry-out; Kaplan-Meier of it. */
static PetscErrorCode finish_films(SbTrackRun run, SbRunStats *s, SbCollect *c, double t1) {
  PetscFunctionBegin;
  PetscCall(sb_track_run_films(run, &(long long){0}, &s->open_films, &s->open_known));
  size_t nwet_impacts = c->nwet;
  c->nwet = 0; /* the table replaces the wetting impacts */
  PetscCall(sb_track_run_open_films(run, on_open_films, c, &s->cohort_table));
  if (s->cohort_table) {
    s->cohort_exact = PETSC_TRUE;
  } else {
    SbTrackRecording rec;
    PetscCall(sb_track_run_recording(run, &rec));
    c->nwet = nwet_impacts;
    s->cohort_exact = rec.all;
  }
  if (c->nwet) qsort(c->wet, c->nwet, sizeof *c->wet, cmp_wet);
  if (c->ndry) qsort(c->dry, c->ndry, sizeof *c->dry, cmp_dry);
  size_t cap = c->nwet + c->ndry, n = 0, i = 0, j = 0;
  double *t = malloc(sizeof *t * (cap ? cap : 1));
  int *e = malloc(sizeof *e * (cap ? cap : 1));
  if (!t || !e) {
    free(t);
    free(e);
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory: %zu films", cap);
  }
  long long dried = 0;
  while (i < c->nwet || j < c->ndry) {
    int cmp = i >= c->nwet   ? 1
              : j >= c->ndry ? -1
                             : cmp_wet(&c->wet[i], &(SbWet){c->dry[j].particle, c->dry[j].t_wet});
    if (cmp < 0) { /* a wetting not dried: open at the run's end */
      t[n] = t1 - c->wet[i].t;
      e[n++] = 0;
      i++;
    } else { /* a dry-out (with its wetting when cmp == 0) */
      const SbDry *d = &c->dry[j];
      if (d->t_dry <= t1) {
        t[n] = d->t_evap;
        e[n++] = 1;
        dried++;
      } else {
        t[n] = t1 - d->t_wet;
        e[n++] = 0;
      }
      j++;
      if (cmp == 0) i++;
    }
  }
  s->cohort = (long long)n;
  s->cohort_dry = dried;
  PetscErrorCode ierr = sb_km(t, e, n, 0, &s->km);
  free(t);
  free(e);
  PetscCall(ierr);
  s->has_km = PETSC_TRUE;
  PetscFunctionReturn(0);
}

static PetscErrorCode compute(SbTrackRun run, const SbStatsOptions *o, SbRunStats *s,
                              SbCollect *c) {
  PetscFunctionBegin;
  s->nfiles = sb_track_run_nfiles(run);
  s->complete = sb_track_run_complete(run);
  PetscCall(sb_track_run_counts(run, &s->impacts, &s->dryouts));
  int need_events = o->from_events || o->npct > 0 || o->nbins > 0 || o->window_set ||
                    !s->complete || o->uncertainty;
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    SbQuantityStats *qs = &s->q[q];
    PetscBool found = PETSC_FALSE;
    if (o->window_set) {
      qs->window[0] = o->window[0];
      qs->window[1] = o->window[1];
      PetscCall(sb_track_run_check_window(run, q, qs->window)); /* the files hold its events */
    } else {
      PetscCall(sb_track_run_window(run, q, qs->window, &found));
      if (!found) {
        qs->window[0] = -INFINITY;
        qs->window[1] = INFINITY;
      }
    }
    c->window[q] = qs->window;
    sb_moments_stream_init(&c->m[q]);
    if (!need_events) {
      PetscCall(sb_track_run_summary(run, q, &qs->m, NULL, NULL, &found));
      if (found)
        qs->from_summary = PETSC_TRUE;
      else
        need_events = 1;
    }
  }
  if (o->hist_fixed) {
    SB_USER_CHECK(
        s->complete && !o->window_set,
        "%s: --hist fixed needs complete track files and the recorded windows (no --window)",
        sb_track_run_file(run, 0));
    for (int q = 0; q < SB_TRACK_NQ; q++) {
      SbQuantityStats *qs = &s->q[q];
      SbHistogram h;
      PetscBool found;
      PetscCall(sb_track_run_summary(run, q, NULL, NULL, &h, &found));
      SB_USER_CHECK(found, "%s: no summary histograms; the run did not finish",
                    sb_track_run_file(run, 0));
      qs->nbins = h.nbins;
      qs->lo = h.lo;
      qs->hi = h.hi;
      qs->count = h.count;
      qs->underflow = h.underflow;
      qs->overflow = h.overflow;
    }
  }
  if (!need_events) PetscFunctionReturn(0);
  c->keep = o->npct > 0 || o->nbins > 0;
  double weff[SB_TRACK_NQ][2];
  if (o->uncertainty) PetscCall(setup_grid(run, s, c, weff));
  PetscCall(sb_track_run_impacts(run, on_impacts, c));
  PetscCall(sb_track_run_dryouts(run, on_dryouts, c));
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    s->q[q].from_summary = PETSC_FALSE;
    s->q[q].m = sb_moments_stream_get(&c->m[q]);
    PetscCall(finish_quantity(&s->q[q], &c->v[q], o));
  }
  if (o->uncertainty) {
    PetscCall(finish_se(s, c, weff));
    PetscCall(finish_films(run, s, c, weff[SB_TRACK_T_EVAP][1]));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode sb_stats_compute(const char *rundir, const SbStatsOptions *o, SbRunStats *s) {
  PetscFunctionBegin;
  memset(s, 0, sizeof *s);
  sb_path_basename(rundir, s->id, sizeof s->id);
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    sb_moments_init(&s->q[q].m);
    for (int k = 0; k < o->npct; k++)
      s->q[q].pct_value[k] = NAN;
  }
  SbTrackRun run;
  PetscCall(sb_track_run_open(rundir, &run));
  SbCollect c;
  memset(&c, 0, sizeof c);
  PetscErrorCode ierr = compute(run, o, s, &c);
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    free(c.v[q].v);
    free(c.bin[q]);
  }
  free(c.wet);
  free(c.dry);
  PetscCall(sb_track_run_close(&run));
  if (ierr) sb_stats_free(s);
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

void sb_stats_free(SbRunStats *s) {
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    free(s->q[q].count);
    s->q[q].count = NULL;
    s->q[q].nbins = 0;
    free(s->infl[q]);
    s->infl[q] = NULL;
  }
  s->nbin = 0;
  sb_km_free(&s->km);
  s->has_km = PETSC_FALSE;
}

PetscErrorCode sb_stats_linear_se(const SbRunStats *s, const double c[SB_TRACK_NQ][3], double *se,
                                  SbBlocking *b) {
  PetscFunctionBegin;
  *se = NAN;
  if (b) memset(b, 0, sizeof *b);
  if (!s->nbin) PetscFunctionReturn(0);
  int nb = s->nbin;
  double *z = calloc((size_t)nb, sizeof *z);
  PetscCheck(z, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory: %d time bins", nb);
  int used = 0;
  for (int q = 0; q < SB_TRACK_NQ; q++)
    for (int k = 0; k < 3; k++) {
      if (c[q][k] == 0) continue;
      double N = s->q[q].m.n;
      if (N < 2 || !s->infl[q]) {
        free(z);
        PetscFunctionReturn(0); /* a moment without events: no standard error */
      }
      used = 1;
      for (int i = 0; i < nb; i++)
        z[i] += c[q][k] * s->infl[q][(size_t)k * nb + i] / N;
    }
  SbBlocking bl;
  PetscErrorCode ierr = used ? sb_blocking(z, (size_t)nb, &bl) : 0;
  free(z);
  PetscCall(ierr);
  if (!used) {
    *se = 0;
    PetscFunctionReturn(0);
  }
  *se = (double)nb * bl.se;
  if (b) *b = bl;
  PetscFunctionReturn(0);
}

int sb_stats_feature_moment(const char *name, int *q, int *k) {
  if (strncmp(name, "mu", 2) || name[2] < '0' || name[2] > '2' || name[3] != '_') return 0;
  for (int i = 0; i < SB_TRACK_NQ; i++)
    if (!strcmp(name + 4, sb_track_quantity_name(i))) {
      *q = i;
      *k = name[2] - '0';
      return 1;
    }
  return 0;
}

PetscErrorCode sb_stats_run_sampling_se(const char *rundir, int p, const char *const *names,
                                        const double *coef, double *se, SbBlocking *b,
                                        PetscBool *found, char *why, size_t n) {
  PetscFunctionBegin;
  PetscCall(sb_stats_run_sampling_window(rundir, p, names, coef, se, b, found, why, n, NULL));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_stats_run_sampling_window(const char *rundir, int p, const char *const *names,
                                            const double *coef, double *se, SbBlocking *b,
                                            PetscBool *found, char *why, size_t n,
                                            double window[2]) {
  PetscFunctionBegin;
  if (window) window[0] = window[1] = NAN;
  *se = NAN;
  *found = PETSC_FALSE;
  if (b) memset(b, 0, sizeof *b);
  double c[SB_TRACK_NQ][3] = {{0}};
  for (int j = 0; j < p; j++) {
    int q, k;
    if (!sb_stats_feature_moment(names[j], &q, &k)) {
      snprintf(why, n, "feature %s is not a moment of a tracked quantity", names[j]);
      PetscFunctionReturn(0);
    }
    c[q][k] += coef[j];
  }
  char path[PETSC_MAX_PATH_LEN];
  snprintf(path, sizeof path, "%s/track_0000.h5", rundir);
  if (access(path, R_OK)) {
    snprintf(why, n, "no track files in %s", rundir);
    PetscFunctionReturn(0);
  }
  SbStatsOptions o;
  SbRunStats s;
  sb_stats_options_default(&o);
  o.uncertainty = PETSC_TRUE;
  PetscCall(sb_stats_compute(rundir, &o, &s));
  PetscErrorCode ierr = sb_stats_linear_se(&s, c, se, b);
  if (window) { /* the union of the windows of the quantities with a coefficient */
    window[0] = INFINITY;
    window[1] = -INFINITY;
    for (int q = 0; q < SB_TRACK_NQ; q++)
      if (c[q][0] != 0 || c[q][1] != 0 || c[q][2] != 0) {
        window[0] = fmin(window[0], isinf(s.q[q].window[0]) ? s.grid[0] : s.q[q].window[0]);
        window[1] = fmax(window[1], isinf(s.q[q].window[1]) ? s.grid[1] : s.q[q].window[1]);
      }
  }
  sb_stats_free(&s);
  PetscCall(ierr);
  if (isnan(*se))
    snprintf(why, n, "too few events in %s for a standard error", rundir);
  else
    *found = PETSC_TRUE;
  PetscFunctionReturn(0);
}

/* The resolved case of a run without its seed line: runs with equal keys are runs of one
 * case with different seeds.  NULL when the run has no resolved.cfg. */
PetscErrorCode sb_stats_case_key(const char *dir, char **key) {
  PetscFunctionBegin;
  *key = NULL;
  char path[PETSC_MAX_PATH_LEN];
  snprintf(path, sizeof path, "%s/resolved.cfg", dir);
  FILE *f = fopen(path, "r");
  if (!f) PetscFunctionReturn(0);
  char *buf = NULL;
  size_t len = 0;
  FILE *o = open_memstream(&buf, &len);
  PetscCheck(o, PETSC_COMM_SELF, PETSC_ERR_MEM, "open_memstream failed");
  char line[4096];
  while (fgets(line, sizeof line, f)) {
    const char *c = line + strspn(line, " \t");
    if (!strncmp(c, "seed", 4) && strchr(" \t=:", c[4])) continue;
    fputs(line, o);
  }
  fclose(f);
  fclose(o);
  *key = buf;
  PetscFunctionReturn(0);
}

void sb_stats_print_pooled(FILE *f, int k, const SbRunStats *const *runs) {
  fprintf(f, "%d runs of one case (", k);
  for (int r = 0; r < k; r++)
    fprintf(f, "%s%s", r ? ", " : "", runs[r]->id);
  fprintf(f, "), pooled over their seeds:\n");
  fprintf(f, "  %-12s %13s %13s %13s %8s  %s\n", "moment", "mean of runs", "between SD",
          "within SE", "ratio", "unit");
  for (int q = 0; q < SB_TRACK_NQ; q++)
    for (int m = 0; m < 3; m++) {
      double sum = 0, ss = 0, se2 = 0;
      int n = 0, nse = 0;
      for (int r = 0; r < k; r++) {
        const SbMoments *mo = &runs[r]->q[q].m;
        double v = m == 0 ? sb_moments_mu0(mo) : m == 1 ? sb_moments_mu1(mo) : sb_moments_mu2(mo);
        if (isnan(v)) continue;
        sum += v;
        ss += v * v;
        n++;
        if (runs[r]->q[q].has_se && !isnan(runs[r]->q[q].se[m])) {
          se2 += runs[r]->q[q].se[m] * runs[r]->q[q].se[m];
          nse++;
        }
      }
      double mean = n ? sum / n : NAN;
      double sd = n > 1 ? sqrt(fmax(0, (ss - n * mean * mean) / (n - 1))) : NAN;
      double se = nse ? sqrt(se2 / nse) : NAN;
      char name[32];
      snprintf(name, sizeof name, "mu%d_%s", m, sb_track_quantity_name(q));
      fprintf(f, "  %-12s %13.6g %13.4g %13.4g %8.3g  %s\n", name, mean, sd, se, sd / se,
              sb_stats_moment_unit(q, m));
    }
  fprintf(f, "  ratio: between-seed SD over the runs' own SE (about 1 when the blocking SE "
             "accounts for what a new seed changes)\n");
}

const char *sb_stats_moment_name(int k) {
  static const char *n[3] = {"mean", "population variance", "third central moment"};
  return k >= 0 && k < 3 ? n[k] : "?";
}

const char *sb_stats_moment_unit(SbTrackQuantity q, int k) {
  static const char *u[SB_TRACK_NQ][3] = {
      {"s", "s2", "s3"}, {"1", "1", "1"}, {"m/s", "m2/s2", "m3/s3"}};
  return q >= 0 && q < SB_TRACK_NQ && k >= 0 && k < 3 ? u[q][k] : "?";
}

static void csv_number(FILE *f, double v) {
  if (isnan(v))
    fputs(",nan", f);
  else
    fprintf(f, ",%.17g", v);
}

void sb_stats_csv_header(FILE *f, const SbStatsOptions *o) {
  fputs("id", f);
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    const char *name = sb_track_quantity_name(q);
    fprintf(f, ",n_%s,mu0_%s,mu1_%s,mu2_%s", name, name, name, name);
    for (int k = 0; k < o->npct; k++)
      fprintf(f, ",p%g_%s", o->pct[k], name);
  }
  fputc('\n', f);
}

void sb_stats_csv_row(FILE *f, const SbRunStats *s, const SbStatsOptions *o) {
  /* the id as a CSV field: quoted when it holds a comma or a quote */
  if (strpbrk(s->id, ",\"")) {
    fputc('"', f);
    for (const char *p = s->id; *p; p++) {
      if (*p == '"') fputc('"', f);
      fputc(*p, f);
    }
    fputc('"', f);
  } else
    fputs(s->id, f);
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    const SbMoments *m = &s->q[q].m;
    fprintf(f, ",%.0f", m->n);
    csv_number(f, sb_moments_mu0(m));
    csv_number(f, sb_moments_mu1(m));
    csv_number(f, sb_moments_mu2(m));
    for (int k = 0; k < o->npct; k++)
      csv_number(f, s->q[q].pct_value[k]);
  }
  fputc('\n', f);
}

void sb_stats_json(SbJson j, const SbRunStats *s, const SbStatsOptions *o) {
  sb_json_string(j, "id", s->id);
  sb_json_int(j, "files", s->nfiles);
  sb_json_bool(j, "complete", s->complete);
  sb_json_int(j, "impacts", s->impacts);
  sb_json_int(j, "dryouts", s->dryouts);
  sb_json_string(j, "variance", "population (1/N)");
  if (s->nbin) {
    sb_json_begin_object(j, "uncertainty");
    sb_json_string(j, "method",
                   "blocking (Flyvbjerg-Petersen, level by Jonsson's test) of the "
                   "moments' influence sums in equal time bins");
    sb_json_int(j, "bins", s->nbin);
    sb_json_number(j, "bin_width", s->bin_width);
    sb_json_begin_array(j, "range");
    sb_json_number(j, NULL, s->grid[0]);
    sb_json_number(j, NULL, s->grid[1]);
    sb_json_end_array(j);
    sb_json_end_object(j);
  }
  if (s->has_km) {
    const SbKaplanMeier *km = &s->km;
    sb_json_begin_object(j, "censoring");
    if (s->open_known)
      sb_json_int(j, "open_films", s->open_films);
    else
      sb_json_null(j, "open_films");
    sb_json_int(j, "films", s->cohort);
    sb_json_string(j, "open_from", s->cohort_table ? "open_films" : "wetting_impacts");
    sb_json_bool(j, "cohort_exact", s->cohort_exact);
    sb_json_int(j, "dried", s->cohort_dry);
    sb_json_int(j, "censored", s->cohort - s->cohort_dry);
    sb_json_number(j, "censored_fraction",
                   s->cohort ? (double)(s->cohort - s->cohort_dry) / (double)s->cohort : NAN);
    sb_json_number(j, "km_tau", km->tau);
    sb_json_number(j, "km_restricted_mean", km->rmean);
    sb_json_number(j, "km_restricted_mean_se", km->rmean_se);
    sb_json_number(j, "km_median", km->median);
    sb_json_end_object(j);
  }
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    const SbQuantityStats *qs = &s->q[q];
    sb_json_begin_object(j, sb_track_quantity_name(q));
    sb_json_string(j, "unit", sb_track_quantity_unit(q));
    sb_json_begin_array(j, "window");
    sb_json_number(j, NULL, qs->window[0]);
    sb_json_number(j, NULL, qs->window[1]);
    sb_json_end_array(j);
    sb_json_int(j, "n", (long long)qs->m.n);
    sb_json_number(j, "mu0", sb_moments_mu0(&qs->m));
    sb_json_number(j, "mu1", sb_moments_mu1(&qs->m));
    sb_json_number(j, "mu2", sb_moments_mu2(&qs->m));
    sb_json_number(j, "skewness", sb_moments_skewness(&qs->m));
    sb_json_number(j, "min", qs->m.n > 0 ? qs->m.min : NAN);
    sb_json_number(j, "max", qs->m.n > 0 ? qs->m.max : NAN);
    sb_json_string(j, "source", qs->from_summary ? "summary" : "events");
    sb_json_begin_object(j, "moments");
    for (int k = 0; k < 3; k++) {
      char key[8];
      snprintf(key, sizeof key, "mu%d", k);
      sb_json_begin_object(j, key);
      sb_json_string(j, "name", sb_stats_moment_name(k));
      sb_json_string(j, "unit", sb_stats_moment_unit(q, k));
      if (qs->has_se) {
        sb_json_number(j, "se", qs->se[k]);
        sb_json_number(j, "n_eff", qs->n_eff[k]);
        sb_json_int(j, "block_bins", 1LL << qs->level[k]);
        sb_json_number(j, "block", s->bin_width * (double)(1LL << qs->level[k]));
        sb_json_bool(j, "converged", qs->converged[k]);
      }
      sb_json_end_object(j);
    }
    sb_json_end_object(j);
    if (o->npct) {
      sb_json_begin_object(j, "percentiles");
      for (int k = 0; k < o->npct; k++) {
        char key[32];
        snprintf(key, sizeof key, "%g", o->pct[k]);
        sb_json_number(j, key, qs->pct_value[k]);
      }
      sb_json_end_object(j);
    }
    if (o->nbins || o->hist_fixed) {
      sb_json_begin_object(j, "histogram");
      sb_json_begin_array(j, "edges");
      for (int k = 0; k <= qs->nbins; k++)
        sb_json_number(j, NULL,
                       k == qs->nbins ? qs->hi : qs->lo + (qs->hi - qs->lo) * k / qs->nbins);
      sb_json_end_array(j);
      sb_json_begin_array(j, "counts");
      for (int k = 0; k < qs->nbins; k++)
        sb_json_int(j, NULL, (long long)qs->count[k]);
      sb_json_end_array(j);
      sb_json_int(j, "underflow", (long long)qs->underflow);
      sb_json_int(j, "overflow", (long long)qs->overflow);
      sb_json_end_object(j);
    }
    sb_json_end_object(j);
  }
}

void sb_stats_print(FILE *f, const SbRunStats *s, const SbStatsOptions *o) {
  fprintf(f, "run %s: %d track file%s%s, %lld impacts, %lld dry-outs recorded\n", s->id, s->nfiles,
          s->nfiles == 1 ? "" : "s", s->complete ? "" : " (incomplete)", s->impacts, s->dryouts);
  fprintf(f, "  %-8s %10s %-18s %9s\n", "quantity", "n", "window [s]", "skewness");
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    const SbQuantityStats *qs = &s->q[q];
    char w[64];
    snprintf(w, sizeof w, "%g:%g", qs->window[0], qs->window[1]);
    fprintf(f, "  %-8s %10.0f %-18s %9.4g\n", sb_track_quantity_name(q), qs->m.n, w,
            sb_moments_skewness(&qs->m));
  }
  int se = s->q[0].has_se;
  fprintf(f, "  %-12s %-22s %13s", "moment", "(standard name)", "value");
  if (se) fprintf(f, " %11s %9s %10s", "SE", "n_eff", "block [s]");
  fprintf(f, "  unit\n");
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    const SbQuantityStats *qs = &s->q[q];
    double v[3] = {sb_moments_mu0(&qs->m), sb_moments_mu1(&qs->m), sb_moments_mu2(&qs->m)};
    for (int k = 0; k < 3; k++) {
      char name[32];
      snprintf(name, sizeof name, "mu%d_%s", k, sb_track_quantity_name(q));
      fprintf(f, "  %-12s %-22s %13.6g", name, sb_stats_moment_name(k), v[k]);
      if (se)
        fprintf(f, " %11.3g %9.4g %10.3g%s", qs->se[k], qs->n_eff[k],
                s->bin_width * (double)(1LL << qs->level[k]), qs->converged[k] ? "" : "*");
      fprintf(f, "  %s\n", sb_stats_moment_unit(q, k));
    }
  }
  fprintf(f, "  variances are population (1/N) ones, as the paper's (23)\n");
  if (se) {
    int unconv = 0;
    for (int q = 0; q < SB_TRACK_NQ; q++)
      for (int k = 0; k < 3; k++)
        unconv += !s->q[q].converged[k] && s->q[q].m.n >= 2;
    fprintf(f, "  SE: blocking of the events' influence sums in %d time bins of %.3g s%s\n",
            s->nbin, s->bin_width,
            unconv ? "; * the blocking did not converge: the run is too short for its "
                     "correlation and the SE too small"
                   : "");
  }
  if (s->has_km) {
    const SbKaplanMeier *km = &s->km;
    long long cens = s->cohort - s->cohort_dry;
    if (s->open_known) fprintf(f, "  films still wet at the end of the run: %lld\n", s->open_films);
    fprintf(f,
            "  t_evap with censoring: %lld films wetted in the window, %lld dried in it, %lld "
            "censored (censored fraction %.3f)\n",
            s->cohort, s->cohort_dry, cens, s->cohort ? (double)cens / (double)s->cohort : NAN);
    if (!s->cohort_table)
      fprintf(f,
              "    (the files have no open_films table: open films found from the recorded "
              "wetting impacts%s)\n",
              s->cohort_exact ? ", all recorded"
                              : ", not all recorded: the cohort is approximate; rerun with this "
                                "spraybed for the exact cohort");
    char med[64];
    if (isnan(km->median))
      snprintf(med, sizeof med, "not reached (S > 0.5 to %.4g s)", km->tau);
    else
      snprintf(med, sizeof med, "%.6g s", km->median);
    fprintf(f,
            "    Kaplan-Meier: restricted mean to %.4g s %.6g +- %.3g s, median %s (mu0 over "
            "the dry-outs: %.6g s)\n",
            km->tau, km->rmean, km->rmean_se, med, sb_moments_mu0(&s->q[0].m));
  }
  if (o->npct) {
    fprintf(f, "  percentiles:\n");
    for (int q = 0; q < SB_TRACK_NQ; q++) {
      fprintf(f, "    %-8s", sb_track_quantity_name(q));
      for (int k = 0; k < o->npct; k++)
        fprintf(f, "  p%g %.6g", o->pct[k], s->q[q].pct_value[k]);
      fputc('\n', f);
    }
  }
  if (o->nbins || o->hist_fixed) {
    for (int q = 0; q < SB_TRACK_NQ; q++) {
      const SbQuantityStats *qs = &s->q[q];
      if (!qs->nbins) continue;
      fprintf(f, "  histogram of %s [%s]:\n", sb_track_quantity_name(q), sb_track_quantity_unit(q));
      for (int k = 0; k < qs->nbins; k++)
        fprintf(f, "    %13.6g %13.6g %10llu\n", qs->lo + (qs->hi - qs->lo) * k / qs->nbins,
                k + 1 == qs->nbins ? qs->hi : qs->lo + (qs->hi - qs->lo) * (k + 1) / qs->nbins,
                (unsigned long long)qs->count[k]);
      if (qs->underflow || qs->overflow)
        fprintf(f, "    below %llu, above %llu\n", (unsigned long long)qs->underflow,
                (unsigned long long)qs->overflow);
    }
  }
}

PetscErrorCode sb_stats_write_run_csv(const char *rundir) {
  PetscFunctionBegin;
  SbStatsOptions o;
  SbRunStats s;
  sb_stats_options_default(&o);
  PetscCall(sb_stats_compute(rundir, &o, &s));
  char path[PETSC_MAX_PATH_LEN];
  snprintf(path, sizeof path, "%s/stats.csv", rundir);
  FILE *f = fopen(path, "w");
  SB_USER_CHECK(f, "%s: cannot write; check the run directory's permissions", path);
  sb_stats_csv_header(f, &o);
  sb_stats_csv_row(f, &s, &o);
  sb_stats_free(&s);
  int bad = ferror(f);
  bad |= fclose(f);
  PetscCheck(!bad, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "%s: write failed; check the disk space",
             path);
  PetscFunctionReturn(0);
}
