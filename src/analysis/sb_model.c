#include "analysis/sb_model.h"
#include "core/sb_path.h"
#include "analysis/sb_stats.h"
#include "core/sb_csv.h"
#include "core/sb_error.h"
#include "core/sb_jsonread.h"
#include "core/sb_log.h"
#include <errno.h>
#include <gsl/gsl_cdf.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

static PetscErrorCode sb_strdup_where(const SbCsv *c, int row, char **w) {
  char buf[PETSC_MAX_PATH_LEN + 32];
  PetscFunctionBegin;
  snprintf(buf, sizeof buf, "%s:%d", c->path, c->line[row]);
  PetscCall(PetscStrallocpy(buf, w));
  PetscFunctionReturn(0);
}

/* "a, b, c" of the columns of a table, for messages. */
static void sb_columns_list(const SbCsv *c, char *buf, size_t n) {
  size_t k = 0;
  buf[0] = 0;
  for (int j = 0; j < c->ncol && k + 8 < n; j++)
    k += (size_t)snprintf(buf + k, n - k, "%s%s", j ? ", " : "", c->header[j]);
  if (k >= n) snprintf(buf + n - 4, 4, "...");
}

static PetscErrorCode sb_need_column(const SbCsv *c, const char *name, const char *what, int *col) {
  PetscFunctionBegin;
  *col = sb_csv_column(c, name);
  if (*col < 0) {
    char cols[512];
    sb_columns_list(c, cols, sizeof cols);
    SB_USER_ERROR("%s:%d: no column '%s' (%s); the table has: %s", c->path, c->header_line, name,
                  what, cols);
  }
  PetscFunctionReturn(0);
}

static int sb_near_equal(double a, double b) {
  return fabs(a - b) <= 1e-12 * fmax(fabs(a), fabs(b));
}

/* ---- feature rows ---------------------------------------------------------------- */

