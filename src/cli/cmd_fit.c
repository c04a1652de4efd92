/* spraybed fit: the product-property mapping from a calibration table (paper 2.3, 3.3). */
#include "analysis/sb_model.h"
#include "analysis/sb_stats.h"
#include "analysis/sb_regression.h"
#include "cli/sb_cli.h"
#include "cli/sb_commands.h"
#include "core/sb_csv.h"
#include "core/sb_error.h"
#include "core/sb_json.h"
#include "core/sb_log.h"
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SB_FIT_MAXLIST 256

typedef struct {
  const char *table, *measured, *target, *id, *method, *select, *output, *target_unit;
  const char *runs[SB_FIT_MAXLIST];
  int nruns;
  char *featbuf;
  const char *features[SB_FIT_MAXLIST];
  int nfeatures;
  double eliminate; /* < 0: none */
  int intercept, folds, folds_given, shuffle, refit, json, have_lambda, boot_given;
  unsigned long long seed;
  double lambda;
  int bootstrap; /* resamples of the pairs bootstrap (lasso), 0: none */
  unsigned long long boot_seed;
} SbFitArgs;

static PetscErrorCode sb_fit_split(SbFitArgs *a, const char *list) {
  PetscFunctionBegin;
  PetscCall(PetscFree(a->featbuf));
  PetscCall(PetscStrallocpy(list, &a->featbuf));
  a->nfeatures = 0;
  for (char *s = a->featbuf, *tok; (tok = strsep(&s, ","));) {
    while (*tok == ' ')
      tok++;
    size_t n = strlen(tok);
    while (n && tok[n - 1] == ' ')
      tok[--n] = 0;
    SB_USER_CHECK(*tok, "--features '%s' has an empty name; separate names by single commas", list);
    SB_USER_CHECK(a->nfeatures < SB_FIT_MAXLIST, "--features: more than %d names", SB_FIT_MAXLIST);
    a->features[a->nfeatures++] = tok;
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_fit_parse(int argc, char **argv, SbFitArgs *a) {
  PetscFunctionBegin;
  a->target = "Sa";
  a->id = "id";
  a->method = "ols";
  a->select = "min";
  a->eliminate = -1;
  a->intercept = 1;
  a->folds = 5;
  a->bootstrap = 1000;
  a->boot_seed = 1;
  for (int i = 1; i < argc; i++) {
    const char *v;
    if (sb_arg_value(argc, argv, &i, "--target", &v)) {
      SB_ARG_NEED("fit", "--target", v);
      a->target = v;
    } else if (sb_arg_value(argc, argv, &i, "--id", &v)) {
      SB_ARG_NEED("fit", "--id", v);
      a->id = v;
    } else if (sb_arg_value(argc, argv, &i, "--features", &v)) {
      SB_ARG_NEED("fit", "--features", v);
      PetscCall(sb_fit_split(a, v));
    } else if (sb_arg_value(argc, argv, &i, "--method", &v)) {
      SB_ARG_NEED("fit", "--method", v);
      SB_USER_CHECK(!strcmp(v, "ols") || !strcmp(v, "lasso"), "--method %s: give ols or lasso", v);
      a->method = v;
    } else if (!strncmp(argv[i], "--eliminate", 11) && (argv[i][11] == 0 || argv[i][11] == '=')) {
      /* --eliminate [P]: the threshold is optional */
      const char *t = argv[i][11] == '=' ? argv[i] + 12 : NULL;
      double P = 0.05;
      if (!t && i + 1 < argc && sb_parse_double(argv[i + 1], &P))
        i++;
      else if (t)
        SB_USER_CHECK(sb_parse_double(t, &P), "--eliminate=%s: give a p-value", t);
      SB_USER_CHECK(P > 0 && P < 1, "--eliminate %g: the p-value threshold must be in (0, 1)", P);
      a->eliminate = P;
    } else if (sb_arg_flag(argv, i, "--no-intercept")) {
      a->intercept = 0;
    } else if (sb_arg_value(argc, argv, &i, "--folds", &v)) {
      SB_ARG_NEED("fit", "--folds", v);
      double k;
      SB_USER_CHECK(sb_parse_double(v, &k) && k == floor(k) && k >= 2 && k <= 1e6,
                    "--folds %s: give an integer >= 2", v);
      a->folds = (int)k;
      a->folds_given = 1;
    } else if (sb_arg_value(argc, argv, &i, "--shuffle", &v)) {
      SB_ARG_NEED("fit", "--shuffle", v);
      char *end;
      errno = 0;
      unsigned long long s = strtoull(v, &end, 10);
      SB_USER_CHECK(*v && !*end && !errno && v[0] != '-',
                    "--shuffle %s: give a seed, a "
                    "non-negative integer",
                    v);
      a->shuffle = 1;
      a->seed = s;
    } else if (sb_arg_value(argc, argv, &i, "--lambda", &v)) {
      SB_ARG_NEED("fit", "--lambda", v);
      SB_USER_CHECK(sb_parse_double(v, &a->lambda) && a->lambda >= 0,
                    "--lambda %s: give a "
                    "number >= 0",
                    v);
      a->have_lambda = 1;
    } else if (sb_arg_value(argc, argv, &i, "--bootstrap", &v)) {
      SB_ARG_NEED("fit", "--bootstrap", v);
      double b;
      SB_USER_CHECK(sb_parse_double(v, &b) && b == floor(b) && (b == 0 || (b >= 100 && b <= 1e7)),
                    "--bootstrap %s: give the number of resamples, >= 100 (1000 or more for a "
                    "95 %% interval), or 0 for none",
                    v);
      a->bootstrap = (int)b;
      a->boot_given = 1;
    } else if (sb_arg_value(argc, argv, &i, "--bootstrap-seed", &v)) {
      SB_ARG_NEED("fit", "--bootstrap-seed", v);
      char *end;
      errno = 0;
      unsigned long long s = strtoull(v, &end, 10);
      SB_USER_CHECK(*v && !*end && !errno && v[0] != '-',
                    "--bootstrap-seed %s: give a seed, a non-negative integer", v);
      a->boot_seed = s;
      a->boot_given = 1;
    } else if (sb_arg_value(argc, argv, &i, "--select", &v)) {
      SB_ARG_NEED("fit", "--select", v);
      SB_USER_CHECK(!strcmp(v, "min") || !strcmp(v, "1se"), "--select %s: give min or 1se", v);
      a->select = v;
    } else if (sb_arg_flag(argv, i, "--refit")) {
      a->refit = 1;
    } else if (sb_arg_value(argc, argv, &i, "--target-unit", &v)) {
      SB_ARG_NEED("fit", "--target-unit", v);
      a->target_unit = v;
    } else if (sb_arg_value(argc, argv, &i, "--output", &v) ||
               sb_arg_value(argc, argv, &i, "-o", &v)) {
      SB_ARG_NEED("fit", "--output", v);
      a->output = v;
    } else if (sb_arg_flag(argv, i, "--json")) {
      a->json = 1;
    } else if (sb_arg_value(argc, argv, &i, "--measured", &v)) {
      SB_ARG_NEED("fit", "--measured", v);
      a->measured = v;
    } else if (sb_arg_flag(argv, i, "--runs")) {
      while (i + 1 < argc && argv[i + 1][0] != '-') {
        SB_USER_CHECK(a->nruns < SB_FIT_MAXLIST, "--runs: more than %d directories",
                      SB_FIT_MAXLIST);
        a->runs[a->nruns++] = argv[++i];
      }
      SB_USER_CHECK(a->nruns > 0, "--runs needs run directories; see 'spraybed help fit'");
    } else if (argv[i][0] != '-' && !a->table) {
      a->table = argv[i];
    } else
      PetscCall(sb_arg_unknown("fit", argv[i]));
  }
  if (a->nruns) {
    SB_USER_CHECK(!a->table, "give either TABLE.csv or --runs DIR... --measured FILE, not both");
    SB_USER_CHECK(a->measured, "--runs needs --measured FILE.csv (columns %s and %s)", a->id,
                  a->target);
  } else {
    SB_USER_CHECK(a->table, "no calibration table; usage: spraybed fit TABLE.csv --target NAME "
                            "(or --runs DIR... --measured FILE.csv)");
    SB_USER_CHECK(!a->measured, "--measured goes with --runs DIR...");
  }
  int lasso = !strcmp(a->method, "lasso");
  SB_USER_CHECK(lasso || !(a->have_lambda || a->folds_given || a->shuffle || a->refit ||
                           a->boot_given || strcmp(a->select, "min")),
                "--lambda, --folds, --shuffle, --select, --refit and --bootstrap go with --method "
                "lasso");
  SB_USER_CHECK(!lasso || a->eliminate < 0 || a->refit, "--eliminate with --method lasso needs "
                                                        "--refit (elimination is an OLS step)");
  SB_USER_CHECK(!(a->have_lambda && (a->folds_given || a->shuffle || strcmp(a->select, "min"))),
                "--lambda fits at one lambda without cross-validation; drop --folds, --shuffle "
                "and --select");
  PetscFunctionReturn(0);
}

static void sb_fit_print(const SbFitTable *t, const SbRegProblem *P, const SbRegFit *f,
                         const SbFitInfo *info, const SbFitArgs *a) {
  double yhat[t->n], res, irr, resm;
  for (int g = 0; g < t->n; g++)
    yhat[g] = sb_regression_predict(f, t->X + (size_t)g * P->p);
  sb_fittable_residuals(t, yhat, &res, &irr, &resm);
  printf("fit: %s from %d candidate feature%s, %d operating points, %d measurements; method "
         "%s\n",
         t->target, P->p, P->p == 1 ? "" : "s", t->n, t->nmeas, info->method);
  if (info->cv)
    printf("lambda: %.6g (%s; lambda_min %.6g, lambda_1se %.6g, lambda_max %.6g), %d-fold CV "
           "error %.6g +- %.2g\n",
           info->lambda, info->select, info->cv->lambda[info->cv->imin],
           info->cv->lambda[info->cv->i1se], info->lambda_max, info->cv->folds,
           info->cv->cv_mean[!strcmp(info->select, "1se") ? info->cv->i1se : info->cv->imin],
           info->cv->cv_se[!strcmp(info->select, "1se") ? info->cv->i1se : info->cv->imin]);
  else if (info->lambda > 0)
    printf("lambda: %.6g (given; lambda_max %.6g)\n", info->lambda, info->lambda_max);
  int w = 9;
  for (int j = 0; j < P->p; j++)
    if ((int)strlen(P->names[j]) > w) w = (int)strlen(P->names[j]);
  if (f->has_stats) {
    printf("  %-*s %15s %15s %12s %9s %9s\n", w, "term", "coefficient", "standardised",
           "std. error", "t", "p");
    if (f->intercept)
      printf("  %-*s %15.6g %15.6g %12.4g %9.3f %9.2g\n", w, "intercept", f->b0, f->w0, f->se0,
             f->tval0, f->p0);
    for (int j = 0; j < P->p; j++)
      if (f->active[j])
        printf("  %-*s %15.6g %15.6g %12.4g %9.3f %9.2g\n", w, P->names[j], f->b[j], f->w[j],
               f->se[j], f->tval[j], f->pval[j]);
  } else {
    printf("  %-*s %15s %15s\n", w, "term", "coefficient", "standardised");
    if (f->intercept) printf("  %-*s %15.6g %15.6g\n", w, "intercept", f->b0, f->w0);
    for (int j = 0; j < P->p; j++)
      if (f->active[j]) printf("  %-*s %15.6g %15.6g\n", w, P->names[j], f->b[j], f->w[j]);
  }
  if (!f->intercept) printf("  (no intercept)\n");
  if (info->eliminate >= 0) {
    printf("eliminated at p > %g:", info->eliminate);
    if (!info->nremoved) printf(" none");
    for (int r = 0; r < info->nremoved; r++)
      printf("%s %s (p = %.2g)", r ? "," : "",
             info->removed[r] < 0 ? "intercept" : P->names[info->removed[r]], info->removed_p[r]);
    printf("\n");
  }
  int dropped = 0;
  for (int j = 0; j < P->p; j++)
    dropped += !f->active[j];
  if (!f->has_stats && dropped) {
    printf("zero coefficients:");
    for (int j = 0, k = 0; j < P->p; j++)
      if (!f->active[j]) printf("%s %s", k++ ? "," : "", P->names[j]);
    printf("\n");
  }
  if (info->boot)
    printf("bootstrap: %d pairs resamples (seed %llu) of the whole fit, lambda chosen again in "
           "each; their covariance of the coefficients is the model's part of predict's "
           "interval\n",
           info->boot->B, info->boot->seed);
  const char *u = a->target_unit;
  if (f->has_stats) printf("R^2 %.4f, adjusted R^2 %.4f, dof %d\n", f->r2, f->r2_adj, f->dof);
  printf("residual (33) %.4g, irreducible (34) %.4g, of the medians %.4g%s%s%s\n", res, irr, resm,
         u ? " (" : "", u ? u : "", u ? ")^2" : "");
  if (a->output) printf("model written to %s\n", a->output);
}

PetscErrorCode sb_cmd_fit(int argc, char **argv) {
  SbFitArgs a = {0};
  SbFitTable *t = NULL;
  SbRegProblem *P = NULL;
  SbRegFit *f = NULL;
  SbLassoCV *cv = NULL;
  SbBootstrap boot = {0};
  PetscFunctionBegin;
  PetscCall(sb_fit_parse(argc, argv, &a));
  const char *const *feat = a.nfeatures ? a.features : NULL;
  char source[1024];
  if (a.nruns) {
    PetscCall(
        sb_fittable_read_runs(a.nruns, a.runs, a.measured, a.id, a.target, a.nfeatures, feat, &t));
    snprintf(source, sizeof source, "%d runs (%s%s) with measurements %s", a.nruns, a.runs[0],
             a.nruns > 1 ? ", ..." : "", a.measured);
  } else {
    PetscCall(sb_fittable_read_csv(a.table, a.id, a.target, a.nfeatures, feat, &t));
    snprintf(source, sizeof source, "%s", a.table);
  }
  PetscCall(
      sb_regression_problem_create(t->n, t->p, t->X, t->y, (const char *const *)t->names, &P));
  PetscCall(sb_regression_fit_create(t->p, &f));
  int removed[t->p + 1], nremoved = 0, lasso_sel[t->p];
  double removed_p[t->p + 1];
  SbFitInfo info = {.method = a.method,
                    .source = source,
                    .target_unit = a.target_unit,
                    .eliminate = a.eliminate,
                    .removed = removed,
                    .removed_p = removed_p,
                    .select = a.have_lambda ? "given" : a.select,
                    .shuffle = a.shuffle,
                    .seed = a.seed};
  if (!strcmp(a.method, "ols")) {
    if (a.eliminate >= 0)
      PetscCall(sb_regression_eliminate(P, NULL, a.intercept, a.eliminate, f, removed, removed_p,
                                        &nremoved));
    else
      PetscCall(sb_regression_ols(P, NULL, a.intercept, f));
  } else {
    PetscCall(sb_regression_lasso_lambda_max(P, a.intercept, &info.lambda_max));
    SbLassoSpec spec = {.intercept = a.intercept,
                        .given = a.have_lambda,
                        .lambda = a.lambda,
                        .cv = {.folds = a.folds,
                               .shuffle = a.shuffle,
                               .seed = a.seed,
                               .nlambda = 100,
                               .ratio = 1e-3},
                        .select_1se = !strcmp(a.select, "1se"),
                        .refit = a.refit,
                        .eliminate = a.eliminate};
    if (!a.have_lambda && !a.folds_given && t->n < spec.cv.folds)
      sb_info("%d operating points: leave-one-out cross-validation (%d folds)", t->n, t->n);
    if (a.folds_given) /* as given, so that too many folds is the user's error */
      SB_USER_CHECK(a.have_lambda || a.folds <= t->n,
                    "--folds %d with %d operating points; give 2 <= k <= %d", a.folds, t->n, t->n);
    double lambda;
    PetscCall(sb_regression_lasso_whole(P, &spec, f, &cv, &lambda, lasso_sel, removed, removed_p,
                                        &nremoved));
    info.cv = cv;
    info.lambda = lambda;
    int kept = 0;
    for (int c = 0; c < t->p; c++)
      kept += lasso_sel[c];
    if (a.refit) {
      SB_USER_CHECK(kept > 0,
                    "the Lasso kept no feature at lambda %g; nothing to refit "
                    "(choose a smaller --lambda or drop --refit)",
                    lambda);
      info.lasso_selected = lasso_sel;
      info.method = "lasso+ols";
    } else if (!f->nactive)
      sb_warn("the Lasso kept no feature at lambda %g: the model is the constant %g", lambda,
              f->b0);
    if (a.bootstrap > 0) {
      PetscCall(sb_regression_bootstrap(P, &spec, a.bootstrap, a.boot_seed, &boot));
      info.boot = &boot;
      if (boot.redrawn || boot.unconverged)
        sb_info("bootstrap: %d resample%s drawn again (not fittable), %ld coordinate descent%s "
                "stopped at 20000 sweeps (degenerate resamples at small lambda)",
                boot.redrawn, boot.redrawn == 1 ? "" : "s", boot.unconverged,
                boot.unconverged == 1 ? "" : "s");
    }
  }
  info.nremoved = nremoved;
  if (a.nruns &&
      (f->has_stats || info.boot)) { /* the calibration runs' own sampling, from their tracks */
    double v = 0;
    int ok = 1;
    for (int r = 0; r < a.nruns && ok; r++) {
      double se;
      PetscBool found;
      char why[512];
      PetscCall(sb_stats_run_sampling_se(a.runs[r], t->p, (const char *const *)P->names, f->b, &se,
                                         NULL, &found, why, sizeof why));
      if (!found) {
        sb_info("%s: its sampling is not known (%s); the model's residual keeps it", a.runs[r],
                why);
        ok = 0;
      }
      v += se * se / a.nruns;
    }
    info.has_cal_sampling = ok;
    info.cal_sampling_var = v;
    info.cal_runs = a.nruns;
  }

  if (a.output) {
    FILE *fp = fopen(a.output, "w");
    SB_USER_CHECK(fp, "%s: cannot write the model (%s); check the path", a.output, strerror(errno));
    SbJson j;
    PetscCall(sb_json_create(fp, &j));
    PetscCall(sb_model_write(j, t, P, f, &info));
    PetscErrorCode ierr = sb_json_destroy(&j);
    int cerr = fclose(fp);
    PetscCall(ierr);
    SB_USER_CHECK(!cerr, "%s: write failed; check the disk", a.output);
  }
  if (a.json) {
    SbJson j;
    PetscCall(sb_json_create(stdout, &j));
    PetscCall(sb_model_write(j, t, P, f, &info));
    PetscCall(sb_json_destroy(&j));
  } else
    sb_fit_print(t, P, f, &info, &a);
  PetscCall(sb_regression_lasso_cv_destroy(&cv));
  sb_regression_bootstrap_free(&boot);
  PetscCall(sb_regression_fit_destroy(&f));
  PetscCall(sb_regression_problem_destroy(&P));
  PetscCall(sb_fittable_destroy(&t));
  PetscCall(PetscFree(a.featbuf));
  PetscFunctionReturn(0);
}
