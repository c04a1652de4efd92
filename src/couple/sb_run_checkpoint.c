#define _XOPEN_SOURCE 700
#include "couple/sb_run_checkpoint.h"
#include "core/sb_error.h"
#include "core/sb_log.h"
#include "dem/sb_dem_mpi.h"
#include "dem/sb_dem_remap.h"
#include "grid/sb_grid.h"
#include "spray/sb_spray_checkpoint.h"
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static volatile sig_atomic_t sb_stop_signal;
static struct sigaction sb_old_int, sb_old_term, sb_old_usr1;
static int sb_agreed_signal;  /* the signal every rank acts on (after sb_run_control_due) */
static double sb_run_w0 = -1; /* wall clock at the start of the command (the wall-time limit) */

void sb_run_walltime_start(void) {
  if (sb_run_w0 < 0) sb_run_w0 = sb_wtime();
}

static void sb_on_signal(int sig) {
  sb_stop_signal = sig;
}

void sb_run_signals_catch(void) {
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = sb_on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sb_stop_signal = 0;
  sb_agreed_signal = 0;
  sigaction(SIGINT, &sa, &sb_old_int);
  sigaction(SIGTERM, &sa, &sb_old_term);
  sigaction(SIGUSR1, &sa, &sb_old_usr1);
}

void sb_run_signals_restore(void) {
  sigaction(SIGINT, &sb_old_int, NULL);
  sigaction(SIGTERM, &sb_old_term, NULL);
  sigaction(SIGUSR1, &sb_old_usr1, NULL);
}

int sb_run_signal(void) {
  return sb_agreed_signal ? sb_agreed_signal : (int)sb_stop_signal;
}

const char *sb_run_signal_name(int sig) {
  return sig == SIGINT            ? "SIGINT"
         : sig == SIGTERM         ? "SIGTERM"
         : sig == SIGUSR1         ? "SIGUSR1"
         : sig == SB_RUN_WALLTIME ? "the wall-time limit"
                                  : "a signal";
}

PetscErrorCode sb_run_control_setup(const SbSetup *s, const char *dir, double dt,
                                    SbRunControl *rc) {
  PetscFunctionBegin;
  memset(rc, 0, sizeof *rc);
  snprintf(rc->dir, sizeof rc->dir, "%s", dir);
  rc->dt = dt;
  rc->wall = s->time.checkpoint_wall;
  rc->keep = s->time.checkpoint_keep > 0 ? (int)s->time.checkpoint_keep : 2;
  rc->w_last = sb_wtime();
  rc->last = -1;
  rc->max_overlap = s->time.max_overlap;
  rc->max_cfl = s->time.max_cfl;
  rc->walltime = s->time.walltime;
  rc->spray_rate = s->gas.enabled && s->spray.n_active > 0 ? s->spray.rate : 0;
  PetscMPIInt size;
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  rc->serial = size == 1;
  rc->w_step = sb_wtime();
  sb_run_walltime_start();
  PetscFunctionReturn(0);
}

double sb_run_walltime_margin(const SbRunControl *rc) {
  /* twice the longest checkpoint so far (before the first: ten of the longest steps, at
   * least 1 s), three of the longest steps, and 1 s for the files written at the end */
  double ck = rc->ck_cost > 0 ? rc->ck_cost : PetscMax(1.0, 10 * rc->step_cost);
  return 2 * ck + 3 * rc->step_cost + 1.0;
}

