#include "analysis/sb_report.h"
#include "core/sb_text.h"
#include "analysis/sb_model.h"
#include "analysis/sb_report_gas.h"
#include "analysis/sb_report_plot.h"
#include "analysis/sb_stats.h"
#include "core/sb_csv.h"
#include "core/sb_error.h"
#include "core/sb_json.h"
#include "core/sb_jsonread.h"
#include "io/sb_snapshot_particles.h"
#include "track/sb_track_h5.h"
#include "track/sb_track_read.h"
#include <hdf5.h>
#include <ctype.h>
#include <errno.h>
#include <float.h>
#include <stdarg.h>
#include <strings.h>
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define MAX_MISSING 256
#define MAX_FIGS    64

typedef struct {
  char figure[64], run[256], reason[512];
} Missing;

typedef struct {
  char name[64], title[256], series[SB_REPORT_MAX_SERIES * 2][128];
  int nseries;
  char data[96];  /* the figure's numbers as CSV, if any */
  char note[512]; /* what was averaged over which window (index.html, figures.json) */
} Made;

typedef struct {
  const SbReportInput *in;
  const char *out;
  char (*names)[256]; /* run names */
  Missing miss[MAX_MISSING];
  int nmiss;
  Made made[MAX_FIGS];
  int nmade;
  /* the tracked quantities of each run, for the page's table (n = -1: none) */
  struct {
    long long n;
    double window[2], mu[3];
  } (*stat)[SB_TRACK_NQ];
} Report;