PetscErrorCode sb_featrows_destroy(SbFeatureRows **r) {
  PetscFunctionBegin;
  if (!*r) PetscFunctionReturn(0);
  SbFeatureRows *R = *r;
  for (int j = 0; R->names && j < R->p; j++)
    PetscCall(PetscFree(R->names[j]));
  for (int i = 0; R->id && i < R->n; i++)
    PetscCall(PetscFree(R->id[i]));
  for (int i = 0; R->where && i < R->n; i++)
    PetscCall(PetscFree(R->where[i]));
  PetscCall(PetscFree(R->names));
  PetscCall(PetscFree(R->id));
  PetscCall(PetscFree(R->where));
  PetscCall(PetscFree(R->X));
  PetscCall(PetscFree(*r));
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_featrows_alloc(SbFeatureRows *R, int n, int p, const char *const *names) {
  PetscFunctionBegin;
  R->p = p;
  PetscCall(PetscCalloc1(p, &R->names));
  for (int j = 0; j < p; j++)
    PetscCall(PetscStrallocpy(names[j], &R->names[j]));
  PetscCall(PetscCalloc1(n, &R->id));
  PetscCall(PetscCalloc1(n, &R->where));
  PetscCall(PetscCalloc1((size_t)n * p, &R->X));
  R->n = 0; /* rows filled so far */
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_featrows_csv_fill(const char *path, const char *id_col, int p,
                                           const char *const *names, SbCsv **c, SbFeatureRows *R) {
  PetscFunctionBegin;
  PetscCall(sb_csv_read(path, 1, c));
  int idc = id_col ? sb_csv_column(*c, id_col) : -1, cols[p > 0 ? p : 1];
  for (int j = 0; j < p; j++)
    PetscCall(sb_need_column(*c, names[j], "a model feature", &cols[j]));
  PetscCall(sb_featrows_alloc(R, (*c)->nrow, p, names));
  for (int i = 0; i < (*c)->nrow; i++) {
    char buf[32];
    const char *id = buf;
    if (idc >= 0)
      id = sb_csv_cell(*c, i, idc);
    else
      snprintf(buf, sizeof buf, "row%d", i + 1);
    SB_USER_CHECK(id[0], "%s:%d: empty id; name the operating point", path, (*c)->line[i]);
    PetscCall(PetscStrallocpy(id, &R->id[i]));
    PetscCall(sb_strdup_where(*c, i, &R->where[i]));
    R->n = i + 1;
    for (int j = 0; j < p; j++)
      PetscCall(sb_csv_number(*c, i, cols[j], &R->X[(size_t)i * p + j]));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode sb_featrows_read_csv(const char *path, const char *id_col, int p,
                                    const char *const *names, SbFeatureRows **r) {
  SbFeatureRows *R;
  SbCsv *c = NULL;
  PetscFunctionBegin;
  *r = NULL;
  PetscCall(PetscNew(&R));
  PetscErrorCode ierr = sb_featrows_csv_fill(path, id_col, p, names, &c, R);
  PetscCall(sb_csv_destroy(&c));
  if (ierr) {
    PetscCall(sb_featrows_destroy(&R));
    return ierr;
  }
  *r = R;
  PetscFunctionReturn(0);
}

static int sb_is_moment_column(const char *h) {
  return h[0] == 'm' && h[1] == 'u' && (h[2] == '0' || h[2] == '1' || h[2] == '2') && h[3] == '_' &&
         h[4];
}

static PetscErrorCode sb_featrows_runs_fill(int nrun, const char *const *dirs, int p,
                                            const char *const *names, SbFeatureRows *R) {
  PetscFunctionBegin;
  SB_USER_CHECK(nrun >= 1, "no run directories given");
  char **auto_names = NULL;
  for (int r = 0; r < nrun; r++) {
    char path[PETSC_MAX_PATH_LEN];
    struct stat st;
    errno = 0;
    int isdir = !stat(dirs[r], &st) && S_ISDIR(st.st_mode);
    SB_USER_CHECK(isdir,
                  "%s: not a run directory (%s); give the directory that 'spraybed run' "
                  "wrote",
                  dirs[r], errno ? strerror(errno) : "not a directory");
    snprintf(path, sizeof path, "%s/stats.csv", dirs[r]);
    if (stat(path, &st)) { /* reduce the run once, as 'spraybed stats' does, and keep it */
      sb_info("%s: no stats.csv yet; computing the statistics of the run", dirs[r]);
      PetscCall(sb_stats_write_run_csv(dirs[r]));
    }
    SbCsv *c;
    PetscCall(sb_csv_read(path, 1, &c));
    if (c->nrow != 1) {
      int nr = c->nrow;
      PetscCall(sb_csv_destroy(&c));
      SB_USER_ERROR("%s: %d data rows; the statistics of one run are one row", path, nr);
    }
    if (r == 0) {
      if (!names) {
        int k = 0;
        PetscCall(PetscMalloc1(c->ncol, &auto_names));
        for (int j = 0; j < c->ncol; j++)
          if (sb_is_moment_column(c->header[j])) auto_names[k++] = c->header[j];
        p = k;
        names = (const char *const *)auto_names;
        if (!p) {
          PetscCall(PetscFree(auto_names));
          PetscCall(sb_csv_destroy(&c));
          SB_USER_ERROR("%s: no columns mu0_*, mu1_*, mu2_*; choose features with --features",
                        path);
        }
      }
      PetscCall(sb_featrows_alloc(R, nrun, p, names));
      PetscCall(PetscFree(auto_names));
      names = (const char *const *)R->names;
    }
    PetscErrorCode ierr = 0;
    char base[256];
    int idc = sb_csv_column(c, "id");
    if (idc >= 0)
      snprintf(base, sizeof base, "%s", sb_csv_cell(c, 0, idc));
    else
      sb_path_basename(dirs[r], base, sizeof base);
    for (int j = 0; j < p && !ierr; j++) {
      int col;
      ierr = sb_need_column(c, names[j], "a feature", &col);
      if (!ierr && !strcasecmp(sb_csv_cell(c, 0, col), "nan")) {
        sb_csv_destroy(&c);
        SB_USER_ERROR("%s: %s is not defined (nan): the run has too few events of that kind in "
                      "its window; simulate longer, widen the window or drop the feature",
                      path, names[j]);
      }
      if (!ierr) ierr = sb_csv_number(c, 0, col, &R->X[(size_t)r * p + j]);
    }
    if (!ierr) ierr = PetscStrallocpy(base, &R->id[r]);
    if (!ierr) ierr = sb_strdup_where(c, 0, &R->where[r]);
    R->n = r + 1;
    PetscCall(sb_csv_destroy(&c));
    PetscCall(ierr);
    SB_USER_CHECK(base[0], "%s: empty run id; give the run an id", path);
    for (int k = 0; k < r; k++)
      SB_USER_CHECK(strcmp(R->id[k], base),
                    "%s: run id '%s' is also the id of %s; give every "
                    "run its own id",
                    R->where[r], base, R->where[k]);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode sb_featrows_read_runs(int nrun, const char *const *dirs, int p,
                                     const char *const *names, SbFeatureRows **r) {
  SbFeatureRows *R;
  PetscFunctionBegin;
  *r = NULL;
  PetscCall(PetscNew(&R));
  PetscErrorCode ierr = sb_featrows_runs_fill(nrun, dirs, p, names, R);
  if (ierr) {
    PetscCall(sb_featrows_destroy(&R));
    return ierr;
  }
  *r = R;
  PetscFunctionReturn(0);
}

/* ---- calibration tables ---------------------------------------------------------- */

PetscErrorCode sb_fittable_destroy(SbFitTable **t) {
  PetscFunctionBegin;
  if (!*t) PetscFunctionReturn(0);
  SbFitTable *T = *t;
  PetscCall(PetscFree(T->target));
  for (int m = 0; m < T->nmeas; m++) {
    if (T->meas_id) PetscCall(PetscFree(T->meas_id[m]));
    if (T->meas_where) PetscCall(PetscFree(T->meas_where[m]));
  }
  PetscCall(PetscFree(T->meas_id));
  PetscCall(PetscFree(T->meas_where));
  PetscCall(PetscFree(T->meas_y));
  PetscCall(PetscFree(T->group));
  for (int j = 0; T->names && j < T->p; j++)
    PetscCall(PetscFree(T->names[j]));
  PetscCall(PetscFree(T->names));
  for (int i = 0; T->id && i < T->n; i++)
    PetscCall(PetscFree(T->id[i]));
  PetscCall(PetscFree(T->id));
  PetscCall(PetscFree(T->count));
  PetscCall(PetscFree(T->X));
  PetscCall(PetscFree(T->y));
  PetscCall(PetscFree(*t));
  PetscFunctionReturn(0);
}

static int sb_cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

/* Group measurements by id (first appearance order); xm: nmeas*p features of each
 * measurement; replicates must agree in their features. */
static PetscErrorCode sb_fittable_group(SbFitTable *T, const double *xm) {
  PetscFunctionBegin;
  int N = T->nmeas, p = T->p;
  int first[N];
  PetscCall(PetscMalloc1(N, &T->group));
  PetscCall(PetscCalloc1(N, &T->id));
  T->n = 0;
  for (int m = 0; m < N; m++) {
    int g = -1;
    for (int k = 0; k < T->n && g < 0; k++)
      if (!strcmp(T->id[k], T->meas_id[m])) g = k;
    if (g < 0) {
      g = T->n++;
      first[g] = m;
      PetscCall(PetscStrallocpy(T->meas_id[m], &T->id[g]));
    }
    T->group[m] = g;
    for (int j = 0; j < p; j++) {
      double a = xm[(size_t)first[g] * p + j], b = xm[(size_t)m * p + j];
      SB_USER_CHECK(sb_near_equal(a, b),
                    "%s: operating point '%s' has %s = %g here and %g at "
                    "%s; replicate measurements of one operating point share its features",
                    T->meas_where[m], T->meas_id[m], T->names[j], b, a, T->meas_where[first[g]]);
    }
  }
  int n = T->n;
  PetscCall(PetscCalloc1(n, &T->count));
  PetscCall(PetscMalloc1((size_t)n * p, &T->X));
  PetscCall(PetscMalloc1(n, &T->y));
  double *v;
  PetscCall(PetscMalloc1(N, &v));
  for (int g = 0; g < n; g++) {
    int k = 0;
    for (int m = 0; m < N; m++)
      if (T->group[m] == g) v[k++] = T->meas_y[m];
    qsort(v, k, sizeof(double), sb_cmp_double);
    T->count[g] = k;
    T->y[g] = k % 2 ? v[k / 2] : 0.5 * (v[k / 2 - 1] + v[k / 2]);
    memcpy(T->X + (size_t)g * p, xm + (size_t)first[g] * p, sizeof(double) * p);
  }
  PetscCall(PetscFree(v));
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_fittable_names(SbFitTable *T, int p, const char *const *names) {
  PetscFunctionBegin;
  for (int j = 0; j < p; j++)
    for (int k = 0; k < j; k++)
      SB_USER_CHECK(strcmp(names[j], names[k]), "feature '%s' is named twice; name it once",
                    names[j]);
  PetscCall(PetscCalloc1(p, &T->names));
  T->p = p;
  for (int j = 0; j < p; j++)
    PetscCall(PetscStrallocpy(names[j], &T->names[j]));
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_fittable_csv_fill(const char *path, const char *id_col, const char *target,
                                           int p, const char *const *features, SbCsv **c,
                                           double **xm, SbFitTable *T) {
  PetscFunctionBegin;
  PetscCall(sb_csv_read(path, 1, c));
  SbCsv *C = *c;
  int idc, yc;
  PetscCall(sb_need_column(C, id_col,
                           "the operating point of each measurement; choose it with "
                           "--id",
                           &idc));
  PetscCall(sb_need_column(C, target, "the measured property; choose it with --target", &yc));
  const char *auto_names[C->ncol];
  if (!features) {
    p = 0;
    for (int j = 0; j < C->ncol; j++)
      if (j != idc && j != yc) auto_names[p++] = C->header[j];
    features = auto_names;
    SB_USER_CHECK(p > 0, "%s:%d: no feature columns besides '%s' and '%s'; add them", path,
                  C->header_line, id_col, target);
  }
  PetscCall(sb_fittable_names(T, p, features));
  int cols[p];
  for (int j = 0; j < p; j++) {
    PetscCall(sb_need_column(C, features[j], "a feature of --features", &cols[j]));
    SB_USER_CHECK(cols[j] != yc && cols[j] != idc, "'%s' cannot be both a feature and the %s",
                  features[j], cols[j] == yc ? "target" : "id");
  }
  int N = C->nrow;
  PetscCall(PetscStrallocpy(target, &T->target));
  PetscCall(PetscCalloc1(N, &T->meas_id));
  PetscCall(PetscCalloc1(N, &T->meas_where));
  PetscCall(PetscMalloc1(N, &T->meas_y));
  PetscCall(PetscMalloc1((size_t)N * p, xm));
  T->nmeas = N;
  for (int i = 0; i < N; i++) {
    const char *id = sb_csv_cell(C, i, idc);
    SB_USER_CHECK(id[0], "%s:%d: empty id; name the operating point", path, C->line[i]);
    PetscCall(PetscStrallocpy(id, &T->meas_id[i]));
    PetscCall(sb_strdup_where(C, i, &T->meas_where[i]));
    PetscCall(sb_csv_number(C, i, yc, &T->meas_y[i]));
    for (int j = 0; j < p; j++)
      PetscCall(sb_csv_number(C, i, cols[j], &(*xm)[(size_t)i * p + j]));
  }
  PetscCall(sb_fittable_group(T, *xm));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_fittable_read_csv(const char *path, const char *id_col, const char *target, int p,
                                    const char *const *features, SbFitTable **t) {
  SbFitTable *T;
  SbCsv *c = NULL;
  double *xm = NULL;
  PetscFunctionBegin;
  *t = NULL;
  PetscCall(PetscNew(&T));
  PetscErrorCode ierr = sb_fittable_csv_fill(path, id_col, target, p, features, &c, &xm, T);
  PetscCall(sb_csv_destroy(&c));
  PetscCall(PetscFree(xm));
  if (ierr) {
    PetscCall(sb_fittable_destroy(&T));
    return ierr;
  }
  *t = T;
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_fittable_runs_fill(int nrun, const char *const *dirs, const char *measured,
                                            const char *id_col, const char *target, int p,
                                            const char *const *features, SbFeatureRows **R,
                                            SbCsv **c, double **xm, SbFitTable *T) {
  PetscFunctionBegin;
  PetscCall(sb_featrows_read_runs(nrun, dirs, p, features, R));
  PetscCall(sb_fittable_names(T, (*R)->p, (const char *const *)(*R)->names));
  p = T->p;
  PetscCall(sb_csv_read(measured, 1, c));
  SbCsv *C = *c;
  int idc, yc;
  PetscCall(sb_need_column(C, id_col, "the run id of each measurement; choose it with --id", &idc));
  PetscCall(sb_need_column(C, target, "the measured property; choose it with --target", &yc));
  int N = C->nrow, used[nrun];
  memset(used, 0, sizeof used);
  PetscCall(PetscStrallocpy(target, &T->target));
  PetscCall(PetscCalloc1(N, &T->meas_id));
  PetscCall(PetscCalloc1(N, &T->meas_where));
  PetscCall(PetscMalloc1(N, &T->meas_y));
  PetscCall(PetscMalloc1((size_t)N * p, xm));
  T->nmeas = N;
  for (int i = 0; i < N; i++) {
    const char *id = sb_csv_cell(C, i, idc);
    int r = -1;
    for (int k = 0; k < (*R)->n && r < 0; k++)
      if (!strcmp((*R)->id[k], id)) r = k;
    if (r < 0) {
      char ids[512];
      size_t k = 0;
      ids[0] = 0;
      for (int q = 0; q < (*R)->n && k + 8 < sizeof ids; q++)
        k += (size_t)snprintf(ids + k, sizeof ids - k, "%s%s", q ? ", " : "", (*R)->id[q]);
      SB_USER_ERROR("%s:%d: id '%s' matches none of the runs (%s); give its run directory or "
                    "fix the id",
                    measured, C->line[i], id, ids);
    }
    used[r] = 1;
    PetscCall(PetscStrallocpy(id, &T->meas_id[i]));
    PetscCall(sb_strdup_where(C, i, &T->meas_where[i]));
    PetscCall(sb_csv_number(C, i, yc, &T->meas_y[i]));
    memcpy(*xm + (size_t)i * p, (*R)->X + (size_t)r * p, sizeof(double) * p);
  }
  for (int r = 0; r < nrun; r++)
    if (!used[r])
      sb_warn("run '%s' (%s) has no measurement in %s; it is left out of the fit", (*R)->id[r],
              dirs[r], measured);
  PetscCall(sb_fittable_group(T, *xm));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_fittable_read_runs(int nrun, const char *const *dirs, const char *measured,
                                     const char *id_col, const char *target, int p,
                                     const char *const *features, SbFitTable **t) {
  SbFitTable *T;
  SbFeatureRows *R = NULL;
  SbCsv *c = NULL;
  double *xm = NULL;
  PetscFunctionBegin;
  *t = NULL;
  PetscCall(PetscNew(&T));
  PetscErrorCode ierr =
      sb_fittable_runs_fill(nrun, dirs, measured, id_col, target, p, features, &R, &c, &xm, T);
  PetscCall(sb_featrows_destroy(&R));
  PetscCall(sb_csv_destroy(&c));
  PetscCall(PetscFree(xm));
  if (ierr) {
    PetscCall(sb_fittable_destroy(&T));
    return ierr;
  }
  *t = T;
  PetscFunctionReturn(0);
}

void sb_fittable_residuals(const SbFitTable *t, const double *yhat, double *res, double *irr,
                           double *res_median) {
  double a = 0, b = 0, c = 0;
  for (int m = 0; m < t->nmeas; m++) {
    int g = t->group[m];
    a += (t->meas_y[m] - yhat[g]) * (t->meas_y[m] - yhat[g]);
    b += (t->meas_y[m] - t->y[g]) * (t->meas_y[m] - t->y[g]);
  }
  for (int g = 0; g < t->n; g++)
    c += (t->y[g] - yhat[g]) * (t->y[g] - yhat[g]);
  *res = a / t->nmeas;
  *irr = b / t->nmeas;
  *res_median = c / t->n;
}

/* ---- model files ----------------------------------------------------------------- */

PetscErrorCode sb_model_write(SbJson j, const SbFitTable *t, const SbRegProblem *P,
                              const SbRegFit *f, const SbFitInfo *info) {
  PetscFunctionBegin;
  int p = P->p, sel[p], k = 0;
  for (int c = 0; c < p; c++)
    if (f->active[c]) sel[k++] = c;
  double yhat[t->n], res, irr, resm;
  for (int g = 0; g < t->n; g++)
    yhat[g] = sb_regression_predict(f, t->X + (size_t)g * p);
  sb_fittable_residuals(t, yhat, &res, &irr, &resm);

  sb_json_begin_object(j, NULL);
  sb_json_string(j, "format", "spraybed-model");
  sb_json_int(j, "version", 1);
  sb_json_string(j, "method", info->method);
  sb_json_string(j, "target", t->target);
  if (info->target_unit)
    sb_json_string(j, "target_unit", info->target_unit);
  else
    sb_json_null(j, "target_unit");
  sb_json_string(j, "source", info->source);
  sb_json_begin_array(j, "features");
  for (int i = 0; i < k; i++)
    sb_json_string(j, NULL, P->names[sel[i]]);
  sb_json_end_array(j);
  sb_json_begin_array(j, "selected");
  for (int i = 0; i < k; i++)
    sb_json_string(j, NULL, P->names[sel[i]]);
  sb_json_end_array(j);
  sb_json_begin_array(j, "candidates");
  for (int c = 0; c < p; c++)
    sb_json_string(j, NULL, P->names[c]);
  sb_json_end_array(j);
  sb_json_bool(j, "fit_intercept", f->intercept);
  sb_json_number(j, "intercept", f->b0);
  sb_json_begin_object(j, "coefficients");
  for (int i = 0; i < k; i++)
    sb_json_number(j, P->names[sel[i]], f->b[sel[i]]);
  sb_json_end_object(j);
  sb_json_number(j, "std_intercept", f->w0);
  sb_json_begin_object(j, "std_coefficients");
  for (int i = 0; i < k; i++)
    sb_json_number(j, P->names[sel[i]], f->w[sel[i]]);
  sb_json_end_object(j);
  sb_json_begin_object(j, "standardisation");
  sb_json_string(j, "kind", "mean and population standard deviation over operating points");
  sb_json_begin_object(j, "mean");
  for (int c = 0; c < p; c++)
    sb_json_number(j, P->names[c], P->mean[c]);
  sb_json_end_object(j);
  sb_json_begin_object(j, "std");
  for (int c = 0; c < p; c++)
    sb_json_number(j, P->names[c], P->sd[c]);
  sb_json_end_object(j);
  sb_json_end_object(j);
  sb_json_begin_object(j, "range");
  for (int c = 0; c < p; c++) {
    double lo = INFINITY, hi = -INFINITY;
    for (int g = 0; g < t->n; g++) {
      lo = fmin(lo, t->X[(size_t)g * p + c]);
      hi = fmax(hi, t->X[(size_t)g * p + c]);
    }
    sb_json_begin_object(j, P->names[c]);
    sb_json_number(j, "min", lo);
    sb_json_number(j, "max", hi);
    sb_json_end_object(j);
  }
  sb_json_end_object(j);
  sb_json_int(j, "n", t->n);
  sb_json_int(j, "n_measurements", t->nmeas);
  sb_json_number(j, "residual", res);
  sb_json_number(j, "residual_irreducible", irr);
  sb_json_number(j, "residual_median", resm);
  if (f->has_stats) {
    sb_json_begin_object(j, "std_errors");
    if (f->intercept) sb_json_number(j, "intercept", f->se0);
    for (int i = 0; i < k; i++)
      sb_json_number(j, P->names[sel[i]], f->se[sel[i]]);
    sb_json_end_object(j);
    sb_json_begin_object(j, "t_values");
    if (f->intercept) sb_json_number(j, "intercept", f->tval0);
    for (int i = 0; i < k; i++)
      sb_json_number(j, P->names[sel[i]], f->tval[sel[i]]);
    sb_json_end_object(j);
    sb_json_begin_object(j, "p_values");
    if (f->intercept) sb_json_number(j, "intercept", f->p0);
    for (int i = 0; i < k; i++)
      sb_json_number(j, P->names[sel[i]], f->pval[sel[i]]);
    sb_json_end_object(j);
    sb_json_number(j, "r2", f->r2);
    sb_json_number(j, "r2_adj", f->r2_adj);
    sb_json_number(j, "rss", f->rss);
    sb_json_number(j, "sigma2", f->sigma2);
    sb_json_int(j, "dof", f->dof);
  }
  if (!f->has_stats && info->boot) {
    /* the Lasso's residual variance with its degrees of freedom, the number of non-zero
     * terms (Zou, Hastie & Tibshirani 2007) */
    int q = k + (f->intercept ? 1 : 0), dof = t->n - q;
    double rss = 0;
    for (int g = 0; g < t->n; g++)
      rss += (t->y[g] - yhat[g]) * (t->y[g] - yhat[g]);
    sb_json_number(j, "rss", rss);
    if (dof >= 1) {
      sb_json_number(j, "sigma2", rss / dof);
      sb_json_int(j, "dof", dof);
    }
  }
  int lasso_dof = t->n - k - (f->intercept ? 1 : 0);
  if (info->has_cal_sampling && (f->has_stats || lasso_dof >= 1)) {
    sb_json_number(j, "sampling_var_calibration", info->cal_sampling_var);
    sb_json_string(j, "sampling_var_calibration_note",
                   "mean over the calibration runs of their own sampling variance of the fitted "
                   "predictor (blocking of the track files; docs/mapping.md), a part of sigma2");
  }
  if (info->boot && (f->has_stats || lasso_dof >= 1)) {
    /* the bootstrap's covariance of (w0, w) over all candidates, standardised */
    const SbBootstrap *bs = info->boot;
    sb_json_string(j, "covariance_method", "pairs bootstrap of the whole fit");
    sb_json_begin_array(j, "covariance_terms");
    for (int c = 0; c < p; c++)
      sb_json_string(j, NULL, P->names[c]);
    sb_json_end_array(j);
    sb_json_begin_array(j, "covariance_std");
    for (int r = 0; r <= p; r++) {
      sb_json_begin_array(j, NULL);
      for (int c = 0; c <= p; c++)
        sb_json_number(j, NULL, bs->cov[r * (p + 1) + c]);
      sb_json_end_array(j);
    }
    sb_json_end_array(j);
    sb_json_begin_object(j, "bootstrap");
    sb_json_string(j, "method",
                   "pairs (operating points with replacement), lambda chosen again in each");
    sb_json_int(j, "resamples", bs->B);
    sb_json_int(j, "seed", (long long)bs->seed);
    sb_json_int(j, "redrawn", bs->redrawn);
    sb_json_int(j, "unconverged_descents", bs->unconverged);
    sb_json_begin_object(j, "selected");
    for (int c = 0; c < p; c++)
      sb_json_number(j, P->names[c], bs->selected[c]);
    sb_json_end_object(j);
    sb_json_end_object(j);
  } else if (f->has_stats) {
    /* covariance of (w0, w_sel) in standardised units, for prediction intervals */
    sb_json_begin_array(j, "covariance_std");
    for (int r = -1; r < k; r++) {
      sb_json_begin_array(j, NULL);
      int ir = r < 0 ? 0 : sel[r] + 1;
      for (int s = -1; s < k; s++) {
        int is = s < 0 ? 0 : sel[s] + 1;
        sb_json_number(j, NULL, f->cov[ir * (p + 1) + is]);
      }
      sb_json_end_array(j);
    }
    sb_json_end_array(j);
  }
  if (info->eliminate >= 0) {
    sb_json_number(j, "eliminate_threshold", info->eliminate);
    sb_json_begin_array(j, "eliminated");
    for (int r = 0; r < info->nremoved; r++) {
      sb_json_begin_object(j, NULL);
      sb_json_string(j, "term", info->removed[r] < 0 ? "intercept" : P->names[info->removed[r]]);
      sb_json_number(j, "p_value", info->removed_p[r]);
      sb_json_end_object(j);
    }
    sb_json_end_array(j);
  }
  if (info->lambda > 0 || info->cv) {
    sb_json_number(j, "lambda", info->lambda);
    sb_json_number(j, "lambda_max", info->lambda_max);
    sb_json_string(j, "lambda_select", info->select);
    if (info->lasso_selected) {
      sb_json_begin_array(j, "lasso_selected");
      for (int c = 0; c < p; c++)
        if (info->lasso_selected[c]) sb_json_string(j, NULL, P->names[c]);
      sb_json_end_array(j);
    }
  }
  if (info->cv) {
    const SbLassoCV *cv = info->cv;
    int isel = !strcmp(info->select, "1se") ? cv->i1se : cv->imin;
    sb_json_number(j, "cv_error", cv->cv_mean[isel]);
    sb_json_number(j, "cv_error_se", cv->cv_se[isel]);
    sb_json_number(j, "lambda_min", cv->lambda[cv->imin]);
    sb_json_number(j, "lambda_1se", cv->lambda[cv->i1se]);
    sb_json_int(j, "folds", cv->folds);
    if (info->shuffle)
      sb_json_int(j, "shuffle_seed", (long long)info->seed);
    else
      sb_json_null(j, "shuffle_seed");
    sb_json_begin_object(j, "cv_path");
    sb_json_begin_array(j, "lambda");
    for (int l = 0; l < cv->nlambda; l++)
      sb_json_number(j, NULL, cv->lambda[l]);
    sb_json_end_array(j);
    sb_json_begin_array(j, "mean");
    for (int l = 0; l < cv->nlambda; l++)
      sb_json_number(j, NULL, cv->cv_mean[l]);
    sb_json_end_array(j);
    sb_json_begin_array(j, "se");
    for (int l = 0; l < cv->nlambda; l++)
      sb_json_number(j, NULL, cv->cv_se[l]);
    sb_json_end_array(j);
    sb_json_begin_array(j, "nnz");
    for (int l = 0; l < cv->nlambda; l++)
      sb_json_int(j, NULL, cv->nnz[l]);
    sb_json_end_array(j);
    sb_json_end_object(j);
  }
  sb_json_begin_array(j, "operating_points");
  for (int g = 0; g < t->n; g++) {
    sb_json_begin_object(j, NULL);
    sb_json_string(j, "id", t->id[g]);
    sb_json_int(j, "n_measurements", t->count[g]);
    sb_json_number(j, "measured_median", t->y[g]);
    sb_json_number(j, "predicted", yhat[g]);
    sb_json_end_object(j);
  }
  sb_json_end_array(j);
  sb_json_end_object(j);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_model_destroy(SbModel **m) {
  PetscFunctionBegin;
  if (!*m) PetscFunctionReturn(0);
  SbModel *M = *m;
  PetscCall(PetscFree(M->path));
  PetscCall(PetscFree(M->method));
  PetscCall(PetscFree(M->target));
  PetscCall(PetscFree(M->target_unit));
  PetscCall(PetscFree(M->note));
  PetscCall(PetscFree(M->range_note));
  for (int j = 0; M->names && j < M->p; j++)
    PetscCall(PetscFree(M->names[j]));
  PetscCall(PetscFree(M->names));
  PetscCall(PetscFree(M->coef));
  PetscCall(PetscFree(M->mean));
  PetscCall(PetscFree(M->sd));
  PetscCall(PetscFree(M->lo));
  PetscCall(PetscFree(M->hi));
  PetscCall(PetscFree(M->cov));
  PetscCall(PetscFree(*m));
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_optstr(const SbJv *o, const char *key, char **s) {
  const SbJv *v = sb_jv_get(o, key);
  PetscFunctionBegin;
  *s = NULL;
  if (!v || v->type == SB_JV_NULL) PetscFunctionReturn(0);
  SB_USER_CHECK(v->type == SB_JV_STRING,
                "%s:%d: key '%s' must be a string or null; fix the "
                "model file",
                v->path, v->line, key);
  PetscCall(PetscStrallocpy(v->string, s));
  PetscFunctionReturn(0);
}

/* The number obj[name] (required). */
static PetscErrorCode sb_named_number(const SbJv *obj, const char *what, const char *name,
                                      double *v) {
  PetscFunctionBegin;
  const SbJv *x = sb_jv_get(obj, name);
  SB_USER_CHECK(x, "%s:%d: '%s' has no value for feature '%s'; add it", obj->path, obj->line, what,
                name);
  SB_USER_CHECK(x->type == SB_JV_NUMBER, "%s:%d: %s of '%s' is %s; it must be a number", x->path,
                x->line, what, name, sb_jv_type_name(x->type));
  *v = x->number;
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_model_fill(const SbJv *root, SbModel *M) {
  PetscFunctionBegin;
  const char *path = root->path;
  SB_USER_CHECK(root->type == SB_JV_OBJECT, "%s:%d: a model file is a JSON object; this is %s",
                path, root->line, sb_jv_type_name(root->type));
  const SbJv *feat, *coef;
  PetscCall(sb_jv_member(root, "features", SB_JV_ARRAY, 1, &feat));
  PetscCall(sb_jv_member(root, "coefficients", SB_JV_OBJECT, 1, &coef));
  PetscCall(sb_jv_number(root, "intercept", 1, &M->intercept, NULL));
  const char *target;
  PetscCall(sb_jv_string(root, "target", 1, &target, NULL));
  PetscCall(PetscStrallocpy(target, &M->target));
  PetscCall(sb_optstr(root, "method", &M->method));
  if (!M->method) PetscCall(PetscStrallocpy("unknown", &M->method));
  PetscCall(sb_optstr(root, "target_unit", &M->target_unit));
  PetscCall(sb_optstr(root, "note", &M->note));
  PetscCall(sb_optstr(root, "range_note", &M->range_note));
  /* a bootstrap's covariance may hold candidates the model dropped: they follow the
   * model's features, with coefficient 0 */
  const SbJv *terms = sb_jv_get(root, "covariance_terms");
  if (terms && terms->type == SB_JV_NULL) terms = NULL;
  if (terms) PetscCall(sb_jv_member(root, "covariance_terms", SB_JV_ARRAY, 1, &terms));
  int p = feat->n, pall = p;
  for (int r = 0; terms && r < terms->n; r++) {
    const SbJv *s = terms->item[r];
    SB_USER_CHECK(s->type == SB_JV_STRING && s->string[0],
                  "%s:%d: 'covariance_terms' must list feature names (strings); element %d is %s",
                  path, s->line, r + 1, sb_jv_type_name(s->type));
    int in = 0;
    for (int j = 0; j < p; j++)
      in |= feat->item[j]->type == SB_JV_STRING && !strcmp(feat->item[j]->string, s->string);
    pall += !in;
  }
  PetscCall(PetscCalloc1(pall, &M->names));
  M->p = pall;
  M->p_model = p;
  PetscCall(PetscCalloc1(pall, &M->coef));
  for (int j = 0; j < p; j++) {
    const SbJv *s = feat->item[j];
    SB_USER_CHECK(s->type == SB_JV_STRING && s->string[0],
                  "%s:%d: 'features' must list feature "
                  "names (strings); element %d is %s",
                  path, s->line, j + 1, sb_jv_type_name(s->type));
    for (int k = 0; k < j; k++)
      SB_USER_CHECK(strcmp(M->names[k], s->string), "%s:%d: feature '%s' is listed twice", path,
                    s->line, s->string);
    PetscCall(PetscStrallocpy(s->string, &M->names[j]));
    PetscCall(sb_named_number(coef, "coefficients", s->string, &M->coef[j]));
  }
  int cidx[pall + 1]; /* covariance row r + 1 -> term index + 1 */
  cidx[0] = 0;
  for (int r = 0, q = p; r < (terms ? terms->n : p); r++) {
    int at = -1;
    const char *nm = terms ? terms->item[r]->string : M->names[r];
    for (int j = 0; j < q; j++)
      if (!strcmp(M->names[j], nm)) at = j;
    if (at < 0) {
      PetscCall(PetscStrallocpy(nm, &M->names[q]));
      at = q++;
    } else if (terms)
      for (int k = 0; k < r; k++)
        SB_USER_CHECK(strcmp(terms->item[k]->string, nm),
                      "%s:%d: '%s' is listed twice in covariance_terms", path, terms->item[r]->line,
                      nm);
    cidx[r + 1] = at + 1;
  }
  int nterm = terms ? terms->n : p;
  const SbJv *std = sb_jv_get(root, "standardisation");
  if (std && std->type != SB_JV_NULL) {
    const SbJv *mean, *sd;
    PetscCall(sb_jv_member(root, "standardisation", SB_JV_OBJECT, 1, &std));
    PetscCall(sb_jv_member(std, "mean", SB_JV_OBJECT, 1, &mean));
    PetscCall(sb_jv_member(std, "std", SB_JV_OBJECT, 1, &sd));
    PetscCall(PetscMalloc1(pall, &M->mean));
    PetscCall(PetscMalloc1(pall, &M->sd));
    for (int j = 0; j < pall; j++) {
      PetscCall(sb_named_number(mean, "standardisation mean", M->names[j], &M->mean[j]));
      PetscCall(sb_named_number(sd, "standardisation std", M->names[j], &M->sd[j]));
      SB_USER_CHECK(M->sd[j] > 0, "%s:%d: standard deviation of '%s' is %g; it must be > 0", path,
                    sd->line, M->names[j], M->sd[j]);
    }
    M->has_std = 1;
  }
  const SbJv *range = sb_jv_get(root, "range");
  if (range && range->type != SB_JV_NULL) {
    PetscCall(sb_jv_member(root, "range", SB_JV_OBJECT, 1, &range));
    PetscCall(PetscMalloc1(pall, &M->lo));
    PetscCall(PetscMalloc1(pall, &M->hi));
    for (int j = 0; j < pall; j++) {
      const SbJv *r;
      char what[300];
      snprintf(what, sizeof what, "range of '%s'", M->names[j]);
      PetscCall(sb_jv_member(range, M->names[j], SB_JV_OBJECT, 1, &r));
      PetscCall(sb_named_number(r, what, "min", &M->lo[j]));
      PetscCall(sb_named_number(r, what, "max", &M->hi[j]));
      SB_USER_CHECK(M->lo[j] <= M->hi[j], "%s:%d: range of '%s' has min %g > max %g; fix it", path,
                    r->line, M->names[j], M->lo[j], M->hi[j]);
    }
    M->has_range = 1;
  }
  const SbJv *cov = sb_jv_get(root, "covariance_std");
  if (cov && cov->type != SB_JV_NULL && M->has_std) {
    PetscCall(sb_jv_member(root, "covariance_std", SB_JV_ARRAY, 1, &cov));
    PetscCall(sb_jv_number(root, "sigma2", 1, &M->sigma2, NULL));
    PetscCall(sb_jv_int(root, "dof", 1, &M->dof, NULL));
    SB_USER_CHECK(M->dof >= 1 && M->sigma2 >= 0,
                  "%s: dof %d and sigma2 %g: need dof >= 1 and "
                  "sigma2 >= 0",
                  path, M->dof, M->sigma2);
    SB_USER_CHECK(cov->n == nterm + 1,
                  "%s:%d: covariance_std has %d rows for %d terms (intercept "
                  "and %s); fix it",
                  path, cov->line, cov->n, nterm + 1, terms ? "covariance_terms" : "features");
    SB_USER_CHECK(nterm == pall, "%s: covariance_terms must include every feature; fix it", path);
    PetscCall(PetscCalloc1((size_t)(pall + 1) * (pall + 1), &M->cov));
    for (int r = 0; r <= nterm; r++) {
      const SbJv *row = cov->item[r];
      SB_USER_CHECK(row->type == SB_JV_ARRAY && row->n == nterm + 1,
                    "%s:%d: row %d of "
                    "covariance_std must be an array of %d numbers",
                    path, row->line, r + 1, nterm + 1);
      for (int s = 0; s <= nterm; s++) {
        SB_USER_CHECK(row->item[s]->type == SB_JV_NUMBER,
                      "%s:%d: covariance_std[%d][%d] is "
                      "%s; it must be a number",
                      path, row->item[s]->line, r, s, sb_jv_type_name(row->item[s]->type));
        M->cov[cidx[r] * (pall + 1) + cidx[s]] = row->item[s]->number;
      }
    }
    M->has_interval = 1;
  }
  const SbJv *cs = sb_jv_get(root, "sampling_var_calibration");
  if (cs && cs->type != SB_JV_NULL) {
    PetscCall(sb_jv_number(root, "sampling_var_calibration", 1, &M->cal_sampling_var, NULL));
    SB_USER_CHECK(M->cal_sampling_var >= 0,
                  "%s: sampling_var_calibration %g is negative; it is a variance", path,
                  M->cal_sampling_var);
    M->has_cal_sampling = 1;
  }
  PetscFunctionReturn(0);
}

double sb_model_part_var(const SbModel *m, const SbPrediction *pred) {
  double r = pred->var_resid;
  if (m->has_cal_sampling) r = r > m->cal_sampling_var ? r - m->cal_sampling_var : 0;
  return pred->var_fit + r;
}

static double tq(double p, double dof) {
  return isfinite(dof) && dof > 0 ? gsl_cdf_tdist_Pinv(p, dof) : gsl_cdf_ugaussian_Pinv(p);
}

void sb_interval_combine(SbIntervalParts *ip) {
  double p = 1 - 0.5 * (1 - ip->level);
  ip->half_model = ip->has_model ? tq(p, ip->dof_model) * sqrt(ip->var_model) : NAN;
  ip->half_run = ip->has_run ? tq(p, ip->dof_run) * sqrt(ip->var_run) : NAN;
  double dof_seeds = ip->nseeds - 1;
  ip->half_seeds = ip->has_seeds ? tq(p, dof_seeds) * sqrt(ip->var_seeds) : NAN;
  double V = 0, den = 0;
  int any = 0;
  if (ip->has_model) {
    V += ip->var_model;
    den += ip->var_model * ip->var_model / ip->dof_model;
    any = 1;
  }
  ip->seeds_used = ip->has_seeds && (!ip->has_run || ip->var_seeds > ip->var_run);
  if (ip->seeds_used) {
    V += ip->var_seeds;
    den += ip->var_seeds * ip->var_seeds / dof_seeds;
    any = 1;
  } else if (ip->has_run) {
    V += ip->var_run;
    if (ip->dof_run > 0) den += ip->var_run * ip->var_run / ip->dof_run;
    any = 1;
  }
  if (!any) {
    ip->half = ip->dof = ip->lower = ip->upper = NAN;
    return;
  }
  ip->dof = den > 0 ? V * V / den : INFINITY;
  ip->half = tq(p, ip->dof) * sqrt(V);
  ip->lower = ip->value - ip->half;
  ip->upper = ip->value + ip->half;
}

PetscErrorCode sb_model_read(const char *path, SbModel **m) {
  SbJv *root = NULL;
  SbModel *M;
  PetscFunctionBegin;
  *m = NULL;
  PetscCall(sb_jsonread_file(path, &root));
  PetscCall(PetscNew(&M));
  PetscCall(PetscStrallocpy(path, &M->path));
  PetscErrorCode ierr = sb_model_fill(root, M);
  PetscCall(sb_jsonread_destroy(&root));
  if (ierr) {
    PetscCall(sb_model_destroy(&M));
    return ierr;
  }
  *m = M;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_model_predict(const SbModel *m, const double *x, double level,
                                SbPrediction *pred) {
  PetscFunctionBegin;
  int p = m->p;
  double y = m->intercept;
  for (int j = 0; j < p; j++) {
    SB_USER_CHECK(isfinite(x[j]), "feature '%s' is not finite; fix the input", m->names[j]);
    y += m->coef[j] * x[j];
  }
  pred->value = y;
  pred->nout = 0;
  for (int j = 0; j < p; j++) {
    pred->out[j] = 0;
    if (!m->has_range || j >= m->p_model) continue; /* coefficient 0: the value ignores it */
    double tol = 1e-9 * (m->hi[j] - m->lo[j]);
    if (x[j] < m->lo[j] - tol || x[j] > m->hi[j] + tol) {
      pred->out[j] = 1;
      pred->nout++;
    }
  }
  pred->has_interval = 0;
  pred->lower = pred->upper = NAN;
  if (m->has_interval && m->has_std) {
    SB_USER_CHECK(level > 0 && level < 1, "prediction level %g; give a level in (0, 1)", level);
    double g[p + 1], v = m->sigma2;
    g[0] = 1;
    for (int j = 0; j < p; j++)
      g[j + 1] = (x[j] - m->mean[j]) / m->sd[j];
    for (int r = 0; r <= p; r++)
      for (int s = 0; s <= p; s++)
        v += g[r] * m->cov[r * (p + 1) + s] * g[s];
    double t = gsl_cdf_tdist_Pinv(1 - 0.5 * (1 - level), m->dof);
    double h = t * sqrt(v > 0 ? v : 0);
    pred->var_resid = m->sigma2;
    pred->var_fit = v - m->sigma2;
    pred->dof = m->dof;
    pred->has_interval = 1;
    pred->lower = y - h;
    pred->upper = y + h;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode sb_interval_of_run(const SbModel *m, const double *x, double se, double dof_run,
                                  double level, SbPrediction *pr, SbIntervalParts *ip) {
  PetscFunctionBegin;
  PetscCall(sb_model_predict(m, x, level, pr));
  memset(ip, 0, sizeof *ip);
  ip->level = level;
  ip->value = pr->value;
  ip->has_run = !isnan(se);
  ip->var_run = ip->has_run ? se * se : 0;
  ip->dof_run = dof_run;
  ip->has_model = pr->has_interval;
  if (ip->has_model) {
    ip->var_model = ip->has_run ? sb_model_part_var(m, pr) : pr->var_fit + pr->var_resid;
    ip->dof_model = pr->dof;
  }
  sb_interval_combine(ip);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_interval_pooled(const SbModel *m, int k, const double *yhat, const double *se,
                                  const double *dof, const double *xmean, double level,
                                  SbPrediction *pr, SbIntervalParts *ip, double *sd_seeds) {
  PetscFunctionBegin;
  double sum = 0, vrun = 0, vden = 0, s2 = 0;
  int allse = 1;
  for (int q = 0; q < k; q++) {
    sum += yhat[q];
    allse &= !isnan(se[q]);
    vrun += se[q] * se[q];
    if (dof[q] > 0) vden += pow(se[q], 4) / dof[q];
  }
  double mean = sum / k;
  for (int q = 0; q < k; q++)
    s2 += (yhat[q] - mean) * (yhat[q] - mean);
  s2 /= k - 1;
  PetscCall(sb_model_predict(m, xmean, level, pr));
  memset(ip, 0, sizeof *ip);
  ip->level = level;
  ip->value = pr->value;
  ip->has_run = allse;
  ip->var_run = allse ? vrun / ((double)k * k) : 0;
  ip->dof_run = vden > 0 ? vrun * vrun / vden : 0;
  ip->has_seeds = 1;
  ip->nseeds = k;
  ip->var_seeds = s2 / k;
  ip->has_model = pr->has_interval;
  if (ip->has_model) {
    /* the residual of one measurement, its sampling part replaced by the pooled one */
    ip->var_model = m->has_cal_sampling ? sb_model_part_var(m, pr) : pr->var_fit + pr->var_resid;
    ip->dof_model = pr->dof;
  }
  sb_interval_combine(ip);
  if (sd_seeds) *sd_seeds = sqrt(s2);
  PetscFunctionReturn(0);
}
