#include "analysis/sb_regression.h"
#include "core/sb_error.h"
#include "core/sb_log.h"
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <math.h>
#include <string.h>

PetscErrorCode sb_regression_problem_create(int n, int p, const double *X, const double *y,
                                            const char *const *names, SbRegProblem **out) {
  SbRegProblem *P;
  PetscFunctionBegin;
  *out = NULL;
  SB_USER_CHECK(n >= 2,
                "%d operating point%s; a fit needs at least 2 (better: many more than "
                "features)",
                n, n == 1 ? "" : "s");
  SB_USER_CHECK(p >= 1, "no feature columns; give at least one with --features");
  for (int i = 0; i < n; i++) {
    SB_USER_CHECK(isfinite(y[i]), "target of row %d is not finite; fix the table", i + 1);
    for (int j = 0; j < p; j++)
      SB_USER_CHECK(isfinite(X[(size_t)i * p + j]),
                    "feature '%s' of row %d is not finite; fix "
                    "the table",
                    names[j], i + 1);
  }
  PetscCall(PetscNew(&P));
  P->n = n;
  P->p = p;
  PetscCall(PetscMalloc1(p, &P->names));
  for (int j = 0; j < p; j++)
    PetscCall(PetscStrallocpy(names[j], &P->names[j]));
  PetscCall(
      PetscMalloc5((size_t)n * p, &P->X, n, &P->y, p, &P->mean, p, &P->sd, (size_t)n * p, &P->Z));
  memcpy(P->X, X, sizeof(double) * n * p);
  memcpy(P->y, y, sizeof(double) * n);
  *out = P; /* from here on the caller destroys it on an error */
  int ycst = 1;
  for (int i = 1; i < n; i++)
    ycst &= y[i] == y[0];
  SB_USER_CHECK(!ycst,
                "the target is %g at all %d operating points; a constant cannot be "
                "mapped to features",
                y[0], n);
  for (int j = 0; j < p; j++) {
    double m = 0, v = 0;
    for (int i = 0; i < n; i++)
      m += X[(size_t)i * p + j];
    m /= n;
    for (int i = 0; i < n; i++)
      v += (X[(size_t)i * p + j] - m) * (X[(size_t)i * p + j] - m);
    double s = sqrt(v / n);
    double scale = fabs(m) > s ? fabs(m) : s;
    SB_USER_CHECK(s > 1e-12 * scale && s > 0,
                  "feature '%s' is constant over the %d operating "
                  "points (%g); it cannot be fitted: drop it from --features",
                  names[j], n, m);
    P->mean[j] = m;
    P->sd[j] = s;
    for (int i = 0; i < n; i++)
      P->Z[(size_t)i * p + j] = (X[(size_t)i * p + j] - m) / s;
  }
  /* the same column twice (up to an affine map): the correlation is +-1 */
  for (int j = 0; j < p; j++)
    for (int k = 0; k < j; k++) {
      double c = 0;
      for (int i = 0; i < n; i++)
        c += P->Z[(size_t)i * p + j] * P->Z[(size_t)i * p + k];
      c /= n;
      SB_USER_CHECK(fabs(fabs(c) - 1.0) > 1e-12,
                    "features '%s' and '%s' are the same column "
                    "(correlation %+.0f); keep one of them",
                    names[k], names[j], c);
    }
  PetscFunctionReturn(0);
}

