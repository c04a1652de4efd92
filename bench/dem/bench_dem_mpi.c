/* DEM strong scaling (bench/dem/run_mpi): the bench bed of bench/dem (20,000 settled parcels
 * of 2.6 mm in a 0.2 m cylinder, Table 4 materials, dt = 1e-4 s, skin 1 mm), read from the
 * LIGGGHTS data file that `bench_dem prepare` writes, decomposed over the ranks of
 * PETSC_COMM_WORLD (dem/sb_dem_mpi.h; boxes of a grid of 1 cm cells over the data file's
 * box: by default cut along x into equal slabs, or -dem_processors MX,MY,MZ) and run for
 * STEPS steps.  On one rank the serial DEM runs (no decomposition: the baseline).
 *   mpirun -np N bench_dem_mpi FILE STEPS
 * Prints the wall time of the loop (slowest rank), the CPU time of each rank and the part
 * of it in the exchanges (MPI waits spin: on a loaded machine a rank burns CPU while its
 * partner is descheduled), the parcels and halo copies per rank, and the rates in
 * particle-steps per second: by wall clock, by the largest CPU time of a rank (psps_cpu),
 * and by the largest CPU time outside the exchanges (psps_cpu_work: the work itself). */
#include <petscsys.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "core/sb_error.h"
#include "core/sb_log.h"
#include "dem/sb_dem_mpi.h"
#include "bench_data.h"

#define CYL_R 0.1

static PetscErrorCode run(const char *file, long long steps) {
  SbDemParams par = params();
  SbDem dem;
  SbDemMpi mp = NULL;
  int rank, size;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  PetscCall(sb_dem_create(&par, &dem));
  SbWall floor = sb_dem_wall_plane((double[3]){0, 0, 0}, (double[3]){0, 1, 0}, "floor");
  SbWall side = sb_dem_wall_cylinder(0, 0, CYL_R, -1.0, 10.0, "side");
  PetscCall(sb_dem_add_wall(dem, &floor));
  PetscCall(sb_dem_add_wall(dem, &side));
  PetscCall(read_data(dem, file));
  if (size > 1) {
    /* the data file's box, -0.11..0.11 x -0.01..0.5 x -0.11..0.11 m, in 1 cm cells */
    SbDemDecomp dc = {.origin = {-0.11, -0.01, -0.11}, .h = 0.01, .n = {22, 51, 22}};
    PetscInt procs[3] = {size, 1, 1}, np = 3;
    PetscBool set;
    PetscCall(PetscOptionsGetIntArray(NULL, NULL, "-dem_processors", procs, &np, &set));
    for (int d = 0; d < 3; d++) {
      dc.m[d] = procs[d];
      dc.l[d] = NULL;
    }
    PetscCall(sb_dem_mpi_create(PETSC_COMM_WORLD, dem, &dc, 1, &mp));
  }
  long long ntot = sb_dem_particles(dem)->n_owned;
  PetscCall(sb_dem_run(dem, 1)); /* distribution, first build and forces, not timed */
  SbDemMpiCounters k0 = {0}, k1 = {0};
  if (mp) sb_dem_mpi_counters(mp, &k0);
  PetscCallMPI(MPI_Barrier(PETSC_COMM_WORLD));
  double w0 = sb_wtime(), c0 = cpu_time();
  PetscCall(sb_dem_run(dem, steps));
  double cpu = cpu_time() - c0;
  PetscCallMPI(MPI_Barrier(PETSC_COMM_WORLD));
  double wall = sb_wtime() - w0;
  if (mp) sb_dem_mpi_counters(mp, &k1);
  double comm = k1.comm_time - k0.comm_time, ccpu = k1.comm_cpu - k0.comm_cpu;
  SbParticles *p = sb_dem_particles(dem);
  double mine[5] = {cpu, comm, ccpu, (double)p->n_owned, (double)p->n_halo}, *all = NULL;
  if (rank == 0) PetscCall(PetscMalloc1(5 * size, &all));
  PetscCallMPI(MPI_Gather(mine, 5, MPI_DOUBLE, all, 5, MPI_DOUBLE, 0, PETSC_COMM_WORLD));
  if (rank == 0) {
    double cmax = 0, wmax = 0;
    for (int r = 0; r < size; r++) {
      const double *a = &all[5 * r];
      printf("rank %d: cpu %.3f s, in the exchanges %.3f s wall and %.3f s cpu, %.0f parcels, "
             "%.0f halo copies\n",
             r, a[0], a[1], a[2], a[3], a[4]);
      if (a[0] > cmax) cmax = a[0];
      if (a[0] - a[2] > wmax) wmax = a[0] - a[2];
    }
    printf("%d rank(s), %lld parcels, %lld steps: loop %.3f s wall, largest cpu %.3f s, %lld "
           "list builds\n",
           size, ntot, steps, wall, cmax, sb_dem_list_builds(dem));
    printf("psps_wall %.6g\npsps_cpu %.6g\npsps_cpu_work %.6g\n", (double)ntot * steps / wall,
           (double)ntot * steps / cmax, (double)ntot * steps / wmax);
    PetscCall(PetscFree(all));
  }
  PetscCall(sb_dem_mpi_destroy(&mp));
  PetscCall(sb_dem_destroy(&dem));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv) {
  PetscErrorCode ierr = PetscInitialize(&argc, &argv, NULL, NULL);
  if (ierr) return 1;
  sb_error_install();
  if (argc >= 3)
    ierr = run(argv[1], atoll(argv[2]));
  else {
    fprintf(stderr, "usage: mpirun -np N bench_dem_mpi FILE STEPS [-dem_processors MX,MY,MZ]\n");
    ierr = 1;
  }
  int rc = ierr ? sb_error_report(ierr) : 0;
  PetscFinalize();
  return rc;
}
