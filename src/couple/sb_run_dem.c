#include "couple/sb_run_dem.h"
#include "core/sb_error.h"
#include "core/sb_log.h"
#include "couple/sb_run_checkpoint.h"
#include "couple/sb_walls_build.h"
#include "dem/sb_dem_mpi.h"
#include "grid/sb_grid.h"
#include "io/sb_snapshot_particles.h"
#include "spray/sb_spray.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

PetscErrorCode sb_run_dem_build(const SbSetup *s, SbDem *dem) {
  PetscFunctionBegin;
  SbDemParams par = sb_dem_params_from_options(&s->dem);
  PetscCall(sb_dem_create(&par, dem));
  SbWallsGeometry g = {.apparatus = &s->apparatus, .spray = &s->spray};
  PetscCall(sb_walls_build(&g, *dem));
  long long n = sb_bed_parcel_count(&s->bed);
  SB_USER_CHECK(n < 2000000000LL,
                "bed.mass gives %lld parcels, more than one process holds; "
                "raise bed.coarse_graining",
                n);
  double lo[3], hi[3];
  sb_apparatus_bounds(&s->apparatus, lo, hi);
  SbDemInsert ins = {.n = n,
                     .radius = 0.5 * sb_bed_parcel_diameter(&s->bed),
                     .density = s->bed.particle_density,
                     .gap = 0.05,
                     .speed = s->dem.agitation,
                     .seed = (uint64_t)s->seed,
                     .inside = sb_walls_inside,
                     .ctx = &g};
  for (int k = 0; k < 3; k++) {
    ins.lo[k] = lo[k];
    ins.hi[k] = hi[k];
  }
  PetscCall(sb_dem_insert(*dem, &ins));
  SbParticles *p = sb_dem_particles(*dem);
  PetscCall(sb_spray_fields_register(p)); /* dry films: every run's snapshots alike */
  for (int i = 0; i < p->n_owned; i++)
    p->temperature[i] = s->bed.initial_temperature;
  PetscFunctionReturn(0);
}

double sb_run_dem_bed_height(SbDem dem) {
  SbParticles *p = sb_dem_particles(dem);
  double sum = 0;
  for (int i = 0; i < p->n_owned; i++)
    sum += p->x[3 * i + 1];
  return p->n_owned ? 2 * sum / p->n_owned : 0;
}

/* On several ranks: the DEM decomposed as the gas grid of the case would be (or as
 * -dem_processors says); every rank inserts the same bed and keeps its own parcels. */
static PetscErrorCode decompose(const SbSetup *s, SbDem dem, SbDemMpi *mp) {
  int size;
  SbGrid grid = NULL;
  PetscFunctionBegin;
  *mp = NULL;
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  if (size == 1) PetscFunctionReturn(0);
  PetscCall(sb_grid_create(PETSC_COMM_WORLD, &s->apparatus, s->gas.cell_size, &grid));
  PetscCall(sb_dem_mpi_create_da(dem, grid->da, grid->origin, grid->h, 1, mp));
  PetscCall(sb_grid_destroy(&grid));
  PetscFunctionReturn(0);
}

/* Every parcel (gathered on rank 0 and sorted by id on several ranks; rank 0 alone writes). */
typedef struct {
  SbDemGathered g;
  int gathered;
} SbRunView;

static PetscErrorCode view_get(SbDem dem, SbDemMpi mp, SbRunView *w) {
  PetscFunctionBegin;
  memset(w, 0, sizeof *w);
  if (mp) {
    PetscCall(sb_dem_mpi_gather(mp, &w->g));
    w->gathered = 1;
    PetscFunctionReturn(0);
  }
  sb_dem_gathered_view(sb_dem_particles(dem), &w->g);
  PetscFunctionReturn(0);
}

static void view_free(SbRunView *w) {
  if (w->gathered) sb_dem_gathered_free(&w->g);
}

PetscErrorCode sb_run_dem_snapshot(SbParticleSnapshot snap, SbDem dem, SbDemMpi mp, double t,
                                   int *count) {
  SbRunView w;
  int rank;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  PetscCall(view_get(dem, mp, &w));
  if (rank == 0) {
    SbParticleScalar sc[SB_FIELD_MAX]; /* the store's fields registered for snapshots */
    for (int k = 0; k < w.g.nscalar; k++)
      sc[k] = (SbParticleScalar){w.g.scalar[k].name, w.g.scalar[k].v, w.g.scalar[k].unit,
                                 w.g.scalar[k].description};
    SbParticleFrame fr = {.n = w.g.n,
                          .x = w.g.x,
                          .v = w.g.v,
                          .omega = w.g.omega,
                          .radius = w.g.radius,
                          .id = w.g.id,
                          .nscalar = w.g.nscalar,
                          .scalar = sc};
    PetscErrorCode err = sb_snapshot_particles_write(snap, t, &fr);
    if (err) view_free(&w);
    PetscCall(err);
  }
  view_free(&w);
  (*count)++;
  PetscFunctionReturn(0);
}

