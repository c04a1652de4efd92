/* The product-property mapping as data: calibration tables, model files, prediction
 * (the paper's sections 2.3, 2.5 and 3.3).
 *
 * A calibration table has one row per measurement: an id of the operating point
 * (replicate measurements share it, and share its features), feature columns and the
 * measured property.  The fit is made to the per-id median y50 (the paper's (34)); two
 * residuals are reported over all N measurements m of all operating points:
 *   residual (33)             = (1/N) sum_m (y_m - y_hat(id_m))^2
 *   residual_irreducible (34) = (1/N) sum_m (y_m - y50(id_m))^2
 * (the second is what a perfect fit to the medians would still leave), and
 *   residual_median           = (1/n) sum_ids (y50 - y_hat)^2.
 *
 * A model file (JSON, docs/mapping.md) holds the features, the coefficients in raw and
 * standardised units, the standardisation, each feature's calibrated range [min, max]
 * over the operating points, and for OLS the residual variance and covariance that give
 * a prediction interval
 *   y_hat +- t(1 - (1 - level)/2, dof) sqrt(sigma^2 + g^T C g),  g = (1, z_1..z_k).
 * Published mappings carry no standardisation and may have no known range.
 */
#pragma once
#include "analysis/sb_regression.h"
#include "core/sb_json.h"
#include <petscsys.h>

/* Rows of features (prediction input, or the runs of a calibration). */
typedef struct {
  int n, p;
  char **names; /* p */
  char **id;    /* n */
  char **where; /* n: "FILE:LINE" */
  double *X;    /* n*p */
} SbFeatureRows;

/* From a CSV table: column `id_col` (absent: ids "row1", "row2", ...) and the named
 * feature columns (missing column, non-numeric cell: user errors). */
PetscErrorCode sb_featrows_read_csv(const char *path, const char *id_col, int p,
                                    const char *const *names, SbFeatureRows **r);
/* From run directories: <dir>/stats.csv, a header and one row (written first by
 * sb_stats_write_run_csv when absent); the id is its column `id` when present, else the
 * directory's base name.  names == NULL: every column named
 * mu0_*, mu1_* or mu2_* of the first run. */
PetscErrorCode sb_featrows_read_runs(int nrun, const char *const *dirs, int p,
                                     const char *const *names, SbFeatureRows **r);
PetscErrorCode sb_featrows_destroy(SbFeatureRows **r);

typedef struct {
  char *target;
  int nmeas;
  char **meas_id;    /* nmeas */
  char **meas_where; /* nmeas: "FILE:LINE" */
  double *meas_y;    /* nmeas */
  int *group;        /* nmeas: operating point of each measurement */
  int n, p;          /* operating points, features */
  char **names;      /* p */
  char **id;         /* n, in order of first appearance */
  int *count;        /* n: measurements of each */
  double *X;         /* n*p */
  double *y;         /* n: medians */
} SbFitTable;

/* A table with columns id_col, target and features (NULL: all other columns). */
PetscErrorCode sb_fittable_read_csv(const char *path, const char *id_col, const char *target, int p,
                                    const char *const *features, SbFitTable **t);
/* Runs (features from stats.csv) joined by id with a CSV of measurements (id_col, target). */
PetscErrorCode sb_fittable_read_runs(int nrun, const char *const *dirs, const char *measured,
                                     const char *id_col, const char *target, int p,
                                     const char *const *features, SbFitTable **t);
PetscErrorCode sb_fittable_destroy(SbFitTable **t);
/* (33), (34) and the residual of the medians for the predictions yhat[n]. */
void sb_fittable_residuals(const SbFitTable *t, const double *yhat, double *res, double *irr,
                           double *res_median);

/* How a fit was made, for the model file. */
typedef struct {
  const char *method;      /* "ols", "lasso", "lasso+ols" */
  const char *source;      /* table path, or a description of the runs */
  const char *target_unit; /* NULL: unknown */
  double eliminate;        /* threshold, < 0 without elimination */
  int nremoved;
  const int *removed; /* feature index, -1 intercept */
  const double *removed_p;
  const SbLassoCV *cv; /* NULL without cross-validation */
  double lambda;       /* the Lasso's lambda (0 for plain OLS) */
  double lambda_max;   /* of the problem */
  const char *select;  /* "min", "1se" or "given" */
  int shuffle;         /* folds after a shuffle with seed */
  unsigned long long seed;
  const int *lasso_selected; /* lasso+ols: the features the Lasso kept (p flags) */
  int has_cal_sampling;      /* fit --runs with track files: sampling_var_calibration */
  double cal_sampling_var;
  int cal_runs;
  const SbBootstrap *boot; /* Lasso: the pairs bootstrap of the whole fit (NULL: none) */
} SbFitInfo;

