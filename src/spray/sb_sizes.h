/* Droplet diameters of a nozzle: the number distribution q0 that belongs to the
 * Rosin-Rammler MASS distribution Q3(d) = 1 - exp(-ln 2 (d/d50)^n),
 *   q0(d) ∝ q3(d) / d^3,
 * truncated to [Q3^-1(0.005), Q3^-1(0.995)] (q0 is not normalisable at d -> 0 for
 * n <= 3) and tabulated on SB_SIZE_POINTS log-spaced diameters; a draw inverts the
 * cumulative table (linear in ln d).  Parcels of N droplets drawn this way carry a mass
 * distributed as the truncated Q3, whose mass median is d50.  Pure functions.
 */
#pragma once

#define SB_SIZE_POINTS 512

typedef struct {
  double d[SB_SIZE_POINTS];   /* m */
  double cdf[SB_SIZE_POINTS]; /* number fraction below d */
} SbSizeTable;

void sb_spray_sizes_init(SbSizeTable *t, double d50, double n);
/* The diameter at number fraction u in [0, 1). */
double sb_spray_sizes_draw(const SbSizeTable *t, double u);
