/* The gas mid-plane of a run for `spraybed report` (paper Fig. 10), read back from the
 * gas snapshots of the coupled run with io/'s reader (src/io/sb_snapshot_gas.h):
 * DIR/gas_<k>.h5 holds the cell fields "/temperature" (K), "/vapour_mass_fraction"
 * (kg/kg), "/pressure_rel_outlet" (Pa), "/velocity" (m/s, 3 components) and "/cell_type"
 * as datasets [n2][n1][n0] (x fastest; velocity [..][3]); its root attributes give the
 * grid (cells, low corner, cell edge) and the snapshot's time.
 *
 * Layer: the cells whose centre is nearest z = 0 (the apparatus mid-plane); when z = 0
 * is a face between two layers (an even number of cells across), the mean of the two.
 * Cells: only gas cells are drawn.  A snapshot with a dataset "/cell_type" (fluid or
 * inlet: sb_snapshot_cell_is_gas) says which; otherwise a cell is a gas cell when its pressure or
 * velocity is non-zero in some snapshot of the run: the pressure of a solid cell is
 * held at exactly 0 and its faces are walls (src/gas/sb_gas.c), and the top row (the
 * outlet row above the domain, sb_grid.h) is never drawn.
 * Mean: the arithmetic mean over the snapshots whose time lies in the window (all when
 * none is given), i.e. a time average for snapshots at equal intervals
 * (time.snapshot_interval).  The gas solver's own running average (sb_gas_get_average)
 * is not written to the snapshots, so it is not used.
 */
#pragma once
#include <math.h>
#include <stddef.h>

/* 1 when time t lies in window w ([t0, t1], s; an end may be infinite) or w is NULL.  The
 * ends are widened by 1e-9 of their size: a snapshot time n dt that rounding put a few
 * ulps past "5 s" still belongs to --window 4.5:5. */
static inline int sb_report_in_window(double t, const double *w) {
  if (!w) return 1;
  double a = isfinite(w[0]) ? fabs(w[0]) : 0, b = isfinite(w[1]) ? fabs(w[1]) : 0;
  double eps = 1e-9 * (a > b ? a : b);
  return t >= w[0] - eps && t <= w[1] + eps;
}

typedef struct {
  int nx, ny;       /* cells of the drawn rectangle (the bounding box of the gas cells) */
  double extent[4]; /* x0, x1, y0, y1 (m): its outer cell edges */
  double h;         /* cell edge (m) */
  int nlayer;       /* 1, or 2 (z = 0 on a face) */
  double z[2];      /* the layers' centres (m) */
  double *T, *Y;    /* nx*ny, x fastest: mean temperature (K) and vapour mass fraction
                       (kg/kg); NAN outside the gas */
  int nsnap;        /* snapshots averaged */
  double t0, t1;    /* their first and last time (s) */
  int nfiles;       /* gas snapshot files of the run (gas_*.h5) */
} SbGasMidplane;

/* 0 on success; -1 with the reason in why (m->nfiles is set in both cases).  window:
 * NULL or [t0, t1] (s). */
int sb_report_gas_midplane(const char *dir, const double *window, SbGasMidplane *m, char *why,
                           size_t nwhy);
void sb_report_gas_midplane_free(SbGasMidplane *m);
