/* ctest: ranks 2 */
/* The porous-plate distributor (SbGasConfig.distributor_dp, gas.distributor_pressure_drop)
 * on three separate 1 x 1-cell channels of one box (the rest of the section solid), each
 * with its own fixed exchange coefficient K_c, that meet only at the outlet (p = 0): three
 * resistances in parallel, fed from one plenum through the plate.
 *
 * A channel of length L = (ny - 1/2) h from the inlet cell's centre to the outlet face,
 * alpha = 1, density rho, superficial mass flux phi: at steady state every face of it
 * carries phi (continuity) and its momentum balance is K u + 8 mu u/h^2 = -dp/dy (the
 * four no-slip walls at half a cell), so p_c = R_c phi with R_c = (K_c + 8 mu/h^2) L/rho.
 * The plate passes phi_c = phi_in (1 + (pbar - p_c)/dp_d), i.e. p_c + r phi_c = pbar + dp_d
 * = P0 (the plenum) with r = dp_d/phi_in; so phi_c = P0/(r + R_c) and, with the mass flow
 * fixed, phi_c/phi_in = N w_c/sum w, w_c = 1/(r + R_c).
 *
 * Checked: (1) dp_d = 0: uniform inflow although the inlet pressures differ by a factor 4;
 * (2) every step's inflow (the monitor's mass_in) is the mass flow to round-off (1e-12);
 * (3) the steady split matches the analytic one to 1e-4 of phi_in for dp_d = 20, 100 and
 * 500 Pa (bed drops 35-138 Pa); (4) a larger dp_d gives a more uniform split; (5) a
 * channel whose pressure exceeds the plenum's (an isothermal mass source in it) is closed:
 * no inflow there (1e-4 of phi_in), the other two carry the mass flow and split it as two
 * resistances behind the plate (1e-4).  On 2 ranks (ctest physics/gas_distributor_np2)
 * the channels lie on both ranks.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include "gas_common.h"

#define NCH 3
static const PetscInt ch_i[NCH] = {2, 4, 6}; /* channel columns (k = 2) */
#define CH_K 2
static const double ch_K[NCH] = {1000, 2000, 4000};

typedef struct {
  double phi[NCH], p[NCH]; /* steady inlet-cell flux (rho alpha u_y) and pressure */
  double max_in_err;       /* max over steps of |inflow/(M dt) - 1| */
  double R[NCH], phi_in;
} Result;