PetscErrorCode sb_regression_problem_destroy(SbRegProblem **P) {
  PetscFunctionBegin;
  if (!*P) PetscFunctionReturn(0);
  for (int j = 0; j < (*P)->p; j++)
    PetscCall(PetscFree((*P)->names[j]));
  PetscCall(PetscFree((*P)->names));
  PetscCall(PetscFree5((*P)->X, (*P)->y, (*P)->mean, (*P)->sd, (*P)->Z));
  PetscCall(PetscFree(*P));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_regression_fit_create(int p, SbRegFit **f) {
  PetscFunctionBegin;
  PetscCall(PetscNew(f));
  (*f)->p = p;
  PetscCall(PetscCalloc1(p, &(*f)->active));
  PetscCall(PetscCalloc5(p, &(*f)->b, p, &(*f)->w, p, &(*f)->se, p, &(*f)->tval, p, &(*f)->pval));
  PetscCall(PetscCalloc1((size_t)(p + 1) * (p + 1), &(*f)->cov));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_regression_fit_destroy(SbRegFit **f) {
  PetscFunctionBegin;
  if (!*f) PetscFunctionReturn(0);
  PetscCall(PetscFree((*f)->active));
  PetscCall(PetscFree5((*f)->b, (*f)->w, (*f)->se, (*f)->tval, (*f)->pval));
  PetscCall(PetscFree((*f)->cov));
  PetscCall(PetscFree(*f));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_regression_fit_copy(const SbRegFit *a, SbRegFit *b) {
  PetscFunctionBegin;
  PetscCheck(a->p == b->p, PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ, "fits of different sizes");
  int p = a->p;
  int *active = b->active;
  double *bb = b->b, *w = b->w, *se = b->se, *t = b->tval, *pv = b->pval, *cov = b->cov;
  *b = *a;
  b->active = active;
  b->b = bb;
  b->w = w;
  b->se = se;
  b->tval = t;
  b->pval = pv;
  b->cov = cov;
  memcpy(active, a->active, sizeof(int) * p);
  memcpy(bb, a->b, sizeof(double) * p);
  memcpy(w, a->w, sizeof(double) * p);
  memcpy(se, a->se, sizeof(double) * p);
  memcpy(t, a->tval, sizeof(double) * p);
  memcpy(pv, a->pval, sizeof(double) * p);
  memcpy(cov, a->cov, sizeof(double) * (p + 1) * (p + 1));
  PetscFunctionReturn(0);
}

static void sb_fit_reset(SbRegFit *f) {
  int p = f->p;
  memset(f->b, 0, sizeof(double) * p);
  memset(f->w, 0, sizeof(double) * p);
  memset(f->se, 0, sizeof(double) * p);
  memset(f->tval, 0, sizeof(double) * p);
  for (int j = 0; j < p; j++)
    f->pval[j] = NAN;
  memset(f->cov, 0, sizeof(double) * (p + 1) * (p + 1));
  f->b0 = f->w0 = f->se0 = f->tval0 = 0;
  f->p0 = NAN;
  f->rss = f->sigma2 = f->r2 = f->r2_adj = 0;
  f->dof = 0;
  f->has_stats = 0;
  f->lambda = 0;
  f->sweeps = 0;
}

/* Raw and standardised coefficients from the design coefficients theta of terms
 * [intercept,] active features, and their covariance when cov_theta is given. */
static void sb_fit_from_theta(const SbRegProblem *P, SbRegFit *f, const int *col, int q,
                              const double *theta, const double *cov_theta) {
  int p = P->p, off = f->intercept ? 1 : 0;
  /* M maps theta to u = (w0, w_1..w_p), N to v = (b0, b_1..b_p): (p+1) x q each */
  double M[(p + 1) * q], N[(p + 1) * q];
  memset(M, 0, sizeof M);
  memset(N, 0, sizeof N);
  if (f->intercept) {
    M[0] = 1;
    N[0] = 1;
  }
  for (int k = off; k < q; k++) {
    int j = col[k];
    M[(j + 1) * q + k] = 1;
    N[(j + 1) * q + k] = 1 / P->sd[j];
    if (f->intercept)
      N[k] = -P->mean[j] / P->sd[j];
    else
      M[k] = P->mean[j] / P->sd[j];
  }
  double u[p + 1], v[p + 1];
  memset(u, 0, sizeof u);
  memset(v, 0, sizeof v);
  for (int r = 0; r <= p; r++) {
    for (int k = 0; k < q; k++) {
      u[r] += M[r * q + k] * theta[k];
      v[r] += N[r * q + k] * theta[k];
    }
  }
  f->w0 = u[0];
  f->b0 = v[0];
  for (int j = 0; j < p; j++) {
    f->w[j] = u[j + 1];
    f->b[j] = v[j + 1];
  }
  if (!cov_theta) return;
  /* C_u = M C M^T, var(v) = diag(N C N^T) */
  double MC[(p + 1) * q], NC[(p + 1) * q];
  for (int r = 0; r <= p; r++)
    for (int k = 0; k < q; k++) {
      double a = 0, b = 0;
      for (int l = 0; l < q; l++) {
        a += M[r * q + l] * cov_theta[l * q + k];
        b += N[r * q + l] * cov_theta[l * q + k];
      }
      MC[r * q + k] = a;
      NC[r * q + k] = b;
    }
  for (int r = 0; r <= p; r++) {
    for (int s = 0; s <= p; s++) {
      double a = 0;
      for (int k = 0; k < q; k++)
        a += MC[r * q + k] * M[s * q + k];
      f->cov[r * (p + 1) + s] = a;
    }
    double vv = 0;
    for (int k = 0; k < q; k++)
      vv += NC[r * q + k] * N[r * q + k];
    double se = sqrt(vv > 0 ? vv : 0);
    if (r == 0)
      f->se0 = se;
    else
      f->se[r - 1] = se;
  }
}

/* t = b/se and its two-sided p-value; an exact fit (se = 0) gives t = +-inf, p = 0, or
 * t = 0, p = 1 for b = 0. */
static void sb_ttest(double b, double se, int dof, double *t, double *p) {
  if (se > 0)
    *t = b / se;
  else
    *t = b == 0 ? 0.0 : (b > 0 ? INFINITY : -INFINITY);
  *p = isfinite(*t) ? 2 * gsl_cdf_tdist_Q(fabs(*t), dof) : 0.0;
}

PetscErrorCode sb_regression_ols(const SbRegProblem *P, const int *active, int intercept,
                                 SbRegFit *f) {
  PetscFunctionBegin;
  int n = P->n, p = P->p;
  int col[p + 1], q = 0;
  if (intercept) col[q++] = -1;
  for (int j = 0; j < p; j++)
    if (!active || active[j]) col[q++] = j;
  SB_USER_CHECK(q >= 1, "no terms to fit: every feature was dropped and there is no "
                        "intercept");
  SB_USER_CHECK(n > q,
                "%d operating points for %d terms (%d features%s): OLS needs more "
                "points than terms; drop features or use --method lasso",
                n, q, q - (intercept ? 1 : 0), intercept ? " and the intercept" : "");
  gsl_set_error_handler_off();
  sb_fit_reset(f);
  f->intercept = intercept ? 1 : 0;
  f->nactive = q - f->intercept;
  for (int j = 0; j < p; j++)
    f->active[j] = 0;
  for (int k = f->intercept; k < q; k++)
    f->active[col[k]] = 1;

  gsl_matrix *A = gsl_matrix_alloc(n, q);
  gsl_vector *tau = gsl_vector_alloc(q), *yv = gsl_vector_alloc(n), *x = gsl_vector_alloc(q),
             *res = gsl_vector_alloc(n);
  gsl_matrix *Ri = gsl_matrix_alloc(q, q);
  PetscCheck(A && tau && yv && x && res && Ri, PETSC_COMM_SELF, PETSC_ERR_MEM,
             "out of memory for OLS");
  for (int i = 0; i < n; i++) {
    for (int k = 0; k < q; k++) {
      int j = col[k];
      double a = j < 0       ? 1.0
                 : intercept ? P->Z[(size_t)i * p + j]
                             : P->X[(size_t)i * p + j] / P->sd[j];
      gsl_matrix_set(A, i, k, a);
    }
    gsl_vector_set(yv, i, P->y[i]);
  }
  int gerr = gsl_linalg_QR_decomp(A, tau);
  /* rank: a column whose R_kk is negligible against its own norm (sqrt(N) or more) is a
   * linear combination of the columns before it */
  int bad = -1;
  for (int k = 0; k < q && bad < 0; k++)
    if (!(fabs(gsl_matrix_get(A, k, k)) > 1e-10 * sqrt((double)n))) bad = k;
  if (!gerr && bad < 0) gerr = gsl_linalg_QR_lssolve(A, tau, yv, x, res);
  if (!gerr && bad < 0) {
    gsl_matrix_set_zero(Ri);
    for (int r = 0; r < q; r++)
      for (int s = r; s < q; s++)
        gsl_matrix_set(Ri, r, s, gsl_matrix_get(A, r, s));
    gerr = gsl_linalg_tri_upper_invert(Ri);
  }
  double theta[q], cov[q * q];
  double rss = 0;
  if (!gerr && bad < 0) {
    for (int k = 0; k < q; k++)
      theta[k] = gsl_vector_get(x, k);
    for (int i = 0; i < n; i++)
      rss += gsl_vector_get(res, i) * gsl_vector_get(res, i);
    double s2 = rss / (n - q);
    for (int r = 0; r < q; r++)
      for (int s = 0; s < q; s++) {
        double a = 0;
        for (int k = (r > s ? r : s); k < q; k++)
          a += gsl_matrix_get(Ri, r, k) * gsl_matrix_get(Ri, s, k);
        cov[r * q + s] = s2 * a;
      }
  }
  gsl_matrix_free(A);
  gsl_matrix_free(Ri);
  gsl_vector_free(tau);
  gsl_vector_free(yv);
  gsl_vector_free(x);
  gsl_vector_free(res);
  if (bad >= 0) {
    if (col[bad] < 0) SB_USER_ERROR("the intercept column is degenerate; fix the table");
    SB_USER_ERROR("feature '%s' is a linear combination of the %s before it (collinear); drop "
                  "one of them",
                  P->names[col[bad]], bad == 1 ? "term" : "terms");
  }
  PetscCheck(!gerr, PETSC_COMM_SELF, PETSC_ERR_LIB, "GSL QR failed: %s", gsl_strerror(gerr));

  sb_fit_from_theta(P, f, col, q, theta, cov);
  f->has_stats = 1;
  f->dof = n - q;
  f->rss = rss;
  f->sigma2 = rss / (n - q);
  double ym = 0, tss = 0;
  if (intercept) {
    for (int i = 0; i < n; i++)
      ym += P->y[i];
    ym /= n;
  }
  for (int i = 0; i < n; i++)
    tss += (P->y[i] - ym) * (P->y[i] - ym);
  f->r2 = tss > 0 ? 1 - rss / tss : NAN;
  f->r2_adj = 1 - (1 - f->r2) * (n - f->intercept) / (double)(n - q);
  if (intercept) sb_ttest(f->b0, f->se0, f->dof, &f->tval0, &f->p0);
  for (int j = 0; j < p; j++)
    if (f->active[j]) sb_ttest(f->b[j], f->se[j], f->dof, &f->tval[j], &f->pval[j]);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_regression_eliminate(const SbRegProblem *P, const int *active, int intercept,
                                       double pmax, SbRegFit *f, int *removed, double *removed_p,
                                       int *nremoved) {
  PetscFunctionBegin;
  int p = P->p, act[p], icpt = intercept ? 1 : 0;
  for (int j = 0; j < p; j++)
    act[j] = !active || active[j];
  *nremoved = 0;
  for (;;) {
    PetscCall(sb_regression_ols(P, act, icpt, f));
    int worst = -2;
    double pw = -1;
    if (icpt && f->p0 > pw) {
      pw = f->p0;
      worst = -1;
    }
    for (int j = 0; j < p; j++)
      if (act[j] && f->pval[j] > pw) {
        pw = f->pval[j];
        worst = j;
      }
    if (worst == -2 || !(pw > pmax) || f->nactive + f->intercept <= 1) break;
    removed[*nremoved] = worst;
    removed_p[*nremoved] = pw;
    (*nremoved)++;
    if (worst < 0)
      icpt = 0;
    else
      act[worst] = 0;
  }
  PetscFunctionReturn(0);
}

/* ---- Lasso ---------------------------------------------------------------------- */

/* Columns of the Lasso design, column major: z_j (intercept) or x_j/s_j. */
static PetscErrorCode sb_lasso_columns(const SbRegProblem *P, int intercept, double **A) {
  PetscFunctionBegin;
  int n = P->n, p = P->p;
  PetscCall(PetscMalloc1((size_t)n * p, A));
  for (int j = 0; j < p; j++)
    for (int i = 0; i < n; i++)
      (*A)[(size_t)j * n + i] =
          intercept ? P->Z[(size_t)i * p + j] : P->X[(size_t)i * p + j] / P->sd[j];
  PetscFunctionReturn(0);
}

typedef struct {
  int n, p, intercept;
  const double *A; /* n x p column major, rows of this subproblem only */
  const double *y;
  double *Ac, *yc, *am, ym, *cn; /* centred copies (or plain), column means, (1/n)|a_j|^2 */
  double *r;                     /* residual yc - Ac w */
} SbLassoWork;

static PetscErrorCode sb_lasso_work_create(int n, int p, int intercept, const double *A,
                                           const double *y, SbLassoWork *W) {
  PetscFunctionBegin;
  W->n = n;
  W->p = p;
  W->intercept = intercept;
  W->A = A;
  W->y = y;
  PetscCall(PetscMalloc5((size_t)n * p, &W->Ac, n, &W->yc, p, &W->am, p, &W->cn, n, &W->r));
  W->ym = 0;
  if (intercept) {
    for (int i = 0; i < n; i++)
      W->ym += y[i];
    W->ym /= n;
  }
  for (int i = 0; i < n; i++)
    W->yc[i] = y[i] - W->ym;
  for (int j = 0; j < p; j++) {
    double m = 0, c = 0;
    if (intercept) {
      for (int i = 0; i < n; i++)
        m += A[(size_t)j * n + i];
      m /= n;
    }
    for (int i = 0; i < n; i++) {
      double a = A[(size_t)j * n + i] - m;
      W->Ac[(size_t)j * n + i] = a;
      c += a * a;
    }
    W->am[j] = m;
    W->cn[j] = c / n;
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_lasso_work_destroy(SbLassoWork *W) {
  PetscFunctionBegin;
  PetscCall(PetscFree5(W->Ac, W->yc, W->am, W->cn, W->r));
  PetscFunctionReturn(0);
}

static double sb_soft(double z, double g) {
  return z > g ? z - g : z < -g ? z + g : 0.0;
}

/* Inside a bootstrap (sb_regression_bootstrap): resamples with duplicated rows can be
 * degenerate at small lambda, where descent is slow; there it stops at a tenth of the
 * sweeps and counts instead of warning, converges to 1e-10 of the target's spread
 * instead of 1e-13 (the coefficients' spread over resamples is many orders larger), and
 * the cross-validation skips the all-rows path that only counts non-zeros. */
static int sb_boot_active;
static long sb_boot_unconverged;

/* Coordinate descent from the given w to convergence at lambda; returns the intercept. */
static PetscErrorCode sb_lasso_cd(SbLassoWork *W, double lambda, double *w, double *w0,
                                  int *sweeps) {
  PetscFunctionBegin;
  int n = W->n, p = W->p;
  double ys = 0;
  for (int i = 0; i < n; i++) {
    double r = W->yc[i];
    for (int j = 0; j < p; j++)
      r -= W->Ac[(size_t)j * n + i] * w[j];
    W->r[i] = r;
    ys += W->yc[i] * W->yc[i];
  }
  ys = sqrt(ys / n);
  const double tol = (sb_boot_active ? 1e-10 : 1e-13) * (ys > 0 ? ys : 1.0);
  const int maxit = sb_boot_active ? 20000 : 200000;
  int it;
  for (it = 1; it <= maxit; it++) {
    double dmax = 0;
    for (int j = 0; j < p; j++) {
      if (!(W->cn[j] > 0)) {
        w[j] = 0;
        continue;
      }
      const double *a = W->Ac + (size_t)j * n;
      double g = 0;
      for (int i = 0; i < n; i++)
        g += a[i] * W->r[i];
      g /= n;
      double wn = sb_soft(g + W->cn[j] * w[j], lambda) / W->cn[j];
      double d = wn - w[j];
      if (d != 0) {
        for (int i = 0; i < n; i++)
          W->r[i] -= d * a[i];
        w[j] = wn;
        dmax = fmax(dmax, fabs(d) * sqrt(W->cn[j]));
      }
    }
    if (dmax <= tol) break;
  }
  if (it > maxit && sb_boot_active)
    sb_boot_unconverged++;
  else if (it > maxit)
    sb_warn("Lasso coordinate descent did not converge in %d sweeps at lambda %g", maxit, lambda);
  double b0 = W->ym;
  for (int j = 0; j < p; j++)
    b0 -= W->am[j] * w[j];
  *w0 = W->intercept ? b0 : 0.0;
  if (sweeps) *sweeps = it;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_regression_lasso_lambda_max(const SbRegProblem *P, int intercept, double *lmax) {
  double *A;
  SbLassoWork W;
  PetscFunctionBegin;
  PetscCall(sb_lasso_columns(P, intercept, &A));
  PetscCall(sb_lasso_work_create(P->n, P->p, intercept, A, P->y, &W));
  double m = 0;
  for (int j = 0; j < P->p; j++) {
    double g = 0;
    for (int i = 0; i < P->n; i++)
      g += W.Ac[(size_t)j * P->n + i] * W.yc[i];
    m = fmax(m, fabs(g) / P->n);
  }
  PetscCall(sb_lasso_work_destroy(&W));
  PetscCall(PetscFree(A));
  *lmax = m;
  PetscFunctionReturn(0);
}

/* Standardised (w0, w) of the Lasso design -> the fit's raw and standardised values. */
static void sb_lasso_store(const SbRegProblem *P, int intercept, double lambda, const double *w,
                           double w0, SbRegFit *f) {
  int p = P->p, col[p + 1], q = 0;
  double theta[p + 1];
  sb_fit_reset(f);
  f->intercept = intercept ? 1 : 0;
  if (intercept) {
    col[q] = -1;
    theta[q++] = w0;
  }
  f->nactive = 0;
  for (int j = 0; j < p; j++) {
    f->active[j] = w[j] != 0;
    f->nactive += f->active[j];
    col[q] = j;
    theta[q++] = w[j];
  }
  sb_fit_from_theta(P, f, col, q, theta, NULL);
  f->lambda = lambda;
}

PetscErrorCode sb_regression_lasso(const SbRegProblem *P, int intercept, double lambda, int warm,
                                   SbRegFit *f) {
  double *A, w[P->p], w0;
  SbLassoWork W;
  PetscFunctionBegin;
  SB_USER_CHECK(lambda >= 0 && isfinite(lambda), "lambda = %g; give a finite lambda >= 0", lambda);
  for (int j = 0; j < P->p; j++)
    w[j] = warm ? f->w[j] : 0.0;
  PetscCall(sb_lasso_columns(P, intercept, &A));
  PetscCall(sb_lasso_work_create(P->n, P->p, intercept, A, P->y, &W));
  int sweeps;
  PetscCall(sb_lasso_cd(&W, lambda, w, &w0, &sweeps));
  PetscCall(sb_lasso_work_destroy(&W));
  PetscCall(PetscFree(A));
  sb_lasso_store(P, intercept, lambda, w, w0, f);
  f->sweeps = sweeps;
  PetscFunctionReturn(0);
}

static unsigned long long sb_splitmix64(unsigned long long *s) {
  unsigned long long z = (*s += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

PetscErrorCode sb_regression_lasso_cv(const SbRegProblem *P, int intercept,
                                      const SbLassoCVOptions *o, SbLassoCV **out) {
  SbLassoCV *cv;
  PetscFunctionBegin;
  int n = P->n, p = P->p, k = o->folds, L = o->nlambda;
  SB_USER_CHECK(k >= 2 && k <= n, "--folds %d with %d operating points; give 2 <= k <= %d", k, n,
                n);
  SB_USER_CHECK(L >= 2 && o->ratio > 0 && o->ratio < 1, "a lambda path needs >= 2 values and a "
                                                        "ratio in (0, 1)");
  double lmax;
  PetscCall(sb_regression_lasso_lambda_max(P, intercept, &lmax));
  SB_USER_CHECK(lmax > 0, "no feature is correlated with the target (lambda_max = 0): is the "
                          "target constant? Check the target column");
  PetscCall(PetscNew(&cv));
  cv->nlambda = L;
  cv->folds = k;
  PetscCall(PetscMalloc4(L, &cv->lambda, L, &cv->cv_mean, L, &cv->cv_se, L, &cv->nnz));
  PetscCall(PetscMalloc1(n, &cv->fold));
  for (int l = 0; l < L; l++)
    cv->lambda[l] = lmax * pow(o->ratio, (double)l / (L - 1));

  /* folds: contiguous blocks of the (possibly shuffled) row order, the first n % k one
   * row longer (scikit-learn's KFold) */
  int order[n];
  for (int i = 0; i < n; i++)
    order[i] = i;
  if (o->shuffle) {
    unsigned long long s = o->seed;
    for (int i = n - 1; i > 0; i--) {
      int r = (int)(sb_splitmix64(&s) % (unsigned long long)(i + 1));
      int t = order[i];
      order[i] = order[r];
      order[r] = t;
    }
  }
  for (int f = 0, pos = 0; f < k; f++) {
    int len = n / k + (f < n % k ? 1 : 0);
    for (int c = 0; c < len; c++)
      cv->fold[order[pos++]] = f;
  }

  double *A, *mse;
  PetscCall(sb_lasso_columns(P, intercept, &A));
  PetscCall(PetscMalloc1((size_t)k * L, &mse));
  double *At, *yt;
  PetscCall(PetscMalloc2((size_t)n * p, &At, n, &yt));
  for (int f = 0; f < k; f++) {
    int nt = 0;
    for (int i = 0; i < n; i++)
      if (cv->fold[i] != f) nt++;
    for (int j = 0; j < p; j++)
      for (int i = 0, r = 0; i < n; i++)
        if (cv->fold[i] != f) At[(size_t)j * nt + r++] = A[(size_t)j * n + i];
    for (int i = 0, r = 0; i < n; i++)
      if (cv->fold[i] != f) yt[r++] = P->y[i];
    SbLassoWork W;
    PetscCall(sb_lasso_work_create(nt, p, intercept, At, yt, &W));
    double w[p], w0;
    for (int j = 0; j < p; j++)
      w[j] = 0;
    for (int l = 0; l < L; l++) {
      PetscCall(sb_lasso_cd(&W, cv->lambda[l], w, &w0, NULL));
      double e = 0;
      int nv = 0;
      for (int i = 0; i < n; i++)
        if (cv->fold[i] == f) {
          double yh = w0;
          for (int j = 0; j < p; j++)
            yh += A[(size_t)j * n + i] * w[j];
          e += (P->y[i] - yh) * (P->y[i] - yh);
          nv++;
        }
      mse[(size_t)f * L + l] = e / nv;
    }
    PetscCall(sb_lasso_work_destroy(&W));
  }
  PetscCall(PetscFree2(At, yt));
  /* the all-rows path, for the number of non-zeros at each lambda (not in a bootstrap) */
  for (int l = 0; sb_boot_active && l < L; l++)
    cv->nnz[l] = -1;
  if (!sb_boot_active) {
    SbLassoWork W;
    PetscCall(sb_lasso_work_create(n, p, intercept, A, P->y, &W));
    double w[p], w0;
    for (int j = 0; j < p; j++)
      w[j] = 0;
    for (int l = 0; l < L; l++) {
      PetscCall(sb_lasso_cd(&W, cv->lambda[l], w, &w0, NULL));
      cv->nnz[l] = 0;
      for (int j = 0; j < p; j++)
        cv->nnz[l] += w[j] != 0;
    }
    PetscCall(sb_lasso_work_destroy(&W));
  }
  PetscCall(PetscFree(A));
  cv->imin = 0;
  for (int l = 0; l < L; l++) {
    double m = 0, v = 0;
    for (int f = 0; f < k; f++)
      m += mse[(size_t)f * L + l];
    m /= k;
    for (int f = 0; f < k; f++)
      v += (mse[(size_t)f * L + l] - m) * (mse[(size_t)f * L + l] - m);
    cv->cv_mean[l] = m;
    cv->cv_se[l] = sqrt(v / (k - 1) / k);
    if (m < cv->cv_mean[cv->imin]) cv->imin = l;
  }
  double bound = cv->cv_mean[cv->imin] + cv->cv_se[cv->imin];
  cv->i1se = cv->imin;
  for (int l = 0; l <= cv->imin; l++)
    if (cv->cv_mean[l] <= bound) {
      cv->i1se = l;
      break;
    }
  PetscCall(PetscFree(mse));
  *out = cv;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_regression_lasso_cv_destroy(SbLassoCV **cv) {
  PetscFunctionBegin;
  if (!*cv) PetscFunctionReturn(0);
  PetscCall(PetscFree4((*cv)->lambda, (*cv)->cv_mean, (*cv)->cv_se, (*cv)->nnz));
  PetscCall(PetscFree((*cv)->fold));
  PetscCall(PetscFree(*cv));
  PetscFunctionReturn(0);
}

double sb_regression_lasso_kkt(const SbRegProblem *P, const SbRegFit *f) {
  int n = P->n, p = P->p;
  double r[n], viol = 0, rs = 0;
  /* in the design coordinates: with an intercept y ~ w0 + z.w, without y ~ (x/s).w */
  for (int i = 0; i < n; i++) {
    double yh = f->intercept ? f->w0 : 0.0;
    for (int j = 0; j < p; j++)
      yh += f->w[j] * (f->intercept ? P->Z[(size_t)i * p + j] : P->X[(size_t)i * p + j] / P->sd[j]);
    r[i] = P->y[i] - yh;
    rs += r[i];
  }
  if (f->intercept) viol = fabs(rs) / n;
  for (int j = 0; j < p; j++) {
    double g = 0;
    for (int i = 0; i < n; i++)
      g += r[i] * (f->intercept ? P->Z[(size_t)i * p + j] : P->X[(size_t)i * p + j] / P->sd[j]);
    g /= n;
    double v = f->w[j] != 0 ? fabs(g - f->lambda * (f->w[j] > 0 ? 1 : -1))
                            : fmax(0.0, fabs(g) - f->lambda);
    viol = fmax(viol, v);
  }
  return viol;
}

double sb_regression_predict(const SbRegFit *f, const double *x) {
  double y = f->b0;
  for (int j = 0; j < f->p; j++)
    if (f->active[j]) y += f->b[j] * x[j];
  return y;
}

PetscErrorCode sb_regression_lasso_whole(const SbRegProblem *P, const SbLassoSpec *s, SbRegFit *f,
                                         SbLassoCV **cvout, double *lambda_out, int *kept,
                                         int *removed, double *removed_p, int *nremoved) {
  SbLassoCV *cv = NULL;
  PetscFunctionBegin;
  double lambda = s->lambda;
  if (nremoved) *nremoved = 0;
  if (!s->given) {
    SbLassoCVOptions o = s->cv;
    if (o.folds > P->n) o.folds = P->n;
    PetscCall(sb_regression_lasso_cv(P, s->intercept, &o, &cv));
    lambda = cv->lambda[s->select_1se ? cv->i1se : cv->imin];
  }
  PetscCall(sb_regression_lasso(P, s->intercept, lambda, 0, f));
  if (kept) memcpy(kept, f->active, sizeof(int) * P->p);
  if (s->refit && f->nactive > 0) {
    int sel[P->p], rm[P->p + 1], nrm;
    double rmp[P->p + 1];
    memcpy(sel, f->active, sizeof sel);
    if (s->eliminate >= 0) {
      PetscCall(sb_regression_eliminate(P, sel, s->intercept, s->eliminate, f,
                                        removed ? removed : rm, removed_p ? removed_p : rmp,
                                        nremoved ? nremoved : &nrm));
    } else
      PetscCall(sb_regression_ols(P, sel, s->intercept, f));
  }
  if (lambda_out) *lambda_out = lambda;
  if (cvout)
    *cvout = cv;
  else
    PetscCall(sb_regression_lasso_cv_destroy(&cv));
  PetscFunctionReturn(0);
}

/* One resample fitted: 0 and the mapped coefficients u, or a user error (cleared). */
static PetscErrorCode sb_boot_one(const SbRegProblem *P, const SbLassoSpec *s, const int *rows,
                                  double *Xb, double *yb, double *u, int *active, int *ok) {
  int n = P->n, p = P->p;
  SbRegProblem *Q = NULL;
  SbRegFit *f = NULL;
  PetscFunctionBegin;
  for (int i = 0; i < n; i++) {
    memcpy(Xb + (size_t)i * p, P->X + (size_t)rows[i] * p, sizeof(double) * p);
    yb[i] = P->y[rows[i]];
  }
  *ok = 0;
  PetscErrorCode ierr =
      sb_regression_problem_create(n, p, Xb, yb, (const char *const *)P->names, &Q);
  if (!ierr) {
    PetscCall(sb_regression_fit_create(p, &f));
    ierr = sb_regression_lasso_whole(Q, s, f, NULL, NULL, NULL, NULL, NULL, NULL);
  }
  if (ierr == SB_ERR_USER) {
    sb_error_clear();
  } else if (!ierr) {
    u[0] = f->b0;
    for (int j = 0; j < p; j++) {
      double b = f->active[j] ? f->b[j] : 0.0;
      u[0] += b * P->mean[j];
      u[j + 1] = b * P->sd[j];
      active[j] = f->active[j] && b != 0;
    }
    *ok = 1;
  }
  PetscCall(sb_regression_fit_destroy(&f));
  PetscCall(sb_regression_problem_destroy(&Q));
  PetscCall(ierr == SB_ERR_USER ? 0 : ierr);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_regression_bootstrap(const SbRegProblem *P, const SbLassoSpec *s, int B,
                                       unsigned long long seed, SbBootstrap *bs) {
  int n = P->n, p = P->p;
  PetscFunctionBegin;
  memset(bs, 0, sizeof *bs);
  SB_USER_CHECK(B >= 2, "a bootstrap needs at least 2 resamples (give >= 1000)");
  bs->B = B;
  bs->p = p;
  bs->seed = seed;
  PetscCall(PetscCalloc1((size_t)(p + 1) * (p + 1), &bs->cov));
  PetscCall(PetscCalloc1(p, &bs->selected));
  double *Xb, *yb, *mean, *u;
  int *rows, *active;
  PetscCall(PetscMalloc4((size_t)n * p, &Xb, n, &yb, p + 1, &mean, p + 1, &u));
  PetscCall(PetscMalloc2(n, &rows, p, &active));
  for (int r = 0; r <= p; r++)
    mean[r] = 0;
  unsigned long long st = seed;
  sb_boot_active = 1;
  sb_boot_unconverged = 0;
  /* Welford's running mean and co-moment, one resample at a time */
  for (int b = 0; b < B;) {
    for (int i = 0; i < n; i++)
      rows[i] = (int)(sb_splitmix64(&st) % (unsigned long long)n);
    int ok;
    PetscErrorCode ierr = sb_boot_one(P, s, rows, Xb, yb, u, active, &ok);
    if (ierr) sb_boot_active = 0;
    PetscCall(ierr);
    if (!ok) {
      if (bs->redrawn + 1 > B) sb_boot_active = 0;
      SB_USER_CHECK(++bs->redrawn <= B,
                    "the bootstrap could not fit %d resamples of the %d operating points "
                    "(constant or duplicated features in a resample): too few operating points "
                    "for a bootstrap; give more, or --bootstrap 0",
                    bs->redrawn, n);
      continue;
    }
    b++;
    for (int j = 0; j < p; j++)
      bs->selected[j] += active[j];
    double d[p + 1];
    for (int r = 0; r <= p; r++) {
      d[r] = u[r] - mean[r];
      mean[r] += d[r] / b;
    }
    for (int r = 0; r <= p; r++)
      for (int c = 0; c <= p; c++)
        bs->cov[r * (p + 1) + c] += d[r] * (u[c] - mean[c]);
  }
  sb_boot_active = 0;
  bs->unconverged = sb_boot_unconverged;
  for (int k = 0; k < (p + 1) * (p + 1); k++)
    bs->cov[k] /= B - 1;
  for (int j = 0; j < p; j++)
    bs->selected[j] /= B;
  PetscCall(PetscFree4(Xb, yb, mean, u));
  PetscCall(PetscFree2(rows, active));
  PetscFunctionReturn(0);
}

void sb_regression_bootstrap_free(SbBootstrap *bs) {
  PetscFree(bs->cov);
  PetscFree(bs->selected);
}
