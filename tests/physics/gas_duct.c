/* Laminar flow in a square duct: the developed velocity profile converges to the analytic
 * series solution at second order under refinement.
 *
 * mu lap(v) = -G on [-a/2, a/2]^2, v = 0 on the walls:
 *
 *   v(x, z) = sum_{n odd} 4 G a^2 (-1)^((n-1)/2) / (mu n^3 pi^3)
 *             [1 - cosh(n pi z/a) / cosh(n pi/2)] cos(n pi x/a),
 *   mean    = G a^2/(12 mu) [1 - 192/pi^5 sum_{n odd} tanh(n pi/2)/n^5].
 *
 * The mean is fixed by the inlet mass flow; the profile is compared at y = 1.5 a, half-way
 * up a duct 3 a long (Re = 0.5: developed there to about 1e-4), after 8 viscous time
 * constants a^2/(2 pi^2 nu) from rest.
 */

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include "gas_common.h"

static double duct_shape(double x, double z, double a) /* v mu/(G a^2) */
{
  double s = 0;
  for (int n = 1; n < 200; n += 2) {
    double q = n * M_PI;
    s += 4 * (((n - 1) / 2) % 2 ? -1 : 1) / (q * q * q) * (1 - cosh(q * z / a) / cosh(q / 2)) *
         cos(q * x / a);
  }
  return s;
}

static double duct_mean_shape(void) {
  double s = 0;
  for (int n = 1; n < 200; n += 2)
    s += tanh(n * M_PI / 2) / pow(n, 5);
  return (1 - 192 / pow(M_PI, 5) * s) / 12;
}

/* Relative L2 error of the developed profile on an N x N cross-section. */
static double duct_error(int N, double *linf) {
  const double a = 0.01, h = a / N, Re = 0.5;
  SbApparatus app = gas_test_box(a, a, 3 * a);
  SbGrid grid;
  SbGas gas;
  SbGasConfig cfg = gas_test_config(0);
  double rho = sb_thermo_density(cfg.initial_T, cfg.pressure, 0),
         mu = sb_thermo_viscosity(cfg.initial_T, 0);
  double nu = mu / rho, U = Re * nu / a;
  cfg.mass_flow = rho * U * a * a;
  assert_int_equal(sb_grid_create(PETSC_COMM_WORLD, &app, h, &grid), 0);
  assert_int_equal(sb_grid_finalize(grid), 0);
  assert_int_equal(sb_gas_create(grid, &cfg, &gas), 0);
  double dt = 0.15 * h * h / nu, tau = a * a / (2 * M_PI * M_PI * nu);
  int steps = (int)ceil(8 * tau / dt);
  for (int s = 0; s < steps; s++)
    assert_int_equal(sb_gas_step(gas, dt), 0);
  double G = U * mu / (a * a * duct_mean_shape()); /* -dp/dy of the developed flow */
  double loc[3] = {0, 0, 0}, all[3];
  for (PetscInt k = grid->xs[2]; k < grid->xs[2] + grid->xm[2]; k++)
    for (PetscInt i = grid->xs[0]; i < grid->xs[0] + grid->xm[0]; i++) {
      PetscInt j = 3 * N / 2;
      if (!sb_grid_owns(grid, i, j, k) || sb_grid_cell_type(grid, i, j, k) != SB_CELL_FLUID)
        continue;
      double x[3];
      SbGasSample smp;
      sb_grid_cell_center(grid, i, j, k, x);
      x[1] = 1.5 * a;
      assert_true(sb_gas_sample(gas, x, PETSC_FALSE, &smp));
      double ex = G * a * a / mu * duct_shape(x[0], x[2], a);
      loc[0] += (smp.u[1] - ex) * (smp.u[1] - ex);
      loc[1] += ex * ex;
      loc[2] = fmax(loc[2], fabs(smp.u[1] - ex) / (G * a * a / mu * duct_shape(0, 0, a)));
    }
  MPI_Allreduce(loc, all, 2, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
  MPI_Allreduce(&loc[2], &all[2], 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  *linf = all[2];
  PetscPrintf(PETSC_COMM_WORLD,
              "  N = %2d: %d steps, L2 error %.3e, max error %.3e (of the centre velocity)\n", N,
              steps, sqrt(all[0] / all[1]), all[2]);
  sb_gas_destroy(&gas);
  sb_grid_destroy(&grid);
  return sqrt(all[0] / all[1]);
}

/* Levels from -duct_levels (default 8,16; scripts/validate-gas.sh runs 8,16,32). */
static void test_duct_order(void **state) {
  PetscInt lv[8] = {8, 16}, n = 8;
  PetscBool set;
  PetscOptionsGetIntArray(NULL, NULL, "-duct_levels", lv, &n, &set);
  if (!set) n = 2;
  double e[8], m[8], order = 0;
  for (PetscInt l = 0; l < n; l++) {
    e[l] = duct_error((int)lv[l], &m[l]);
    if (l) {
      order = log(e[l - 1] / e[l]) / log((double)lv[l] / lv[l - 1]);
      PetscPrintf(
          PETSC_COMM_WORLD, "  N %d -> %d: observed order (L2) %.2f, (max) %.2f; expected 2\n",
          (int)lv[l - 1], (int)lv[l], order, log(m[l - 1] / m[l]) / log((double)lv[l] / lv[l - 1]));
    }
  }
  assert_true(order > 1.8 && order < 2.3);
  /* The wall-adjacent ghost condition shifts a plane Poiseuille profile by h^2/8, i.e.
   * 1.5/N^2 of the mean: the error must stay within twice that. */
  assert_true(e[n - 1] < 3.0 / (lv[n - 1] * lv[n - 1]));
}

int main(int argc, char **argv) {
  PetscInitialize(&argc, &argv, NULL, NULL);
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_duct_order)};
  int r = cmocka_run_group_tests(tests, NULL, NULL);
  PetscFinalize();
  return r;
}
