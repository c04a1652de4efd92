/* Exact streaming moments and fixed-bin histograms of a tracked quantity.
 *
 * The accumulator holds n, the mean, M2 = sum (x - mean)^2 and M3 = sum (x - mean)^3.
 * Two accumulators A and B merge by the pairwise update of Pebay (2008), with
 * n = nA + nB and d = meanB - meanA:
 *   mean = meanA + d nB / n
 *   M2   = M2A + M2B + d^2 nA nB / n
 *   M3   = M3A + M3B + d^3 nA nB (nA - nB) / n^2 + 3 d (nA M2B - nB M2A) / n
 * and one value is the merge with {1, x, 0, 0}.  Merging is associative and commutative
 * up to rounding, so ranks, files and chunks can be combined in any order.  Adding
 * values goes through a block of SB_MOMENTS_BLOCK values merged into the total, a
 * pairwise scheme whose rounding grows like log n rather than n.
 * The paper's statistics (22)-(24) are population (1/N) moments:
 *   mu0 = mean, mu1 = M2 / n, mu2 = M3 / n;  standardised skewness mu2 / mu1^(3/2).
 * Empty accumulators give NaN; a zero variance gives a NaN skewness.
 */
#pragma once
#include <math.h>
#include <stdint.h>

/* Neumaier's compensated sum: s[0] the running sum, s[1] its compensation (the sum is
 * s[0] + s[1]); for the tracker's mass totals and the run checks that compare them. */
static inline void sb_moments_neumaier(double s[2], double x) {
  double t = s[0] + x;
  if (fabs(s[0]) >= fabs(x))
    s[1] += (s[0] - t) + x;
  else
    s[1] += (x - t) + s[0];
  s[0] = t;
}

typedef struct {
  double n, mean, m2, m3; /* n is a count kept as a double (exact up to 2^53) */
  double min, max;        /* +inf / -inf when empty */
} SbMoments;

/* A streaming accumulator: the running total and the current block. */
#define SB_MOMENTS_BLOCK 256
typedef struct {
  SbMoments total, block;
} SbMomentsStream;

void sb_moments_init(SbMoments *m);
/* Add one value (sequential Welford/Pebay update). */
void sb_moments_add(SbMoments *m, double x);
/* a <- a merged with b (Pebay's pairwise formulas above). */
void sb_moments_merge(SbMoments *a, const SbMoments *b);
double sb_moments_mu0(const SbMoments *m);
double sb_moments_mu1(const SbMoments *m);
double sb_moments_mu2(const SbMoments *m);
double sb_moments_skewness(const SbMoments *m);

void sb_moments_stream_init(SbMomentsStream *s);
void sb_moments_stream_add(SbMomentsStream *s, double x);
/* The moments of everything added so far (total merged with the open block). */
SbMoments sb_moments_stream_get(const SbMomentsStream *s);

/* Fixed bins: nbins equal bins over [lo, hi]; x < lo counts as underflow, x > hi as
 * overflow (x == hi goes to the last bin), NaN is ignored. */
typedef struct {
  int nbins;
  double lo, hi;
  uint64_t *count; /* nbins */
  uint64_t underflow, overflow;
} SbHistogram;

/* Returns 0 on success, -1 when out of memory or nbins < 1 or hi <= lo. */
int sb_histogram_init(SbHistogram *h, int nbins, double lo, double hi);
void sb_histogram_free(SbHistogram *h);
void sb_histogram_add(SbHistogram *h, double x);
/* Bin index of x: -1 underflow, nbins overflow. */
int sb_histogram_bin(const SbHistogram *h, double x);
/* a <- a + b; returns -1 when the bins differ. */
int sb_histogram_merge(SbHistogram *a, const SbHistogram *b);
