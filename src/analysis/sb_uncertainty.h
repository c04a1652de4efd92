/* Uncertainty of a run's statistics: blocking standard errors of correlated series and
 * the Kaplan-Meier estimate of censored lifetimes (docs/tracking.md, docs/mapping.md).
 *
 * Blocking (Flyvbjerg & Petersen 1989, J. Chem. Phys. 91, 461): a series x_0..x_{n-1}
 * is replaced level by level by the means of adjacent pairs (an odd last value is
 * dropped), n_{k+1} = floor(n_k / 2).  At level k, with the level's mean m_k,
 *   s2_k    = (1/n_k) sum (x_i - m_k)^2,
 *   g_k     = (1/n_k) sum_{i < n_k - 1} (x_i - m_k)(x_{i+1} - m_k),
 *   var_k   = s2_k / (n_k - 1)      the variance of the mean if blocks are independent.
 * The level is chosen by Jonsson's test (2018, Phys. Rev. E 98, 043304): the first k
 * whose M_k = sum_{j >= k} n_j (g_j / s2_j)^2 is below the 99 % quantile of chi-square
 * with (levels - k) degrees of freedom.  The test accepts blocks still a little
 * correlated (for AR(1), phi = 0.9, it gives 0.67 of the true variance at n = 2000 and
 * 0.87 at n = 65536), so the level's residual lag-1 correlation rho = g_k / s2_k
 * (clipped to [0, 0.5]) is corrected for as an AR(1)'s:
 *   var_mean = var_k (1 + rho) / (1 - rho)
 * (then 1.07, 1.03 and 1.02 of the truth at n = 2000, 4000, 65536; 1.02 for independent
 * values).  Degrees of freedom: the level's blocks less one.  The effective sample size
 * is s2_0 / var_mean.  `converged` is 1 when a level passed with at least 16 blocks;
 * when no level passes (the series is too short for its correlation) the largest
 * level's variance is used, and is likely too small.
 *
 * Kaplan-Meier (Kaplan & Meier 1958, JASA 53, 457): lifetimes T_i observed (event 1)
 * or right-censored (event 0).  At each distinct event time t_j with d_j events among
 * n_j at risk (ties: events before censorings), S(t_j) = S(t_j-) (1 - d_j / n_j).
 * Restricted mean up to tau: RM = integral_0^tau S(t) dt; its variance (Greenwood form,
 * independent lifetimes) sum_j A_j^2 d_j / (n_j (n_j - d_j)), A_j = integral_{t_j}^tau S,
 * terms with n_j = d_j left out.  Median: the smallest t with S(t) <= 0.5 (NaN when S
 * stays above).
 */
#pragma once
#include <petscsys.h>
#include <stddef.h>

typedef struct {
  size_t n;        /* values */
  double mean;     /* of all n values */
  double var;      /* population variance of the values, s2_0 */
  double var_mean; /* variance of the mean at the chosen level */
  double se;       /* sqrt(var_mean) */
  double n_eff;    /* s2_0 / var_mean */
  int level;       /* chosen level: blocks of 2^level values */
  size_t blocks;   /* blocks at that level */
  double dof;      /* blocks - 1 */
  double rho;      /* the residual lag-1 correlation corrected for */
  int nlevels;     /* levels examined (n_k >= 2) */
  int converged;
} SbBlocking;

/* Blocking of x[n] (n >= 4; else *b has NaNs and converged 0). */
PetscErrorCode sb_blocking(const double *x, size_t n, SbBlocking *b);
/* The quantile p of Student's t with dof degrees of freedom (dof <= 0 or infinite:
 * the standard normal's; GSL). */
double sb_t_quantile(double p, double dof);

typedef struct {
  size_t n, events, censored;
  double tau;      /* restriction time of the restricted mean */
  double rmean;    /* restricted mean lifetime up to tau */
  double rmean_se; /* its standard error */
  double median;   /* NaN when S(t) stays above 0.5 */
  size_t nt;       /* points of the curve */
  double *t, *s;   /* the distinct event times and S just after each (nt) */
} SbKaplanMeier;

/* time[n] >= 0, event[n] 1 observed / 0 censored; tau <= 0 or NaN: the largest time.
 * The curve is allocated; free with sb_km_free. */
PetscErrorCode sb_km(const double *time, const int *event, size_t n, double tau, SbKaplanMeier *km);
void sb_km_free(SbKaplanMeier *km);
