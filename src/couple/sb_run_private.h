/* The state of one run (sb_run.h) and the parts its driver (sb_run.c) calls: the DEM's
 * (sb_run_dem.c) and the coupled run's (sb_run_coupled.c).  Every handle starts NULL and
 * sb_run_teardown destroys those that are set, so any part may fail half way. */
#pragma once
#include "core/sb_events.h"
#include "core/sb_log.h"
#include "couple/sb_average.h"
#include "couple/sb_run.h"
#include "couple/sb_run_checkpoint.h"
#include "couple/sb_run_dem.h"
#include "io/sb_snapshot_gas.h"
#include "spray/sb_spray.h"
#include <stdio.h>

/* The gas snapshot (ParaView): pressure, temperature, vapour, density, void fraction, the
 * cell-centred velocity and the cell types (io/sb_snapshot_gas.h). */
typedef struct {
  SbGasSnapshot snap;
  DM dm3;
  Vec sc[5], u;
  int typed; /* the cell types given to the writer */
} SbGasOut;

typedef struct {
  const SbSetup *s;
  const char *dir;
  char monitors[PETSC_MAX_PATH_LEN + 16]; /* dir/monitors.csv */
  double dt, w0;                          /* the step; the wall clock at the start */
  long long sub, n0; /* DEM sub-steps of a coupled step; the step a restart starts from */
  int rank, size;
  SbRunSchedule sch;
  SbRunControl rc;
  /* built (NULL: not yet, or not in this run: grid, gas, cpl, spray, tracker are coupled) */
  SbGrid grid;
  SbGas gas;
  SbDem dem;
  SbDemMpi mp;
  SbCouple cpl;
  SbSpray spray;
  SbTracker tracker;
  SbParticleSnapshot snap;
  SbGasOut gout;
  SbAverage avg;   /* the time averages (coupled) */
  SbCheckpoint ck; /* the checkpoint a restart reads */
  FILE *mon;       /* monitors.csv on rank 0 */
  SbProgress pg;
  int signals, nsnap;  /* signals caught (sb_run_signals_catch); particle snapshots so far */
  double t_after;      /* wall s of the spray's after-step (coupling time) */
  double ev0[SB_EV_N]; /* the events at the start of the loop (timings.json) */
} SbRun;

/* The DEM-only run's parts (sb_run_dem.c) and the coupled run's (sb_run_coupled.c): build;
 * the header of monitors.csv and a row; a fresh DEM run's first forces; the spray and its
 * tracker (resumed from ck); a coupled step; the gas snapshots; balance.json; the end. */
PetscErrorCode sb_run_dem_setup(SbRun *r);
void sb_run_dem_monitor_header(FILE *f);
PetscErrorCode sb_run_dem_monitor(SbRun *r, SbRunResult *res);
PetscErrorCode sb_run_dem_begin(SbRun *r);
PetscErrorCode sb_run_dem_finish(SbRun *r, SbRunResult *res);
PetscErrorCode sb_run_coupled_setup(SbRun *r);
void sb_run_coupled_monitor_header(SbRun *r, FILE *f);
PetscErrorCode sb_run_coupled_monitor(SbRun *r, SbRunResult *res);
PetscErrorCode sb_run_coupled_spray(SbRun *r, SbCheckpoint ck);
PetscErrorCode sb_run_coupled_step(SbRun *r, long long n);
PetscErrorCode sb_gas_out_create(SbGrid grid, const char *dir, SbGasOut *o);
PetscErrorCode sb_gas_out_write(SbGasOut *o, SbGas gas, double t);
PetscErrorCode sb_gas_out_destroy(SbGasOut *o);
PetscErrorCode sb_run_write_balance(SbSpray spray, const char *dir, double t);
PetscErrorCode sb_run_coupled_finish(SbRun *r, SbRunResult *res);
