/* Bed pressure drop of the paper's particles (650 um, 1400 kg/m3, delta_CG = 4) in N2 at
 * 85 degC, two points of the fluidisation curve:
 *   fixed bed at U = 0.5 u_mf (Wen-Yu): dp = sum_rows h [150 mu U (1-e)^2/(e^3 d^2)
 *     + 1.75 rho U^2 (1-e)/(e^3 d)] (Ergun, e the area-mean gas fraction of the row) within
 *     5 %, with the drag law of Gidaspow (Ergun below e = 0.8, so the test checks the
 *     coupling, not the law).  Ergun with the bulk voidage of the parcels (L = 2 <y>) is
 *     printed too: at e = 0.43 a 1 % error in e is 10 % in dp, and L is uncertain by a
 *     fraction of a parcel;
 *   fluidised at U = 1.6 u_mf: the mean vertical fluid force (drag + pressure gradient)
 *     on the parcels, less their momentum change over the window (the bed slugs in this
 *     narrow duct), and the gas-side distributor pressure (monitors' dp_bed, time mean less
 *     the same momentum term) both equal the buoyant bed weight within 3 % (the issue's
 *     criterion); the parcels' momentum balance (fluid force + walls - gravity = momentum
 *     change) closes within 1e-5 of the weight (the half kicks at the window's ends;
 *     4e-7 measured; the window one step short, as it was, gives 3e-3).  The gas' face
 *     drag is af^2 times the mean of K/alpha^2 of the two cells (sb_gas.c, exact Ergun
 *     over a packed layer); the parcels feel its adjoint, beta (u~ - s v) per direction
 *     (sb_gas_get_exchange_view), so that what the gas loses where alpha jumps (the bed
 *     surface, the floor row) is what they receive.  With the cell-centred drag the gas
 *     side was 3.2 % above W/A (docs/coupling.md).  The gap between the two is printed.
 * The measured dp is the distributor pressure less the gas column's weight (monitors).
 * A 5.46 cm square duct, 7 x 7 cells of 7.8 mm (3 parcel diameters), 6000 parcels. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "couple/sb_monitor.h"
#include "couple_common.h"

static double momentum_y(SbCouple c) {
  SbParticles *p = sb_dem_particles(sb_couple_dem(c));
  double s = 0;
  for (int i = 0; i < p->n_owned; i++)
    s += p->mass[i] * p->v[3 * i + 1];
  return s;
}

/* The walls' (floor included) vertical impulse on the parcels so far, N s. */
static double walls_impulse_y(SbDem dem) {
  double s = 0, J[3];
  for (int w = 0; w < sb_dem_n_walls(dem); w++) {
    sb_dem_wall_impulse(dem, w, J);
    s += J[1];
  }
  return s;
}

/* Mean of dp over the last t_avg of t_run; *dP: the parcels' momentum change over it, *Ff
 * the mean vertical fluid force (drag + pressure gradient) on them, *Fw the walls' (floor
 * included), N. */
static double run_mean_dp(SbCouple c, double t_run, double t_avg, double *dP, double *Ff,
                          double *Fw) {
  int n = (int)round(t_run / sb_couple_config(c)->dt),
      na = (int)round(t_avg / sb_couple_config(c)->dt), k = 0;
  double s = 0, I0 = 0, J0 = 0;
  for (int q = 0; q < n; q++) {
    assert_int_equal(sb_couple_step(c), 0);
    if (q == n - na - 1) { /* the state before the window's first step */
      SbCoupleTotals t;
      sb_couple_totals(c, &t);
      *dP = -momentum_y(c);
      I0 = t.impulse_particles[1];
      J0 = walls_impulse_y(sb_couple_dem(c));
    }
    if (q >= n - na) {
      SbCoupleMonitor m;
      assert_int_equal(sb_couple_monitor(c, &m), 0);
      s += m.dp_bed - m.dp_gas;
      k++;
    }
  }
  *dP += momentum_y(c);
  SbCoupleTotals t;
  sb_couple_totals(c, &t);
  *Ff = (t.impulse_particles[1] - I0) / t_avg;
  *Fw = (walls_impulse_y(sb_couple_dem(c)) - J0) / t_avg;
  return s / k;
}

/* Ergun summed over the gas rows with their area-mean gas fraction. */
static double ergun_rows(SbGas gas, double U, double rho, double mu) {
  SbGrid g = sb_gas_grid(gas);
  const PetscScalar ***A;
  double dp = 0;
  assert_int_equal(DMDAVecGetArrayRead(g->da, sb_gas_alpha(gas), &A), 0);
  for (PetscInt j = 0; j < g->ny_fluid; j++) {
    double s = 0;
    int n = 0;
    for (PetscInt k = 0; k < g->n[2]; k++)
      for (PetscInt i = 0; i < g->n[0]; i++)
        if (sb_grid_cell_type(g, i, j, k) == SB_CELL_FLUID) s += A[k][j][i], n++;
    double e = s / n;
    if (e >= 1) continue;
    dp += g->h * (150 * mu * U * (1 - e) * (1 - e) / (e * e * e * CPL_DP * CPL_DP) +
                  1.75 * rho * U * U * (1 - e) / (e * e * e * CPL_DP));
  }
  assert_int_equal(DMDAVecRestoreArrayRead(g->da, sb_gas_alpha(gas), &A), 0);
  return dp;
}

