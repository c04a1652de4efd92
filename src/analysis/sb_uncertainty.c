#include "analysis/sb_uncertainty.h"
#include <gsl/gsl_cdf.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

double sb_t_quantile(double p, double dof) {
  if (!(dof > 0) || isinf(dof)) return gsl_cdf_ugaussian_Pinv(p);
  return gsl_cdf_tdist_Pinv(p, dof);
}

#define SB_BLOCK_MAXLEVELS 64
#define SB_BLOCK_RHO_MAX   0.5

PetscErrorCode sb_blocking(const double *x, size_t n, SbBlocking *b) {
  PetscFunctionBegin;
  memset(b, 0, sizeof *b);
  b->n = n;
  b->mean = b->var = b->var_mean = b->se = b->n_eff = NAN;
  if (n < 4) PetscFunctionReturn(0);
  double *w = malloc(sizeof *w * n);
  PetscCheck(w, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory blocking %zu values", n);
  memcpy(w, x, sizeof *w * n);
  double s2[SB_BLOCK_MAXLEVELS], g1[SB_BLOCK_MAXLEVELS], var[SB_BLOCK_MAXLEVELS],
      term[SB_BLOCK_MAXLEVELS];
  size_t nk = n;
  int K = 0;
  double sum = 0;
  for (size_t i = 0; i < n; i++)
    sum += x[i];
  b->mean = sum / (double)n;
  while (nk >= 2 && K < SB_BLOCK_MAXLEVELS) {
    double m = 0, ss = 0, g = 0;
    for (size_t i = 0; i < nk; i++)
      m += w[i];
    m /= (double)nk;
    for (size_t i = 0; i < nk; i++)
      ss += (w[i] - m) * (w[i] - m);
    for (size_t i = 0; i + 1 < nk; i++)
      g += (w[i] - m) * (w[i + 1] - m);
    s2[K] = ss / (double)nk;
    g1[K] = g / (double)nk;
    var[K] = ss / ((double)nk * (double)(nk - 1));
    term[K] = s2[K] > 0 ? (double)nk * (g / ss) * (g / ss) : 0; /* n_k (g_k / s2_k)^2 */
    K++;
    size_t h = nk / 2;
    for (size_t i = 0; i < h; i++)
      w[i] = 0.5 * (w[2 * i] + w[2 * i + 1]);
    nk = h;
  }
  free(w);
  b->nlevels = K;
  b->var = s2[0];
  /* M_k = sum_{j >= k} term_j against chi2_0.99(K - k) */
  double M[SB_BLOCK_MAXLEVELS];
  double acc = 0;
  for (int k = K - 1; k >= 0; k--) {
    acc += term[k];
    M[k] = acc;
  }
  int level = -1;
  for (int k = 0; k < K; k++)
    if (M[k] < gsl_cdf_chisq_Pinv(0.99, (double)(K - k))) {
      level = k;
      break;
    }
  b->converged = level >= 0 && (n >> level) >= 16; /* a passed level of 16 blocks or more */
  if (level < 0) level = K - 1;
  b->level = level;
  b->blocks = n >> level;
  b->dof = (double)b->blocks - 1;
  /* the residual lag-1 correlation of the level's block means, corrected as an AR(1)'s */
  double rho = s2[level] > 0 ? g1[level] / s2[level] : 0;
  if (rho < 0) rho = 0;
  if (rho > SB_BLOCK_RHO_MAX) rho = SB_BLOCK_RHO_MAX;
  b->rho = rho;
  b->var_mean = var[level] * (1 + rho) / (1 - rho);
  b->se = sqrt(b->var_mean);
  b->n_eff = b->var_mean > 0 ? s2[0] / b->var_mean : NAN;
  PetscFunctionReturn(0);
}

typedef struct {
  double t;
  int e;
} SbLife;

static int cmp_life(const void *a, const void *b) {
  const SbLife *x = a, *y = b;
  if (x->t != y->t) return (x->t > y->t) - (x->t < y->t);
  return y->e - x->e; /* events before censorings */
}

void sb_km_free(SbKaplanMeier *km) {
  free(km->t);
  free(km->s);
  km->t = km->s = NULL;
  km->nt = 0;
}

PetscErrorCode sb_km(const double *time, const int *event, size_t n, double tau,
                     SbKaplanMeier *km) {
  PetscFunctionBegin;
  memset(km, 0, sizeof *km);
  km->n = n;
  km->rmean = km->rmean_se = km->median = km->tau = NAN;
  if (!n) PetscFunctionReturn(0);
  SbLife *L = malloc(sizeof *L * n);
  km->t = malloc(sizeof *km->t * n);
  km->s = malloc(sizeof *km->s * n);
  if (!L || !km->t || !km->s) {
    free(L);
    sb_km_free(km);
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory: Kaplan-Meier of %zu lifetimes", n);
  }
  double tmax = 0;
  for (size_t i = 0; i < n; i++) {
    L[i].t = time[i];
    L[i].e = event[i] ? 1 : 0;
    km->events += (size_t)L[i].e;
    if (time[i] > tmax) tmax = time[i];
  }
  km->censored = n - km->events;
  qsort(L, n, sizeof *L, cmp_life);
  if (!(tau > 0)) tau = tmax;
  km->tau = tau;
  /* the curve and, per event time, d_j and n_j */
  size_t *d = malloc(sizeof *d * n), *r = malloc(sizeof *r * n);
  if (!d || !r) {
    free(L);
    free(d);
    free(r);
    sb_km_free(km);
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory: Kaplan-Meier of %zu lifetimes", n);
  }
  double S = 1;
  size_t at_risk = n, nt = 0;
  for (size_t i = 0; i < n;) {
    size_t j = i, dj = 0;
    while (j < n && L[j].t == L[i].t) {
      dj += (size_t)L[j].e;
      j++;
    }
    if (dj) {
      S *= 1 - (double)dj / (double)at_risk;
      km->t[nt] = L[i].t;
      km->s[nt] = S;
      d[nt] = dj;
      r[nt] = at_risk;
      nt++;
    }
    at_risk -= j - i;
    i = j;
  }
  km->nt = nt;
  /* restricted mean: S is 1 before t_0 and s_j on [t_j, t_{j+1}) */
  double rm = 0, prev_t = 0, prev_s = 1;
  for (size_t j = 0; j < nt && km->t[j] < tau; j++) {
    rm += prev_s * (km->t[j] - prev_t);
    prev_t = km->t[j];
    prev_s = km->s[j];
  }
  if (tau > prev_t) rm += prev_s * (tau - prev_t);
  km->rmean = rm;
  /* A_j = integral_{t_j}^{tau} S, accumulated backwards */
  double var = 0, A = 0, upper = tau;
  for (size_t jj = nt; jj-- > 0;) {
    if (km->t[jj] >= tau) continue;
    A += km->s[jj] * (upper - km->t[jj]);
    upper = km->t[jj];
    if (r[jj] > d[jj]) var += A * A * (double)d[jj] / ((double)r[jj] * (double)(r[jj] - d[jj]));
  }
  km->rmean_se = sqrt(var);
  km->median = NAN;
  for (size_t j = 0; j < nt; j++)
    if (km->s[j] <= 0.5) {
      km->median = km->t[j];
      break;
    }
  free(L);
  free(d);
  free(r);
  PetscFunctionReturn(0);
}
