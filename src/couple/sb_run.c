#include "core/sb_error.h"
#include "couple/sb_run_private.h"
#include "dem/sb_dem_mpi.h"
#include "io/sb_snapshot_particles.h"
#include "spray/sb_spray_checkpoint.h"
#include <math.h>
#include <string.h>

static long long sb_run_steps(double t, double dt) {
  if (!(t > 0)) return 0;
  long long n = llround(t / dt);
  return n < 1 ? 1 : n;
}

void sb_run_schedule_make(const SbTimeOptions *t, double dt, SbRunSchedule *sch) {
  const long long snap = sb_run_steps(t->snapshot_interval, dt);
  const PetscBool T = PETSC_TRUE, F = PETSC_FALSE;
  *sch = (SbRunSchedule){
      .total = llround(t->end / dt),
      .a = {
          [SB_RUN_MONITOR] = {"time.monitor_interval", sb_run_steps(t->monitor_interval, dt), T, T},
          [SB_RUN_SNAPSHOT] = {"time.snapshot_interval", snap, snap > 0 ? T : F, T},
          [SB_RUN_CHECKPOINT] = {"time.checkpoint_interval",
                                 sb_run_steps(t->checkpoint_interval, dt), F, T},
          [SB_RUN_CONTROL] = {"every step", 1, F, F},
          [SB_RUN_PROGRESS] = {"every step", 1, F, F}}};
}

PetscBool sb_run_schedule_due(const SbRunSchedule *sch, SbRunAction a, long long n) {
  const SbRunEvery *e = &sch->a[a];
  if (n == 0) return e->start;
  return (e->every > 0 && n % e->every == 0) || (e->end && n == sch->total) ? PETSC_TRUE
                                                                            : PETSC_FALSE;
}

static PetscBool due(const SbRun *r, SbRunAction a, long long n) {
  return sb_run_schedule_due(&r->sch, a, n);
}

/* The snapshots at time t (the step count times the step): particles, coupled the gas. */
static PetscErrorCode sb_run_snapshot(SbRun *r, double t) {
  PetscFunctionBegin;
  PetscCall(sb_run_dem_snapshot(r->snap, r->dem, t, &r->nsnap));
  if (r->cpl) PetscCall(sb_gas_out_write(&r->gout, r->gas, t));
  PetscFunctionReturn(0);
}

/* Every module's state into checkpoint ck (docs/checkpoint.md lists the datasets). */
static PetscErrorCode sb_run_checkpoint_fill(SbRun *r, SbCheckpoint ck) {
  PetscFunctionBegin;
  PetscCall(sb_dem_checkpoint_write(r->dem, ck));
  if (r->mp) PetscCall(sb_dem_mpi_checkpoint_write(r->mp, ck));
  if (r->cpl) PetscCall(sb_couple_checkpoint_write(r->cpl, ck));
  if (r->gas) PetscCall(sb_gas_checkpoint_write(r->gas, ck));
  PetscCall(sb_snapshot_particles_checkpoint_write(r->snap, ck, "snapshots/particles"));
  if (r->gas) PetscCall(sb_snapshot_gas_checkpoint_write(r->gout.snap, ck, "snapshots/gas"));
  if (r->spray) PetscCall(sb_spray_checkpoint_write(r->spray, ck));
  if (r->tracker) PetscCall(sb_tracker_checkpoint_write(r->tracker, ck));
  PetscFunctionReturn(0);
}

/* The checkpoint after step n; with a spray also balance.json (the balances so far). */
static PetscErrorCode sb_run_checkpoint(SbRun *r, long long n) {
  SbCheckpoint ck;
  PetscFunctionBegin;
  PetscCall(sb_run_checkpoint_begin(&r->rc, n, r->cpl ? n * r->dt : sb_dem_time(r->dem), &ck));
  PetscErrorCode ierr = sb_run_checkpoint_fill(r, ck);
  ierr = sb_checkpoint_agree(PETSC_COMM_WORLD, ierr); /* a rank that failed fails them all */
  if (ierr) sb_checkpoint_abandon(&ck);               /* no .tmp left, no open file at exit */
  PetscCall(ierr);
  if (r->spray) PetscCall(sb_run_write_balance(r->spray, r->dir, n * r->dt));
  PetscCall(sb_run_checkpoint_end(&r->rc, &ck));
  if (r->avg) PetscCall(sb_average_write(r->avg, n * r->dt)); /* average.h5 */
  PetscFunctionReturn(0);
}

/* The state of checkpoint ck into the freshly built run (the DEM first: the coupling
 * recomputes the void fraction from its particles, then the gas takes its own; the
 * tracker was resumed with the spray). */