static void test_fluidisation_points(void **state) {
  const double ax = 0.0546, H = 0.2, h = 0.0078, dpar = 4 * CPL_DP;
  const long long N = 6000;
  double rho = sb_thermo_density(CPL_T85, 101325, 0), mu = sb_thermo_viscosity(CPL_T85, 0);
  double umf = sb_closure_umf_wenyu(CPL_DP, CPL_RHO, rho, mu), A = ax * ax;
  SbApparatus app = cpl_box(ax, ax, H);
  SbGasConfig gc = cpl_gas_config(CPL_T85, rho * 0.5 * umf * A);
  SbGrid grid;
  SbGas gas;
  SbDem dem;
  SbCouple cpl;
  SbDemParams dp = cpl_dem_params();
  SbCoupleConfig cc = cpl_config("gidaspow", 4);
  cc.heat = PETSC_FALSE;
  assert_int_equal(sb_grid_create(PETSC_COMM_WORLD, &app, h, &grid), 0);
  assert_int_equal(sb_grid_finalize(grid), 0);
  assert_int_equal(sb_gas_create(grid, &gc, &gas), 0);
  assert_int_equal(sb_dem_create(&dp, &dem), 0);
  assert_int_equal(cpl_box_bed(dem, ax, ax, H, N, dpar, 5), 0);
  assert_int_equal(sb_couple_create(gas, dem, &cc, &cpl), 0);
  SbParticles *p = sb_dem_particles(dem);
  double Vp = M_PI / 6 * dpar * dpar * dpar, M = 0;
  for (int i = 0; i < p->n_owned; i++)
    M += p->mass[i];
  const double Mg = -M * sb_dem_params(dem)->gravity[1], W = Mg * (1 - rho / CPL_RHO) / A;

  /* fixed bed */
  double U = 0.5 * umf;
  double dP, Ff, Fw, dp1 = run_mean_dp(cpl, 0.2, 0.05, &dP, &Ff, &Fw), ym = 0;
  for (int i = 0; i < p->n_owned; i++)
    ym += p->x[3 * i + 1] / p->n_owned;
  double L = 2 * ym, e = 1 - N * Vp / (A * L);
  double erg = L * (150 * mu * U * (1 - e) * (1 - e) / (e * e * e * CPL_DP * CPL_DP) +
                    1.75 * rho * U * U * (1 - e) / (e * e * e * CPL_DP));
  double ergr = ergun_rows(gas, U, rho, mu), err1 = fabs(dp1 - ergr) / ergr;
  printf("  u_mf (Wen-Yu) %.4f m/s; fixed bed at %.4f m/s: dp %.2f Pa; Ergun over the rows %.2f "
         "Pa, error %.2f %%; "
         "Ergun with the bulk L %.4f m, eps %.4f: %.2f Pa (%+.1f %%)\n",
         umf, U, dp1, ergr, 100 * err1, L, e, erg, 100 * (dp1 - erg) / erg);
  assert_true(err1 < 0.05);

  /* fluidised */
  U = 1.6 * umf;
  assert_int_equal(sb_gas_set_inlet(gas, rho * U * A, CPL_T85, 0), 0);
  const double t_avg = 0.3;
  double dp2 = run_mean_dp(cpl, 0.45, t_avg, &dP, &Ff, &Fw);
  double dp2c = dp2 - dP / (A * t_avg), err2 = fabs(dp2c - W) / W;
  double Fc = (Ff - dP / t_avg) / A, err3 = fabs(Fc - W) / W;
  printf(
      "  fluidised at %.4f m/s (slugging in this narrow duct): mean dp over %.2f s %.2f Pa, less "
      "the parcels' momentum change / (A t) %.2f Pa; buoyant weight / area %.2f Pa, error %.2f "
      "%%\n",
      U, t_avg, dp2, dp2c, W, 100 * err2);
  printf("  fluidised: fluid force on the parcels / A less their momentum change %.2f Pa, error "
         "%.2f %%; "
         "gas-side dp exceeds it by %.2f %%\n",
         Fc, 100 * err3, 100 * (dp2c - Fc) / Fc);
  /* the parcels' momentum balance over the window: fluid force (it carries the buoyancy)
   * + walls - gravity = momentum change; only the half kicks at the window's ends differ */
  double bal = (Ff + Fw - Mg - dP / t_avg) / Mg;
  printf("  fluidised: the walls and the floor carry %.2f %% of the weight; momentum balance "
         "%.2e of it\n",
         100 * Fw / Mg, bal);
  assert_true(err3 < 0.03);
  assert_true(err2 < 0.03);
  assert_true(fabs(bal) < 1e-5);
  sb_couple_destroy(&cpl);
  sb_dem_destroy(&dem);
  sb_gas_destroy(&gas);
  sb_grid_destroy(&grid);
}

int main(int argc, char **argv) {
  if (PetscInitialize(&argc, &argv, NULL, NULL)) return 1;
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_fluidisation_points)};
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  PetscFinalize();
  return rc;
}
