/* The gas' exchange view (sb_gas_get_exchange_view) is the adjoint of the face weighting
 * the momentum predictor gives the cell sources K and f: with jumps of alpha_g (a packed
 * layer with a horizontal gradient, a loose row, a clipped cell, a loose row under the
 * outlet), walls inside the gas (a solid block) and an inflow, the momentum the sources
 * took from the gas in a step (sb_gas_exchange_force, the face sum V_f (K_f u_f - f_f))
 * equals sum_c V (K_c u~_cd - f_cd s_cd) to round-off, while the cell-centred sum
 * sum_c V (K_c u_c - f_cd) (what the parcels received before) differs by more than 1e-3.
 * Where alpha is uniform along d between two interior faces, s = 1 and u~ is the
 * cell-centred velocity. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include <math.h>
#include <string.h>
#include "gas/sb_gas.h"
#include "thermo/sb_thermo.h"

static double alpha_of(PetscInt i, PetscInt j, PetscInt k, PetscInt ny) {
  if (j < 3) return 0.4 + 0.03 * i;
  if (j == 3) return i == 2 && k == 1 ? 0.05 : 0.7; /* 0.05: clipped at alpha_min */
  if (j == 4) return 0.9 + 0.01 * k;
  if (j == ny - 1) return 0.8;
  return 1;
}

