/* Gas solver throughput on a case's grid (default: the GF3 reference case).
 *
 *   bench_gas [CASE] [-steps N] [-log_view]     (mpirun -np R for R ranks)
 *
 * The grid and gas options come from CASE; a nozzle shaft (20 mm, 30 mm tall) on the axis,
 * its atomisation air (4 kg/h, 70 degC, 30 m/s up, spread over 1.5 cells) and a fixed bed
 * (alpha_g = 0.45 below 8 cm, Gidaspow-Ergun exchange coefficient of 650 um particles at
 * rest, updated every step through the source fields as the coupling does) make the step
 * cost what it costs in a run.  Prints cell-steps per second (gas cells x steps / wall
 * time of sb_gas_step, after 5 warm-up steps) and the share of the pressure solve.
 */
#include "closure/sb_closure.h"
#include "core/sb_case.h"
#include "core/sb_error.h"
#include "gas/sb_gas.h"
#include "grid/sb_apparatus.h"
#include <math.h>
#include <stdio.h>
#include <time.h>

static PetscErrorCode bed_sources(SbGas gas, SbGrid grid) {
  SbGasSource ***src;
  const double eps = 0.45, d = 650e-6;
  PetscFunctionBegin;
  PetscCall(sb_gas_sources_zero(gas));
  PetscCall(sb_gas_sources_get(gas, &src));
  for (PetscInt k = grid->xs[2]; k < grid->xs[2] + grid->xm[2]; k++)
    for (PetscInt j = grid->xs[1]; j < grid->xs[1] + grid->xm[1]; j++)
      for (PetscInt i = grid->xs[0]; i < grid->xs[0] + grid->xm[0]; i++) {
        double x[3];
        SbGasSample g;
        sb_grid_cell_center(grid, i, j, k, x);
        if (x[1] > 0.08 || sb_grid_cell_type(grid, i, j, k) != SB_CELL_FLUID) continue;
        if (!sb_gas_sample(gas, x, PETSC_FALSE, &g)) continue;
        double u = sqrt(g.u[0] * g.u[0] + g.u[1] * g.u[1] + g.u[2] * g.u[2]);
        src[k][j][i].K =
            150 * (1 - eps) * (1 - eps) * g.mu / (eps * d * d) + 1.75 * (1 - eps) * g.rho * u / d;
      }
  PetscCall(sb_gas_sources_restore(gas, &src));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv) {
  char path[PETSC_MAX_PATH_LEN] = "cases/gf3/gf3-ref.cfg";
  PetscInt steps = 40;
  SbCase c;
  SbApparatus app;
  SbGasOptions o;
  SbGasConfig cfg;
  SbGrid grid;
  SbGas gas;
  PetscLogStage stage;
  PetscFunctionBeginUser;
  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  if (argc > 1 && argv[1][0] != '-') PetscCall(PetscStrncpy(path, argv[1], sizeof path));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-steps", &steps, NULL));
  PetscCall(sb_case_load(path, &c));
  PetscCall(sb_apparatus_read(c, &app));
  PetscCall(sb_gas_read_options(c, &o));
  sb_gas_config_from_options(&o, SB_GRAVITY, &cfg);
  PetscCall(sb_grid_create(PETSC_COMM_WORLD, &app, o.cell_size, &grid));
  double s0[3] = {0, 0, 0}, s1[3] = {0, 0.03, 0};
  PetscCall(sb_grid_add_solid_cylinder(grid, s0, s1, 0.01));
  PetscCall(sb_grid_finalize(grid));
  PetscCall(sb_gas_create(grid, &cfg, &gas));
  SbGasPointSource noz = {.x = {0, 0.035, 0},
                          .radius = 1.5 * o.cell_size,
                          .mass_rate = 4.0 / 3600,
                          .velocity = {0, 30, 0},
                          .T = 343.15,
                          .y = 0};
  PetscInt id;
  PetscCall(sb_gas_point_source_add(gas, &noz, &id));
  PetscScalar ***al;
  PetscCall(DMDAVecGetArray(grid->da, sb_gas_alpha(gas), &al));
  for (PetscInt k = grid->xs[2]; k < grid->xs[2] + grid->xm[2]; k++)
    for (PetscInt j = grid->xs[1]; j < grid->xs[1] + grid->xm[1]; j++)
      for (PetscInt i = grid->xs[0]; i < grid->xs[0] + grid->xm[0]; i++)
        al[k][j][i] = (j + 0.5) * grid->h < 0.08 ? 0.45 : 1;
  PetscCall(DMDAVecRestoreArray(grid->da, sb_gas_alpha(gas), &al));
  for (int s = 0; s < 5; s++) {
    PetscCall(bed_sources(gas, grid));
    PetscCall(sb_gas_step(gas, o.timestep));
  }
  SbGasMonitor m0, m1;
  PetscCall(sb_gas_monitor(gas, &m0));
  PetscCall(PetscLogStageRegister("gas steps", &stage));
  PetscCall(PetscLogStagePush(stage));
  double tsrc = 0;
  clock_t c0 = clock();
  for (PetscInt s = 0; s < steps; s++) {
    double t0 = MPI_Wtime();
    PetscCall(bed_sources(gas, grid));
    tsrc += MPI_Wtime() - t0;
    PetscCall(sb_gas_step(gas, o.timestep));
  }
  double cpu = (double)(clock() - c0) / CLOCKS_PER_SEC, cpumax;
  PetscCall(PetscLogStagePop());
  PetscCallMPI(MPI_Allreduce(&cpu, &cpumax, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD));
  PetscCall(sb_gas_monitor(gas, &m1));
  double w[3] = {m1.wall_step - m0.wall_step, m1.wall_pressure - m0.wall_pressure, tsrc}, wmax[3];
  PetscCallMPI(MPI_Allreduce(w, wmax, 3, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD));
  PetscMPIInt size;
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  PetscCall(PetscPrintf(
      PETSC_COMM_WORLD,
      "bench_gas %s: %d ranks, grid %d x %d x %d (h = %.4g m), %d gas cells, dt %.3g s, %d steps\n"
      "  %.4g cell-steps per wall second (%.3f s per step), %.4g per CPU second of the busiest "
      "rank\n"
      "  pressure assembly + solve %.1f %% of the step (wall), last solve %d CG its\n"
      "  outflow Courant %.3f, outlet T %.2f K, inlet-outlet dp %.1f Pa, bench-side sources %.3f "
      "s\n",
      path, (int)size, (int)grid->n[0], (int)grid->n[1], (int)grid->n[2], grid->h,
      (int)grid->n_fluid, o.timestep, (int)steps, grid->n_fluid * (double)steps / wmax[0],
      wmax[0] / steps, grid->n_fluid * (double)steps / cpumax, 100 * wmax[1] / wmax[0],
      (int)m1.ksp_its, m1.cfl, m1.T_out, m1.dp, wmax[2]));
  PetscCall(sb_gas_destroy(&gas));
  PetscCall(sb_grid_destroy(&grid));
  PetscCall(sb_case_destroy(&c));
  PetscCall(PetscFinalize());
  return 0;
}