PetscErrorCode sb_run_control_due(SbRunControl *rc, long long n, int *due) {
  PetscFunctionBegin;
  double now = sb_wtime();
  if (now - rc->w_step > rc->step_cost) rc->step_cost = now - rc->w_step;
  rc->w_step = now;
  /* what each rank saw (its signal; rank 0's clocks decide the wall-clock ones), agreed
   * over all ranks every step: they act on the same step */
  int rank = 0, loc[3] = {(int)sb_stop_signal, 0, 0}, all[3];
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  if (rank == 0) {
    loc[1] = rc->wall > 0 && now - rc->w_last >= rc->wall;
    loc[2] = rc->walltime > 0 && now - sb_run_w0 + sb_run_walltime_margin(rc) >= rc->walltime;
  }
  if (rc->serial)
    memcpy(all, loc, sizeof all);
  else
    PetscCallMPI(MPI_Allreduce(loc, all, 3, MPI_INT, MPI_MAX, PETSC_COMM_WORLD));
  *due = 0;
  if (all[0])
    sb_agreed_signal = all[0], *due = 2;
  else if (all[2])
    sb_agreed_signal = SB_RUN_WALLTIME, *due = 2;
  else if (all[1])
    *due = 1;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_run_checkpoint_begin(SbRunControl *rc, long long n, double t, SbCheckpoint *ck) {
  PetscFunctionBegin;
  rc->w_ck = sb_wtime();
  PetscCall(sb_checkpoint_open_write(rc->dir, n, ck));
  PetscErrorCode ierr = sb_checkpoint_write_long(*ck, "run/step", n);
  if (!ierr) ierr = sb_checkpoint_write_double(*ck, "run/time", t);
  if (ierr) sb_checkpoint_abandon(ck);
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_run_checkpoint_end(SbRunControl *rc, SbCheckpoint *ck) {
  PetscFunctionBegin;
  long long n = sb_checkpoint_step(*ck);
  PetscCall(sb_checkpoint_close(ck));
  PetscCall(sb_checkpoint_prune(rc->dir, rc->keep));
  rc->last = n;
  rc->w_last = sb_wtime();
  if (rc->w_last - rc->w_ck > rc->ck_cost) rc->ck_cost = rc->w_last - rc->w_ck;
  rc->w_step = rc->w_last; /* the checkpoint is not a step's cost */
  PetscFunctionReturn(0);
}

PetscErrorCode sb_run_checkpoint_open(const char *dir, SbCheckpoint *ck, long long *n, double *t) {
  PetscFunctionBegin;
  PetscCall(sb_checkpoint_open_latest(dir, ck));
  PetscCall(sb_checkpoint_read_long(*ck, "run/step", n));
  PetscCall(sb_checkpoint_read_double(*ck, "run/time", t));
  sb_info("restart from %s (step %lld, t = %g s)", sb_checkpoint_path(*ck), *n, *t);
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_run_monitors_resume_0(const char *path, double t, double dt, FILE **out);

PetscErrorCode sb_run_monitors_resume(const char *path, double t, double dt, FILE **out) {
  int rank;
  PetscFunctionBegin;
  *out = NULL;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  PetscErrorCode ierr = rank == 0 ? sb_run_monitors_resume_0(path, t, dt, out) : 0;
  PetscCall(sb_checkpoint_agree(PETSC_COMM_WORLD, ierr));
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_run_monitors_resume_0(const char *path, double t, double dt, FILE **out) {
  PetscFunctionBegin;
  FILE *f = fopen(path, "r");
  SB_USER_CHECK(f, "cannot read %s to continue it; a restart needs the run's monitors.csv", path);
  char *text = NULL;
  size_t len = 0;
  FILE *m = open_memstream(&text, &len);
  PetscCheck(m, PETSC_COMM_SELF, PETSC_ERR_MEM, "open_memstream failed");
  char *line = NULL;
  size_t cap = 0;
  ssize_t nl;
  int first = 1;
  while ((nl = getline(&line, &cap, f)) > 0) {
    /* the header, then the rows up to the checkpoint's time */
    if (!first && strtod(line, NULL) > t + 0.5 * dt) break;
    if (line[nl - 1] != '\n') break; /* a row cut short by the interruption */
    fwrite(line, 1, (size_t)nl, m);
    first = 0;
  }
  free(line);
  fclose(f);
  fclose(m);
  f = fopen(path, "w");
  if (f) {
    fwrite(text, 1, len, f);
    fflush(f);
  }
  free(text);
  SB_USER_CHECK(f, "cannot write %s", path);
  *out = f;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_run_monitors_create(const char *path, FILE **f) {
  int rank, bad = 0;
  PetscFunctionBegin;
  *f = NULL;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  if (rank == 0) {
    *f = fopen(path, "w");
    bad = !*f;
  }
  PetscCallMPI(MPI_Bcast(&bad, 1, MPI_INT, 0, PETSC_COMM_WORLD));
  PetscCheck(!bad, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot write %s", path);
  PetscFunctionReturn(0);
}

/* The deepest contact of this rank's owned parcels (with halo copies and walls), as a
 * fraction of the smaller diameter; `who` names it: ids, contact point, normal approach
 * speed (a scan of the contact list). */
static double sb_run_worst_contact(SbDem dem, char *who, size_t len) {
  SbParticles *p = sb_dem_particles(dem);
  SbDemState st;
  sb_dem_state_view(dem, &st);
  /* pairs of the list (halo copies included), then walls */
  double worst = -1, at[3] = {0}, vn = 0;
  long long a = -1, b = -1;
  int wall = -1;
  const int nall = p->n_owned + p->n_halo;
  for (int i = 0; i < st.list_n && i < p->n_owned; i++) {
    for (int q = st.nb_start[i]; q < st.nb_start[i + 1]; q++) {
      int j = st.nb_j[q];
      if (j >= nall) continue;
      double d[3], d2 = 0;
      for (int k = 0; k < 3; k++)
        d[k] = p->x[3 * j + k] - p->x[3 * i + k], d2 += d[k] * d[k];
      double r = sqrt(d2), ov = p->radius[i] + p->radius[j] - r;
      double rel = ov / (2 * PetscMin(p->radius[i], p->radius[j]));
      if (rel <= worst || !(r > 0)) continue;
      worst = rel, a = p->id[i], b = p->id[j], wall = -1, vn = 0;
      for (int k = 0; k < 3; k++) {
        at[k] = p->x[3 * i + k] + d[k] * p->radius[i] / r;
        vn -= (p->v[3 * j + k] - p->v[3 * i + k]) * d[k] / r; /* > 0: approaching */
      }
    }
    for (int w = 0; w < sb_dem_n_walls(dem); w++) {
      double dir[3];
      double dist = sb_dem_wall_distance(sb_dem_wall(dem, w), &p->x[3 * i], dir);
      double rel = (p->radius[i] - dist) / (2 * p->radius[i]);
      if (rel <= worst) continue;
      worst = rel, a = p->id[i], b = -1, wall = w, vn = 0;
      for (int k = 0; k < 3; k++)
        at[k] = p->x[3 * i + k] + dist * dir[k], vn += p->v[3 * i + k] * dir[k];
    }
  }
  if (a < 0)
    snprintf(who, len, "a particle");
  else if (wall >= 0)
    snprintf(who, len,
             "particle %lld and wall %d (contact at x = %.4g, %.4g, %.4g m; speed towards the wall "
             "%.3g m/s)",
             a, wall, at[0], at[1], at[2], vn);
  else
    snprintf(who, len,
             "particles %lld and %lld (contact at x = %.4g, %.4g, %.4g m; approach speed "
             "%.3g m/s)",
             a, b, at[0], at[1], at[2], vn);
  return worst;
}

/* On several ranks: `who` of the rank with the largest v, on every rank. */
static PetscErrorCode sb_run_guard_name(const SbRunControl *rc, double v, char *who) {
  struct {
    double v;
    int rank;
  } mine = {v, 0}, top;
  PetscFunctionBegin;
  if (rc->serial) PetscFunctionReturn(0);
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &mine.rank));
  PetscCallMPI(MPI_Allreduce(&mine, &top, 1, MPI_DOUBLE_INT, MPI_MAXLOC, PETSC_COMM_WORLD));
  PetscCallMPI(MPI_Bcast(who, SB_RUN_WHO_MAX, MPI_CHAR, top.rank, PETSC_COMM_WORLD));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_run_guard_dem(const SbRunControl *rc, SbDem dem, long long n) {
  SbParticles *p = sb_dem_particles(dem);
  SbDemState st;
  char who[SB_RUN_WHO_MAX] = "a particle";
  PetscFunctionBegin;
  double sum = 0;
  for (int i = 0; i < 3 * p->n_owned; i++)
    sum += p->x[i] + p->v[i];
  sb_dem_state_view(dem, &st);
  /* one reduction on several ranks: a non-finite particle anywhere, the deepest overlap */
  double loc[2] = {isfinite(sum) ? 0.0 : 1.0, st.max_overlap_rel}, all[2] = {loc[0], loc[1]};
  if (!rc->serial) PetscCallMPI(MPI_Allreduce(loc, all, 2, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD));
  const double dt = sb_dem_params(dem)->dt, ray = dt / sb_dem_rayleigh_dt(dem),
               t = sb_dem_time(dem);
  if (all[0] > 0) {
    for (int i = 0, found = 0; i < p->n_owned && loc[0] > 0 && !found; i++)
      for (int k = 0; k < 3 && !found; k++)
        if ((found = !isfinite(p->x[3 * i + k]) || !isfinite(p->v[3 * i + k])))
          snprintf(who, sizeof who, "particle %lld has a non-finite %s", (long long)p->id[i],
                   isfinite(p->x[3 * i + k]) ? "velocity" : "position");
    PetscCall(sb_run_guard_name(rc, loc[0], who));
    SB_USER_ERROR("step %lld (t = %g s): %s; the integration is unstable: dem.timestep = %g s is "
                  "%.2f of the Rayleigh step, reduce it",
                  n, t, who, dt, ray);
  }
  if (all[1] <= rc->max_overlap) PetscFunctionReturn(0);
  PetscCall(sb_run_guard_name(rc, sb_run_worst_contact(dem, who, sizeof who), who));
  SB_USER_ERROR("step %lld (t = %g s): %s overlap by %.3g of the diameter, above "
                "time.max_overlap = %g; the contacts are too soft for the impacts or "
                "dem.timestep = %g s (%.2f of the Rayleigh step) is too long: reduce it",
                n, t, who, all[1], rc->max_overlap, dt, ray);
}

PetscErrorCode sb_run_guard_gas(const SbRunControl *rc, SbGas gas, long long n) {
  SbGasBadCell bad;
  PetscFunctionBegin;
  PetscCall(sb_gas_check_finite(gas, &bad));
  SB_USER_CHECK(!bad.bad,
                "step %lld (t = %g s): the gas %s is not finite in cell (%" PetscInt_FMT
                ", %" PetscInt_FMT ", %" PetscInt_FMT
                "); the gas step is unstable: reduce gas.timestep (now %g s)",
                n, n * rc->dt, bad.field, bad.cell[0], bad.cell[1], bad.cell[2], rc->dt);
  double cfl = sb_gas_last_cfl(gas);
  SB_USER_CHECK(cfl <= rc->max_cfl || rc->spray_rate <= 0,
                "step %lld (t = %g s): the gas' outflow Courant number is %.3g, above "
                "time.max_cfl = %g: the spray (spray.rate = %g g/min) evaporates into the gas and "
                "its vapour and heat drive the outflow; reduce spray.rate or gas.timestep (now "
                "%g s), or the nozzle air and gas.flow_rate",
                n, n * rc->dt, cfl, rc->max_cfl, rc->spray_rate * 6e4, rc->dt);
  SB_USER_CHECK(cfl <= rc->max_cfl,
                "step %lld (t = %g s): the gas' outflow Courant number is %.3g, above "
                "time.max_cfl = %g: reduce gas.timestep (now %g s) or the gas velocities "
                "(nozzle air, gas.flow_rate)",
                n, n * rc->dt, cfl, rc->max_cfl, rc->dt);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_run_checkpoint_check_end(SbCheckpoint ck, const char *dir, long long n,
                                           long long total, double dt) {
  PetscFunctionBegin;
  SB_USER_CHECK(n < total,
                "the run in %s is finished: its checkpoint %s is at t = %g s, time.end = %g s; "
                "to continue it, raise the end: spraybed run --restart %s --set time.end=\"T s\"",
                dir, sb_checkpoint_path(ck), n * dt, total * dt, dir);
  PetscFunctionReturn(0);
}

/* ---- a checkpoint of another rank count (docs/checkpoint.md) ---------------------- */

PetscBool sb_run_checkpoint_other_ranks(SbCheckpoint ck) {
  PetscMPIInt size = 1;
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  return sb_checkpoint_ranks(ck) != size ? PETSC_TRUE : PETSC_FALSE;
}

PetscErrorCode sb_run_checkpoint_remap_dem(SbCheckpoint ck, const SbSetup *s, SbDem dem,
                                           SbDemMpi *mp) {
  PetscMPIInt rank, size;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  const int N = sb_checkpoint_ranks(ck);
  sb_info("checkpoint %s was written on %d rank%s, this run has %d: the parcels, gas cells, "
          "droplets and track files are redistributed; the run continues with the same state "
          "but not bit for bit (docs/checkpoint.md)",
          sb_checkpoint_path(ck), N, N == 1 ? "" : "s", (int)size);
  /* this rank reads the parts w = rank, rank + size, ...; the migration of the
   * decomposition then takes every parcel, with its pair history by id, to its owner */
  int *parts, np = 0;
  PetscCall(PetscMalloc1(N / size + 1, &parts));
  for (int w = rank; w < N; w += size)
    parts[np++] = w;
  if (*mp) PetscCall(sb_dem_mpi_destroy(mp));
  PetscErrorCode ierr = sb_dem_checkpoint_read_parts(dem, ck, parts, np);
  PetscCall(PetscFree(parts));
  PetscCall(sb_checkpoint_agree(PETSC_COMM_WORLD, ierr));
  if (size == 1) {
    PetscCall(sb_dem_remap_serial(dem));
    PetscFunctionReturn(0);
  }
  /* the case's decomposition (the gas grid's, or -dem_processors), the entries held
   * disjointly: they move to their owners now */
  SbGrid grid;
  PetscCall(sb_grid_create(PETSC_COMM_WORLD, &s->apparatus, s->gas.cell_size, &grid));
  ierr = sb_dem_mpi_create_da(dem, grid->da, grid->origin, grid->h, 0, mp);
  PetscCall(sb_grid_destroy(&grid));
  PetscCall(ierr);
  PetscCall(sb_dem_mpi_distribute(*mp));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_run_checkpoint_remap_coupled(SbCheckpoint ck, SbCouple cpl, SbSpray spray,
                                               SbParticleSnapshot snap, SbGasSnapshot gsnap) {
  PetscMPIInt rank;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  /* the coupling's totals are sums over all ranks, the same in every part: rank 0's */
  PetscCall(sb_checkpoint_agree(PETSC_COMM_WORLD, sb_couple_checkpoint_read(cpl, ck)));
  PetscCall(
      sb_checkpoint_agree(PETSC_COMM_WORLD, sb_gas_checkpoint_read_parts(sb_couple_gas(cpl), ck)));
  /* the snapshot series is rank 0's */
  PetscErrorCode ierr = 0;
  if (rank == 0) ierr = sb_snapshot_particles_checkpoint_read(snap, ck, "snapshots/particles");
  if (rank == 0 && !ierr) ierr = sb_snapshot_gas_checkpoint_read(gsnap, ck, "snapshots/gas");
  PetscCall(sb_checkpoint_agree(PETSC_COMM_WORLD, ierr));
  if (spray)
    PetscCall(sb_checkpoint_agree(PETSC_COMM_WORLD, sb_spray_checkpoint_read_parts(spray, ck)));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_run_checkpoint_snapshots(SbCheckpoint ck, SbParticleSnapshot snap) {
  PetscMPIInt rank;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  PetscErrorCode ierr = 0;
  if (!sb_run_checkpoint_other_ranks(ck) || rank == 0)
    ierr = sb_snapshot_particles_checkpoint_read(snap, ck, "snapshots/particles");
  PetscCall(sb_checkpoint_agree(PETSC_COMM_WORLD, ierr));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_run_checkpoint_tracker(const SbTrackerSetup *ts, SbCheckpoint ck, SbTracker *tr) {
  PetscMPIInt rank;
  PetscFunctionBegin;
  if (!sb_run_checkpoint_other_ranks(ck)) {
    PetscCall(sb_tracker_resume(ts, ck, tr));
    PetscFunctionReturn(0);
  }
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  /* the track files there are before any rank adds one: rank 0 counts them */
  int nfiles = 0;
  if (rank == 0) {
    char path[PETSC_MAX_PATH_LEN + 32];
    for (;; nfiles++) {
      snprintf(path, sizeof path, "%s/track_%04d.h5", ts->rundir, nfiles);
      if (access(path, F_OK)) break;
    }
  }
  PetscCallMPI(MPI_Bcast(&nfiles, 1, MPI_INT, 0, PETSC_COMM_WORLD));
  PetscCall(sb_checkpoint_agree(PETSC_COMM_WORLD, sb_tracker_resume_parts(ts, ck, nfiles, tr)));
  PetscFunctionReturn(0);
}
