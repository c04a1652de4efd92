/* Linear regression for the product-property mapping (the paper's (26)-(28)).
 *
 *   y = b0 + sum_j b_j x_j                       raw units
 *     = w0 + sum_j w_j z_j,  z_j = (x_j - m_j)/s_j   standardised
 *
 * m_j is the mean and s_j the population (1/N) standard deviation of feature j over the
 * calibration rows (scikit-learn's StandardScaler), so b_j = w_j/s_j and
 * b0 = w0 - sum_j w_j m_j/s_j.
 *
 * OLS, (27): Householder QR of the design matrix (GSL); with an intercept the columns are
 * the z_j and a column of ones, without one the columns are x_j/s_j (centring would bring
 * the intercept back), so "no intercept" means b0 = 0 in raw units and w0 = sum_j b_j m_j.
 * sigma^2 = RSS/(N - q) for q fitted terms; Cov = sigma^2 (R^T R)^-1; t = b/SE(b) and
 * two-sided p-values from Student's t with N - q degrees of freedom; the p-value of the
 * intercept tests b0 = 0 in raw units.  R^2 = 1 - RSS/TSS (TSS about the mean with an
 * intercept, about zero without, as R does); adjusted R^2 = 1 - (1 - R^2)(N - i)/(N - q).
 * Backward elimination drops the term (intercept included) of largest p-value while it
 * exceeds a threshold.
 *
 * Lasso, (28) in the scikit-learn/glmnet scaling: minimise
 *   (1/(2N)) |y - w0 - Z w|^2 + lambda |w|_1
 * over w (w0 not penalised) by cyclic coordinate descent with soft thresholding; a path
 * of lambda from lambda_max = max_j |z_j . (y - mean y)|/N (all w = 0) down to
 * ratio * lambda_max, log-spaced, warm-started; k-fold cross-validation with folds
 * contiguous in row order (or after a seeded shuffle): the mean squared error of each
 * held-out fold, their mean and its standard error (sample SD over folds / sqrt(k), as
 * glmnet); lambda_min minimises the mean, lambda_1se is the largest lambda whose mean is
 * within one standard error of that minimum.  The standardisation is that of all rows
 * (as the paper standardises before fitting); each fold's intercept is its own.
 *
 * Assumptions: rows are independent operating points (replicates are reduced to their
 * median before, in sb_model); features are finite and not constant.
 */
#pragma once
#include <petscsys.h>

typedef struct {
  int n, p;
  char **names; /* p feature names (copied) */
  double *X;    /* n*p raw values, row major (copied) */
  double *y;    /* n */
  double *mean; /* p */
  double *sd;   /* p, population standard deviation */
  double *Z;    /* n*p standardised */
} SbRegProblem;

/* Copies the data, standardises it.  User errors: fewer than 2 rows, a non-finite value,
 * a constant feature, two features that are the same column up to scale and sign. */
PetscErrorCode sb_regression_problem_create(int n, int p, const double *X, const double *y,
                                            const char *const *names, SbRegProblem **P);
PetscErrorCode sb_regression_problem_destroy(SbRegProblem **P);

typedef struct {
  int p;
  int intercept; /* 1 when the model has an intercept */
  int *active;   /* p flags: 1 when feature j is a term of the model */
  int nactive;
  double b0, *b; /* raw intercept and coefficients (0 when inactive) */
  double w0, *w; /* standardised intercept and coefficients */
  /* OLS statistics (has_stats = 1) */
  int has_stats;
  int dof; /* N - q */
  double rss, sigma2, r2, r2_adj;
  double se0, *se;     /* standard errors of b0, b */
  double tval0, *tval; /* t statistics */
  double p0, *pval;    /* two-sided p-values */
  double *cov;         /* (p+1)^2, row major: covariance of (w0, w_1..w_p) */
  /* Lasso */
  double lambda; /* 0 for OLS */
  int sweeps;    /* coordinate-descent sweeps used */
} SbRegFit;

PetscErrorCode sb_regression_fit_create(int p, SbRegFit **f);
PetscErrorCode sb_regression_fit_destroy(SbRegFit **f);
PetscErrorCode sb_regression_fit_copy(const SbRegFit *from, SbRegFit *to);

/* OLS on the features flagged in `active` (NULL: all).  User error when the terms are
 * not fewer than the rows or are collinear. */
PetscErrorCode sb_regression_ols(const SbRegProblem *P, const int *active, int intercept,
                                 SbRegFit *f);

/* Backward elimination from the terms of `active` (NULL: all) and the intercept (when
 * `intercept`): refit, drop the term of largest p-value while that p-value exceeds pmax,
 * keep at least one term.  removed[k] is the k-th dropped term (-1 the intercept, else a
 * feature index) and removed_p[k] its p-value then; both have room for p+1 entries. */
