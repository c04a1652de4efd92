#include "couple/sb_run_dem.h"
#include "core/sb_error.h"
#include "core/sb_log.h"
#include "couple/sb_run_checkpoint.h"
#include "couple/sb_walls_build.h"
#include "io/sb_snapshot_particles.h"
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

PetscErrorCode sb_run_dem_snapshot(SbParticleSnapshot snap, SbDem dem, double t) {
  SbParticles *p = sb_dem_particles(dem);
  PetscFunctionBegin;
  SbParticleScalar sc[3] = {
      {"temperature", p->temperature}, {"m_surface", p->m_surface}, {"m_solid", p->m_solid}};
  SbParticleFrame fr = {.n = p->n_owned,
                        .x = p->x,
                        .v = p->v,
                        .omega = p->omega,
                        .radius = p->radius,
                        .id = p->id,
                        .nscalar = 3,
                        .scalar = sc};
  PetscCall(sb_snapshot_particles_write(snap, t, &fr));
  PetscFunctionReturn(0);
}

/* The final state as plain CSV (id, position, radius, velocity) for quick analysis. */
static PetscErrorCode write_final_csv(SbDem dem, const char *path) {
  SbParticles *p = sb_dem_particles(dem);
  PetscFunctionBegin;
  FILE *f = fopen(path, "w");
  PetscCheck(f, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot write %s", path);
  fprintf(f, "id [-],x [m],y [m],z [m],radius [m],vx [m/s],vy [m/s],vz [m/s]\n");
  for (int i = 0; i < p->n_owned; i++)
    fprintf(f, "%lld,%.9g,%.9g,%.9g,%.9g,%.6g,%.6g,%.6g\n", (long long)p->id[i], p->x[3 * i],
            p->x[3 * i + 1], p->x[3 * i + 2], p->radius[i], p->v[3 * i], p->v[3 * i + 1],
            p->v[3 * i + 2]);
  int bad = ferror(f);
  bad |= fclose(f);
  PetscCheck(!bad, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot write %s (disk full?)", path);
  PetscFunctionReturn(0);
}

static void monitor_row(FILE *f, SbDem dem) {
  SbDemStats st;
  sb_dem_stats(dem, &st);
  fprintf(f, "%.9g,%.9g,%d,%d,%.9g,%.9g,%.9g,%.9g,%lld\n", sb_dem_time(dem), st.kinetic,
          st.contacts, st.wall_contacts, st.max_overlap, st.max_overlap_rel, st.mean_overlap_rel,
          sb_run_dem_bed_height(dem), sb_dem_list_builds(dem));
  fflush(f);
}

/* Checkpoint after step n: the DEM and the snapshot series (sb_run_checkpoint.h). */
static PetscErrorCode dem_checkpoint(SbRunControl *rc, SbDem dem, SbParticleSnapshot snap,
                                     long long n) {
  SbCheckpoint ck;
  PetscFunctionBegin;
  PetscCall(sb_run_checkpoint_begin(rc, n, sb_dem_time(dem), &ck));
  PetscErrorCode ierr = sb_dem_checkpoint_write(dem, ck);
  if (!ierr) ierr = sb_snapshot_particles_checkpoint_write(snap, ck, "snapshots/particles");
  if (ierr) sb_checkpoint_abandon(&ck); /* no .tmp left, no open file at exit */
  PetscCall(ierr);
  PetscCall(sb_run_checkpoint_end(rc, &ck));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_run_dem(const SbSetup *s, const char *dir, PetscBool restart,
                          SbRunDemResult *res) {
  SbDem dem = NULL;
  SbParticleSnapshot snap = NULL;
  SbProgress pg = NULL;
  SbRunControl rc;
  FILE *mon = NULL;
  char path[4200];
  PetscFunctionBegin;
  double w0 = sb_wtime();
  memset(res, 0, sizeof *res);
  PetscCall(sb_run_dem_build(s, &dem));
  double dt = s->dem.timestep, t_end = s->time.end;
  double dt_r = sb_dem_rayleigh_dt(dem);
  sb_info("DEM only: %d parcels of %.3g mm, dt %g s (%.2f of the Rayleigh step), %d walls",
          sb_dem_particles(dem)->n_owned, 1e3 * sb_bed_parcel_diameter(&s->bed), dt, dt / dt_r,
          sb_dem_n_walls(dem));
  PetscCall(sb_run_control_setup(s, dir, dt, &rc));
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
    PetscCall(sb_dem_checkpoint_read(dem, ck));
    PetscCall(sb_snapshot_particles_checkpoint_read(snap, ck, "snapshots/particles"));
    PetscCall(sb_checkpoint_close(&ck));
    PetscCall(sb_run_monitors_resume(path, t_ck, dt, &mon));
    rc.last = done;
  } else {
    mon = fopen(path, "w");
    PetscCheck(mon, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot write %s", path);
    fprintf(mon, "time [s],kinetic_energy [J],contacts [-],wall_contacts [-],max_overlap [m],"
                 "max_overlap_ratio [-],mean_overlap_ratio [-],bed_height [m],list_builds [-]\n");
    PetscCall(sb_dem_run(dem, 0));
    monitor_row(mon, dem);
    if (every_snap > 0) PetscCall(sb_run_dem_snapshot(snap, dem, sb_dem_time(dem)));
  }
  PetscCall(sb_progress_create("dem", t_end, "s simulated", &pg));
  if (rc.serial) sb_run_signals_catch();
  /* one step at a time: the guards and a signal act after the step they concern */
  PetscErrorCode ierr = 0;
  while (!ierr && done < total) {
    ierr = sb_dem_run(dem, 1);
    if (ierr) break;
    done++;
    ierr = sb_run_guard_dem(&rc, dem, done);
    if (ierr) break;
    if (done % every_mon == 0 || done == total) monitor_row(mon, dem);
    if (every_snap > 0 && done % every_snap == 0)
      ierr = sb_run_dem_snapshot(snap, dem, sb_dem_time(dem));
    if (!ierr && done == total && (every_snap == 0 || total % every_snap != 0))
      ierr = sb_run_dem_snapshot(snap, dem, sb_dem_time(dem));
    int due = sb_run_control_due(&rc, done);
    if (!ierr && rc.serial && (due || done == total)) ierr = dem_checkpoint(&rc, dem, snap, done);
    if (!ierr) ierr = sb_progress_update(pg, sb_dem_time(dem));
    if (due == 2 && done < total) { /* a signal after the last step: the run is finished */
      res->interrupted = sb_run_signal();
      break;
    }
  }
  if (rc.serial) sb_run_signals_restore();
  fclose(mon);
  PetscCall(ierr);
  PetscCall(sb_progress_destroy(&pg));
  if (!res->interrupted) {
    snprintf(path, sizeof path, "%s/particles_final.csv", dir);
    PetscCall(write_final_csv(dem, path));
  }
  res->parcels = sb_dem_particles(dem)->n_owned;
  res->steps = sb_dem_steps(dem);
  res->list_builds = sb_dem_list_builds(dem);
  res->t_end = sb_dem_time(dem);
  res->bed_height = sb_run_dem_bed_height(dem);
  res->snapshots = sb_snapshot_particles_count(snap);
  res->checkpoint = rc.last;
  sb_dem_stats(dem, &res->last);
  res->wall = sb_wtime() - w0;
  PetscCall(sb_snapshot_particles_destroy(&snap));
  PetscCall(sb_dem_destroy(&dem));
  PetscFunctionReturn(0);
}