/* The final state as plain CSV (id, position, radius, velocity) for quick analysis. */
static PetscErrorCode write_final_csv(SbDem dem, SbDemMpi mp, const char *path) {
  SbRunView w;
  int rank, bad = 0;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  PetscCall(view_get(dem, mp, &w));
  if (rank == 0) {
    const SbDemGathered *g = &w.g;
    FILE *f = fopen(path, "w");
    if (f) {
      fprintf(f, "id [-],x [m],y [m],z [m],radius [m],vx [m/s],vy [m/s],vz [m/s]\n");
      for (int i = 0; i < g->n; i++)
        fprintf(f, "%lld,%.9g,%.9g,%.9g,%.9g,%.6g,%.6g,%.6g\n", (long long)g->id[i], g->x[3 * i],
                g->x[3 * i + 1], g->x[3 * i + 2], g->radius[i], g->v[3 * i], g->v[3 * i + 1],
                g->v[3 * i + 2]);
      bad = ferror(f);
      bad |= fclose(f);
    } else
      bad = 2;
  }
  view_free(&w);
  PetscCheck(bad != 2, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot write %s", path);
  PetscCheck(!bad, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot write %s (disk full?)", path);
  PetscFunctionReturn(0);
}

/* Monitors over all ranks: statistics, bed height, parcel count. */
static PetscErrorCode run_stats(SbDem dem, SbDemMpi mp, SbDemStats *st, double *bed_height,
                                long long *parcels) {
  PetscFunctionBegin;
  if (!mp) {
    sb_dem_stats(dem, st);
    *bed_height = sb_run_dem_bed_height(dem);
    *parcels = sb_dem_particles(dem)->n_owned;
    PetscFunctionReturn(0);
  }
  SbParticles *p = sb_dem_particles(dem);
  double sum = 0, all;
  for (int i = 0; i < p->n_owned; i++)
    sum += p->x[3 * i + 1];
  PetscCall(sb_dem_mpi_stats(mp, st));
  PetscCall(sb_dem_mpi_count(mp, parcels));
  PetscCallMPI(MPI_Allreduce(&sum, &all, 1, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD));
  *bed_height = *parcels ? 2 * all / *parcels : 0;
  PetscFunctionReturn(0);
}

static PetscErrorCode monitor_row(FILE *f, SbDem dem, SbDemMpi mp) {
  SbDemStats st;
  double hb;
  long long np;
  PetscFunctionBegin;
  PetscCall(run_stats(dem, mp, &st, &hb, &np));
  if (f) {
    fprintf(f, "%.9g,%.9g,%d,%d,%.9g,%.9g,%.9g,%.9g,%lld\n", sb_dem_time(dem), st.kinetic,
            st.contacts, st.wall_contacts, st.max_overlap, st.max_overlap_rel, st.mean_overlap_rel,
            hb, sb_dem_list_builds(dem));
    fflush(f);
  }
  PetscFunctionReturn(0);
}

/* Checkpoint after step n: the DEM and the snapshot series (sb_run_checkpoint.h). */
static PetscErrorCode dem_checkpoint(SbRunControl *rc, SbDem dem, SbDemMpi mp,
                                     SbParticleSnapshot snap, long long n) {
  SbCheckpoint ck;
  PetscFunctionBegin;
  PetscCall(sb_run_checkpoint_begin(rc, n, sb_dem_time(dem), &ck));
  PetscErrorCode ierr = sb_dem_checkpoint_write(dem, ck);
  if (!ierr && mp) ierr = sb_dem_mpi_checkpoint_write(mp, ck);
  if (!ierr) ierr = sb_snapshot_particles_checkpoint_write(snap, ck, "snapshots/particles");
  ierr = sb_checkpoint_agree(PETSC_COMM_WORLD, ierr);
  if (ierr) sb_checkpoint_abandon(&ck); /* no .tmp left, no open file at exit */
  PetscCall(ierr);
  PetscCall(sb_run_checkpoint_end(rc, &ck));
  PetscFunctionReturn(0);
}

/* The guards of sb_run_guard_dem on several ranks, after a stretch of steps: a particle
 * with a non-finite position or velocity, or an overlap above time.max_overlap, on any
 * rank stops every rank with the same one-line error (said once, by rank 0). */
static PetscErrorCode guard_ranks(const SbRunControl *rc, SbDem dem, long long n) {
  SbParticles *p = sb_dem_particles(dem);
  SbDemState st;
  PetscFunctionBegin;
  double sum = 0;
  for (int i = 0; i < 3 * p->n_owned; i++)
    sum += p->x[i] + p->v[i];
  sb_dem_state_view(dem, &st);
  double loc[2] = {isfinite(sum) ? 0.0 : 1.0, st.max_overlap_rel}, all[2];
  PetscCallMPI(MPI_Allreduce(loc, all, 2, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD));
  SB_USER_CHECK(all[0] == 0,
                "step %lld (t = %g s): a particle has a non-finite position or velocity; the "
                "integration is unstable: dem.timestep = %g s is %.2f of the Rayleigh step, "
                "reduce it",
                n, sb_dem_time(dem), sb_dem_params(dem)->dt,
                sb_dem_params(dem)->dt / sb_dem_rayleigh_dt(dem));
  if (all[1] <= rc->max_overlap) PetscFunctionReturn(0);
  /* the rank holding the deepest contact names it to every rank */
  char who[SB_RUN_WHO_MAX];
  struct {
    double v;
    int rank;
  } mine, top;
  mine.v = sb_run_worst_contact(dem, who, sizeof who);
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &mine.rank));
  PetscCallMPI(MPI_Allreduce(&mine, &top, 1, MPI_DOUBLE_INT, MPI_MAXLOC, PETSC_COMM_WORLD));
  PetscCallMPI(MPI_Bcast(who, sizeof who, MPI_CHAR, top.rank, PETSC_COMM_WORLD));
  SB_USER_CHECK(all[1] <= rc->max_overlap,
                "step %lld (t = %g s): %s overlap by %.3g of the diameter, above "
                "time.max_overlap = %g; the contacts are too soft for the impacts or "
                "dem.timestep = %g s (%.2f of the Rayleigh step) is too long: reduce it",
                n, sb_dem_time(dem), who, all[1], rc->max_overlap, sb_dem_params(dem)->dt,
                sb_dem_params(dem)->dt / sb_dem_rayleigh_dt(dem));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_run_dem_guard(const SbRunControl *rc, SbDem dem, SbDemMpi mp, long long n) {
  PetscFunctionBegin;
  PetscCall(mp ? guard_ranks(rc, dem, n) : sb_run_guard_dem(rc, dem, n));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_run_dem(const SbSetup *s, const char *dir, PetscBool restart,
                          SbRunDemResult *res) {
  SbDem dem = NULL;
  SbDemMpi mp = NULL;
  SbParticleSnapshot snap = NULL;
  SbProgress pg = NULL;
  SbRunControl rc;
  FILE *mon = NULL;
  char path[4200];
  int rank, size, nsnap = 0;
  PetscFunctionBegin;
  double w0 = sb_wtime();
  memset(res, 0, sizeof *res);
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  PetscCall(sb_run_dem_build(s, &dem));
  double dt = s->dem.timestep, t_end = s->time.end;
  double dt_r = sb_dem_rayleigh_dt(dem);
  sb_info("DEM only: %d parcels of %.3g mm, dt %g s (%.2f of the Rayleigh step), %d walls, "
          "%d rank(s)",
          sb_dem_particles(dem)->n_owned, 1e3 * sb_bed_parcel_diameter(&s->bed), dt, dt / dt_r,
          sb_dem_n_walls(dem), size);
  PetscCall(sb_run_control_setup(s, dir, dt, &rc));
  PetscCall(decompose(s, dem, &mp));
  snprintf(path, sizeof path, "%s/monitors.csv", dir);
  PetscCall(sb_snapshot_particles_create(dir, "particles", &snap));
  long long total = llround(t_end / dt);
  long long every_mon = s->time.monitor_interval > 0 ? llround(s->time.monitor_interval / dt) : 0;
  long long every_snap =
      s->time.snapshot_interval > 0 ? llround(s->time.snapshot_interval / dt) : 0;
  if (every_mon < 1) every_mon = total > 0 ? total : 1;
  long long done = 0;
  if (restart) {
    SbCheckpoint ck;
    double t_ck;
    PetscCall(sb_run_checkpoint_open(dir, &ck, &done, &t_ck));
    PetscBool other = sb_run_checkpoint_other_ranks(ck); /* then redistributed */
    PetscCall(sb_run_checkpoint_check_end(ck, dir, done, total, dt));
    if (mp && !other) PetscCall(sb_dem_mpi_distribute(mp)); /* then replaced by the checkpoint's */
    if (other) PetscCall(sb_run_checkpoint_remap_dem(ck, s, dem, &mp));
    if (!other) PetscCall(sb_dem_checkpoint_read(dem, ck));
    if (mp && !other) PetscCall(sb_dem_mpi_checkpoint_read(mp, ck));
    PetscCall(sb_run_checkpoint_snapshots(ck, snap));
    PetscCall(sb_checkpoint_close(&ck));
    PetscCall(sb_run_monitors_resume(path, t_ck, dt, &mon));
    nsnap = sb_snapshot_particles_count(snap); /* rank 0 keeps the series */
    PetscCallMPI(MPI_Bcast(&nsnap, 1, MPI_INT, 0, PETSC_COMM_WORLD));
    rc.last = done;
  } else {
    PetscCall(sb_run_monitors_create(path, &mon));
    if (mon)
      fprintf(mon, "time [s],kinetic_energy [J],contacts [-],wall_contacts [-],max_overlap [m],"
                   "max_overlap_ratio [-],mean_overlap_ratio [-],bed_height [m],list_builds [-]\n");
    PetscCall(sb_dem_run(dem, 0));
    if (mp) {
      SbParticles *p = sb_dem_particles(dem);
      int mn, mx, no = p->n_owned;
      long long all;
      PetscCallMPI(MPI_Allreduce(&no, &mn, 1, MPI_INT, MPI_MIN, PETSC_COMM_WORLD));
      PetscCallMPI(MPI_Allreduce(&no, &mx, 1, MPI_INT, MPI_MAX, PETSC_COMM_WORLD));
      PetscCall(sb_dem_mpi_count(mp, &all));
      sb_info("decomposed over %d ranks: %d to %d parcels per rank", size, mn, mx);
      /* the gas grid's boxes may cut the tall domain above a settled bed (docs/parallel.md) */
      if (mx > 1.5 * (double)all / size)
        sb_warn("the busiest rank holds %d of %lld parcels (%.0f %% of the mean): the DEM runs "
                "at its pace; cut across the bed with --petsc \"-dem_processors MX,MY,MZ\" "
                "(docs/parallel.md)",
                mx, all, 100.0 * mx * size / (double)all);
    }
    PetscCall(monitor_row(mon, dem, mp));
    if (every_snap > 0) PetscCall(sb_run_dem_snapshot(snap, dem, mp, done * dt, &nsnap));
  }
  PetscCall(sb_progress_create("dem", t_end, "s simulated", &pg));
  sb_run_signals_catch();
  /* One step at a time: the guards, a signal and the wall-time limit act after the step
   * they concern (on several ranks each step already synchronises the halos; the guards
   * and the signal add two small reductions). */
  PetscErrorCode ierr = 0;
  while (!ierr && done < total) {
    long long next = done + 1;
    ierr = sb_dem_run(dem, next - done);
    if (ierr) break;
    done = next;
    ierr = sb_run_dem_guard(&rc, dem, mp, done);
    if (ierr) break;
    if (done % every_mon == 0 || done == total) ierr = monitor_row(mon, dem, mp);
    if (!ierr && every_snap > 0 && done % every_snap == 0)
      ierr = sb_run_dem_snapshot(snap, dem, mp, done * dt, &nsnap);
    if (!ierr && done == total && (every_snap == 0 || total % every_snap != 0))
      ierr = sb_run_dem_snapshot(snap, dem, mp, done * dt, &nsnap);
    int due = 0;
    if (!ierr) ierr = sb_run_control_due(&rc, done, &due); /* the same on every rank */
    if (!ierr && (due || done == total)) ierr = dem_checkpoint(&rc, dem, mp, snap, done);
    if (!ierr) ierr = sb_progress_update(pg, sb_dem_time(dem));
    if (due == 2 && done < total) { /* a signal after the last step: the run is finished */
      res->interrupted = sb_run_signal();
      break;
    }
  }
  sb_run_signals_restore();
  if (mon) fclose(mon);
  PetscCall(ierr);
  PetscCall(sb_progress_destroy(&pg));
  if (!res->interrupted) {
    snprintf(path, sizeof path, "%s/particles_final.csv", dir);
    PetscCall(write_final_csv(dem, mp, path));
  }
  PetscCall(run_stats(dem, mp, &res->last, &res->bed_height, &res->parcels));
  res->steps = sb_dem_steps(dem);
  res->list_builds = sb_dem_list_builds(dem);
  res->t_end = sb_dem_time(dem);
  /* the series' count (continued by a restart); several ranks: rank 0 writes, all count */
  res->snapshots = mp ? nsnap : sb_snapshot_particles_count(snap);
  res->checkpoint = rc.last;
  res->wall = sb_wtime() - w0;
  PetscCall(sb_snapshot_particles_destroy(&snap));
  PetscCall(sb_dem_mpi_destroy(&mp));
  PetscCall(sb_dem_destroy(&dem));
  PetscFunctionReturn(0);
}
