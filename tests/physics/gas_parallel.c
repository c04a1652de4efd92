/* ctest: ranks 2 */
/* The decomposition does not change the answer: a small case with everything switched
 * on (cylinder with a nozzle shaft, hot humid inlet, point source, porous region with
 * exchange coefficient, heat and vapour sources, Smagorinsky, gravity) run on all ranks
 * of PETSC_COMM_WORLD and on rank 0 alone gives the same fields to 1e-10 relative.
 * Run under `mpirun -np 2` (ctest physics/gas_parallel_np2); on one rank it compares a
 * serial run with itself.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include "gas_common.h"

static const SbGasField fields[] = {SB_GAS_FIELD_P,   SB_GAS_FIELD_T,  SB_GAS_FIELD_Y,
                                    SB_GAS_FIELD_RHO, SB_GAS_FIELD_UX, SB_GAS_FIELD_UY,
                                    SB_GAS_FIELD_UZ};
#define NF ((int)(sizeof fields / sizeof fields[0]))

static double porous(const double x[3]) /* alpha of a smooth porous lump */
{
  double r2 = x[0] * x[0] + (x[1] - 0.02) * (x[1] - 0.02) + x[2] * x[2];
  return 1 - 0.5 * exp(-r2 / (0.01 * 0.01));
}

/* Runs the case on comm; returns the fields gathered on rank 0 in natural ordering. */
static void run_case(MPI_Comm comm, Vec out[NF]) {
  const double D = 0.04, H = 0.06, h = 5e-3, dt = 1e-3;
  SbApparatus app = gas_test_box(D, D, H);
  app.shape = SB_SHAPE_CYLINDER;
  app.base_diameter = app.top_diameter = D;
  SbGrid grid;
  SbGas gas;
  SbGasConfig cfg = gas_test_config(0);
  cfg.gravity[1] = -9.81;
  cfg.smagorinsky = PETSC_TRUE;
  cfg.inlet_T = 358.15;
  cfg.inlet_y = 0.01;
  cfg.mass_flow = 1.0 * 0.4 * M_PI * D * D / 4;
  assert_int_equal(sb_grid_create(comm, &app, h, &grid), 0);
  double s0[3] = {0, 0, 0}, s1[3] = {0, 0.01, 0};
  assert_int_equal(sb_grid_add_solid_cylinder(grid, s0, s1, 0.003), 0);
  assert_int_equal(sb_grid_finalize(grid), 0);
  assert_int_equal(sb_gas_create(grid, &cfg, &gas), 0);
  SbGasPointSource noz = {.x = {0.001, 0.0125, 0.001},
                          .radius = 0.006,
                          .mass_rate = 1e-5,
                          .velocity = {0, 3, 0},
                          .T = 300,
                          .y = 0};
  PetscInt id;
  assert_int_equal(sb_gas_point_source_add(gas, &noz, &id), 0);
  for (int s = 0; s < 25; s++) {
    PetscScalar ***al;
    SbGasSource ***src;
    DMDAVecGetArray(grid->da, sb_gas_alpha(gas), &al);
    sb_gas_sources_zero(gas);
    sb_gas_sources_get(gas, &src);
    for (PetscInt k = grid->xs[2]; k < grid->xs[2] + grid->xm[2]; k++)
      for (PetscInt j = grid->xs[1]; j < grid->xs[1] + grid->xm[1]; j++)
        for (PetscInt i = grid->xs[0]; i < grid->xs[0] + grid->xm[0]; i++) {
          double x[3];
          SbGasSample g;
          sb_grid_cell_center(grid, i, j, k, x);
          al[k][j][i] = porous(x);
          if (sb_grid_cell_type(grid, i, j, k) != SB_CELL_FLUID) continue;
          assert_true(sb_gas_sample(gas, x, PETSC_FALSE, &g));
          double eps = porous(x), lam = 50 * (1 - eps);
          src[k][j][i].K = 3e3 * (1 - eps);
          src[k][j][i].f[1] = 3e3 * (1 - eps) * 0.05;
          src[k][j][i].y_ex = lam * 0.05;
          src[k][j][i].y_im = lam;
          src[k][j][i].mass = lam * (0.05 - g.y);
          src[k][j][i].h_ex = 2e4 * (1 - eps) * 320;
          src[k][j][i].h_im = 2e4 * (1 - eps);
        }
    sb_gas_sources_restore(gas, &src);
    DMDAVecRestoreArray(grid->da, sb_gas_alpha(gas), &al);
    assert_int_equal(sb_gas_step(gas, dt), 0);
  }
  Vec f, nat;
  DMCreateGlobalVector(grid->da, &f);
  DMDACreateNaturalVector(grid->da, &nat);
  for (int q = 0; q < NF; q++) {
    VecScatter sc;
    sb_gas_get_field(gas, fields[q], f);
    DMDAGlobalToNaturalBegin(grid->da, f, INSERT_VALUES, nat);
    DMDAGlobalToNaturalEnd(grid->da, f, INSERT_VALUES, nat);
    VecScatterCreateToZero(nat, &sc, &out[q]);
    VecScatterBegin(sc, nat, out[q], INSERT_VALUES, SCATTER_FORWARD);
    VecScatterEnd(sc, nat, out[q], INSERT_VALUES, SCATTER_FORWARD);
    VecScatterDestroy(&sc);
  }
  SbGasMonitor m;
  sb_gas_monitor(gas, &m);
  int size;
  MPI_Comm_size(comm, &size);
  PetscPrintf(comm, "  %d rank(s): outlet T %.6f K, y %.8f, dp %.6f Pa, pressure its %d\n", size,
              m.T_out, m.y_out, m.dp, (int)m.ksp_its);
  VecDestroy(&f);
  VecDestroy(&nat);
  sb_gas_destroy(&gas);
  sb_grid_destroy(&grid);
}

static void test_parallel(void **state) {
  Vec par[NF], ser[NF];
  int rank;
  PetscOptionsSetValue(NULL, "-gas_ksp_rtol", "1e-14");
  PetscOptionsSetValue(NULL, "-gas_ksp_atol", "1e-30");
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  run_case(PETSC_COMM_WORLD, par);
  if (rank == 0) {
    run_case(PETSC_COMM_SELF, ser);
    for (int q = 0; q < NF; q++) {
      double dmax, ref;
      VecNorm(ser[q], NORM_INFINITY, &ref);
      VecAXPY(par[q], -1, ser[q]);
      VecNorm(par[q], NORM_INFINITY, &dmax);
      printf("  %-8s max |parallel - serial| / max |serial| = %.2e\n", sb_gas_field_name(fields[q]),
             dmax / ref);
      assert_true(dmax <= 1e-10 * ref);
      VecDestroy(&ser[q]);
    }
  }
  for (int q = 0; q < NF; q++)
    VecDestroy(&par[q]);
}

int main(int argc, char **argv) {
  PetscInitialize(&argc, &argv, NULL, NULL);
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_parallel)};
  int r = cmocka_run_group_tests(tests, NULL, NULL);
  PetscFinalize();
  return r;
}