static PetscErrorCode sb_run_restore(SbRun *r, SbCheckpoint ck) {
  PetscFunctionBegin;
  /* the DEM-only run's decomposition starts here (the coupled one's when it was built),
   * then the checkpoint's parcels replace the inserted ones */
  if (r->mp && !r->cpl) PetscCall(sb_dem_mpi_distribute(r->mp));
  PetscCall(sb_dem_checkpoint_read(r->dem, ck));
  if (r->mp) PetscCall(sb_dem_mpi_checkpoint_read(r->mp, ck));
  if (r->cpl) PetscCall(sb_couple_checkpoint_read(r->cpl, ck));
  if (r->gas) PetscCall(sb_gas_checkpoint_read(r->gas, ck));
  PetscCall(sb_snapshot_particles_checkpoint_read(r->snap, ck, "snapshots/particles"));
  if (r->gas) PetscCall(sb_snapshot_gas_checkpoint_read(r->gout.snap, ck, "snapshots/gas"));
  if (r->spray) PetscCall(sb_spray_checkpoint_read(r->spray, ck));
  PetscFunctionReturn(0);
}

/* The rest of a checkpoint written on another rank count, after
 * sb_run_checkpoint_remap_dem (docs/checkpoint.md, "Another rank count"). */
static PetscErrorCode sb_run_remap(SbRun *r, SbCheckpoint ck) {
  PetscFunctionBegin;
  if (r->cpl)
    PetscCall(sb_run_checkpoint_remap_coupled(ck, r->cpl, r->spray, r->snap, r->gout.snap));
  else
    PetscCall(sb_run_checkpoint_snapshots(ck, r->snap));
  PetscFunctionReturn(0);
}

/* A restart: the latest checkpoint's state, monitors.csv cut to its time.  A fresh run:
 * the header of monitors.csv and what is due at step 0. */
static PetscErrorCode sb_run_start(SbRun *r, PetscBool restart, SbRunResult *res) {
  PetscFunctionBegin;
  if (restart) {
    double t_ck;
    PetscCall(sb_run_checkpoint_open(r->dir, &r->ck, &r->n0, &t_ck));
    /* written on another rank count: the state is redistributed, the parcels first (the
     * spray takes the decomposition it makes) */
    PetscBool other = sb_run_checkpoint_other_ranks(r->ck);
    PetscCall(sb_run_checkpoint_check_end(r->ck, r->dir, r->n0, r->sch.total, r->dt));
    if (other) PetscCall(sb_run_checkpoint_remap_dem(r->ck, r->s, r->dem, &r->mp));
    if (r->cpl) PetscCall(sb_run_coupled_spray(r, r->ck));
    PetscCall(other ? sb_run_remap(r, r->ck) : sb_run_restore(r, r->ck));
    PetscCall(sb_checkpoint_close(&r->ck));
    PetscCall(sb_run_monitors_resume(r->monitors, t_ck, r->dt, &r->mon));
    r->nsnap = sb_snapshot_particles_count(r->snap); /* rank 0 keeps the series */
    PetscCallMPI(MPI_Bcast(&r->nsnap, 1, MPI_INT, 0, PETSC_COMM_WORLD));
    r->rc.last = r->n0;
    PetscFunctionReturn(0);
  }
  if (r->cpl) PetscCall(sb_run_coupled_spray(r, NULL));
  PetscCall(sb_run_monitors_create(r->monitors, &r->mon));
  if (r->mon && r->cpl) sb_run_coupled_monitor_header(r, r->mon);
  if (r->mon && !r->cpl) sb_run_dem_monitor_header(r->mon);
  if (!r->cpl) PetscCall(sb_run_dem_begin(r));
  if (due(r, SB_RUN_MONITOR, 0))
    PetscCall((r->cpl ? sb_run_coupled_monitor : sb_run_dem_monitor)(r, res));
  if (due(r, SB_RUN_SNAPSHOT, 0)) PetscCall(sb_run_snapshot(r, 0));
  PetscFunctionReturn(0);
}

/* One step after the other: the step and its guards (a user error naming the step), then
 * what the schedule says is due.  The guards, a signal and the wall-time limit act after
 * the step they concern (several ranks agree on them: two small reductions a step). */
