#include "analysis/sb_stats.h"
#include "core/sb_path.h"
#include "core/sb_csv.h"
#include "track/sb_track_read.h"
#include <math.h>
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
  const double *window[SB_TRACK_NQ];
  SbMomentsStream m[SB_TRACK_NQ];
  SbValues v[SB_TRACK_NQ];
  int keep, oom;
} SbCollect;

static void keep(SbCollect *c, int q, double x) {
  sb_moments_stream_add(&c->m[q], x);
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

static int inside(const double *w, double t) {
  return t >= w[0] && t <= w[1];
}

static PetscErrorCode on_impacts(void *vctx, const SbImpact *e, size_t n) {
  PetscFunctionBegin;
  SbCollect *c = vctx;
  for (size_t i = 0; i < n; i++) {
    if (inside(c->window[SB_TRACK_X_S_IMP], e[i].t)) keep(c, SB_TRACK_X_S_IMP, e[i].x_s);
    if (inside(c->window[SB_TRACK_V_IMP], e[i].t)) keep(c, SB_TRACK_V_IMP, e[i].v);
  }
  PetscCheck(!c->oom, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory collecting impact values");
  PetscFunctionReturn(0);
}

static PetscErrorCode on_dryouts(void *vctx, const SbDryout *e, size_t n) {
  PetscFunctionBegin;
  SbCollect *c = vctx;
  for (size_t i = 0; i < n; i++)
    if (inside(c->window[SB_TRACK_T_EVAP], e[i].t_dry)) keep(c, SB_TRACK_T_EVAP, e[i].t_evap);
  PetscCheck(!c->oom, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory collecting dry-out values");
  PetscFunctionReturn(0);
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

static PetscErrorCode compute(SbTrackRun run, const SbStatsOptions *o, SbRunStats *s,
                              SbCollect *c) {
  PetscFunctionBegin;
  s->nfiles = sb_track_run_nfiles(run);
  s->complete = sb_track_run_complete(run);
  PetscCall(sb_track_run_counts(run, &s->impacts, &s->dryouts));
  int need_events = o->from_events || o->npct > 0 || o->nbins > 0 || o->window_set || !s->complete;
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
  PetscCall(sb_track_run_impacts(run, on_impacts, c));
  PetscCall(sb_track_run_dryouts(run, on_dryouts, c));
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    s->q[q].from_summary = PETSC_FALSE;
    s->q[q].m = sb_moments_stream_get(&c->m[q]);
    PetscCall(finish_quantity(&s->q[q], &c->v[q], o));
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
  for (int q = 0; q < SB_TRACK_NQ; q++)
    free(c.v[q].v);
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
  }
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
  fprintf(f, "  %-8s %10s %-18s %13s %13s %13s %9s  %s\n", "quantity", "n", "window [s]", "mu0",
          "mu1", "mu2", "skewness", "unit");
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    const SbQuantityStats *qs = &s->q[q];
    char w[64];
    snprintf(w, sizeof w, "%g:%g", qs->window[0], qs->window[1]);
    fprintf(f, "  %-8s %10.0f %-18s %13.6g %13.6g %13.6g %9.4g  %s\n", sb_track_quantity_name(q),
            qs->m.n, w, sb_moments_mu0(&qs->m), sb_moments_mu1(&qs->m), sb_moments_mu2(&qs->m),
            sb_moments_skewness(&qs->m), sb_track_quantity_unit(q));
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