static void test_exchange_adjoint(void **state) {
  SbApparatus a;
  memset(&a, 0, sizeof a);
  a.shape = SB_SHAPE_BOX;
  a.base_length = a.top_length = 0.03;
  a.base_width = a.top_width = 0.02;
  a.taper_height = a.height = 0.05;
  SbGasConfig cfg;
  memset(&cfg, 0, sizeof cfg);
  cfg.pressure = 101325;
  cfg.gravity[1] = -9.81;
  cfg.inlet_T = cfg.initial_T = 330;
  cfg.alpha_min = 0.1;
  cfg.sc_t = cfg.pr_t = 0.7;
  cfg.mass_flow = sb_thermo_density(330, 101325, 0) * 0.3 * 0.03 * 0.02;
  SbGrid grid;
  SbGas gas;
  DM dm3;
  Vec s, u, uc;
  assert_int_equal(sb_grid_create(PETSC_COMM_WORLD, &a, 5e-3, &grid), 0);
  const double lo[3] = {0.01, 0.025, 0.005}, hi[3] = {0.02, 0.035, 0.015};
  assert_int_equal(sb_grid_add_solid_box(grid, lo, hi), 0);
  assert_int_equal(sb_grid_finalize(grid), 0);
  assert_int_equal(sb_gas_create(grid, &cfg, &gas), 0);
  assert_int_equal(sb_grid_create_dm(grid, 3, DMDA_STENCIL_BOX, &dm3), 0);
  assert_int_equal(DMCreateGlobalVector(dm3, &s), 0);
  assert_int_equal(DMCreateGlobalVector(dm3, &u), 0);
  assert_int_equal(DMCreateGlobalVector(dm3, &uc), 0);
  PetscInt ny = grid->ny_fluid;
  PetscScalar ***al;
  assert_int_equal(DMDAVecGetArray(grid->da, sb_gas_alpha(gas), &al), 0);
  for (PetscInt k = grid->xs[2]; k < grid->xs[2] + grid->xm[2]; k++)
    for (PetscInt j = grid->xs[1]; j < grid->xs[1] + grid->xm[1]; j++)
      for (PetscInt i = grid->xs[0]; i < grid->xs[0] + grid->xm[0]; i++)
        al[k][j][i] = alpha_of(i, j, k, ny);
  assert_int_equal(DMDAVecRestoreArray(grid->da, sb_gas_alpha(gas), &al), 0);
  /* K and f = K v_p of a bed with some particle velocity field, steady over the steps */
  double Kc[4096][4];
  PetscInt nc = 0;
  for (int step = 0; step < 4; step++) {
    SbGasSource ***Q;
    assert_int_equal(sb_gas_sources_zero(gas), 0);
    assert_int_equal(sb_gas_sources_get(gas, &Q), 0);
    nc = 0;
    for (PetscInt k = grid->xs[2]; k < grid->xs[2] + grid->xm[2]; k++)
      for (PetscInt j = grid->xs[1]; j < grid->xs[1] + grid->xm[1]; j++)
        for (PetscInt i = grid->xs[0]; i < grid->xs[0] + grid->xm[0]; i++, nc++) {
          assert_true(nc < 4096);
          double K = 0, v[3] = {0, 0, 0};
          if (sb_grid_cell_type(grid, i, j, k) == SB_CELL_FLUID && alpha_of(i, j, k, ny) < 1) {
            K = 2e3 * (1 + 0.3 * sin(i + 2.0 * j + 3.0 * k));
            v[0] = 0.05 * cos(i + k), v[1] = 0.1 * sin(j + 0.5 * i), v[2] = -0.03 * cos(k * j);
          }
          Q[k][j][i].K = K;
          Kc[nc][0] = K;
          for (int d = 0; d < 3; d++)
            Q[k][j][i].f[d] = Kc[nc][1 + d] = K * v[d];
        }
    assert_int_equal(sb_gas_sources_restore(gas, &Q), 0);
    assert_int_equal(sb_gas_step(gas, 5e-4), 0);
  }
  double Fg[3];
  assert_int_equal(sb_gas_exchange_force(gas, Fg), 0);
  assert_int_equal(sb_gas_get_exchange_view(gas, s, u), 0);
  assert_int_equal(sb_gas_get_velocity(gas, uc), 0);
  const PetscScalar *S, *U, *UC;
  assert_int_equal(VecGetArrayRead(s, &S), 0);
  assert_int_equal(VecGetArrayRead(u, &U), 0);
  assert_int_equal(VecGetArrayRead(uc, &UC), 0);
  const double V = grid->h * grid->h * grid->h;
  double Fa[3] = {0, 0, 0}, Fc[3] = {0, 0, 0}, scale[3] = {0, 0, 0}, eu = 0;
  int nuni = 0;
  PetscInt q = 0;
  for (PetscInt k = grid->xs[2]; k < grid->xs[2] + grid->xm[2]; k++)
    for (PetscInt j = grid->xs[1]; j < grid->xs[1] + grid->xm[1]; j++)
      for (PetscInt i = grid->xs[0]; i < grid->xs[0] + grid->xm[0]; i++, q++) {
        if (sb_grid_cell_type(grid, i, j, k) != SB_CELL_FLUID) {
          for (int d = 0; d < 3; d++)
            assert_true(S[3 * q + d] == 0 && U[3 * q + d] == 0);
          continue;
        }
        for (int d = 0; d < 3; d++) {
          Fa[d] += V * (Kc[q][0] * U[3 * q + d] - Kc[q][1 + d] * S[3 * q + d]);
          Fc[d] += V * (Kc[q][0] * UC[3 * q + d] - Kc[q][1 + d]);
          scale[d] += V * (fabs(Kc[q][0] * U[3 * q + d]) + fabs(Kc[q][1 + d] * S[3 * q + d]));
        }
        /* y in row 1 of the packed layer: alpha uniform along y between interior
         * faces (the solid block lies higher) */
        if (j == 1) {
          eu = fmax(eu, fabs(S[3 * q + 1] - 1) + fabs(U[3 * q + 1] - UC[3 * q + 1]));
          nuni++;
        }
      }
  assert_int_equal(VecRestoreArrayRead(uc, &UC), 0);
  assert_int_equal(VecRestoreArrayRead(u, &U), 0);
  assert_int_equal(VecRestoreArrayRead(s, &S), 0);
  for (int d = 0; d < 3; d++) {
    double ea = fabs(Fa[d] - Fg[d]) / scale[d], ec = fabs(Fc[d] - Fg[d]) / scale[d];
    printf("  d = %d: gas loses %.9e N; adjoint view %.9e N (%.1e); cell-centred %.9e N "
           "(%.1e)\n",
           d, Fg[d], Fa[d], ea, Fc[d], ec);
    assert_true(ea < 1e-12);
    assert_true(ec > 1e-3);
  }
  printf("  uniform alpha along y (%d cells): max |s - 1| + |u~ - u_c| = %.1e\n", nuni, eu);
  assert_true(nuni > 0);
  assert_true(eu < 1e-14);
  VecDestroy(&s);
  VecDestroy(&u);
  VecDestroy(&uc);
  DMDestroy(&dm3);
  sb_gas_destroy(&gas);
  sb_grid_destroy(&grid);
}

int main(int argc, char **argv) {
  PetscInitialize(&argc, &argv, NULL, NULL);
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_exchange_adjoint)};
  int r = cmocka_run_group_tests(tests, NULL, NULL);
  PetscFinalize();
  return r;
}
