/* One run of a case, DEM-only (gas.enabled = false) or coupled CFD-DEM: build, restore,
 * loop, finish (docs/architecture.md, "The run").
 *   build    the DEM (sb_run_dem_build) and, coupled, the grid of gas.cell_size with the
 *            nozzle shafts solid, the gas, the coupling (sb_exchange.h), with active nozzles
 *            the spray and its tracker; on several ranks the decomposition;
 *   restore  with `restart`, the latest checkpoint of dir (same case): monitors.csv and the
 *            snapshot series go on where it left them;
 *   loop     a step (DEM-only: one of dem.timestep; coupled: one of gas.timestep with
 *            gas.timestep / dem.timestep DEM sub-steps, then the films) and its guards,
 *            then the periodic actions of the schedule below;
 *   finish   the final files and the checks of the whole run.
 * On an error every part built so far is destroyed: a refused run leaks nothing.
 * Files in dir: monitors.csv (DEM-only: kinetic energy, contacts, overlaps, bed height;
 * coupled: sb_monitor.h and the spray's columns), particles_<k>.h5 + particles.xmf;
 * coupled also gas_<k>.h5 + gas.xmf, timings.json (wall s per step in DEM, coupling and
 * gas) and with a spray balance.json and the track files (checked at the end: the
 * recorded impacts account for the deposited water and solids); DEM-only
 * particles_final.csv.  Checkpoints, signals and guards: sb_run_checkpoint.h.
 */
#pragma once
#include "couple/sb_monitor.h"
#include "couple/sb_setup.h"

/* The periodic actions, one schedule for every run.  Each is due after step n when its
 * interval in steps divides n, after step 0 of a fresh run when it starts the series, and
 * after the last step when it ends it.  An interval of t seconds is round(t / dt) steps
 * and at least one: an interval below the step means every step. */
typedef enum {
  SB_RUN_MONITOR,    /* a row of monitors.csv: time.monitor_interval; start, end */
  SB_RUN_SNAPSHOT,   /* time.snapshot_interval (0: the final state only); start if > 0, end */
  SB_RUN_CHECKPOINT, /* time.checkpoint_interval (0: none); end */
  SB_RUN_CONTROL,    /* every step: signals, time.checkpoint_wall, time.walltime (ranks agree) */
  SB_RUN_PROGRESS,   /* every step (printed at most every 0.2 s on a terminal, else 10 s) */
  SB_RUN_NACTIONS
} SbRunAction;

typedef struct {
  const char *key; /* where the interval comes from */
  long long every; /* steps, 0: never between the start and the end */
  PetscBool start, end;
} SbRunEvery;

typedef struct {
  long long total; /* steps of the run: round(time.end / dt) */
  SbRunEvery a[SB_RUN_NACTIONS];
} SbRunSchedule;

/* The schedule of a run of steps of dt seconds, from the time.* keys. */
void sb_run_schedule_make(const SbTimeOptions *t, double dt, SbRunSchedule *sch);
/* Whether action a is due after step n (0: the start of a fresh run). */
PetscBool sb_run_schedule_due(const SbRunSchedule *sch, SbRunAction a, long long n);

typedef struct {
  long long parcels, steps; /* steps: DEM steps (DEM-only) or coupled steps */
  long long steps_run;      /* steps of this process (fewer after a restart) */
  long long cells;          /* gas cells, 0: DEM-only */
  double t_end;             /* s simulated */
  double wall;              /* s */
  int snapshots;
  int interrupted;       /* the signal that stopped the run (a checkpoint was written), 0: none */
  long long checkpoint;  /* step of the last checkpoint written, -1: none */
  long long list_builds; /* DEM-only; the bed height (m, twice the mean parcel height), */
  double bed_height;     /* the statistics at the end */
  SbDemStats dem;
  double t_dem, t_couple, t_gas; /* coupled: wall s in the three parts (this process; the
                                    coupling includes the spray's sources, films, deposits) */
  SbCoupleMonitor last;          /* coupled: the last row of monitors.csv */
} SbRunResult;

PetscErrorCode sb_run(const SbSetup *s, const char *dir, PetscBool restart, SbRunResult *res);
