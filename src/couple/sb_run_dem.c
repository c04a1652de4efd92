#include "core/sb_error.h"
#include "couple/sb_run_private.h"
#include "couple/sb_walls_build.h"
#include "dem/sb_dem_mpi.h"
#include "grid/sb_grid.h"
#include "io/sb_snapshot_particles.h"
#include "spray/sb_spray.h"
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

PetscErrorCode sb_run_dem_build(const SbSetup *s, SbDem *dem) {
  PetscFunctionBegin;
  long long n = sb_bed_parcel_count(&s->bed);
  SB_USER_CHECK(n < 2000000000LL,
                "bed.mass gives %lld parcels, more than one process holds; "
                "raise bed.coarse_graining",
                n);
  SbDemParams par = sb_dem_params_from_options(&s->dem);
  PetscCall(sb_dem_create(&par, dem));
  SbWallsGeometry g = {.apparatus = &s->apparatus, .spray = &s->spray};
  PetscCall(sb_walls_build(&g, *dem));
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

PetscErrorCode sb_run_dem_snapshot(SbParticleSnapshot snap, SbDem dem, double t, int *count) {
  SbDemGathered g; /* this rank's own parcels, in its store's order: every rank writes them */
  PetscFunctionBegin;
  sb_dem_gathered_view(sb_dem_particles(dem), &g);
  SbParticleScalar sc[SB_FIELD_MAX]; /* the store's fields registered for snapshots */
  for (int k = 0; k < g.nscalar; k++)
    sc[k] = (SbParticleScalar){g.scalar[k].name, g.scalar[k].v, g.scalar[k].unit,
                               g.scalar[k].description};
  SbParticleFrame fr = {.n = g.n,
                        .x = g.x,
                        .v = g.v,
                        .omega = g.omega,
                        .radius = g.radius,
                        .id = g.id,
                        .nscalar = g.nscalar,
                        .scalar = sc};
  PetscCall(sb_snapshot_particles_write(snap, t, &fr));
  (*count)++;
  PetscFunctionReturn(0);
}

/* This rank's part of the final CSV: rank 0's begins with the header; then a line per
 * own parcel, in the store's order.  *buf is malloc'ed. */
static PetscErrorCode csv_format(const SbParticles *p, int rank, char **buf, size_t *len) {
  static const char head[] = "id [-],x [m],y [m],z [m],radius [m],vx [m/s],vy [m/s],vz [m/s]\n";
  enum { SB_CSV_LINE = 160 }; /* more than a line takes: 20 + 4 x 17 + 3 x 14 bytes */
  const size_t cap = sizeof head + (size_t)p->n_owned * SB_CSV_LINE;
  PetscFunctionBegin;
  *len = 0;
  *buf = malloc(cap);
  PetscCheck(*buf, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  if (rank == 0) *len = (size_t)snprintf(*buf, cap, "%s", head);
  for (int i = 0; i < p->n_owned; i++)
    *len += (size_t)snprintf(*buf + *len, cap - *len, "%lld,%.9g,%.9g,%.9g,%.9g,%.6g,%.6g,%.6g\n",
                             (long long)p->id[i], p->x[3 * i], p->x[3 * i + 1], p->x[3 * i + 2],
                             p->radius[i], p->v[3 * i], p->v[3 * i + 1], p->v[3 * i + 2]);
  PetscCheck(*len < (size_t)INT_MAX, PETSC_COMM_SELF, PETSC_ERR_SUP,
             "%zu bytes of the final CSV on one rank: more than one MPI write takes", *len);
  PetscFunctionReturn(0);
}

/* The final state as plain CSV (id, position, radius, velocity) for quick analysis: the
 * header, then every rank's own parcels, rank 0's first (one file through MPI-IO, each
 * rank's lines after the bytes of the ranks before it; no rank holds more than its own
 * parcels; collective). */
static PetscErrorCode write_final_csv(SbDem dem, const char *path) {
  MPI_Comm comm = PETSC_COMM_WORLD;
  char *buf = NULL;
  size_t len;
  int rank;
  MPI_File fh;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscErrorCode ierr = csv_format(sb_dem_particles(dem), rank, &buf, &len);
  if (ierr) free(buf);
  PetscCall(sb_checkpoint_agree(comm, ierr));
  long long n = (long long)len, off = 0;
  PetscCallMPI(MPI_Exscan(&n, &off, 1, MPI_LONG_LONG, MPI_SUM, comm));
  if (rank == 0) off = 0; /* MPI_Exscan leaves rank 0's undefined */
  int bad = MPI_File_open(comm, path, MPI_MODE_WRONLY | MPI_MODE_CREATE, MPI_INFO_NULL, &fh);
  int opened = bad == MPI_SUCCESS;
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &bad, 1, MPI_INT, MPI_MAX, comm));
  if (!bad) bad = MPI_File_set_size(fh, 0); /* collective: every rank opened it */
  if (!bad) bad = MPI_File_write_at_all(fh, off, buf, (int)len, MPI_CHAR, MPI_STATUS_IGNORE);
  free(buf);
  if (opened) bad |= MPI_File_close(&fh);
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &bad, 1, MPI_INT, MPI_MAX, comm));
  SB_AGREED_CHECK(opened || !bad, rank, PETSC_ERR_FILE_OPEN, "cannot write %s", path);
  SB_AGREED_CHECK(!bad, rank, PETSC_ERR_FILE_WRITE, "cannot write %s (disk full?)", path);
  PetscFunctionReturn(0);
}

