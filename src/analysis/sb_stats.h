/* Statistics of a run's tracked quantities (paper 2.3): for each quantity X of
 * t_evap, x_s_imp, v_imp over the events i in its sampling window, N events,
 *   mu0 = (1/N) sum X_i                  (22)  the mean
 *   mu1 = (1/N) sum (X_i - mu0)^2        (23)  the population variance
 *   mu2 = (1/N) sum (X_i - mu0)^3        (24)  the un-normalised third central moment
 * and the standardised skewness mu2 / mu1^(3/2).  Percentiles p (0..100) interpolate
 * linearly between order statistics: with the sorted values x_(0..N-1) and
 * h = (N - 1) p / 100, P = x_(floor h) + (h - floor h)(x_(floor h + 1) - x_(floor h)).
 * A histogram has N equal bins from the window's minimum to its maximum (the last bin
 * closed; one value v alone gives the range [v - 0.5, v + 0.5]); or, with hist_fixed, the
 * fixed-bin histograms the run kept of its recorded windows (no event read).
 * Windows (an event is in [t0, t1] when t0 <= t <= t1; t is the impact time, or the
 * time dry of a dry-out): the one given, else the one the run recorded per quantity
 * (track.*_window), else every event.  When nothing asks for more than the moments of
 * the recorded windows and every file is complete, the moments come from the files'
 * streaming summaries (no event is read); otherwise from the events, in chunks.
 * Reads files only (no simulation).  Runs of several ranks are merged.
 */
/*
 * Uncertainty (o->uncertainty; docs/tracking.md "Standard errors"): the run's time is cut
 * into nbin = 2^d equal bins over the union of the windows; each bin holds, per quantity,
 * the sums over its events of the moments' influence functions
 *   psi0 = x - mu0,  psi1 = (x - mu0)^2 - mu1,  psi2 = (x - mu0)^3 - mu2 - 3 mu1 (x - mu0),
 * so that mu_k(estimated) - mu_k = (1/N) sum_i psi_k,i to first order.  The standard error
 * of mu_k is (nb / N) times the blocking standard error (sb_uncertainty.h) of the mean of
 * the nb bin sums inside the quantity's window; the effective sample size is
 * (sum psi_k^2 / N) / SE^2 (N when events are independent).  Any linear combination of
 * the nine moments gets its standard error the same way (sb_stats_linear_se), so the
 * moments' covariance, within and across quantities, is accounted for.
 * Censoring (t_evap): the films wetted inside the t_evap window [t0, t1] form a cohort:
 * the dry-outs with t_wet in the window (a film that dried by t1 is an observed lifetime,
 * one that dried later is right-censored at t1 - t_wet) and the films still wet at the
 * run's end with t_wet in the window (table open_films, censored at t1 - t_wet);
 * Kaplan-Meier of the cohort with its restricted mean (to the largest observed time) and
 * median.  Files without the open_films table (older spraybeds): the open films are found
 * from the recorded wetting impacts, which misses those whose wetting impact was not
 * recorded (track.record = windows, track.impact_stride > 1): the cohort is approximate.
 */
#pragma once
#include "analysis/sb_uncertainty.h"
#include "core/sb_json.h"
#include "track/sb_tracker.h"
#include <stdio.h>

#define SB_STATS_MAX_PCT 32

typedef struct {
  PetscBool window_set;
  double window[2]; /* s; -inf / +inf for open ends */
  int npct;
  double pct[SB_STATS_MAX_PCT]; /* 0..100 */
  int nbins;                    /* 0: no histogram */
  PetscBool hist_fixed;         /* the run's fixed-bin histograms instead (wins over nbins) */
  PetscBool from_events;        /* read the events even where the summaries would do */
  PetscBool uncertainty;        /* standard errors, censoring (reads the events) */
} SbStatsOptions;

typedef struct {
  double window[2];
  SbMoments m;
  double pct_value[SB_STATS_MAX_PCT];
  int nbins; /* 0 when no histogram */
  double lo, hi;
  uint64_t *count;
  uint64_t underflow, overflow; /* outside [lo, hi] (fixed bins) */
  PetscBool from_summary;
  /* uncertainty */
  PetscBool has_se;
  double se[3], n_eff[3]; /* of mu0, mu1, mu2 */
  int level[3];           /* blocks of 2^level bins */
  PetscBool converged[3];
  int b0, b1; /* the grid's bins [b0, b1) the window covers */
} SbQuantityStats;