/* Runs the channels with plate drop dp (Pa) and a mass source S (kg/(m3 s)) in channel 2. */
static void run(double dp, double S, Result *res) {
  const double h = 0.01, H = 12 * h, U = 0.3, dt = 1e-3;
  SbApparatus app = gas_test_box(7 * h, 3 * h, H);
  SbGrid grid;
  SbGas gas;
  SbGasConfig cfg = gas_test_config(0);
  double rho = sb_thermo_density(cfg.initial_T, cfg.pressure, 0),
         mu = sb_thermo_viscosity(cfg.initial_T, 0);
  cfg.mass_flow = rho * U * NCH * h * h;
  cfg.distributor_dp = dp;
  assert_int_equal(sb_grid_create(PETSC_COMM_WORLD, &app, h, &grid), 0);
  assert_int_equal(grid->n[0], 9); /* 7 x 3 fluid cells and the solid margin */
  assert_int_equal(grid->n[2], 5);
  for (PetscInt k = 0; k < grid->n[2]; k++)
    for (PetscInt i = 0; i < grid->n[0]; i++) {
      int open = 0;
      for (int c = 0; c < NCH; c++)
        open |= (i == ch_i[c] && k == CH_K);
      if (open) continue;
      double lo[3] = {grid->origin[0] + (i + 0.1) * h, -1, grid->origin[2] + (k + 0.1) * h};
      double hi[3] = {grid->origin[0] + (i + 0.9) * h, 1, grid->origin[2] + (k + 0.9) * h};
      assert_int_equal(sb_grid_add_solid_box(grid, lo, hi), 0);
    }
  assert_int_equal(sb_grid_finalize(grid), 0);
  assert_true(fabs(sb_grid_inlet_area(grid) - NCH * h * h) < 1e-12 * h * h);
  assert_int_equal(sb_gas_create(grid, &cfg, &gas), 0);
  const double L = (grid->ny_fluid - 0.5) * h;
  res->phi_in = cfg.mass_flow / (NCH * h * h);
  for (int c = 0; c < NCH; c++)
    res->R[c] = (ch_K[c] + 8 * mu / (h * h)) * L / rho;
  res->max_in_err = 0;
  SbGasMonitor m0, m1;
  assert_int_equal(sb_gas_monitor(gas, &m0), 0);
  for (int s = 0; s < 150; s++) {
    SbGasSource ***src;
    assert_int_equal(sb_gas_sources_zero(gas), 0);
    assert_int_equal(sb_gas_sources_get(gas, &src), 0);
    for (PetscInt k = grid->xs[2]; k < grid->xs[2] + grid->xm[2]; k++)
      for (PetscInt j = grid->xs[1]; j < grid->xs[1] + grid->xm[1]; j++)
        for (PetscInt i = grid->xs[0]; i < grid->xs[0] + grid->xm[0]; i++)
          for (int c = 0; c < NCH; c++)
            if (i == ch_i[c] && k == CH_K) {
              src[k][j][i].K = ch_K[c];
              if (c == 2) /* gas at the cell's temperature: isothermal */
                src[k][j][i].mass = S, src[k][j][i].h_ex = S * sb_thermo_enthalpy(cfg.initial_T, 0);
            }
    assert_int_equal(sb_gas_sources_restore(gas, &src), 0);
    assert_int_equal(sb_gas_step(gas, dt), 0);
    assert_int_equal(sb_gas_monitor(gas, &m1), 0);
    double e = fabs((m1.mass_in - m0.mass_in) / (cfg.mass_flow * dt) - 1);
    res->max_in_err = PetscMax(res->max_in_err, e);
    m0 = m1;
  }
  double loc[2 * NCH] = {0}, all[2 * NCH];
  for (int c = 0; c < NCH; c++) {
    double x[3];
    SbGasSample g;
    sb_grid_cell_center(grid, ch_i[c], 0, CH_K, x);
    if (sb_gas_sample(gas, x, PETSC_FALSE, &g)) {
      loc[c] = g.rho * g.alpha * g.u[1];
      loc[NCH + c] = g.p;
    }
  }
  MPI_Allreduce(loc, all, 2 * NCH, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
  /* on 2 ranks the inlet cells are on both (ranks split the section) */
  PetscMPIInt size;
  int mine = 0, holders;
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  for (int c = 0; c < NCH; c++)
    mine |= grid->xs[1] == 0 && ch_i[c] >= grid->xs[0] && ch_i[c] < grid->xs[0] + grid->xm[0] &&
            CH_K >= grid->xs[2] && CH_K < grid->xs[2] + grid->xm[2];
  MPI_Allreduce(&mine, &holders, 1, MPI_INT, MPI_SUM, PETSC_COMM_WORLD);
  assert_int_equal(holders, PetscMin(size, 2));
  for (int c = 0; c < NCH; c++)
    res->phi[c] = all[c], res->p[c] = all[NCH + c];
  sb_gas_destroy(&gas);
  sb_grid_destroy(&grid);
}

static void test_uniform(void **state) {
  Result r;
  run(0, 0, &r);
  PetscPrintf(PETSC_COMM_WORLD, "  dp_d = 0: phi/phi_in %.9f %.9f %.9f, p_c %.4g %.4g %.4g Pa\n",
              r.phi[0] / r.phi_in, r.phi[1] / r.phi_in, r.phi[2] / r.phi_in, r.p[0], r.p[1],
              r.p[2]);
  assert_true(r.max_in_err < 1e-12);
  assert_true(r.p[2] > 3 * r.p[0]); /* the channels' inlet pressures differ */
  for (int c = 0; c < NCH; c++)
    assert_true(fabs(r.phi[c] / r.phi_in - 1) < 1e-6);
}

static void test_split(void **state) {
  const double dps[3] = {20, 100, 500};
  double spread[3];
  for (int q = 0; q < 3; q++) {
    Result r;
    run(dps[q], 0, &r);
    double w[NCH], sw = 0, rr = dps[q] / r.phi_in;
    for (int c = 0; c < NCH; c++)
      sw += w[c] = 1 / (rr + r.R[c]);
    double err = 0;
    for (int c = 0; c < NCH; c++)
      err = PetscMax(err, fabs(r.phi[c] / r.phi_in - NCH * w[c] / sw));
    spread[q] = (r.phi[0] - r.phi[2]) / r.phi_in;
    PetscPrintf(PETSC_COMM_WORLD,
                "  dp_d = %g Pa (bed %.3g-%.3g Pa): phi/phi_in %.6f %.6f %.6f, analytic %.6f "
                "%.6f %.6f (max error %.2e); inflow error %.2e\n",
                dps[q], r.R[0] * r.phi_in, r.R[2] * r.phi_in, r.phi[0] / r.phi_in,
                r.phi[1] / r.phi_in, r.phi[2] / r.phi_in, NCH * w[0] / sw, NCH * w[1] / sw,
                NCH * w[2] / sw, err, r.max_in_err);
    assert_true(r.max_in_err < 1e-12);
    assert_true(err < 1e-4);
    assert_true(spread[q] > 0.01); /* the plate lets the loose channel take more */
  }
  assert_true(spread[1] < spread[0]);
  assert_true(spread[2] < spread[1]);
}

/* A mass source in channel 2 lifts its inlet pressure above the plenum's: the plate passes
 * nothing there (clipped, not backflow), channels 0 and 1 carry the whole mass flow. */
static void test_clip(void **state) {
  Result r;
  run(20, 30, &r);
  PetscPrintf(PETSC_COMM_WORLD, "  clipped: phi/phi_in %.6f %.6f %.6f; inflow error %.2e\n",
              r.phi[0] / r.phi_in, r.phi[1] / r.phi_in, r.phi[2] / r.phi_in, r.max_in_err);
  assert_true(r.max_in_err < 1e-12);
  double f2 = r.phi[2] - 30 * 0.5 * 0.01; /* channel 2's inlet face: its centre less S h/2 */
  PetscPrintf(PETSC_COMM_WORLD, "  channel 2's inlet face %.3g phi_in\n", f2 / r.phi_in);
  assert_true(fabs(r.phi[0] + r.phi[1] - NCH * r.phi_in) < 1e-4 * r.phi_in);
  assert_true(fabs(f2) < 1e-4 * r.phi_in);
  /* the open channels 0 and 1 share the plenum as in test_split, with channel 2 closed */
  double rr = 20 / r.phi_in, w0 = 1 / (rr + r.R[0]), w1 = 1 / (rr + r.R[1]);
  double e0 = fabs(r.phi[0] / r.phi_in - NCH * w0 / (w0 + w1));
  PetscPrintf(PETSC_COMM_WORLD, "  open channels: analytic %.6f %.6f (error %.2e)\n",
              NCH * w0 / (w0 + w1), NCH * w1 / (w0 + w1), e0);
  assert_true(e0 < 1e-4);
}

int main(int argc, char **argv) {
  PetscInitialize(&argc, &argv, NULL, NULL);
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_uniform), cmocka_unit_test(test_split),
                                     cmocka_unit_test(test_clip)};
  int r = cmocka_run_group_tests(tests, NULL, NULL);
  PetscFinalize();
  return r;
}