/* Over all ranks: the statistics, the bed height (twice the mean parcel height), the
 * parcel count. */
static PetscErrorCode run_stats(SbDem dem, SbDemMpi mp, SbDemStats *st, double *bed_height,
                                long long *parcels) {
  SbParticles *p = sb_dem_particles(dem);
  double sum = 0;
  PetscFunctionBegin;
  for (int i = 0; i < p->n_owned; i++)
    sum += p->x[3 * i + 1];
  *parcels = p->n_owned;
  if (mp) {
    PetscCall(sb_dem_mpi_stats(mp, st));
    PetscCall(sb_dem_mpi_count(mp, parcels));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &sum, 1, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD));
  } else
    sb_dem_stats(dem, st);
  *bed_height = *parcels ? 2 * sum / *parcels : 0;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_run_dem_setup(SbRun *r) {
  const SbSetup *s = r->s;
  PetscFunctionBegin;
  PetscCall(sb_run_dem_build(s, &r->dem));
  r->dt = s->dem.timestep;
  sb_info("DEM only: %d parcels of %.3g mm, dt %g s (%.2f of the Rayleigh step), %d walls, "
          "%d rank(s)",
          sb_dem_particles(r->dem)->n_owned, 1e3 * sb_bed_parcel_diameter(&s->bed), r->dt,
          r->dt / sb_dem_rayleigh_dt(r->dem), sb_dem_n_walls(r->dem), r->size);
  if (r->size > 1) { /* decomposed as the gas grid of the case (or as -dem_processors says) */
    PetscCall(sb_grid_create(PETSC_COMM_WORLD, &s->apparatus, s->gas.cell_size, &r->grid));
    PetscCall(sb_dem_mpi_create_da(r->dem, r->grid->da, r->grid->origin, r->grid->h, 1, &r->mp));
    PetscCall(sb_grid_destroy(&r->grid)); /* every rank inserted the bed: keeps its own */
  }
  PetscFunctionReturn(0);
}

void sb_run_dem_monitor_header(FILE *f) {
  fprintf(f, "time [s],kinetic_energy [J],contacts [-],wall_contacts [-],max_overlap [m],"
             "max_overlap_ratio [-],mean_overlap_ratio [-],bed_height [m],list_builds [-]\n");
}

PetscErrorCode sb_run_dem_monitor(SbRun *r, SbRunResult *res) {
  SbDemStats st;
  double hb;
  long long np;
  PetscFunctionBegin;
  PetscCall(run_stats(r->dem, r->mp, &st, &hb, &np));
  if (r->mon) {
    fprintf(r->mon, "%.9g,%.9g,%d,%d,%.9g,%.9g,%.9g,%.9g,%lld\n", sb_dem_time(r->dem), st.kinetic,
            st.contacts, st.wall_contacts, st.max_overlap, st.max_overlap_rel, st.mean_overlap_rel,
            hb, sb_dem_list_builds(r->dem));
    fflush(r->mon);
  }
  PetscFunctionReturn(0);
}

/* A fresh run: the forces of the inserted bed (on several ranks the first distribution). */
PetscErrorCode sb_run_dem_begin(SbRun *r) {
  PetscFunctionBegin;
  PetscCall(sb_dem_run(r->dem, 0));
  if (!r->mp) PetscFunctionReturn(0);
  SbParticles *p = sb_dem_particles(r->dem);
  int mn, mx, no = p->n_owned, size = r->size;
  long long all;
  PetscCallMPI(MPI_Allreduce(&no, &mn, 1, MPI_INT, MPI_MIN, PETSC_COMM_WORLD));
  PetscCallMPI(MPI_Allreduce(&no, &mx, 1, MPI_INT, MPI_MAX, PETSC_COMM_WORLD));
  PetscCall(sb_dem_mpi_count(r->mp, &all));
  sb_info("decomposed over %d ranks: %d to %d parcels per rank", size, mn, mx);
  /* the gas grid's boxes may cut the tall domain above a settled bed (docs/parallel.md) */
  if (mx > 1.5 * (double)all / size)
    sb_warn("the busiest rank holds %d of %lld parcels (%.0f %% of the mean): the DEM runs "
            "at its pace; cut across the bed with --petsc \"-dem_processors MX,MY,MZ\" "
            "(docs/parallel.md)",
            mx, all, 100.0 * mx * size / (double)all);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_run_dem_finish(SbRun *r, SbRunResult *res) {
  char path[PETSC_MAX_PATH_LEN + 32];
  PetscFunctionBegin;
  if (!res->interrupted) {
    snprintf(path, sizeof path, "%s/particles_final.csv", r->dir);
    PetscCall(write_final_csv(r->dem, path));
  }
  PetscCall(run_stats(r->dem, r->mp, &res->dem, &res->bed_height, &res->parcels));
  res->steps = sb_dem_steps(r->dem);
  res->steps_run = res->steps - r->n0;
  res->list_builds = sb_dem_list_builds(r->dem);
  res->t_end = sb_dem_time(r->dem);
  PetscFunctionReturn(0);
}