typedef struct {
  char id[256]; /* run name: the directory's last component */
  int nfiles;
  PetscBool complete;
  long long impacts, dryouts; /* records of every time */
  SbQuantityStats q[SB_TRACK_NQ];
  /* uncertainty: the time grid and the influence sums, infl[q][k * nbin + b] */
  int nbin;
  double grid[2], bin_width; /* s */
  double *infl[SB_TRACK_NQ];
  /* censoring */
  PetscBool has_km;
  PetscBool open_known;         /* complete files: their open_films attribute */
  long long open_films;         /* films still wet at the run's end (attribute) */
  long long cohort, cohort_dry; /* films wetted in the t_evap window; dried by its end */
  /* the films open at the end came from the files' open_films table (exact), else (files
   * without it) from the recorded wetting impacts: exact only when every impact is
   * recorded (cohort_exact) */
  PetscBool cohort_table, cohort_exact;
  SbKaplanMeier km;
} SbRunStats;

void sb_stats_options_default(SbStatsOptions *o);
/* Parse "10,50,90" (user error naming `what` when malformed or outside 0..100). */
PetscErrorCode sb_stats_parse_percentiles(const char *text, const char *what, SbStatsOptions *o);
/* The statistics of run directory `rundir` (what `predict` calls). */
PetscErrorCode sb_stats_compute(const char *rundir, const SbStatsOptions *o, SbRunStats *s);
void sb_stats_free(SbRunStats *s);
/* The standard error of sum_q sum_k c[q][k] mu_k(q) (b: its blocking, may be NULL). */
PetscErrorCode sb_stats_linear_se(const SbRunStats *s, const double c[SB_TRACK_NQ][3], double *se,
                                  SbBlocking *b);
/* Feature "mu<k>_<q>" -> (q, k); 0 when the name is not a moment of a tracked quantity. */
int sb_stats_feature_moment(const char *name, int *q, int *k);
/* The run's sampling standard error of sum_j coef[j] feature_j (raw units) for the
 * features names[p], from the run's track files; *found 0 (se NaN) when the directory
 * has no track_0000.h5, a feature is not a moment, or a moment has too few events.
 * why (n chars) says which. */
PetscErrorCode sb_stats_run_sampling_se(const char *rundir, int p, const char *const *names,
                                        const double *coef, double *se, SbBlocking *b,
                                        PetscBool *found, char *why, size_t n);
/* The same, and window[2]: the union [t0, t1] of the sampling windows of the quantities
 * with a non-zero coefficient (s; NaN when not found).  The SE falls as 1/sqrt(t1 - t0)
 * while the windows grow (track windows of 0, or longer than the run). */
PetscErrorCode sb_stats_run_sampling_window(const char *rundir, int p, const char *const *names,
                                            const double *coef, double *se, SbBlocking *b,
                                            PetscBool *found, char *why, size_t n,
                                            double window[2]);
/* The run's resolved.cfg without its `seed` line (malloc'ed; NULL without the file): runs
 * with equal keys are runs of one case with different seeds. */
PetscErrorCode sb_stats_case_key(const char *dir, char **key);
/* Several runs of one case: per moment the mean over the k runs, the between-seed SD
 * and the root mean square of the runs' own SEs (printed by `stats`). */
void sb_stats_print_pooled(FILE *f, int k, const SbRunStats *const *runs);
/* Standard names and the unit of moment k (0..2) of quantity q ("s", "s2", "s3"; "1";
 * "m/s", "m2/s2", "m3/s3"). */
const char *sb_stats_moment_name(int k);
const char *sb_stats_moment_unit(SbTrackQuantity q, int k);

/* The feature table: "id" then n_<q>, mu0_<q>, mu1_<q>, mu2_<q> for q in t_evap,
 * x_s_imp, v_imp, then p<P>_<q> for the percentiles asked for.  NaN is written "nan". */
void sb_stats_csv_header(FILE *f, const SbStatsOptions *o);
void sb_stats_csv_row(FILE *f, const SbRunStats *s, const SbStatsOptions *o);
/* The members of one run's JSON object (the caller opens and closes it). */
void sb_stats_json(SbJson j, const SbRunStats *s, const SbStatsOptions *o);
/* A table for people. */
void sb_stats_print(FILE *f, const SbRunStats *s, const SbStatsOptions *o);
/* <rundir>/stats.csv: the header and one row, default windows, no percentiles. */
PetscErrorCode sb_stats_write_run_csv(const char *rundir);
