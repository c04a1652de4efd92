/* Run control of the run driver (sb_run.h): checkpoints on their schedule and on signals,
 * the restart's bookkeeping, and the guards.
 *
 * Checkpoints (io/sb_checkpoint.h, docs/checkpoint.md) are written after step n when
 *   n is a multiple of time.checkpoint_interval / dt (simulated time),
 *   time.checkpoint_wall seconds of wall clock passed since the last one,
 *   SIGINT or SIGTERM arrived (then the run stops: "interrupted"), or the run ends;
 * the newest time.checkpoint_keep are kept.  Writing a checkpoint changes nothing in the
 * run: a run restarted from any of them continues bit for bit as the uninterrupted run.
 * Guards, checked after every step: a non-finite particle position or velocity, a
 * particle overlap above time.max_overlap of the diameter, a non-finite gas field, the
 * gas' outflow Courant number above time.max_cfl; each stops the run with a one-line
 * user error naming the step, the particle or cell and the likely cause; the
 * checkpoints written so far stay.  On several ranks every rank writes its own part
 * (io/sb_checkpoint.h); a signal caught by any rank, and rank 0's wall clock, are agreed
 * over all ranks after every step (one small MPI_Allreduce), so all act on the same step.
 * SIGINT, SIGTERM and SIGUSR1 (which mpirun forwards) stop the run with a checkpoint, and
 * so does time.walltime (run --walltime) before the limit, with a margin from the measured
 * cost of a checkpoint and of a step.
 */
#pragma once
#include "couple/sb_setup.h"
#include "dem/sb_dem.h"
#include "gas/sb_gas.h"
#include "couple/sb_exchange.h"
#include "dem/sb_dem_mpi.h"
#include "io/sb_checkpoint.h"
#include "io/sb_snapshot_gas.h"
#include "io/sb_snapshot_particles.h"
#include "spray/sb_spray.h"
#include "track/sb_tracker.h"
#include <stdio.h>

typedef struct {
  char dir[PETSC_MAX_PATH_LEN];
  double wall; /* s of wall clock between checkpoints, 0: none */
  int keep;
  double w_last;  /* wall clock of the last checkpoint (or the start) */
  long long last; /* step of the last checkpoint, -1: none */
  double dt;
  double max_overlap, max_cfl;
  int serial;               /* one rank: no agreement needed */
  double walltime;          /* s of wall clock for the command (0: none) */
  double spray_rate;        /* kg/s of an active spray (the Courant guard names it), 0: none */
  double w_step, step_cost; /* wall clock of the last step's end; the longest step so far */
  double w_ck, ck_cost;     /* start of the checkpoint being written; the longest so far */
} SbRunControl;

/* The "signal" of a run stopped by its wall-time limit (sb_run_signal, sb_run_signal_name). */
#define SB_RUN_WALLTIME 1000

PetscErrorCode sb_run_control_setup(const SbSetup *s, const char *dir, double dt, SbRunControl *rc);
/* Why a checkpoint is due after step n besides the schedule of time.checkpoint_interval
 * (sb_run.h): 0 none, 1 time.checkpoint_wall, 2 a signal or the wall-time limit (then the
 * run stops).  Collective: the same on every rank. */
PetscErrorCode sb_run_control_due(SbRunControl *rc, long long n, int *due);
/* The margin kept before the wall-time limit, s. */
double sb_run_walltime_margin(const SbRunControl *rc);
/* Start the wall clock of the wall-time limit (the first call counts). */
void sb_run_walltime_start(void);
/* Open checkpoint n (run/step, run/time written) and, after the modules wrote theirs,
 * commit it and drop the old ones. */
PetscErrorCode sb_run_checkpoint_begin(SbRunControl *rc, long long n, double t, SbCheckpoint *ck);
PetscErrorCode sb_run_checkpoint_end(SbRunControl *rc, SbCheckpoint *ck);
/* The latest complete checkpoint of dir, its step and time. */
PetscErrorCode sb_run_checkpoint_open(const char *dir, SbCheckpoint *ck, long long *n, double *t);

/* A checkpoint of another rank count (docs/checkpoint.md, "Another rank count"): the
 * state is redistributed, the run continues with the same state, not bit for bit.
 * Whether ck was written on another rank count than run now. */
PetscBool sb_run_checkpoint_other_ranks(SbCheckpoint ck);
/* The DEM: this rank reads the parts rank, rank + size, ...; on several ranks *mp is made
 * anew (the case's decomposition) and the parcels move to their owners with their pair
 * history by id; on one rank the lists are rebuilt.  Before the spray is created (it
 * keeps *mp).  Collective. */
PetscErrorCode sb_run_checkpoint_remap_dem(SbCheckpoint ck, const SbSetup *s, SbDem dem,
                                           SbDemMpi *mp);
/* The coupling (rank 0's totals), the gas (each rank its box from the writers), the
 * snapshot series (rank 0) and the spray (droplets by owner, totals onto rank 0), after
 * sb_run_checkpoint_remap_dem.  Collective. */
PetscErrorCode sb_run_checkpoint_remap_coupled(SbCheckpoint ck, SbCouple cpl, SbSpray spray,
                                               SbParticleSnapshot snap, SbGasSnapshot gsnap);
/* The particle snapshot series of a restart (on another rank count: rank 0's). */
PetscErrorCode sb_run_checkpoint_snapshots(SbCheckpoint ck, SbParticleSnapshot snap);
/* The tracker of a restart: sb_tracker_resume, or on another rank count
 * sb_tracker_resume_parts.  Collective. */
PetscErrorCode sb_run_checkpoint_tracker(const SbTrackerSetup *ts, SbCheckpoint ck, SbTracker *tr);

/* A user error when checkpoint step n is the end of the run (total steps): a restart of a
 * finished run names time.end. */
PetscErrorCode sb_run_checkpoint_check_end(SbCheckpoint ck, const char *dir, long long n,
                                           long long total, double dt);

/* monitors.csv opened for writing by rank 0 (*f NULL on the others); a failure to open it
 * stops every rank.  Collective. */
PetscErrorCode sb_run_monitors_create(const char *path, FILE **f);
/* monitors.csv of a restart: drop the rows after time t (+ half a step), open to append. */
PetscErrorCode sb_run_monitors_resume(const char *path, double t, double dt, FILE **f);

/* SIGINT/SIGTERM/SIGUSR1 set a flag (sb_run_signal: the signal every rank agreed on, or
 * SB_RUN_WALLTIME; 0 none) instead of ending the process; restore puts the previous
 * handlers back. */
void sb_run_signals_catch(void);
void sb_run_signals_restore(void);
int sb_run_signal(void);
const char *sb_run_signal_name(int sig);

/* Guards after step n (user errors): on several ranks every rank together, the message
 * naming the particle or the deepest contact (ids, contact point, approach speed). */
PetscErrorCode sb_run_guard_dem(const SbRunControl *rc, SbDem dem, long long n);
#define SB_RUN_WHO_MAX 200
PetscErrorCode sb_run_guard_gas(const SbRunControl *rc, SbGas gas, long long n);