/* The model object (fit --json and the model file are the same document). */
PetscErrorCode sb_model_write(SbJson j, const SbFitTable *t, const SbRegProblem *P,
                              const SbRegFit *f, const SbFitInfo *info);

typedef struct {
  char *path, *method, *target, *target_unit, *note;
  int p;        /* features: the model's, then those only its covariance has */
  int p_model;  /* the model's own (`features`); names[p_model..p-1] have coef 0 */
  char **names; /* p */
  double intercept, *coef;
  int has_std; /* standardisation known */
  double *mean, *sd;
  int has_range;
  double *lo, *hi;
  char *range_note;
  int has_interval; /* OLS: sigma2, dof and covariance */
  double sigma2;
  int dof;
  double *cov; /* (p+1)^2 over (intercept, features) in standardised units */
  /* the mean over the calibration runs of their own sampling variance of the fitted
   * linear predictor (written by fit --runs when the runs have track files): a part of
   * sigma2 that a prediction replaces by the predicted run's own */
  int has_cal_sampling;
  double cal_sampling_var;
} SbModel;

PetscErrorCode sb_model_read(const char *path, SbModel **m);
PetscErrorCode sb_model_destroy(SbModel **m);

typedef struct {
  double value;
  int has_interval;
  double lower, upper;
  int nout;
  int *out; /* p flags: feature outside its calibrated range */
  /* the interval's variance (has_interval): var_fit = g^T C g, var_resid = sigma2 */
  double var_fit, var_resid;
  int dof;
} SbPrediction;

/* A prediction interval from its parts (docs/mapping.md "Uncertainty of a prediction"),
 * variances in target units^2, each part absent (has_* 0) when unknown:
 *   model: var_fit + var_resid with dof_model degrees of freedom, where var_resid is
 *          sigma2 less the calibration runs' mean sampling variance (when known) and the
 *          predicted run's own sampling takes its place;
 *   run:   the run's sampling (blocking through the linear model), with the blocking's
 *          degrees of freedom (its blocks less one; 0: normal);
 *   seeds: the spread of k runs of one case, s^2 / k with k - 1 degrees of freedom.
 * The seeds' spread holds the runs' sampling too: the sampling part of the combined
 * interval is the larger of run and seeds (with its degrees of freedom), never both.
 * Combined: half = t(1 - (1 - level)/2, nu) sqrt(V), V the sum of the parts used, nu by
 * Welch-Satterthwaite.  Each part's half-width alone is its own quantile times its SD. */
typedef struct {
  double level, value;
  int has_model, has_run, has_seeds;
  double var_model, dof_model;
  double var_run, dof_run; /* dof_run 0: normal */
  double var_seeds;
  int nseeds;
  /* results */
  double half_model, half_run, half_seeds, half;
  double dof, lower, upper;
  int seeds_used;   /* 1 when the seeds' part stood for the sampling */
  double want_half; /* predict --half-width (0: none) */
} SbIntervalParts;

void sb_interval_combine(SbIntervalParts *ip);
/* The model's part for prediction pred of model m: var_fit + var_resid less the
 * calibration sampling (not below var_fit). */
double sb_model_part_var(const SbModel *m, const SbPrediction *pred);

/* x: the model's p features in raw units; pred->out must have room for p flags. */
PetscErrorCode sb_model_predict(const SbModel *m, const double *x, double level,
                                SbPrediction *pred);

/* The interval of one run's prediction as predict gives it: pred from the model at the
 * run's features x (pred->out with room for m->p flags), the run's part from its sampling
 * SE se (NaN: unknown) with dof_run degrees of freedom (0: normal), the model's part
 * (sigma2 less the calibration sampling when the run's is known, whole otherwise),
 * combined.  User error for a non-finite feature. */
PetscErrorCode sb_interval_of_run(const SbModel *m, const double *x, double se, double dof_run,
                                  double level, SbPrediction *pred, SbIntervalParts *ip);
/* k >= 2 runs of one case (different seeds) pooled: the mean of their predictions yhat[k]
 * (the value is the model at the mean features xmean), the seeds' part s^2 / k, the
 * pooled run part sum se^2 / k^2 (when every se is known; dof by Welch-Satterthwaite),
 * the model's part at xmean; combined. */
PetscErrorCode sb_interval_pooled(const SbModel *m, int k, const double *yhat, const double *se,
                                  const double *dof, const double *xmean, double level,
                                  SbPrediction *pred, SbIntervalParts *ip, double *sd_seeds);
