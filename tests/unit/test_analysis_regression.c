/* Regression numerics: OLS against the NIST StRD Longley certified values, the Lasso
 * against its exact solution on an orthogonal design, its KKT conditions on random
 * problems and OLS at lambda = 0, support recovery with cross-validation, backward
 * elimination of irrelevant features, and the user errors of degenerate tables. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "analysis/sb_regression.h"
#include "core/sb_csv.h"
#include "core/sb_error.h"

/* ---- deterministic random numbers for synthetic problems ---- */
static unsigned long long rng_state;
static double urand(void) {
  unsigned long long z = (rng_state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return ((z >> 11) + 0.5) / 9007199254740992.0;
}
static double nrand(void) {
  return sqrt(-2 * log(urand())) * cos(2 * M_PI * urand());
}

static const char *names10[] = {"f0", "f1", "f2", "f3", "f4", "f5", "f6", "f7", "f8", "f9"};

static double relerr(double a, double b) {
  return fabs(a - b) / fabs(b);
}

static void load_longley(double *X, double *y) {
  SbCsv *c;
  assert_int_equal(sb_csv_read("data/longley.csv", 16, &c), 0);
  assert_int_equal(c->nrow, 16);
  int cy = sb_csv_column(c, "y");
  for (int i = 0; i < 16; i++) {
    assert_int_equal(sb_csv_number(c, i, cy, &y[i]), 0);
    for (int j = 0; j < 6; j++) {
      char nm[4] = {'x', (char)('1' + j), 0};
      assert_int_equal(sb_csv_number(c, i, sb_csv_column(c, nm), &X[i * 6 + j]), 0);
    }
  }
  assert_int_equal(sb_csv_destroy(&c), 0);
}

static void test_longley(void **state) {
  /* NIST StRD certified values */
  const double B[7] = {-3482258.63459582, 15.0618722713733,  -0.358191792925910E-01,
                       -2.02022980381683, -1.03322686717359, -0.511041056535807E-01,
                       1829.15146461355};
  const double SE[7] = {890420.383607373,  84.9149257747669,  0.334910077722432E-01,
                        0.488399681651699, 0.214274163161675, 0.226073200069370,
                        455.478499142212};
  const double sdres = 304.854073561965, r2 = 0.995479004577296;
  double X[96], y[16];
  load_longley(X, y);
  SbRegProblem *P;
  SbRegFit *f;
  assert_int_equal(sb_regression_problem_create(16, 6, X, y, names10, &P), 0);
  assert_int_equal(sb_regression_fit_create(6, &f), 0);
  assert_int_equal(sb_regression_ols(P, NULL, 1, f), 0);
  double eb = relerr(f->b0, B[0]), es = relerr(f->se0, SE[0]);
  for (int j = 0; j < 6; j++) {
    eb = fmax(eb, relerr(f->b[j], B[j + 1]));
    es = fmax(es, relerr(f->se[j], SE[j + 1]));
  }
  double esd = relerr(sqrt(f->sigma2), sdres), er2 = relerr(f->r2, r2);
  printf("  Longley: max rel. error coefficients %.2e, standard errors %.2e, residual SD "
         "%.2e, R^2 %.2e\n",
         eb, es, esd, er2);
  assert_true(eb < 1e-8); /* 8 significant digits at least */
  assert_true(es < 1e-8);
  assert_true(esd < 1e-8);
  assert_true(er2 < 1e-12);
  assert_int_equal(f->dof, 9);
  /* adjusted R^2 and the two-sided p-values of the t-tests, as R's summary.lm gives them */
  const double r2adj = 0.992465007628826;
  const double pv[7] = {0.003560403663727821, 0.8631408328094988,    0.31268106109283655,
                        0.002535091734112218, 0.0009443667641619271, 0.8262117957636328,
                        0.0030368033416315245};
  double ep = relerr(f->p0, pv[0]);
  for (int j = 0; j < 6; j++)
    ep = fmax(ep, relerr(f->pval[j], pv[j + 1]));
  printf("  Longley: adjusted R^2 rel. error %.2e, p-values max rel. error %.2e\n",
         relerr(f->r2_adj, r2adj), ep);
  assert_true(relerr(f->r2_adj, r2adj) < 1e-10);
  assert_true(ep < 1e-6);

  /* through the origin (R: lm(y ~ 0 + x1 + ... + x6)) */
  const double B0[6] = {-52.99357013868291, 0.07107319907358,  -0.42346585566399,
                        -0.57256866841929,  -0.41420358884978, 48.41786562001326};
  assert_int_equal(sb_regression_ols(P, NULL, 0, f), 0);
  double e0 = 0;
  for (int j = 0; j < 6; j++)
    e0 = fmax(e0, relerr(f->b[j], B0[j]));
  printf("  Longley without intercept: max rel. error of coefficients %.2e\n", e0);
  assert_true(e0 < 1e-9);
  assert_true(f->b0 == 0.0 && f->intercept == 0);
  /* raw and standardised coefficients describe the same function */
  double dmax = 0;
  for (int i = 0; i < 16; i++) {
    double ys = f->w0;
    for (int j = 0; j < 6; j++)
      ys += f->w[j] * P->Z[i * 6 + j];
    dmax = fmax(dmax, fabs(ys - sb_regression_predict(f, X + i * 6)) / 6e4);
  }
  assert_true(dmax < 1e-12);
  assert_int_equal(sb_regression_fit_destroy(&f), 0);
  assert_int_equal(sb_regression_problem_destroy(&P), 0);
}

/* Orthogonal design: with columns z_j orthonormal under (1/N) sum, the Lasso solution is
 * w_j = soft(z_j . y / N, lambda) exactly. */
static void test_lasso_orthogonal(void **state) {
  const int n = 8, p = 3;
  double X[24], y[8];
  for (int i = 0; i < n; i++) { /* Walsh functions: +-1 columns, mean 0, orthogonal */
    X[i * 3 + 0] = (i & 1) ? 1 : -1;
    X[i * 3 + 1] = (i & 2) ? 2 : -2; /* scale and shift do not matter after standardising */
    X[i * 3 + 2] = (i & 4) ? 13 : 7;
    y[i] = 1.0 + 0.3 * i + 0.1 * (i * i % 5);
  }
  SbRegProblem *P;
  SbRegFit *f;
  assert_int_equal(sb_regression_problem_create(n, p, X, y, names10, &P), 0);
  assert_int_equal(sb_regression_fit_create(p, &f), 0);
  double g[3], ym = 0;
  for (int i = 0; i < n; i++)
    ym += y[i] / n;
  for (int j = 0; j < p; j++) {
    g[j] = 0;
    for (int i = 0; i < n; i++)
      g[j] += P->Z[i * p + j] * y[i] / n;
  }
  double lmax;
  assert_int_equal(sb_regression_lasso_lambda_max(P, 1, &lmax), 0);
  assert_true(fabs(lmax - fmax(fabs(g[0]), fmax(fabs(g[1]), fabs(g[2])))) < 1e-14);
  double err = 0;
  for (int k = 0; k <= 10; k++) {
    double lam = lmax * k / 10.0;
    assert_int_equal(sb_regression_lasso(P, 1, lam, 0, f), 0);
    for (int j = 0; j < p; j++) {
      double ex = g[j] > lam ? g[j] - lam : g[j] < -lam ? g[j] + lam : 0;
      err = fmax(err, fabs(f->w[j] - ex));
    }
    err = fmax(err, fabs(f->w0 - ym));
  }
  printf("  orthogonal design: max |w - soft(g, lambda)| = %.2e\n", err);
  assert_true(err < 1e-12);
  assert_int_equal(sb_regression_fit_destroy(&f), 0);
  assert_int_equal(sb_regression_problem_destroy(&P), 0);
}

static void make_problem_c(int n, int p, const double *beta, double b0, double noise, double corr,
                           double *X, double *y) {
  for (int i = 0; i < n; i++) {
    double common = corr * nrand(); /* correlated features */
    y[i] = b0 + noise * nrand();
    for (int j = 0; j < p; j++) {
      X[i * p + j] = 3.0 * j + (1.0 + j) * (common + nrand());
      y[i] += beta[j] * X[i * p + j];
    }
  }
}

static void make_problem(int n, int p, const double *beta, double b0, double noise, double *X,
                         double *y) {
  make_problem_c(n, p, beta, b0, noise, 0.5, X, y);
}

static void test_lasso_kkt(void **state) {
  double worst = 0, eols = 0;
  for (int trial = 0; trial < 6; trial++) {
    rng_state = 1000 + trial;
    int n = 25 + 7 * trial, p = 4 + trial, icpt = trial % 2 == 0;
    double X[n * p], y[n], beta[p];
    for (int j = 0; j < p; j++)
      beta[j] = (j % 3 == 1) ? 0.0 : nrand();
    make_problem(n, p, beta, 2.0, 1.0, X, y);
    SbRegProblem *P;
    SbRegFit *f, *o;
    assert_int_equal(sb_regression_problem_create(n, p, X, y, names10, &P), 0);
    assert_int_equal(sb_regression_fit_create(p, &f), 0);
    assert_int_equal(sb_regression_fit_create(p, &o), 0);
    double lmax;
    assert_int_equal(sb_regression_lasso_lambda_max(P, icpt, &lmax), 0);
    /* at lambda_max all zero, the KKT conditions hold along the path */
    assert_int_equal(sb_regression_lasso(P, icpt, lmax, 0, f), 0);
    assert_int_equal(f->nactive, 0);
    for (int k = 0; k < 12; k++) {
      double lam = lmax * pow(1e-3, k / 11.0);
      assert_int_equal(sb_regression_lasso(P, icpt, lam, k > 0, f), 0);
      worst = fmax(worst, sb_regression_lasso_kkt(P, f));
    }
    /* lambda = 0 is OLS */
    assert_int_equal(sb_regression_lasso(P, icpt, 0.0, 0, f), 0);
    assert_int_equal(sb_regression_ols(P, NULL, icpt, o), 0);
    for (int j = 0; j < p; j++)
      eols = fmax(eols, fabs(f->w[j] - o->w[j]) / (1 + fabs(o->w[j])));
    eols = fmax(eols, fabs(f->b0 - o->b0) / (1 + fabs(o->b0)));
    assert_int_equal(sb_regression_fit_destroy(&f), 0);
    assert_int_equal(sb_regression_fit_destroy(&o), 0);
    assert_int_equal(sb_regression_problem_destroy(&P), 0);
  }
  printf("  Lasso: worst KKT violation on 6 random problems x 12 lambdas %.2e; "
         "lambda = 0 vs OLS max rel. difference %.2e\n",
         worst, eols);
  assert_true(worst < 1e-8);
  assert_true(eols < 1e-8);
}

static void test_lasso_support(void **state) {
  rng_state = 42;
  const int n = 60, p = 10;
  double beta[10] = {3, 0, 0, -2, 0, 0, 0, 1.5, 0, 0};
  double X[600], y[60];
  for (int j = 0; j < p; j++)
    beta[j] /= (1.0 + j); /* comparable standardised effects */
  make_problem_c(n, p, beta, 5.0, 0.5, 0.0, X, y);
  SbRegProblem *P;
  SbRegFit *f;
  SbLassoCV *cv;
  assert_int_equal(sb_regression_problem_create(n, p, X, y, names10, &P), 0);
  assert_int_equal(sb_regression_fit_create(p, &f), 0);
  SbLassoCVOptions o = {.folds = 5, .nlambda = 100, .ratio = 1e-3};
  assert_int_equal(sb_regression_lasso_cv(P, 1, &o, &cv), 0);
  assert_true(cv->i1se <= cv->imin);
  assert_true(cv->lambda[0] > cv->lambda[99]);
  assert_true(fabs(cv->lambda[99] / cv->lambda[0] - 1e-3) < 1e-12);
  assert_int_equal(sb_regression_lasso(P, 1, cv->lambda[cv->i1se], 0, f), 0);
  printf("  support recovery: lambda_min %.4g (cv %.4g), lambda_1se %.4g (cv %.4g); 1se "
         "coefficients:",
         cv->lambda[cv->imin], cv->cv_mean[cv->imin], cv->lambda[cv->i1se], cv->cv_mean[cv->i1se]);
  for (int j = 0; j < p; j++)
    printf(" %.3f", f->w[j]);
  printf("\n");
  for (int j = 0; j < p; j++)
    assert_int_equal(f->active[j], beta[j] != 0);
  /* the CV error at lambda_1se is within one standard error of the minimum */
  assert_true(cv->cv_mean[cv->i1se] <= cv->cv_mean[cv->imin] + cv->cv_se[cv->imin]);
  /* lambda_min keeps the true support too */
  assert_int_equal(sb_regression_lasso(P, 1, cv->lambda[cv->imin], 0, f), 0);
  for (int j = 0; j < p; j++)
    if (beta[j] != 0) assert_true(f->active[j]);
  /* contiguous folds of sizes 12 x 5 in row order */
  for (int i = 0; i < n; i++)
    assert_int_equal(cv->fold[i], i / 12);
  assert_int_equal(sb_regression_lasso_cv_destroy(&cv), 0);
  /* 60 rows in 7 folds: 9,9,9,9,8,8,8; shuffled folds keep the sizes */
  o.folds = 7;
  o.shuffle = 1;
  o.seed = 3;
  assert_int_equal(sb_regression_lasso_cv(P, 1, &o, &cv), 0);
  int size[7] = {0}, moved = 0;
  for (int i = 0; i < n; i++)
    size[cv->fold[i]]++;
  for (int i = 1; i < n; i++)
    moved += cv->fold[i] < cv->fold[i - 1];
  for (int k = 0; k < 7; k++)
    assert_int_equal(size[k], k < 4 ? 9 : 8);
  assert_true(moved > 0);
  assert_int_equal(sb_regression_lasso_cv_destroy(&cv), 0);
  assert_int_equal(sb_regression_fit_destroy(&f), 0);
  assert_int_equal(sb_regression_problem_destroy(&P), 0);
}

static void test_elimination(void **state) {
  rng_state = 7;
  const int n = 40, p = 6;
  double beta[6] = {2.0, 0, -1.5, 0, 0, 1.0};
  double X[240], y[40];
  make_problem(n, p, beta, 4.0, 1.0, X, y);
  SbRegProblem *P;
  SbRegFit *f;
  assert_int_equal(sb_regression_problem_create(n, p, X, y, names10, &P), 0);
  assert_int_equal(sb_regression_fit_create(p, &f), 0);
  int removed[7], nrem;
  double rp[7];
  assert_int_equal(sb_regression_eliminate(P, NULL, 1, 0.05, f, removed, rp, &nrem), 0);
  printf("  elimination removed:");
  for (int k = 0; k < nrem; k++)
    printf(" %s (p=%.3f)", removed[k] < 0 ? "intercept" : names10[removed[k]], rp[k]);
  printf("; kept p-values %.1e %.1e %.1e, intercept %.1e\n", f->pval[0], f->pval[2], f->pval[5],
         f->p0);
  assert_int_equal(nrem, 3);
  for (int j = 0; j < p; j++)
    assert_int_equal(f->active[j], beta[j] != 0);
  assert_int_equal(f->intercept, 1);
  for (int k = 1; k < nrem; k++)
    assert_true(rp[k] > 0.05);

  /* a target through the origin: the intercept is among the candidates and goes too */
  for (int i = 0; i < n; i++)
    y[i] -= 4.0;
  assert_int_equal(sb_regression_problem_destroy(&P), 0);
  assert_int_equal(sb_regression_problem_create(n, p, X, y, names10, &P), 0);
  assert_int_equal(sb_regression_eliminate(P, NULL, 1, 0.05, f, removed, rp, &nrem), 0);
  int gone = 0;
  for (int k = 0; k < nrem; k++)
    gone |= removed[k] < 0;
  printf("  through the origin: %d terms removed, intercept %s\n", nrem, gone ? "removed" : "kept");
  assert_true(gone);
  assert_int_equal(f->intercept, 0);
  for (int j = 0; j < p; j++)
    assert_int_equal(f->active[j], beta[j] != 0);
  assert_int_equal(sb_regression_fit_destroy(&f), 0);
  assert_int_equal(sb_regression_problem_destroy(&P), 0);
}

static void expect_user_error(PetscErrorCode ierr, const char *what) {
  printf("  -> %s\n", sb_error_message());
  assert_int_equal(ierr, SB_ERR_USER);
  assert_non_null(strstr(sb_error_message(), what));
  sb_error_clear();
}

static void test_errors(void **state) {
  double X[12] = {1, 2, 3, 2, 3, 5, 3, 4, 4, 4, 5, 9}, y[4] = {1, 2, 3, 5};
  SbRegProblem *P = NULL;
  SbRegFit *f;
  sb_error_clear();
  expect_user_error(sb_regression_problem_create(1, 3, X, y, names10, &P), "1 operating point");
  assert_null(P);
  /* f1 = f0 + 1: the same column */
  expect_user_error(sb_regression_problem_create(4, 3, X, y, names10, &P), "are the same column");
  assert_int_equal(sb_regression_problem_destroy(&P), 0);
  double Xc[8] = {1, 7, 2, 7, 3, 7, 4, 7};
  expect_user_error(sb_regression_problem_create(4, 2, Xc, y, names10, &P), "'f1' is constant");
  assert_int_equal(sb_regression_problem_destroy(&P), 0);
  double yc[4] = {2.5, 2.5, 2.5, 2.5};
  expect_user_error(sb_regression_problem_create(4, 1, X, yc, names10, &P), "target is 2.5 at all");
  assert_int_equal(sb_regression_problem_destroy(&P), 0);
  double Xn[8] = {1, 7, 2, NAN, 3, 7, 4, 8};
  expect_user_error(sb_regression_problem_create(4, 2, Xn, y, names10, &P), "not finite");
  assert_int_equal(sb_regression_problem_destroy(&P), 0);
  /* f2 = f0 + f1: collinear, only OLS notices */
  double Xl[15] = {1, 0, 1, 2, 1, 3, 3, 5, 8, 4, 1, 5, 0, 2, 2}, yl[5] = {1, 2, 3, 5, 4};
  assert_int_equal(sb_regression_problem_create(5, 3, Xl, yl, names10, &P), 0);
  assert_int_equal(sb_regression_fit_create(3, &f), 0);
  expect_user_error(sb_regression_ols(P, NULL, 1, f), "'f2' is a linear combination");
  int two[3] = {1, 1, 0};
  assert_int_equal(sb_regression_ols(P, two, 1, f), 0);
  assert_int_equal(sb_regression_fit_destroy(&f), 0);
  assert_int_equal(sb_regression_problem_destroy(&P), 0);
  /* more terms than rows */
  double Xm[12] = {1, 0, 5, 2, 1, 3, 3, 5, 8, 4, 1, 6};
  assert_int_equal(sb_regression_problem_create(4, 3, Xm, y, names10, &P), 0);
  assert_int_equal(sb_regression_fit_create(3, &f), 0);
  expect_user_error(sb_regression_ols(P, NULL, 1, f), "OLS needs more points than terms");
  assert_int_equal(sb_regression_ols(P, NULL, 0, f), 0); /* 3 terms, 4 rows: fine */
  SbLassoCV *cv;
  SbLassoCVOptions o = {.folds = 5, .nlambda = 100, .ratio = 1e-3};
  expect_user_error(sb_regression_lasso_cv(P, 1, &o, &cv), "--folds 5 with 4");
  assert_int_equal(sb_regression_fit_destroy(&f), 0);
  assert_int_equal(sb_regression_problem_destroy(&P), 0);
}

/* The pairs bootstrap of a fit at a fixed tiny lambda (the Lasso is then OLS): with
 * n = 400 homoscedastic rows its covariance must agree with OLS's sigma^2 (Z'Z)^-1 (the
 * pairs bootstrap estimates the sandwich covariance, equal to it here up to O(1/sqrt(n))
 * and the bootstrap's own 1/sqrt(2B)): standard errors within 12 %; the same seed gives
 * the same covariance bit for bit, another seed a different one; with cross-validation
 * (lambda chosen in each resample) a pure-noise feature is kept in some resamples and
 * the true ones in all. */
static void test_bootstrap(void **state) {
  (void)state;
  enum { N = 400, B = 1000 };
  double X[N * 3], y[N];
  rng_state = 99;
  for (int i = 0; i < N; i++) {
    for (int j = 0; j < 3; j++)
      X[i * 3 + j] = nrand();
    y[i] = 2 + 1.5 * X[i * 3] - 0.7 * X[i * 3 + 1] + 0.5 * nrand();
  }
  SbRegProblem *P;
  SbRegFit *f;
  assert_int_equal(sb_regression_problem_create(N, 3, X, y, names10, &P), 0);
  assert_int_equal(sb_regression_fit_create(3, &f), 0);
  assert_int_equal(sb_regression_ols(P, NULL, 1, f), 0);
  SbLassoSpec s = {.intercept = 1, .given = 1, .lambda = 1e-12, .eliminate = -1};
  SbBootstrap bs, bs2, bs3;
  assert_int_equal(sb_regression_bootstrap(P, &s, B, 5, &bs), 0);
  for (int r = 0; r < 4; r++) {
    double a = sqrt(bs.cov[r * 4 + r]), b = sqrt(f->cov[r * 4 + r]);
    printf("  term %d: bootstrap SE %.5f, OLS SE %.5f (ratio %.3f)\n", r, a, b, a / b);
    assert_true(fabs(a / b - 1) < 0.12);
  }
  assert_int_equal(sb_regression_bootstrap(P, &s, B, 5, &bs2), 0);
  assert_int_equal(sb_regression_bootstrap(P, &s, B, 6, &bs3), 0);
  assert_memory_equal(bs.cov, bs2.cov, sizeof(double) * 16);
  assert_true(bs3.cov[5] != bs.cov[5]);
  sb_regression_bootstrap_free(&bs);
  sb_regression_bootstrap_free(&bs2);
  sb_regression_bootstrap_free(&bs3);
  SbLassoSpec cv = {
      .intercept = 1, .cv = {.folds = 5, .nlambda = 100, .ratio = 1e-3}, .eliminate = -1};
  assert_int_equal(sb_regression_problem_destroy(&P), 0);
  assert_int_equal(sb_regression_problem_create(40, 3, X, y, names10, &P), 0);
  assert_int_equal(sb_regression_bootstrap(P, &cv, 200, 7, &bs), 0);
  printf("  kept in the resamples: %.3f %.3f %.3f (redrawn %d)\n", bs.selected[0], bs.selected[1],
         bs.selected[2], bs.redrawn);
  assert_true(bs.selected[0] == 1 && bs.selected[1] == 1);
  assert_true(bs.selected[2] > 0 && bs.selected[2] < 1);
  sb_regression_bootstrap_free(&bs);
  sb_regression_fit_destroy(&f);
  sb_regression_problem_destroy(&P);
}

int main(void) {
  if (PetscInitializeNoArguments()) return 1;
  if (sb_error_install()) return 1;
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_longley),     cmocka_unit_test(test_lasso_orthogonal),
      cmocka_unit_test(test_lasso_kkt),   cmocka_unit_test(test_lasso_support),
      cmocka_unit_test(test_elimination), cmocka_unit_test(test_errors),
      cmocka_unit_test(test_bootstrap),
  };
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  PetscFinalize();
  return rc;
}
