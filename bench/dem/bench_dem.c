/* DEM benchmark driver (bench/dem/run): prepares the settled 20,000-parcel bed in a 0.2 m
 * cylinder (2.6 mm parcels, Table 4 materials, dt = 1e-4 s, skin 1 mm) and times spraybed's
 * DEM on a LIGGGHTS data file, so that both codes start from the same state.
 *   bench_dem prepare DIR      settle the bed, write DIR/packed.data and DIR/agitated.data
 *   bench_dem run FILE STEPS   run STEPS steps from FILE, print particle-steps per second and
 *                              the profile */
#include <petscsys.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "core/sb_error.h"
#include "core/sb_log.h"
#include "dem/sb_dem.h"
#include "bench_data.h"

#define NPART   20000
#define RADIUS  0.0013
#define DENSITY 1400.0
#define CYL_R   0.1

static PetscErrorCode add_walls(SbDem dem) {
  PetscFunctionBegin;
  SbWall floor = sb_dem_wall_plane((double[3]){0, 0, 0}, (double[3]){0, 1, 0}, "floor");
  SbWall side = sb_dem_wall_cylinder(0, 0, CYL_R, -1.0, 10.0, "side");
  PetscCall(sb_dem_add_wall(dem, &floor));
  PetscCall(sb_dem_add_wall(dem, &side));
  PetscFunctionReturn(0);
}

static int inside_cylinder(void *ctx, const double x[3], double r) {
  return sqrt(x[0] * x[0] + x[2] * x[2]) < CYL_R - r && x[1] > r;
}

static PetscErrorCode write_data(SbDem dem, const char *path) {
  SbParticles *p = sb_dem_particles(dem);
  FILE *f = fopen(path, "w");
  PetscFunctionBegin;
  PetscCheck(f, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot write %s", path);
  fprintf(f, "LIGGGHTS data file: spraybed bench/dem\n\n%d atoms\n2 atom types\n\n", p->n_owned);
  fprintf(f, "-0.11 0.11 xlo xhi\n-0.01 0.5 ylo yhi\n-0.11 0.11 zlo zhi\n\nAtoms\n\n");
  for (int i = 0; i < p->n_owned; i++)
    fprintf(f, "%d 1 %.17g %.17g %.17g %.17g %.17g\n", i + 1, 2 * p->radius[i], DENSITY,
            p->x[3 * i], p->x[3 * i + 1], p->x[3 * i + 2]);
  fprintf(f, "\nVelocities\n\n");
  for (int i = 0; i < p->n_owned; i++)
    fprintf(f, "%d %.17g %.17g %.17g %.17g %.17g %.17g\n", i + 1, p->v[3 * i], p->v[3 * i + 1],
            p->v[3 * i + 2], p->omega[3 * i], p->omega[3 * i + 1], p->omega[3 * i + 2]);
  fclose(f);
  PetscFunctionReturn(0);
}

static PetscErrorCode prepare(const char *dir) {
  SbDemParams par = params();
  SbDem dem;
  char path[1024];
  PetscFunctionBegin;
  PetscCall(sb_dem_create(&par, &dem));
  PetscCall(add_walls(dem));
  SbDemInsert ins = {.n = NPART,
                     .radius = RADIUS,
                     .density = DENSITY,
                     .lo = {-CYL_R, 0, -CYL_R},
                     .hi = {CYL_R, 0.5, CYL_R},
                     .gap = 0.1,
                     .speed = 0.0,
                     .seed = 1,
                     .inside = inside_cylinder};
  PetscCall(sb_dem_insert(dem, &ins));
  SbDemStats s;
  for (int k = 0; k < 12; k++) { /* 0.6 s of settling */
    PetscCall(sb_dem_run(dem, 500));
    sb_dem_stats(dem, &s);
    fprintf(stderr,
            "settling t = %.2f s: kinetic energy %.3e J, contacts %d, max overlap %.2f %%\n",
            sb_dem_time(dem), s.kinetic, s.contacts, 100 * s.max_overlap_rel);
    if (s.kinetic < 1e-9 && k > 4) break;
  }
  SbParticles *p = sb_dem_particles(dem);
  for (int i = 0; i < p->n_owned; i++)
    for (int k = 0; k < 3; k++)
      p->v[3 * i + k] = p->omega[3 * i + k] = 0;
  snprintf(path, sizeof path, "%s/packed.data", dir);
  PetscCall(write_data(dem, path));
  sb_dem_randomize_velocities(dem, 0.5, 2);
  snprintf(path, sizeof path, "%s/agitated.data", dir);
  PetscCall(write_data(dem, path));
  PetscCall(sb_dem_destroy(&dem));
  PetscFunctionReturn(0);
}

static PetscErrorCode run(const char *file, long long steps) {
  SbDemParams par = params();
  SbDem dem;
  PetscFunctionBegin;
  PetscCall(sb_dem_create(&par, &dem));
  PetscCall(add_walls(dem));
  PetscCall(read_data(dem, file));
  PetscCall(sb_dem_run(dem, 1)); /* first build and forces, not timed */
  SbDemTiming t0, t1;
  sb_dem_timing(dem, &t0);
  double w0 = sb_wtime(), c0 = cpu_time();
  PetscCall(sb_dem_run(dem, steps));
  double wall = sb_wtime() - w0, cpu = cpu_time() - c0;
  sb_dem_timing(dem, &t1);
  SbDemStats s;
  sb_dem_stats(dem, &s);
  int n = sb_dem_particles(dem)->n_owned;
  printf("spraybed loop %.3f s for %lld steps with %d particles: %.4g particle-steps/s\n", wall,
         steps, n, (double)n * steps / wall);
  printf("spraybed profile: pairs %.1f %%, walls %.1f %%, lists %.1f %% (%lld builds), integrate "
         "%.1f %%; %d contacts, %ld pairs in the list\n",
         100 * (t1.pairs - t0.pairs) / wall, 100 * (t1.walls - t0.walls) / wall,
         100 * (t1.lists - t0.lists) / wall, sb_dem_list_builds(dem),
         100 * (t1.integrate - t0.integrate) / wall, s.contacts, t1.pairs_in_list);
  printf("spraybed_psps %.6g\nspraybed_cpu_psps %.6g\n", (double)n * steps / wall,
         (double)n * steps / cpu);
  /* the final state, to the last bit: an optimisation that keeps the physics keeps it */
  const SbParticles *p = sb_dem_particles(dem);
  double cx = 0, cv = 0, cw = 0;
  for (int i = 0; i < 3 * n; i++) {
    cx += p->x[i] * (1 + i % 7);
    cv += p->v[i] * (1 + i % 5);
    cw += p->omega[i] * (1 + i % 3);
  }
  printf("spraybed state checksum %.17g %.17g %.17g\n", cx, cv, cw);
  PetscCall(sb_dem_destroy(&dem));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv) {
  PetscErrorCode ierr = PetscInitializeNoArguments();
  if (ierr) return 1;
  sb_error_install();
  if (argc == 3 && !strcmp(argv[1], "prepare"))
    ierr = prepare(argv[2]);
  else if (argc == 4 && !strcmp(argv[1], "run"))
    ierr = run(argv[2], atoll(argv[3]));
  else {
    fprintf(stderr, "usage: bench_dem prepare DIR | bench_dem run FILE STEPS\n");
    ierr = 1;
  }
  int rc = ierr ? sb_error_report(ierr) : 0;
  PetscFinalize();
  return rc;
}