PetscErrorCode sb_regression_eliminate(const SbRegProblem *P, const int *active, int intercept,
                                       double pmax, SbRegFit *f, int *removed, double *removed_p,
                                       int *nremoved);

/* The smallest lambda at which every coefficient is zero. */
PetscErrorCode sb_regression_lasso_lambda_max(const SbRegProblem *P, int intercept, double *lmax);
/* Lasso at one lambda on all rows (w starts from f->w when `warm`, else from zero). */
PetscErrorCode sb_regression_lasso(const SbRegProblem *P, int intercept, double lambda, int warm,
                                   SbRegFit *f);

typedef struct {
  int folds;               /* k >= 2, <= rows */
  int shuffle;             /* 1: shuffle rows with `seed` before making the folds */
  unsigned long long seed; /* splitmix64 seed */
  int nlambda;             /* 100 */
  double ratio;            /* 1e-3: lambda_min/lambda_max of the path */
} SbLassoCVOptions;

typedef struct {
  int nlambda, folds;
  double *lambda;  /* decreasing */
  double *cv_mean; /* mean over folds of the held-out MSE */
  double *cv_se;   /* its standard error */
  int *nnz;        /* non-zero coefficients of the all-rows fit at each lambda */
  int imin, i1se;  /* indices of lambda_min and lambda_1se */
  int *fold;       /* n: fold of each row */
} SbLassoCV;

PetscErrorCode sb_regression_lasso_cv(const SbRegProblem *P, int intercept,
                                      const SbLassoCVOptions *o, SbLassoCV **cv);
PetscErrorCode sb_regression_lasso_cv_destroy(SbLassoCV **cv);

/* Largest violation of the Lasso optimality (KKT) conditions of `f` on P's rows:
 * |g_j - lambda sign(w_j)| for w_j != 0, max(0, |g_j| - lambda) for w_j = 0, with
 * g_j = z_j . r / N, and |sum r|/N for the intercept. */
double sb_regression_lasso_kkt(const SbRegProblem *P, const SbRegFit *f);

/* Prediction in raw units. */
double sb_regression_predict(const SbRegFit *f, const double *x);

/* The whole Lasso fit as `spraybed fit --method lasso` makes it: lambda given, or chosen
 * by cross-validation (folds > rows: leave-one-out) and the rule min/1se; the fit on all
 * rows at that lambda; with `refit`, OLS on the features kept (with backward elimination
 * at p > eliminate when eliminate >= 0; a resample that keeps nothing gets the constant
 * model).  Outputs, each NULL when not wanted: cv the cross-validation, lambda the value
 * used, kept[p] the features the Lasso kept (before the refit), removed/removed_p/nremoved
 * the elimination's (as sb_regression_eliminate). */
typedef struct {
  int intercept;
  int given; /* 1: fit at `lambda`, no cross-validation */
  double lambda;
  SbLassoCVOptions cv;
  int select_1se;
  int refit;
  double eliminate; /* < 0: no elimination (with refit) */
} SbLassoSpec;

PetscErrorCode sb_regression_lasso_whole(const SbRegProblem *P, const SbLassoSpec *s, SbRegFit *f,
                                         SbLassoCV **cv, double *lambda, int *kept, int *removed,
                                         double *removed_p, int *nremoved);

/* A pairs bootstrap of the whole fit (Efron & Tibshirani 1993, ch. 9): B resamples of
 * the rows (operating points) with replacement, splitmix64 seeded by `seed`; each is
 * standardised on its own and fitted by sb_regression_lasso_whole (lambda chosen again);
 * its raw coefficients (b0, b) are mapped into P's standardisation,
 *   u0 = b0 + sum_j b_j m_j,  u_j = b_j s_j   (m, s of P),
 * and `cov` is their sample covariance (1/(B-1)), (p+1)^2 over (intercept, features) in
 * P's order, so that var(y_hat(x)) = g^T cov g with g = (1, (x - m)/s) as for OLS.  A
 * resample that cannot be fitted (a constant or duplicated feature, too few distinct
 * rows) is drawn again and counted in `redrawn`; more than B redraws is a user error.
 * selected[j]: the fraction of resamples with a non-zero coefficient of feature j.
 * Coordinate descent in a resample stops at 20000 sweeps (duplicated rows can make it
 * degenerate at the path's small lambdas) and is counted in `unconverged`, not warned. */
typedef struct {
  int B, p;
  unsigned long long seed;
  int redrawn;
  long unconverged; /* descents stopped at 20000 sweeps (degenerate resamples) */
  double *cov;      /* (p+1)^2 */
  double *selected; /* p */
} SbBootstrap;

PetscErrorCode sb_regression_bootstrap(const SbRegProblem *P, const SbLassoSpec *s, int B,
                                       unsigned long long seed, SbBootstrap *bs);
void sb_regression_bootstrap_free(SbBootstrap *bs);
