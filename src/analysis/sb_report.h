/* `spraybed report`: figures of runs, fits and predictions, and an index.html.
 *
 * From run directories (one series per run, named by the directory):
 *   temperature     mean particle temperature over time, from monitors.csv (Fig. 8, 12)
 *   surface-water   mean surface water per parcel over time, from monitors.csv (Fig. 8, 12)
 *   dist-<q>        the distribution of tracked quantity q (t_evap, x_s_imp, v_imp) as a
 *                   probability density over the run's recorded window: a histogram of
 *                   `nbins` equal bins, count / (N bin width) at the bin centres
 *                   (Fig. 15-17)
 *   moments         mu0, mu1, mu2 of each quantity, (22)-(24), one bar per run (Fig. 15)
 *   profiles        time-averaged particle surface water and temperature along the
 *                   apparatus length (x), from particle snapshots (Fig. 13)
 *   gas-midplane    the mean gas temperature and vapour mass fraction of the cell layer at
 *                   z = 0 over the gas snapshots in the window, colour maps over x and y
 *                   (Fig. 10; analysis/sb_report_gas.h), one row of two panels per run,
 *                   the numbers also in OUT/gas-midplane.csv
 * From a model and a table (Fig. 18, 19): parity-<k>, the measured target against the
 * model's prediction for every row (features and target from the table), and the median
 * of each id's replicates, with the model's 95 % prediction interval as error bars on the
 * medians (models with a covariance).
 *   t_evap-survival  beside each other: the Kaplan-Meier survival of the films wetted in
 *                   the t_evap window (the films still wet at the end right-censored) and
 *                   the survival 1 - F of the recorded dry-outs' t_evap alone (the paper's
 *                   distribution, biased to short lifetimes), one line per run
 * With a model (--model): interval-<run>, one figure per run (and per group of runs of one
 * case, pooled over seeds) of the half-widths of the 95 % interval's parts as `predict`
 * gives them: model, sampling (the run's own), seeds, combined.
 * Every figure without a colour map writes its points to OUT/<figure>.csv
 * (panel,series,x,y,ylo,yhi), its "data" in figures.json.
 *
 * Columns of monitors.csv are found by name, case-insensitively, the unit in brackets:
 * time: a name starting with "time" or equal to "t"; temperature: T_p, T_p_mean,
 * particle_temperature, or a name with "particle" and "temperature"; surface water:
 * M_s, M_s_mean, m_surface, m_surface_mean, surface_water, or a name with "water" or
 * "liquid" and with "surface", "parcel" or "particle".  K is drawn in degC, kg in ug.
 * Profiles: DIR/particles_*.h5 (src/io/sb_snapshot_particles.h: position n x 3, and
 * temperature, m_surface of n), the snapshots whose time (the file's attribute) lies in
 * the window (default: every one after t = 0, the start-up left out), 40 slices of x
 * between the smallest and largest particle x; the mean of the particles in each slice
 * over those snapshots.  Gas: DIR/gas_*.h5 (src/io/sb_snapshot_gas.h), timed by their
 * attributes, the same window.  index.html also holds each run's key case parameters
 * (DIR/resolved.cfg), a table of the tracked statistics and an explanation of them.
 * A figure a run cannot give is listed as missing with the reason (in index.html and in
 * figures.json), never dropped silently.  Reads files only.
 */
#pragma once
#include <petscsys.h>

typedef struct {
  int nrun;
  const char *const *runs;
  int nfit; /* parity plots: model file and table, pairwise */
  const char *const *fit_model;
  const char *const *fit_table;
  const char *id_col; /* id column of the tables (default "id") */
  int nbins;          /* histogram bins (default 40) */
  const char *model;  /* --model: the runs' predictions and their interval's parts (NULL: none) */
  int window_set;     /* simulated-time window [t0, t1] (s) for the tracked quantities and */
  double window[2];   /* the snapshots; default: the run's windows, every snapshot after
                       * t = 0 */
} SbReportInput;

/* Writes OUT/<figure>.svg, OUT/<figure>.png, OUT/index.html and OUT/figures.json
 * ({"figures": [{name, title, svg, png, [data,] series: [...]}], "missing": [{figure, run,
 * reason}]}; data: a CSV file of the figure's numbers); OUT must exist. */
PetscErrorCode sb_report_make(const SbReportInput *in, const char *out);