static PetscErrorCode sb_run_loop(SbRun *r, SbRunResult *res) {
  const long long total = r->sch.total;
  PetscFunctionBegin;
  PetscCall(sb_progress_create(r->cpl ? "cfd-dem" : "dem", total * r->dt, "s simulated", &r->pg));
  sb_run_signals_catch();
  r->signals = 1;
  if (r->cpl) {
    PetscCall(sb_events_start()); /* timings.json's phases */
    sb_events_snapshot(r->ev0);
  }
  for (long long n = r->n0 + 1; n <= total; n++) {
    PetscCall(r->cpl ? sb_run_coupled_step(r, n) : sb_dem_run(r->dem, 1));
    PetscCall(sb_run_guard_dem(&r->rc, r->dem, n));
    if (r->gas) PetscCall(sb_run_guard_gas(&r->rc, r->gas, n));
    /* a module's own work after each step goes into the step (e.g. the time averages:
     * sb_run_coupled_step) */
    if (due(r, SB_RUN_MONITOR, n))
      PetscCall((r->cpl ? sb_run_coupled_monitor : sb_run_dem_monitor)(r, res));
    if (due(r, SB_RUN_SNAPSHOT, n)) PetscCall(sb_run_snapshot(r, n * r->dt));
    int ctl = 0; /* 1: a wall-clock checkpoint, 2: a signal or the wall-time limit: stop */
    if (due(r, SB_RUN_CONTROL, n)) PetscCall(sb_run_control_due(&r->rc, n, &ctl));
    if (ctl || due(r, SB_RUN_CHECKPOINT, n)) PetscCall(sb_run_checkpoint(r, n));
    if (due(r, SB_RUN_PROGRESS, n)) PetscCall(sb_progress_update(r->pg, n * r->dt));
    if (ctl == 2 && n < total) { /* a signal after the last step: the run is finished */
      res->interrupted = sb_run_signal();
      break;
    }
  }
  sb_run_signals_restore();
  r->signals = 0;
  PetscCall(sb_progress_destroy(&r->pg));
  PetscFunctionReturn(0);
}

/* What is built, destroyed in reverse; NULL handles are skipped. */
static PetscErrorCode sb_run_teardown(SbRun *r) {
  PetscFunctionBegin;
  if (r->signals) sb_run_signals_restore();
  if (r->mon) fclose(r->mon);
  if (r->ck) sb_checkpoint_abandon(&r->ck);
  PetscCall(sb_progress_destroy(&r->pg));
  PetscCall(sb_tracker_destroy(&r->tracker));
  PetscCall(sb_average_destroy(&r->avg));
  PetscCall(sb_gas_out_destroy(&r->gout));
  PetscCall(sb_spray_destroy(&r->spray));
  PetscCall(sb_snapshot_particles_destroy(&r->snap));
  PetscCall(sb_couple_destroy(&r->cpl));
  PetscCall(sb_dem_mpi_destroy(&r->mp));
  PetscCall(sb_dem_destroy(&r->dem));
  PetscCall(sb_gas_destroy(&r->gas));
  PetscCall(sb_grid_destroy(&r->grid));
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_run_all(SbRun *r, PetscBool restart, SbRunResult *res) {
  const SbSetup *s = r->s;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &r->rank));
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &r->size));
  snprintf(r->monitors, sizeof r->monitors, "%s/monitors.csv", r->dir);
  /* build */
  PetscCall(s->gas.enabled ? sb_run_coupled_setup(r) : sb_run_dem_setup(r));
  sb_run_schedule_make(&s->time, r->dt, &r->sch);
  PetscCall(sb_run_control_setup(s, r->dir, r->dt, &r->rc));
  PetscCall(sb_snapshot_particles_create(PETSC_COMM_WORLD, r->dir, "particles", &r->snap));
  if (r->gas) PetscCall(sb_gas_out_create(r->grid, r->dir, &r->gout));
  /* restore, loop, finish */
  PetscCall(sb_run_start(r, restart, res));
  /* time averages (couple/sb_average.h): the window's state is the gas' (checkpointed) */
  if (r->cpl) PetscCall(sb_average_create(r->cpl, r->dir, s->time.average_from, r->n0, &r->avg));
  PetscCall(sb_run_loop(r, res));
  res->checkpoint = r->rc.last;
  /* the series' count (continued by a restart); several ranks: rank 0 keeps the series,
   * all count */
  res->snapshots = r->mp ? r->nsnap : sb_snapshot_particles_count(r->snap);
  res->wall = sb_wtime() - r->w0;
  PetscCall(r->cpl ? sb_run_coupled_finish(r, res) : sb_run_dem_finish(r, res));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_run(const SbSetup *s, const char *dir, PetscBool restart, SbRunResult *res) {
  SbRun r = {.s = s, .dir = dir, .w0 = sb_wtime()}; /* every handle NULL */
  PetscFunctionBegin;
  memset(res, 0, sizeof *res);
  PetscErrorCode ierr = sb_run_all(&r, restart, res);
  PetscErrorCode ierr_down = sb_run_teardown(&r); /* on every path, the error's too */
  PetscCall(ierr);
  PetscCall(ierr_down);
  PetscFunctionReturn(0);
}