static void missing(Report *R, const char *fig, const char *run, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static void missing(Report *R, const char *fig, const char *run, const char *fmt, ...) {
  if (R->nmiss >= MAX_MISSING) return;
  Missing *m = &R->miss[R->nmiss++];
  snprintf(m->figure, sizeof m->figure, "%s", fig);
  snprintf(m->run, sizeof m->run, "%s", run ? run : "");
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(m->reason, sizeof m->reason, fmt, ap);
  va_end(ap);
}

/* A CSV field: quoted (quotes doubled) when it holds a comma, quote or newline. */
static void csv_field(const char *v, char *buf, size_t n) {
  if (!strpbrk(v, ",\"\n")) {
    snprintf(buf, n, "%s", v);
    return;
  }
  size_t k = 0;
  buf[k++] = '"';
  for (; *v && k + 3 < n; v++) {
    if (*v == '"') buf[k++] = '"';
    buf[k++] = *v;
  }
  buf[k++] = '"';
  buf[k] = 0;
}

/* OUT/<figure>.csv: every point drawn, "panel,series,x,y,ylo,yhi" (panel from 0, the
 * error bar's ends or empty), full precision; not for colour-map figures (their own CSV). */
static PetscErrorCode write_data(Report *R, const SbFigure *f, int *written) {
  PetscFunctionBegin;
  *written = 0;
  for (int p = 0; p < f->npanel; p++)
    if (f->panel[p].image) PetscFunctionReturn(0);
  char path[4200];
  snprintf(path, sizeof path, "%s/%s.csv", R->out, f->name);
  FILE *o = fopen(path, "w");
  SB_USER_CHECK(o, "%s: cannot write (%s); check the output directory", path, strerror(errno));
  fprintf(o, "panel,series,x,y,ylo,yhi\n");
  for (int p = 0; p < f->npanel; p++)
    for (int k = 0; k < f->panel[p].nseries; k++) {
      const SbSeries *S = &f->panel[p].series[k];
      char nm[160];
      csv_field(S->name, nm, sizeof nm);
      for (int i = 0; i < S->n; i++) {
        fprintf(o, "%d,%s,%.17g,%.17g", p, nm, S->x[i], S->y[i]);
        if (S->ylo)
          fprintf(o, ",%.17g,%.17g\n", S->ylo[i], S->yhi[i]);
        else
          fprintf(o, ",,\n");
      }
    }
  int bad = ferror(o);
  bad |= fclose(o);
  SB_USER_CHECK(!bad, "%s: cannot write; check free space", path);
  *written = 1;
  PetscFunctionReturn(0);
}

static PetscErrorCode emit(Report *R, SbFigure *f) {
  PetscFunctionBegin;
  PetscCall(sb_figure_render(f, R->out));
  int data;
  PetscCall(write_data(R, f, &data));
  PetscCheck(R->nmade < MAX_FIGS, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "too many figures");
  Made *m = &R->made[R->nmade++];
  snprintf(m->name, sizeof m->name, "%s", f->name);
  snprintf(m->title, sizeof m->title, "%s", f->title);
  const char *nm[SB_REPORT_MAX_SERIES * 2];
  m->nseries = sb_figure_series_names(f, nm, SB_REPORT_MAX_SERIES * 2);
  for (int s = 0; s < m->nseries; s++)
    snprintf(m->series[s], sizeof m->series[s], "%s", nm[s]);
  if (data) snprintf(m->data, sizeof m->data, "%s.csv", f->name);
  PetscFunctionReturn(0);
}

/* A line under the figure last emitted, in index.html and figures.json ("note"). */
static void note(Report *R, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void note(Report *R, const char *fmt, ...) {
  if (!R->nmade) return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(R->made[R->nmade - 1].note, sizeof R->made[0].note, fmt, ap);
  va_end(ap);
}

/* The snapshots used: --window, or by default every snapshot after t = 0 (the start-up
 * state, an initial lattice with the bed's initial temperature, left out). */
static void snap_window(const Report *R, double w[2]) {
  if (R->in->window_set)
    w[0] = R->in->window[0], w[1] = R->in->window[1];
  else
    w[0] = DBL_TRUE_MIN, w[1] = INFINITY;
}

static void window_text(const Report *R, char *buf, size_t n) {
  if (R->in->window_set)
    snprintf(buf, n, "window %g:%g s", R->in->window[0], R->in->window[1]);
  else
    snprintf(buf, n, "default window: after t = 0, the start-up left out");
}

/* The same for a narrow panel. */
static void window_text_short(const Report *R, char *buf, size_t n) {
  if (R->in->window_set)
    snprintf(buf, n, "window %g:%g s", R->in->window[0], R->in->window[1]);
  else
    snprintf(buf, n, "default window t > 0");
}

/* ---- monitors ---- */

static int has(const char *hay, const char *needle) {
  size_t n = strlen(needle);
  for (; *hay; hay++)
    if (!strncasecmp(hay, needle, n)) return 1;
  return 0;
}

static void unit_of(const char *name, char *u, size_t n) {
  const char *a = strrchr(name, '['), *b = a ? strchr(a, ']') : NULL;
  if (a && b)
    snprintf(u, n, "%.*s", (int)(b - a - 1), a + 1);
  else
    snprintf(u, n, "%s", "");
}

typedef enum { COL_TIME, COL_TEMP, COL_WATER } ColKind;

/* 1 when the name before its " [unit]" is one of the '|'-separated aliases. */
static int is_alias(const char *h, const char *aliases) {
  size_t n = strcspn(h, "[");
  while (n > 0 && h[n - 1] == ' ')
    n--;
  for (const char *a = aliases; *a;) {
    size_t l = strcspn(a, "|");
    if (l == n && !strncasecmp(h, a, n)) return 1;
    a += l + (a[l] == '|');
  }
  return 0;
}

static int find_column(const SbCsv *c, ColKind k) {
  for (int j = 0; j < c->ncol; j++) {
    const char *h = c->header[j];
    if (k == COL_TEMP && is_alias(h, "T_p|T_p_mean|particle_temperature")) return j;
    if (k == COL_WATER && is_alias(h, "M_s|M_s_mean|m_surface|m_surface_mean|surface_water"))
      return j;
    if (k == COL_TIME &&
        (!strncasecmp(h, "time", 4) || !strcasecmp(h, "t") || !strncasecmp(h, "t [", 3)))
      return j;
    if (k == COL_TEMP && has(h, "particle") && has(h, "temperature")) return j;
    if (k == COL_WATER && (has(h, "water") || has(h, "liquid")) &&
        (has(h, "surface") || has(h, "parcel") || has(h, "particle")))
      return j;
  }
  return -1;
}

/* A quantity in the file's unit -> the unit drawn, and its label text. */
static double convert(const char *unit, double v, char *label, size_t n) {
  if (!strcmp(unit, "K")) {
    snprintf(label, n, "#uo#dC");
    return v - 273.15;
  }
  if (!strcmp(unit, "kg")) {
    snprintf(label, n, "#gmg");
    return v * 1e9;
  }
  snprintf(label, n, "%s", *unit ? unit : "-");
  return v;
}

static PetscErrorCode monitors(Report *R) {
  PetscFunctionBegin;
  static const char *fig[2] = {"temperature", "surface-water"};
  static const char *what[2] = {"mean particle temperature", "mean surface water per parcel"};
  SbFigure *f[2];
  PetscCall(sb_figure_create(fig[0], "Mean particle temperature over time (paper Fig. 8, 12)", 1, 1,
                             &f[0]));
  PetscCall(sb_figure_create(fig[1], "Mean particle surface water over time (paper Fig. 8, 12)", 1,
                             1, &f[1]));
  char ylab[2][64] = {"", ""};
  for (int r = 0; r < R->in->nrun; r++) {
    char path[4200];
    snprintf(path, sizeof path, "%s/monitors.csv", R->in->runs[r]);
    if (access(path, R_OK)) {
      for (int k = 0; k < 2; k++)
        missing(R, fig[k], R->names[r], "no monitors.csv in %s", R->in->runs[r]);
      continue;
    }
    SbCsv *c;
    PetscErrorCode ierr = sb_csv_read(path, 1, &c);
    if (ierr) {
      for (int k = 0; k < 2; k++)
        missing(R, fig[k], R->names[r], "%s", sb_error_message());
      sb_error_clear();
      continue;
    }
    int tc = find_column(c, COL_TIME);
    for (int k = 0; k < 2; k++) {
      int vc = find_column(c, k == 0 ? COL_TEMP : COL_WATER);
      if (tc < 0 || vc < 0) {
        missing(R, fig[k], R->names[r], "%s has no column of %s (a name with %s)%s", path,
                tc < 0 ? "time" : what[k],
                tc < 0   ? "'time'"
                : k == 0 ? "'particle' and 'temperature'"
                         : "'water' or 'liquid' and 'surface', 'parcel' or 'particle'",
                "");
        continue;
      }
      char tu[32], vu[32], tl[32];
      unit_of(c->header[tc], tu, sizeof tu);
      unit_of(c->header[vc], vu, sizeof vu);
      double *x = malloc(sizeof *x * (size_t)c->nrow), *y = malloc(sizeof *y * (size_t)c->nrow);
      PetscCheck(x && y, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
      for (int i = 0; i < c->nrow; i++) {
        double a, b;
        x[i] = sb_parse_double(sb_csv_cell(c, i, tc), &a) ? convert(tu, a, tl, sizeof tl) : NAN;
        y[i] = sb_parse_double(sb_csv_cell(c, i, vc), &b) ? convert(vu, b, ylab[k], sizeof ylab[k])
                                                          : NAN;
      }
      convert(tu, 0, tl, sizeof tl);
      convert(vu, 0, ylab[k], sizeof ylab[k]);
      snprintf(f[k]->panel[0].xlabel, sizeof f[k]->panel[0].xlabel, "time [%s]", tl);
      snprintf(f[k]->panel[0].ylabel, sizeof f[k]->panel[0].ylabel, "%s [%s]", what[k], ylab[k]);
      PetscCall(sb_figure_add(f[k], 0, R->names[r], SB_SERIES_LINE, c->nrow, x, y));
      free(x);
      free(y);
    }
    PetscCall(sb_csv_destroy(&c));
  }
  for (int k = 0; k < 2; k++) {
    if (f[k]->panel[0].nseries) {
      PetscCall(emit(R, f[k]));
      note(R, "a time series: every row of each run's monitors.csv, the whole run (no window "
              "applies)");
    } else
      missing(R, fig[k], NULL, "no run has the monitor column");
    PetscCall(sb_figure_destroy(&f[k]));
  }
  PetscFunctionReturn(0);
}

/* ---- tracked quantities ---- */

static const char *qlabel[SB_TRACK_NQ] = {"t#devap#u", "x#ds,imp#u", "v#dimp#u"};
static const char *qunit[SB_TRACK_NQ] = {"s", "-", "m/s"};

static void power_unit(int q, int k, char *buf, size_t n) {
  if (q == SB_TRACK_X_S_IMP)
    snprintf(buf, n, "-");
  else if (k == 1)
    snprintf(buf, n, "%s", qunit[q]);
  else if (q == SB_TRACK_T_EVAP)
    snprintf(buf, n, "s#u%d#d", k);
  else
    snprintf(buf, n, "m#u%d#d/s#u%d#d", k, k);
}

/* The note of a figure of tracked quantity q (-1: all): events and window of each run. */
static void tracked_note(Report *R, int q) {
  char buf[512] = "";
  size_t l = 0;
  for (int r = 0; r < R->in->nrun && l < sizeof buf - 1; r++)
    for (int k = q < 0 ? 0 : q; k < (q < 0 ? SB_TRACK_NQ : q + 1) && l < sizeof buf - 1; k++) {
      if (R->stat[r][k].n < 0) continue;
      snprintf(buf + l, sizeof buf - l, "%s%s%s%s: %lld events in %g-%g s", l ? "; " : "",
               R->names[r], q < 0 ? " " : "", q < 0 ? sb_track_quantity_name(k) : "",
               R->stat[r][k].n, R->stat[r][k].window[0], R->stat[r][k].window[1]);
      l = strlen(buf);
    }
  note(R, "%s (%s)", buf,
       R->in->window_set ? "the --window given"
                         : "each run's recording window, track.*_window of its case");
}

static PetscErrorCode tracked(Report *R) {
  PetscFunctionBegin;
  int nrun = R->in->nrun;
  SbRunStats *s = calloc((size_t)(nrun ? nrun : 1), sizeof *s);
  int *ok = calloc((size_t)(nrun ? nrun : 1), sizeof *ok);
  PetscCheck(s && ok, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  SbStatsOptions o;
  sb_stats_options_default(&o);
  o.nbins = R->in->nbins;
  if (R->in->window_set) {
    o.window_set = PETSC_TRUE;
    o.window[0] = R->in->window[0];
    o.window[1] = R->in->window[1];
  }
  for (int r = 0; r < nrun; r++) {
    PetscErrorCode ierr = sb_stats_compute(R->in->runs[r], &o, &s[r]);
    /* a run without a tracker has no tracked figures; a damaged track file stops the report */
    if (ierr && sb_track_run_present(R->in->runs[r])) {
      free(s);
      free(ok);
      PetscCall(ierr);
    }
    if (ierr) {
      missing(R, "dist-*, moments", R->names[r], "no tracked quantities: %s", sb_error_message());
      sb_error_clear();
    } else
      ok[r] = 1;
    for (int q = 0; q < SB_TRACK_NQ; q++) {
      R->stat[r][q].n = -1;
      if (!ok[r]) continue;
      const SbQuantityStats *Q = &s[r].q[q];
      R->stat[r][q].n = (long long)Q->m.n;
      R->stat[r][q].window[0] = Q->window[0];
      R->stat[r][q].window[1] = Q->window[1];
      R->stat[r][q].mu[0] = sb_moments_mu0(&Q->m);
      R->stat[r][q].mu[1] = sb_moments_mu1(&Q->m);
      R->stat[r][q].mu[2] = sb_moments_mu2(&Q->m);
    }
  }
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    char name[64], title[256];
    snprintf(name, sizeof name, "dist-%s", sb_track_quantity_name(q));
    snprintf(title, sizeof title, "Distribution of %s (paper Fig. 15-17)",
             sb_track_quantity_name(q));
    SbFigure *f;
    PetscCall(sb_figure_create(name, title, 1, 1, &f));
    SbPanel *P = &f->panel[0];
    snprintf(P->xlabel, sizeof P->xlabel, "%s [%s]", qlabel[q], qunit[q]);
    if (q == SB_TRACK_X_S_IMP)
      snprintf(P->ylabel, sizeof P->ylabel, "probability density [-]");
    else
      snprintf(P->ylabel, sizeof P->ylabel, "probability density [%s]",
               q == SB_TRACK_T_EVAP ? "1/s" : "s/m");
    P->zero_based = 1;
    for (int r = 0; r < nrun; r++) {
      if (!ok[r]) continue;
      const SbQuantityStats *Q = &s[r].q[q];
      if (Q->m.n == 0 || Q->nbins == 0) {
        missing(R, name, R->names[r], "no %s events in the window %g:%g s",
                sb_track_quantity_name(q), Q->window[0], Q->window[1]);
        continue;
      }
      double w = (Q->hi - Q->lo) / Q->nbins, *x = malloc(sizeof *x * (size_t)Q->nbins),
             *y = malloc(sizeof *y * (size_t)Q->nbins);
      PetscCheck(x && y, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
      for (int b = 0; b < Q->nbins; b++) {
        x[b] = Q->lo + (b + 0.5) * w;
        y[b] = (double)Q->count[b] / (Q->m.n * w);
      }
      PetscCall(sb_figure_add(f, 0, R->names[r], SB_SERIES_LINE, Q->nbins, x, y));
      free(x);
      free(y);
    }
    if (P->nseries) {
      PetscCall(emit(R, f));
      tracked_note(R, q);
    } else
      missing(R, name, NULL, "no run has %s events", sb_track_quantity_name(q));
    PetscCall(sb_figure_destroy(&f));
  }
  /* moments side by side: rows t_evap, x_s_imp, v_imp; columns mu0, mu1, mu2 */
  SbFigure *f;
  PetscCall(sb_figure_create(
      "moments", "Moments (22)-(24) of the tracked quantities (paper Fig. 15)", 3, 3, &f));
  int any = 0;
  for (int q = 0; q < SB_TRACK_NQ; q++)
    for (int k = 0; k < 3; k++) {
      SbPanel *P = &f->panel[q * 3 + k];
      char u[32];
      power_unit(q, k + 1, u, sizeof u);
      snprintf(P->ylabel, sizeof P->ylabel, "#gm#d%d#u(%s) [%s]", k, qlabel[q], u);
      P->no_xticks = P->zero_based = 1;
      for (int r = 0; r < nrun; r++) {
        if (!ok[r] || s[r].q[q].m.n == 0) continue;
        const SbMoments *m = &s[r].q[q].m;
        double x = r, y = k == 0   ? sb_moments_mu0(m)
                          : k == 1 ? sb_moments_mu1(m)
                                   : sb_moments_mu2(m);
        PetscCall(sb_figure_add(f, q * 3 + k, R->names[r], SB_SERIES_BARS, 1, &x, &y));
        any = 1;
      }
    }
  if (any) {
    PetscCall(emit(R, f));
    tracked_note(R, -1);
  } else
    missing(R, "moments", NULL, "no run has tracked events");
  PetscCall(sb_figure_destroy(&f));
  for (int r = 0; r < nrun; r++)
    if (ok[r]) sb_stats_free(&s[r]);
  free(s);
  free(ok);
  PetscFunctionReturn(0);
}

/* ---- censoring and the interval's parts ---- */

/* The t_evap survival: Kaplan-Meier (open films censored) beside the dry-outs' own
 * (1 - F at the histogram's edges); with a model, one figure per run (and per group of
 * runs of one case) of the 95 % interval's parts. */
static PetscErrorCode uncertainty(Report *R) {
  PetscFunctionBegin;
  int nrun = R->in->nrun;
  SbModel *m = NULL;
  if (R->in->model) PetscCall(sb_model_read(R->in->model, &m));
  SbStatsOptions o;
  sb_stats_options_default(&o);
  o.nbins = R->in->nbins;
  o.uncertainty = PETSC_TRUE;
  if (R->in->window_set) {
    o.window_set = PETSC_TRUE;
    o.window[0] = R->in->window[0];
    o.window[1] = R->in->window[1];
  }
  SbFigure *f;
  PetscCall(sb_figure_create("t_evap-survival",
                             "Survival of the films: Kaplan-Meier with the open films censored, "
                             "beside the dry-outs alone (paper Fig. 15)",
                             2, 1, &f));
  snprintf(f->panel[0].title, sizeof f->panel[0].title, "Kaplan-Meier (films still wet censored)");
  snprintf(f->panel[1].title, sizeof f->panel[1].title, "the dry-outs only (the paper's #gm#d0#u)");
  for (int p = 0; p < 2; p++) {
    snprintf(f->panel[p].xlabel, sizeof f->panel[p].xlabel, "t#devap#u [s]");
    snprintf(f->panel[p].ylabel, sizeof f->panel[p].ylabel, "S(t) = P(t#devap#u > t) [-]");
    f->panel[p].zero_based = 1;
  }
  int n = m ? m->p : 0;
  double *X = calloc((size_t)(nrun ? nrun : 1) * (size_t)(n ? n : 1), sizeof *X);
  double *yh = calloc((size_t)(nrun ? nrun : 1), sizeof *yh);
  double *se = calloc((size_t)(nrun ? nrun : 1), sizeof *se);
  double *dof = calloc((size_t)(nrun ? nrun : 1), sizeof *dof);
  int *okm = calloc((size_t)(nrun ? nrun : 1), sizeof *okm);
  char **key = calloc((size_t)(nrun ? nrun : 1), sizeof *key);
  PetscCheck(X && yh && se && dof && okm && key, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  double censored[SB_REPORT_MAX_SERIES];
  for (int r = 0; r < SB_REPORT_MAX_SERIES; r++)
    censored[r] = NAN;
  for (int r = 0; r < nrun; r++) {
    SbRunStats st;
    PetscErrorCode ierr = sb_stats_compute(R->in->runs[r], &o, &st);
    if (ierr) {
      missing(R, "t_evap-survival", R->names[r], "no tracked quantities: %s", sb_error_message());
      if (m) missing(R, "interval-*", R->names[r], "no tracked quantities");
      sb_error_clear();
      continue;
    }
    const SbQuantityStats *Q = &st.q[SB_TRACK_T_EVAP];
    censored[r] = st.cohort > 0 ? (double)(st.cohort - st.cohort_dry) / st.cohort : NAN;
    if (st.has_km && st.km.nt > 0) {
      size_t nt = st.km.nt, np = 2 * nt + 2;
      double *x = malloc(sizeof *x * np), *y = malloc(sizeof *y * np);
      PetscCheck(x && y, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
      size_t k = 0;
      x[k] = 0, y[k++] = 1; /* steps: S holds until the next event time */
      for (size_t i = 0; i < nt; i++) {
        x[k] = st.km.t[i], y[k++] = i ? st.km.s[i - 1] : 1;
        x[k] = st.km.t[i], y[k++] = st.km.s[i];
      }
      x[k] = st.km.tau, y[k++] = st.km.s[nt - 1];
      PetscCall(sb_figure_add(f, 0, R->names[r], SB_SERIES_LINE, (int)k, x, y));
      free(x);
      free(y);
    } else
      missing(R, "t_evap-survival", R->names[r], "no film wetted in the t_evap window");
    if (Q->m.n > 0 && Q->nbins > 0) {
      double w = (Q->hi - Q->lo) / Q->nbins, *x = malloc(sizeof *x * (size_t)(Q->nbins + 1)),
             *y = malloc(sizeof *y * (size_t)(Q->nbins + 1));
      PetscCheck(x && y, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
      double cum = 0;
      x[0] = Q->lo, y[0] = 1;
      for (int b = 0; b < Q->nbins; b++) {
        cum += (double)Q->count[b];
        x[b + 1] = Q->lo + (b + 1) * w;
        y[b + 1] = 1 - cum / (double)Q->m.n;
      }
      PetscCall(sb_figure_add(f, 1, R->names[r], SB_SERIES_LINE, Q->nbins + 1, x, y));
      free(x);
      free(y);
    }
    if (m) { /* the features: the moments of the run's statistics */
      double c[SB_TRACK_NQ][3] = {{0}};
      okm[r] = 1;
      for (int j = 0; j < n && okm[r]; j++) {
        int q, k;
        okm[r] = sb_stats_feature_moment(m->names[j], &q, &k);
        if (!okm[r]) break;
        const SbMoments *M = &st.q[q].m;
        X[(size_t)r * n + j] = k == 0   ? sb_moments_mu0(M)
                               : k == 1 ? sb_moments_mu1(M)
                                        : sb_moments_mu2(M);
        okm[r] = isfinite(X[(size_t)r * n + j]);
        c[q][k] += m->coef[j];
      }
      if (!okm[r])
        missing(R, "interval-*", R->names[r], "a feature of %s is not a moment of the run",
                R->in->model);
      SbBlocking bl;
      if (okm[r]) PetscCall(sb_stats_linear_se(&st, c, &se[r], &bl));
      dof[r] = okm[r] ? bl.dof : 0;
      PetscCall(sb_stats_case_key(R->in->runs[r], &key[r]));
    }
    sb_stats_free(&st);
  }
  if (f->panel[0].nseries || f->panel[1].nseries) {
    PetscCall(emit(R, f));
    char cs[512] = "";
    for (int r = 0, k = 0; r < nrun && k + 64 < (int)sizeof cs; r++)
      if (isfinite(censored[r]))
        k += snprintf(cs + k, sizeof cs - k, "%s%s %.3f", k ? ", " : "", R->names[r], censored[r]);
    note(R,
         "left: Kaplan-Meier of the films wetted in each run's t_evap window, those still wet "
         "at its end right-censored (steps at the dry-outs); right: the recorded dry-outs' own "
         "survival at %d histogram edges (what mu0 of t_evap averages: short lifetimes only); "
         "censored fraction: %s (docs/tracking.md)",
         R->in->nbins, cs[0] ? cs : "none");
  } else
    missing(R, "t_evap-survival", NULL, "no run has films in its t_evap window");
  PetscCall(sb_figure_destroy(&f));
  /* the interval's parts, per run and per group of runs of one case */
  int *done = calloc((size_t)(nrun ? nrun : 1), sizeof *done);
  int *out = calloc((size_t)(n ? n : 1), sizeof *out);
  PetscCheck(done && out, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  for (int pass = 0; m && pass < 2; pass++)
    for (int r = 0; r < nrun; r++) {
      if (!okm[r]) continue;
      SbPrediction pr = {.out = out};
      SbIntervalParts ip;
      char name[64], title[512], nm[300];
      int k = 1;
      if (pass == 0) {
        PetscCall(sb_interval_of_run(m, X + (size_t)r * n, se[r], dof[r], 0.95, &pr, &ip));
        yh[r] = pr.value;
        snprintf(nm, sizeof nm, "%s", R->names[r]);
      } else { /* runs of one case with different seeds, pooled */
        if (done[r] || !key[r]) continue;
        double gy[nrun], gs[nrun], gd[nrun], xm[n ? n : 1];
        for (int j = 0; j < n; j++)
          xm[j] = 0;
        k = 0;
        size_t len = (size_t)snprintf(nm, sizeof nm, "pooled(%s", R->names[r]);
        for (int q = r; q < nrun; q++)
          if (okm[q] && key[q] && !strcmp(key[q], key[r])) {
            done[q] = 1;
            gy[k] = yh[q], gs[k] = se[q], gd[k++] = dof[q];
            for (int j = 0; j < n; j++)
              xm[j] += X[(size_t)q * n + j];
            if (q != r && len + 2 < sizeof nm)
              len += (size_t)snprintf(nm + len, sizeof nm - len, ",%s", R->names[q]);
          }
        if (len + 2 < sizeof nm) snprintf(nm + len, sizeof nm - len, ")");
        if (k < 2) continue;
        for (int j = 0; j < n; j++)
          xm[j] /= k;
        PetscCall(sb_interval_pooled(m, k, gy, gs, gd, xm, 0.95, &pr, &ip, NULL));
      }
      snprintf(name, sizeof name, "interval-%s%.40s", pass ? "pooled-" : "", R->names[r]);
      for (char *c = name; *c; c++)
        if (!isalnum((unsigned char)*c) && *c != '-' && *c != '_') *c = '_';
      snprintf(title, sizeof title, "%s of %s = %.4g: the 95 %% interval's parts", m->target, nm,
               ip.value);
      SbFigure *g;
      PetscCall(sb_figure_create(name, title, 1, 1, &g));
      SbPanel *P = &g->panel[0];
      char u[64];
      snprintf(u, sizeof u, "%s", m->target_unit && *m->target_unit ? m->target_unit : "-");
      if (!strcmp(u, "um")) snprintf(u, sizeof u, "#gmm");
      snprintf(P->title, sizeof P->title, "%.200s", nm);
      snprintf(P->ylabel, sizeof P->ylabel, "half-width of the 95 %% interval [%s]", u);
      P->no_xticks = P->zero_based = 1;
      const char *pn[4] = {"model", "sampling (the run's own)", "seeds", "combined"};
      double hv[4] = {ip.has_model ? ip.half_model : NAN, ip.has_run ? ip.half_run : NAN,
                      ip.has_seeds ? ip.half_seeds : NAN, ip.half};
      for (int b = 0; b < 4; b++) {
        double x = b;
        PetscCall(sb_figure_add(g, 0, pn[b], SB_SERIES_BARS, 1, &x, &hv[b]));
      }
      PetscCall(emit(R, g));
      char absent[128] = "";
      for (int b = 0, l = 0; b < 3; b++)
        if (isnan(hv[b]))
          l += snprintf(absent + l, sizeof absent - l, "%s%s", l ? ", " : "", b ? pn[b] : "model");
      note(R,
           "%s %s: half-widths of the parts as 'spraybed predict' gives them (docs/mapping.md); "
           "combined %s; %s%s%s",
           m->target, ip.has_seeds ? "pooled over the seeds" : "of the run",
           ip.seeds_used ? "= model + seeds (they stand for the sampling)" : "= model + sampling",
           absent[0] ? "no bar: " : "", absent, absent[0] ? " (not known)" : "");
      PetscCall(sb_figure_destroy(&g));
    }
  free(done);
  free(out);
  for (int r = 0; r < nrun; r++)
    free(key[r]);
  free(key);
  free(X);
  free(yh);
  free(se);
  free(dof);
  free(okm);
  PetscCall(sb_model_destroy(&m));
  PetscFunctionReturn(0);
}

/* ---- snapshots ---- */

/* Names of the snapshot files DIR/<prefix>_*.h5 (the caller frees them). */
static int list_snapshots(const char *dir, const char *prefix, char ***names) {
  DIR *d = opendir(dir);
  *names = NULL;
  if (!d) return 0;
  int n = 0, cap = 0;
  struct dirent *e;
  size_t lp = strlen(prefix);
  while ((e = readdir(d))) {
    size_t l = strlen(e->d_name);
    if (l <= lp + 4 || strcmp(e->d_name + l - 3, ".h5") || strncmp(e->d_name, prefix, lp) ||
        e->d_name[lp] != '_')
      continue;
    if (n == cap) {
      char **nn = realloc(*names, sizeof *nn * (size_t)(cap = cap ? 2 * cap : 16));
      if (!nn) break;
      *names = nn;
    }
    size_t m = strlen(dir) + l + 2;
    if (!((*names)[n] = malloc(m))) break;
    snprintf((*names)[n++], m, "%s/%s", dir, e->d_name);
  }
  closedir(d);
  return n;
}

/* Dataset `name` of n x ncomp doubles (ncomp 1: a vector of n); 0 on success. */
static int read_dataset(hid_t f, const char *name, int ncomp, double **v, hsize_t *n) {
  *v = NULL;
  if (H5Lexists(f, name, H5P_DEFAULT) <= 0) return -1;
  hid_t ds = H5Dopen2(f, name, H5P_DEFAULT);
  if (ds < 0) return -1;
  hid_t sp = H5Dget_space(ds);
  hsize_t dims[2] = {0, 1};
  int rank = H5Sget_simple_extent_ndims(sp);
  int ok = rank >= 1 && rank <= 2 && H5Sget_simple_extent_dims(sp, dims, NULL) == rank &&
           (rank == 1 ? ncomp == 1 : dims[1] == (hsize_t)ncomp);
  H5Sclose(sp);
  if (ok) {
    *n = dims[0];
    *v = malloc(sizeof **v * (size_t)(dims[0] * (hsize_t)ncomp + 1));
    ok = *v &&
         (dims[0] == 0 || H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, *v) >= 0);
  }
  H5Dclose(ds);
  if (!ok) {
    free(*v);
    *v = NULL;
  }
  return ok ? 0 : -1;
}

/* The time of snapshot file `h5` (its root attribute, io/sb_snapshot_particles.h); 0 when
 * found. */
static int snapshot_time(const char *h5, double *t) {
  hid_t f = H5Fopen(h5, H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return -1;
  int rc = sb_snapshot_particles_time(f, t);
  H5Fclose(f);
  return rc;
}

#define NPROF 40

/* Time average over the run's particle snapshots of surface water and temperature in
 * NPROF slices of x between the smallest and largest particle x of all snapshots. */
static int profile_run(const char *dir, const double *window, double *xc, double *ms, double *tp,
                       int *nsnap, double *t0, double *t1, char *why, size_t nwhy) {
  char **files;
  int nf = list_snapshots(dir, "particles", &files);
  if (nf == 0) {
    snprintf(why, nwhy, "no particle snapshots (particles_*.h5); set time.snapshot_interval");
    free(files);
    return -1;
  }
  *t0 = INFINITY, *t1 = -INFINITY;
  { /* keep the snapshots timed inside the window */
    int k = 0, untimed = 0;
    for (int i = 0; i < nf; i++) {
      double t;
      int timed = !snapshot_time(files[i], &t);
      untimed += !timed;
      if (timed && sb_report_in_window(t, window)) {
        files[k++] = files[i];
        *t0 = fmin(*t0, t), *t1 = fmax(*t1, t);
      } else
        free(files[i]);
    }
    if (k == 0) {
      if (untimed)
        snprintf(why, nwhy,
                 "the particle snapshots have no times (attribute time: snapshots of spraybed "
                 "0.9 or later)");
      else if (window[0] <= DBL_MIN && isinf(window[1]))
        snprintf(why, nwhy, "no particle snapshot after t = 0 (only the start-up state)");
      else
        snprintf(why, nwhy, "no particle snapshot in the window %g:%g s", window[0], window[1]);
      free(files);
      return -1;
    }
    nf = k;
    *nsnap = k;
  }
  double lo = INFINITY, hi = -INFINITY, sm[NPROF] = {0}, st[NPROF] = {0}, cnt[NPROF] = {0};
  int rc = 0;
  for (int pass = 0; pass < 2 && !rc; pass++)
    for (int k = 0; k < nf && !rc; k++) {
      hid_t f = H5Fopen(files[k], H5F_ACC_RDONLY, H5P_DEFAULT);
      double *x = NULL, *T = NULL, *M = NULL;
      hsize_t n = 0, nt = 0, nm = 0;
      if (f < 0 || read_dataset(f, "position", 3, &x, &n)) {
        snprintf(why, nwhy, "%s: no dataset position (n x 3)", files[k]);
        rc = -1;
      } else if (pass == 1 && (read_dataset(f, "temperature", 1, &T, &nt) ||
                               read_dataset(f, "m_surface", 1, &M, &nm) || nt != n || nm != n)) {
        snprintf(why, nwhy, "%s: no datasets temperature and m_surface of %llu particles", files[k],
                 (unsigned long long)n);
        rc = -1;
      } else
        for (hsize_t i = 0; i < n; i++) {
          double xi = x[3 * i];
          if (pass == 0) {
            lo = fmin(lo, xi);
            hi = fmax(hi, xi);
            continue;
          }
          int b = hi > lo ? (int)((xi - lo) / (hi - lo) * NPROF) : 0;
          b = b < 0 ? 0 : b >= NPROF ? NPROF - 1 : b;
          sm[b] += M[i];
          st[b] += T[i];
          cnt[b] += 1;
        }
      free(x);
      free(T);
      free(M);
      if (f >= 0) H5Fclose(f);
    }
  if (!rc && !(hi >= lo)) {
    snprintf(why, nwhy, "the particle snapshots hold no particles");
    rc = -1;
  }
  for (int b = 0; !rc && b < NPROF; b++) {
    xc[b] = lo + (b + 0.5) * (hi - lo) / NPROF;
    ms[b] = cnt[b] > 0 ? sm[b] / cnt[b] * 1e9 : NAN;    /* ug */
    tp[b] = cnt[b] > 0 ? st[b] / cnt[b] - 273.15 : NAN; /* degC */
  }
  for (int k = 0; k < nf; k++)
    free(files[k]);
  free(files);
  return rc;
}

/* ---- gas mid-plane ---- */

/* One row per run with gas snapshots: mean gas temperature [degC] and vapour mass
 * fraction [g/kg] in the mid-plane, and the same numbers in OUT/gas-midplane.csv. */
static PetscErrorCode gas_midplane(Report *R) {
  PetscFunctionBegin;
  int nrun = R->in->nrun, nok = 0;
  SbGasMidplane *g = calloc((size_t)(nrun ? nrun : 1), sizeof *g);
  int *ok = calloc((size_t)(nrun ? nrun : 1), sizeof *ok);
  PetscCheck(g && ok, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  double w[2];
  snap_window(R, w);
  char wt[80];
  window_text(R, wt, sizeof wt);
  for (int r = 0; r < nrun; r++) {
    char why[600];
    if (sb_report_gas_midplane(R->in->runs[r], w, &g[r], why, sizeof why))
      missing(R, "gas-midplane", R->names[r], "%s", why);
    else
      ok[r] = 1, nok++;
  }
  PetscErrorCode ierr = 0;
  if (nok) {
    SbFigure *f = NULL;
    char path[4200];
    snprintf(path, sizeof path, "%s/gas-midplane.csv", R->out);
    FILE *csv = fopen(path, "w");
    if (!csv) {
      for (int r = 0; r < nrun; r++)
        sb_report_gas_midplane_free(&g[r]);
      free(g);
      free(ok);
    }
    SB_USER_CHECK(csv, "%s: cannot write; check the output directory", path);
    fprintf(csv, "# spraybed report: gas in the mid-plane, mean over the snapshots in the window\n"
                 "run,x [m],y [m],z [m],snapshots,t0 [s],t1 [s],T [K],vapour mass fraction "
                 "[kg/kg]\n");
    ierr = sb_figure_create("gas-midplane",
                            "Time-averaged gas temperature and vapour mass fraction in the "
                            "mid-plane z = 0 (paper Fig. 10)",
                            2, nok, &f);
    int row = 0;
    for (int r = 0; !ierr && r < nrun; r++) {
      if (!ok[r]) continue;
      const SbGasMidplane *m = &g[r];
      size_t n = (size_t)m->nx * (size_t)m->ny;
      double *v = malloc(sizeof *v * n);
      if (!v) {
        ierr = PETSC_ERR_MEM;
        break;
      }
      char when[192], where[64], ws[80];
      window_text_short(R, ws, sizeof ws);
      if (m->nsnap == 1)
        snprintf(when, sizeof when, "instantaneous, t = %g s (%s)", m->t0, ws);
      else
        snprintf(when, sizeof when, "mean of %d snapshots %g-%g s (%s)", m->nsnap, m->t0, m->t1,
                 ws);
      if (m->nlayer == 2)
        snprintf(where, sizeof where, "z = 0 m (mean of 2 layers)");
      else
        snprintf(where, sizeof where, "z = %g m", fabs(m->z[0]) < 1e-9 * m->h ? 0 : m->z[0]);
      for (int q = 0; q < 2 && !ierr; q++) {
        SbPanel *P = &f->panel[2 * row + q];
        for (size_t c = 0; c < n; c++)
          v[c] = q == 0 ? m->T[c] - 273.15 : m->Y[c] * 1e3;
        snprintf(P->title, sizeof P->title, "%s: %s, %s", R->names[r],
                 q == 0 ? "gas temperature" : "vapour mass fraction", where);
        snprintf(P->xlabel, sizeof P->xlabel, "x [m]");
        snprintf(P->ylabel, sizeof P->ylabel, "y (height) [m]");
        ierr = sb_figure_set_image(f, 2 * row + q, R->names[r], m->nx, m->ny, v, m->extent,
                                   q == 0 ? "T#dgas#u [#uo#dC]" : "vapour y [g/kg]", when);
      }
      free(v);
      for (int j = 0; !ierr && j < m->ny; j++)
        for (int i = 0; i < m->nx; i++) {
          size_t c = (size_t)j * (size_t)m->nx + (size_t)i;
          if (!isfinite(m->T[c])) continue;
          fprintf(csv, "%s,%.10g,%.10g,%.10g,%d,%.10g,%.10g,%.17g,%.17g\n", R->names[r],
                  m->extent[0] + (i + 0.5) * m->h, m->extent[2] + (j + 0.5) * m->h,
                  m->nlayer == 2 || fabs(m->z[0]) < 1e-9 * m->h ? 0 : m->z[0], m->nsnap, m->t0,
                  m->t1, m->T[c], m->Y[c]);
        }
      row++;
    }
    if (f) f->height = 420 * nok + 60;
    if (!ierr) ierr = emit(R, f);
    if (!ierr) snprintf(R->made[R->nmade - 1].data, sizeof R->made[0].data, "gas-midplane.csv");
    if (!ierr)
      note(R,
           "%s: the mean of the gas snapshots in it, cell by cell, in the cell layer nearest z = 0",
           wt);
    if (f) PetscCall(sb_figure_destroy(&f));
    int bad = fclose(csv);
    if (!ierr && bad) ierr = PETSC_ERR_FILE_WRITE;
  } /* else every run is listed as missing, with its reason */
  for (int r = 0; r < nrun; r++)
    sb_report_gas_midplane_free(&g[r]);
  free(g);
  free(ok);
  PetscCheck(ierr != PETSC_ERR_MEM, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  SB_USER_CHECK(ierr != PETSC_ERR_FILE_WRITE, "%s/gas-midplane.csv: cannot write; check free space",
                R->out);
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

static PetscErrorCode snapshots(Report *R) {
  PetscFunctionBegin;
  sb_track_h5_quiet();
  SbFigure *f;
  PetscCall(sb_figure_create("profiles",
                             "Time-averaged particle surface water and temperature along the "
                             "apparatus length (paper Fig. 13)",
                             1, 2, &f));
  snprintf(f->panel[0].ylabel, sizeof f->panel[0].ylabel, "surface water per parcel [#gmg]");
  snprintf(f->panel[1].ylabel, sizeof f->panel[1].ylabel, "particle temperature [#uo#dC]");
  for (int p = 0; p < 2; p++)
    snprintf(f->panel[p].xlabel, sizeof f->panel[p].xlabel, "x (apparatus length) [m]");
  double w[2];
  snap_window(R, w);
  char used[160] = "";
  for (int r = 0; r < R->in->nrun; r++) {
    double xc[NPROF], ms[NPROF], tp[NPROF], t0, t1;
    int ns = 0;
    char why[600];
    if (profile_run(R->in->runs[r], w, xc, ms, tp, &ns, &t0, &t1, why, sizeof why)) {
      missing(R, "profiles", R->names[r], "%s", why);
      continue;
    }
    size_t l = strlen(used);
    if (ns == 1)
      snprintf(used + l, sizeof used - l, "%s%s: t = %g s", l ? "; " : "", R->names[r], t0);
    else
      snprintf(used + l, sizeof used - l, "%s%s: mean of %d snapshots %g-%g s", l ? "; " : "",
               R->names[r], ns, t0, t1);
    PetscCall(sb_figure_add(f, 0, R->names[r], SB_SERIES_LINE, NPROF, xc, ms));
    PetscCall(sb_figure_add(f, 1, R->names[r], SB_SERIES_LINE, NPROF, xc, tp));
  }
  if (f->panel[0].nseries) {
    char wt[80];
    window_text(R, wt, sizeof wt);
    snprintf(f->panel[0].title, sizeof f->panel[0].title, "%s (%s)", used, wt);
    PetscCall(emit(R, f));
    note(R, "%s: the snapshots of %s, every particle in each of 40 slices of x", wt, used);
  }
  PetscCall(sb_figure_destroy(&f));
  PetscCall(gas_midplane(R));
  PetscFunctionReturn(0);
}

/* ---- parity ---- */

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static PetscErrorCode parity(Report *R, int k) {
  PetscFunctionBegin;
  const char *mpath = R->in->fit_model[k], *tpath = R->in->fit_table[k];
  SbModel *m;
  PetscCall(sb_model_read(mpath, &m));
  SbFeatureRows *rows = NULL;
  SbCsv *c = NULL;
  PetscErrorCode ierr =
      sb_featrows_read_csv(tpath, R->in->id_col, m->p, (const char *const *)m->names, &rows);
  if (!ierr) ierr = sb_csv_read(tpath, 1, &c);
  int tc = !ierr ? sb_csv_column(c, m->target) : -1;
  if (!ierr && tc < 0) {
    PetscCall(sb_csv_destroy(&c));
    PetscCall(sb_featrows_destroy(&rows));
    char target[128];
    snprintf(target, sizeof target, "%s", m->target);
    PetscCall(sb_model_destroy(&m));
    SB_USER_ERROR("%s: no column '%s' (the measured target of the model); add it to compare "
                  "measured and predicted",
                  tpath, target);
  }
  double *meas = NULL, *pred = NULL, *mx = NULL, *my = NULL;
  int nmed = 0, *out = calloc((size_t)(m->p + 1), sizeof *out);
  if (!ierr) {
    meas = malloc(sizeof *meas * (size_t)c->nrow);
    pred = malloc(sizeof *pred * (size_t)c->nrow);
    mx = malloc(sizeof *mx * (size_t)c->nrow);
    my = malloc(sizeof *my * (size_t)c->nrow);
    if (!meas || !pred || !mx || !my || !out) ierr = PETSC_ERR_MEM;
  }
  double *lo = NULL, *hi = NULL, *mlo = NULL, *mhi = NULL;
  if (!ierr) {
    lo = malloc(sizeof *lo * (size_t)c->nrow);
    hi = malloc(sizeof *hi * (size_t)c->nrow);
    mlo = malloc(sizeof *mlo * (size_t)c->nrow);
    mhi = malloc(sizeof *mhi * (size_t)c->nrow);
    if (!lo || !hi || !mlo || !mhi) ierr = PETSC_ERR_MEM;
  }
  for (int i = 0; !ierr && i < c->nrow; i++) {
    ierr = sb_csv_number(c, i, tc, &meas[i]);
    SbPrediction pr = {.out = out};
    if (!ierr) ierr = sb_model_predict(m, rows->X + (size_t)i * (size_t)m->p, 0.95, &pr);
    if (!ierr) pred[i] = pr.value, lo[i] = pr.lower, hi[i] = pr.upper; /* NaN: no interval */
  }
  /* medians of the replicates of each id */
  for (int i = 0; !ierr && i < c->nrow; i++) {
    int first = 1;
    for (int j = 0; j < i && first; j++)
      first = strcmp(rows->id[j], rows->id[i]) != 0;
    if (!first) continue;
    int n = 0;
    double *v = malloc(sizeof *v * (size_t)c->nrow);
    if (!v) {
      ierr = PETSC_ERR_MEM;
      break;
    }
    for (int j = i; j < c->nrow; j++)
      if (!strcmp(rows->id[j], rows->id[i])) v[n++] = meas[j];
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    mx[nmed] = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    mlo[nmed] = lo[i];
    mhi[nmed] = hi[i];
    my[nmed++] = pred[i];
    free(v);
  }
  SbFigure *f = NULL;
  if (!ierr) {
    char name[64], title[512], u[64];
    snprintf(name, sizeof name, "parity-%d", k + 1);
    snprintf(title, sizeof title, "Parity of %s on %s (paper Fig. 18, 19)", mpath, tpath);
    snprintf(u, sizeof u, "%s", m->target_unit && *m->target_unit ? m->target_unit : "-");
    if (!strcmp(u, "um")) snprintf(u, sizeof u, "#gmm");
    ierr = sb_figure_create(name, title, 1, 1, &f);
    if (!ierr) {
      SbPanel *P = &f->panel[0];
      P->identity = 1;
      snprintf(P->xlabel, sizeof P->xlabel, "measured %s [%s]", m->target, u);
      snprintf(P->ylabel, sizeof P->ylabel, "predicted %s [%s]", m->target, u);
      ierr = sb_figure_add(f, 0, "measurements", SB_SERIES_POINTS, c->nrow, meas, pred);
      if (!ierr) ierr = sb_figure_add(f, 0, "median of each id", SB_SERIES_POINTS, nmed, mx, my);
      if (!ierr && m->has_interval) ierr = sb_figure_set_errors(f, 0, 1, mlo, mhi);
      if (!ierr) ierr = emit(R, f);
      if (!ierr)
        note(R,
             "every row of the table and the median of each id's replicates (no time window); "
             "%s",
             m->has_interval
                 ? "bars: the model's 95 % prediction interval at each id (fit and residual; a "
                   "table has no run sampling), docs/mapping.md"
                 : "no bars: the model has no covariance (a published model)");
    }
  }
  if (f) PetscCall(sb_figure_destroy(&f));
  free(meas);
  free(pred);
  free(mx);
  free(my);
  free(lo);
  free(hi);
  free(mlo);
  free(mhi);
  free(out);
  if (c) PetscCall(sb_csv_destroy(&c));
  if (rows) PetscCall(sb_featrows_destroy(&rows));
  PetscCall(sb_model_destroy(&m));
  PetscCheck(ierr != PETSC_ERR_MEM, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

/* ---- index.html, figures.json ---- */

/* PLplot escapes of titles -> plain text for HTML. */
static void plain(char *s) {
  char *w = s;
  for (char *r = s; *r; r++) {
    if (r[0] == '#' && (r[1] == 'u' || r[1] == 'd'))
      r++;
    else if (r[0] == '#' && r[1] == 'g' && r[2] == 'm')
      *w++ = 'u', r += 2;
    else
      *w++ = *r;
  }
  *w = 0;
}

static const char *run_status(const char *dir, char *buf, size_t n) {
  char path[4200];
  snprintf(path, sizeof path, "%s/run.json", dir);
  snprintf(buf, n, "no run.json");
  if (access(path, R_OK)) return buf;
  SbJv *root = NULL;
  if (sb_jsonread_file(path, &root) || !root) {
    sb_error_clear();
    snprintf(buf, n, "unreadable run.json");
    return buf;
  }
  const SbJv *st = sb_jv_get(root, "status");
  snprintf(buf, n, "%s", st && st->type == SB_JV_STRING ? st->string : "?");
  sb_jsonread_destroy(&root);
  return buf;
}

/* The key parameters of a run's case, from DIR/resolved.cfg ("# key = value" lines: every
 * key with the value used, SI units). */
static const char *const key_param[][2] = {
    {"apparatus.shape", "apparatus"},
    {"apparatus.base_diameter", "base diameter"},
    {"apparatus.height", "height"},
    {"bed.mass", "bed mass"},
    {"bed.particle_diameter", "particle diameter"},
    {"bed.coarse_graining", "coarse-graining factor"},
    {"bed.initial_temperature", "initial bed temperature"},
    {"gas.enabled", "gas phase (CFD)"},
    {"gas.flow_rate", "gas mass flow"},
    {"gas.inlet_temperature", "inlet gas temperature"},
    {"gas.inlet_humidity", "inlet humidity [kg/kg]"},
    {"gas.cell_size", "CFD cell size"},
    {"gas.timestep", "CFD step"},
    {"dem.timestep", "DEM step"},
    {"spray.rate", "spray rate"},
    {"spray.solids_fraction", "solids fraction of the liquid"},
    {"track.t_evap_window", "t_evap recording window (last)"},
    {"track.impact_window", "impact recording window (last)"},
    {"time.end", "simulated time"},
    {"time.snapshot_interval", "snapshot interval"},
};
#define NKEY ((int)(sizeof key_param / sizeof key_param[0]))

static int case_value(const char *dir, const char *key, char *v, size_t n) {
  char path[4200], line[512], k[256], val[256];
  snprintf(path, sizeof path, "%s/resolved.cfg", dir);
  FILE *f = fopen(path, "r");
  if (!f) return -1;
  int found = 0;
  while (!found && fgets(line, sizeof line, f))
    if (sscanf(line, "# %255s = %255[^\n]", k, val) == 2 && !strcmp(k, key)) {
      size_t l = strlen(val);
      while (l && val[l - 1] == ' ')
        val[--l] = 0;
      if (l >= 2 && val[0] == '"' && val[l - 1] == '"') val[l - 1] = 0, memmove(val, val + 1, l);
      double x;
      char unit[16];
      if (sscanf(val, "%lf %15s", &x, unit) == 2 && !strcmp(unit, "K"))
        snprintf(v, n, "%s (%.4g \u00b0C)", val, x - 273.15);
      else
        snprintf(v, n, "%s", val);
      found = 1;
    }
  fclose(f);
  return found ? 0 : -1;
}

/* HTML unit of moment k (1, 2, 3) of tracked quantity q. */
static void html_unit(int q, int k, char *buf, size_t n) {
  const char *u = q == SB_TRACK_T_EVAP ? "s" : q == SB_TRACK_V_IMP ? "m/s" : NULL;
  if (!u)
    snprintf(buf, n, "-");
  else if (k == 1)
    snprintf(buf, n, "%s", u);
  else if (q == SB_TRACK_T_EVAP)
    snprintf(buf, n, "s<sup>%d</sup>", k);
  else
    snprintf(buf, n, "m<sup>%d</sup>/s<sup>%d</sup>", k, k);
}

static void write_params(Report *R, FILE *f) {
  int any = 0;
  char v[300];
  for (int r = 0; r < R->in->nrun; r++)
    any |= !case_value(R->in->runs[r], "time.end", v, sizeof v);
  if (!any) return;
  fputs("<h2>Case parameters</h2>\n<p>The values each run used (its <code>resolved.cfg</code>, "
        "SI units).</p>\n<table>\n<tr><th>parameter</th>",
        f);
  for (int r = 0; r < R->in->nrun; r++) {
    fputs("<th>", f);
    sb_text_xml(f, R->names[r]);
    fputs("</th>", f);
  }
  fputs("</tr>\n", f);
  for (int k = 0; k < NKEY; k++) {
    fputs("<tr><td>", f);
    sb_text_xml(f, key_param[k][1]);
    fprintf(f, " <small>(<code>%s</code>)</small></td>", key_param[k][0]);
    for (int r = 0; r < R->in->nrun; r++) {
      fputs("<td>", f);
      sb_text_xml(f, case_value(R->in->runs[r], key_param[k][0], v, sizeof v) ? "-" : v);
      fputs("</td>", f);
    }
    fputs("</tr>\n", f);
  }
  fputs("</table>\n", f);
}

static void write_stats(Report *R, FILE *f) {
  int any = 0;
  for (int r = 0; r < R->in->nrun; r++)
    for (int q = 0; q < SB_TRACK_NQ; q++)
      any |= R->stat[r][q].n > 0;
  if (!any) return;
  fputs("<h2 id=\"statistics\">Statistics of the tracked quantities</h2>\n<table>\n"
        "<tr><th>run</th><th>quantity</th><th>events</th><th>window [s]</th>"
        "<th>&mu;<sub>0</sub>: mean</th><th>&mu;<sub>1</sub>: population variance</th>"
        "<th>&mu;<sub>2</sub>: third central moment</th><th>standard deviation "
        "&radic;&mu;<sub>1</sub></th></tr>\n",
        f);
  for (int r = 0; r < R->in->nrun; r++)
    for (int q = 0; q < SB_TRACK_NQ; q++) {
      if (R->stat[r][q].n < 0) continue;
      char u[3][48];
      for (int k = 0; k < 3; k++)
        html_unit(q, k + 1, u[k], sizeof u[k]);
      fputs("<tr><td>", f);
      sb_text_xml(f, R->names[r]);
      fprintf(f, "</td><td>%s</td><td>%lld</td><td>%g-%g</td>", sb_track_quantity_name(q),
              R->stat[r][q].n, R->stat[r][q].window[0], R->stat[r][q].window[1]);
      if (R->stat[r][q].n == 0) {
        fputs("<td colspan=\"4\">no events in the window</td></tr>\n", f);
        continue;
      }
      for (int k = 0; k < 3; k++)
        fprintf(f, "<td>%.5g %s</td>", R->stat[r][q].mu[k], u[k]);
      fprintf(f, "<td>%.5g %s</td></tr>\n", sqrt(fmax(R->stat[r][q].mu[1], 0)), u[0]);
    }
  fputs("</table>\n", f);
}

static const char explain_html[] =
    "<h2 id=\"reading\">Reading this page</h2>\n"
    "<p><b>Tracked quantities</b> (paper section 2.3): <i>t</i><sub>evap</sub> is the time a "
    "particle's surface stays wet from the deposit that wets it to its dry-out [s]; "
    "<i>x</i><sub>s,imp</sub> the solids mass fraction of a droplet when it hits a particle "
    "[kg/kg]; <i>v</i><sub>imp</sub> its speed relative to the particle at impact [m/s].</p>\n"
    "<p><b>Moments</b> (paper eqs. 22-24), over the events in the window: &mu;<sub>0</sub> is "
    "the mean (unit of the quantity); &mu;<sub>1</sub> the population variance, the mean "
    "squared deviation from the mean, divided by <i>n</i> (unit squared; pandas' "
    "<code>var()</code> divides by <i>n</i> - 1: use <code>var(ddof=0)</code>); "
    "&mu;<sub>2</sub> the third central moment, the mean cubed deviation (unit cubed; the "
    "skewness is &mu;<sub>2</sub> / &mu;<sub>1</sub><sup>1.5</sup>).</p>\n"
    "<p><b>Windows.</b> Tracked events count in each run's recording window (the last "
    "<code>track.t_evap_window</code> or <code>track.impact_window</code> of the run), or in "
    "<code>--window t0:t1</code> when given. Snapshot figures (profiles, gas mid-plane) "
    "average the snapshots in <code>--window</code>; without it every snapshot after t = 0, "
    "so the start-up state (the initial lattice at the bed's initial temperature) is left "
    "out. Each figure says what it averaged.</p>\n";

static PetscErrorCode write_index(Report *R) {
  PetscFunctionBegin;
  char path[4200];
  snprintf(path, sizeof path, "%s/index.html", R->out);
  FILE *f = fopen(path, "w");
  SB_USER_CHECK(f, "%s: cannot write; check the output directory", path);
  fputs("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        "<title>spraybed report</title>\n<style>body{font-family:sans-serif;max-width:80em;"
        "margin:auto;line-height:1.4}img{max-width:100%;border:1px solid #ccc}td,th{padding:0 "
        "1em;text-align:left}table{border-collapse:collapse}tr:nth-child(even){background:"
        "#f4f4f4}.note{color:#444;font-size:90%}</style>\n</head>\n<body>\n<h1>spraybed "
        "report</h1>\n",
        f);
  if (R->in->nrun) {
    fputs("<h2>Runs</h2>\n<table>\n<tr><th>name</th><th>directory</th><th>status</th></tr>\n", f);
    for (int r = 0; r < R->in->nrun; r++) {
      char st[64];
      fputs("<tr><td>", f);
      sb_text_xml(f, R->names[r]);
      fputs("</td><td>", f);
      sb_text_xml(f, R->in->runs[r]);
      fputs("</td><td>", f);
      sb_text_xml(f, run_status(R->in->runs[r], st, sizeof st));
      fputs("</td></tr>\n", f);
    }
    fputs("</table>\n", f);
    write_params(R, f);
    write_stats(R, f);
  }
  fputs(explain_html, f);
  fputs("<h2>Figures</h2>\n", f);
  for (int i = 0; i < R->nmade; i++) {
    Made *m = &R->made[i];
    char t[256];
    snprintf(t, sizeof t, "%s", m->title);
    plain(t);
    fprintf(f, "<h3 id=\"%s\">", m->name);
    sb_text_xml(f, t);
    fprintf(f,
            "</h3>\n<p><a href=\"%s.png\"><img src=\"%s.png\" alt=\"%s\"></a><br>"
            "<a href=\"%s.svg\">SVG</a> | <a href=\"%s.png\">PNG</a> | ",
            m->name, m->name, m->name, m->name, m->name);
    if (m->data[0]) fprintf(f, "<a href=\"%s\">CSV</a> | ", m->data);
    int runs = 1; /* are the curves the runs? */
    for (int s = 0; s < m->nseries; s++) {
      int is = 0;
      for (int r = 0; r < R->in->nrun; r++)
        is |= !strcmp(m->series[s], R->names[r]);
      runs &= is;
    }
    fputs(runs && R->in->nrun ? (m->nseries > 1 ? "runs: " : "run: ") : "shown: ", f);
    for (int s = 0; s < m->nseries; s++) {
      fputs(s ? ", " : "", f);
      sb_text_xml(f, m->series[s]);
    }
    if (m->note[0]) {
      char t[512];
      snprintf(t, sizeof t, "%s", m->note);
      plain(t);
      fputs("<br><span class=\"note\">", f);
      sb_text_xml(f, t);
      fputs("</span>", f);
    }
    fputs("</p>\n", f);
  }
  if (!R->nmade) fputs("<p>No figure could be made.</p>\n", f);
  fputs("<h2>Missing figures</h2>\n", f);
  if (R->nmiss) {
    fputs("<table>\n<tr><th>figure</th><th>run</th><th>why</th></tr>\n", f);
    for (int i = 0; i < R->nmiss; i++) {
      fputs("<tr class=\"missing\"><td>", f);
      sb_text_xml(f, R->miss[i].figure);
      fputs("</td><td>", f);
      sb_text_xml(f, R->miss[i].run[0] ? R->miss[i].run : "(all)");
      fputs("</td><td>", f);
      sb_text_xml(f, R->miss[i].reason);
      fputs("</td></tr>\n", f);
    }
    fputs("</table>\n", f);
  } else
    fputs("<p>None.</p>\n", f);
  fputs("</body>\n</html>\n", f);
  SB_USER_CHECK(!fclose(f), "%s: cannot write; check free space", path);

  snprintf(path, sizeof path, "%s/figures.json", R->out);
  f = fopen(path, "w");
  SB_USER_CHECK(f, "%s: cannot write; check the output directory", path);
  SbJson j;
  PetscCall(sb_json_create(f, &j));
  sb_json_begin_object(j, NULL);
  sb_json_begin_array(j, "figures");
  for (int i = 0; i < R->nmade; i++) {
    Made *m = &R->made[i];
    char t[256], file[128];
    snprintf(t, sizeof t, "%s", m->title);
    plain(t);
    sb_json_begin_object(j, NULL);
    sb_json_string(j, "name", m->name);
    sb_json_string(j, "title", t);
    snprintf(file, sizeof file, "%s.svg", m->name);
    sb_json_string(j, "svg", file);
    snprintf(file, sizeof file, "%s.png", m->name);
    sb_json_string(j, "png", file);
    if (m->data[0]) sb_json_string(j, "data", m->data);
    if (m->note[0]) sb_json_string(j, "note", m->note);
    sb_json_begin_array(j, "series");
    for (int s = 0; s < m->nseries; s++)
      sb_json_string(j, NULL, m->series[s]);
    sb_json_end_array(j);
    sb_json_end_object(j);
  }
  sb_json_end_array(j);
  sb_json_begin_array(j, "missing");
  for (int i = 0; i < R->nmiss; i++) {
    sb_json_begin_object(j, NULL);
    sb_json_string(j, "figure", R->miss[i].figure);
    if (R->miss[i].run[0])
      sb_json_string(j, "run", R->miss[i].run);
    else
      sb_json_null(j, "run");
    sb_json_string(j, "reason", R->miss[i].reason);
    sb_json_end_object(j);
  }
  sb_json_end_array(j);
  sb_json_end_object(j);
  PetscCall(sb_json_destroy(&j));
  SB_USER_CHECK(!fclose(f), "%s: cannot write; check free space", path);
  PetscFunctionReturn(0);
}

static void run_names(const SbReportInput *in, char (*names)[256]) {
  for (int r = 0; r < in->nrun; r++) {
    const char *d = in->runs[r];
    size_t l = strlen(d);
    while (l > 1 && d[l - 1] == '/')
      l--;
    size_t b = l;
    while (b > 0 && d[b - 1] != '/')
      b--;
    snprintf(names[r], 256, "%.*s", (int)(l - b), d + b);
  }
  for (int r = 0; r < in->nrun; r++) /* two runs of one name: use the paths */
    for (int q = r + 1; q < in->nrun; q++)
      if (!strcmp(names[r], names[q])) {
        snprintf(names[r], 256, "%s", in->runs[r]);
        snprintf(names[q], 256, "%s", in->runs[q]);
      }
}

PetscErrorCode sb_report_make(const SbReportInput *in, const char *out) {
  PetscFunctionBegin;
  SB_USER_CHECK(in->nrun + in->nfit > 0,
                "'report' needs run directories or --fit MODEL --table CSV; see 'spraybed help "
                "report'");
  SB_USER_CHECK(in->nrun <= SB_REPORT_MAX_SERIES,
                "'report' draws at most %d runs in one figure, not %d; make several reports",
                SB_REPORT_MAX_SERIES, in->nrun);
  Report *R = calloc(1, sizeof *R);
  PetscCheck(R, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  R->in = in;
  R->out = out;
  R->names = calloc((size_t)(in->nrun ? in->nrun : 1), sizeof *R->names);
  R->stat = calloc((size_t)(in->nrun ? in->nrun : 1), sizeof *R->stat);
  PetscErrorCode ierr = R->names && R->stat ? 0 : PETSC_ERR_MEM;
  if (!ierr) run_names(in, R->names);
  if (!ierr && in->nrun) ierr = monitors(R);
  if (!ierr && in->nrun) ierr = tracked(R);
  if (!ierr && in->nrun) ierr = uncertainty(R);
  if (!ierr) ierr = snapshots(R);
  for (int k = 0; !ierr && k < in->nfit; k++)
    ierr = parity(R, k);
  if (!ierr) ierr = write_index(R);
  free(R->names);
  free(R->stat);
  free(R);
  PetscCheck(ierr != PETSC_ERR_MEM, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  PetscCall(ierr);
  PetscFunctionReturn(0);
}
