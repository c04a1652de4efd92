/* Balances through an empty column (cylinder: staircase walls), gravity and Smagorinsky
 * on: a step in inlet temperature (20 -> 85 degC) and humidity (0 -> 0.02) at t = 0, plus
 * a nozzle point source of warm air.  Mass, vapour and energy (sensible enthalpy):
 *   stored(t) - stored(0) = in - out + sources     to 1e-8 of what came in.
 * Also: the outlet temperature rises towards the inlet one, and the mass stored follows
 * the ideal-gas density (the continuity target) to a small lag.  Run twice: with uniform
 * inflow and behind a porous-plate distributor of 0.05 Pa (SbGasConfig.distributor_dp, of
 * the order of the inlet's pressure differences: the inflow moves, faces may close).
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include "gas_common.h"

static void check_balance(const char *what, double stored0, double stored, double in, double out,
                          double src) {
  double err = fabs((stored - stored0) - (in - out + src)) / fabs(in);
  PetscPrintf(PETSC_COMM_WORLD,
              "  %-7s in %.9e out %.9e sources %.3e stored %+.9e: imbalance %.2e of in\n", what, in,
              out, src, stored - stored0, err);
  assert_true(err < 1e-8);
}

static void test_balance(void **state) {
  const double D = 0.04, H = 0.1, h = 5e-3, dp_plate = *state ? *(const double *)*state : 0;
  SbApparatus app = gas_test_box(D, D, H);
  app.shape = SB_SHAPE_CYLINDER;
  app.base_diameter = app.top_diameter = D;
  SbGrid grid;
  SbGas gas;
  SbGasConfig cfg = gas_test_config(0);
  cfg.gravity[1] = -9.81;
  cfg.smagorinsky = PETSC_TRUE;
  cfg.distributor_dp = dp_plate;
  double rho = sb_thermo_density(358.15, cfg.pressure, 0.02);
  assert_int_equal(sb_grid_create(PETSC_COMM_WORLD, &app, h, &grid), 0);
  double s0[3] = {0, 0, 0}, s1[3] = {0, 0.01, 0};
  assert_int_equal(sb_grid_add_solid_cylinder(grid, s0, s1, 0.004), 0); /* a nozzle shaft */
  assert_int_equal(sb_grid_finalize(grid), 0);
  assert_int_equal(sb_gas_create(grid, &cfg, &gas), 0);
  double A = sb_grid_inlet_area(grid);
  assert_int_equal(sb_gas_set_inlet(gas, rho * 0.3 * A, 358.15, 0.02), 0);
  SbGasPointSource noz = {
      .x = {0.0025, 0.0125, 0.0025}, .mass_rate = 2e-5, .velocity = {0, 2, 0}, .T = 343.15, .y = 0};
  PetscInt id;
  assert_int_equal(sb_gas_point_source_add(gas, &noz, &id), 0);
  SbGasMonitor m0, m;
  assert_int_equal(sb_gas_monitor(gas, &m0), 0);
  const double dt = 2e-3;
  for (int s = 0; s < 300; s++)
    assert_int_equal(sb_gas_step(gas, dt), 0);
  assert_int_equal(sb_gas_monitor(gas, &m), 0);
  PetscPrintf(PETSC_COMM_WORLD, "  after %.3f s: CFL %.3f, outlet T %.2f K, y %.5f, dp %.3f Pa\n",
              m.time, m.cfl, m.T_out, m.y_out, m.dp);
  check_balance("mass", m0.mass, m.mass, m.mass_in, m.mass_out, m.mass_source);
  check_balance("vapour", m0.vapour, m.vapour, m.vapour_in, m.vapour_out, m.vapour_source);
  check_balance("energy", m0.energy, m.energy, m.energy_in, m.energy_out, m.energy_source);
  assert_true(m.T_out > 345 && m.T_out < 358.15 + 1e-9);
  assert_true(m.y_out > 0.015 && m.y_out <= 0.02 + 1e-12);
  /* Stored mass against the ideal-gas mass of the fields. */
  Vec T, y;
  DMCreateGlobalVector(grid->da, &T);
  VecDuplicate(T, &y);
  sb_gas_get_field(gas, SB_GAS_FIELD_T, T);
  sb_gas_get_field(gas, SB_GAS_FIELD_Y, y);
  const PetscScalar ***Ta, ***ya;
  double loc = 0, all;
  DMDAVecGetArrayRead(grid->da, T, &Ta);
  DMDAVecGetArrayRead(grid->da, y, &ya);
  for (PetscInt k = grid->xs[2]; k < grid->xs[2] + grid->xm[2]; k++)
    for (PetscInt j = grid->xs[1]; j < grid->xs[1] + grid->xm[1]; j++)
      for (PetscInt i = grid->xs[0]; i < grid->xs[0] + grid->xm[0]; i++)
        if (sb_grid_cell_type(grid, i, j, k) == SB_CELL_FLUID)
          loc += sb_thermo_density(Ta[k][j][i], cfg.pressure, ya[k][j][i]) * h * h * h;
  DMDAVecRestoreArrayRead(grid->da, T, &Ta);
  DMDAVecRestoreArrayRead(grid->da, y, &ya);
  MPI_Allreduce(&loc, &all, 1, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
  PetscPrintf(PETSC_COMM_WORLD,
              "  stored mass %.6e kg vs ideal gas of the fields %.6e kg (rel. %.2e)\n", m.mass, all,
              fabs(m.mass / all - 1));
  assert_true(fabs(m.mass / all - 1) < 5e-3);
  VecDestroy(&T);
  VecDestroy(&y);
  sb_gas_destroy(&gas);
  sb_grid_destroy(&grid);
}

int main(int argc, char **argv) {
  PetscInitialize(&argc, &argv, NULL, NULL);
  static double plate = 0.05; /* Pa: a porous-plate distributor that moves the inflow */
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_balance),
      cmocka_unit_test_prestate_setup_teardown(test_balance, NULL, NULL, &plate)};
  int r = cmocka_run_group_tests(tests, NULL, NULL);
  PetscFinalize();
  return r;
}
