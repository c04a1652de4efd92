/* One wet parcel held in a steady stream of hot dry gas dries at the rate of (8)-(10):
 * its surface water M_s(t) and temperature follow a direct RK4 integration of
 *   dM/dt = -cg^3 beta pi d^2 phi_wet(M/cg^3) rho_g (y*(T_p) - y),
 *   C dT/dt = -M' (L + h_v(T_p) - c_l (T_p - T_ref)),  C = m c_p + M c_l,
 * (beta = Sh D/d with Gunn's Sh, Sc for Pr; phi_wet of Kariuki (9)-(10)) driven by the gas
 * of the parcel's cell as the coupled scheme sees it (y^{n+1}, T, rho, u of each step).
 * Also: the film dries (the wet flag drops) when M_s/cg^3 falls below the threshold, the
 * gas gains exactly the water the film lost, and the parcel's energy change equals the
 * latent heat plus the vapour enthalpy given to the gas.  No gas-particle heat transfer
 * here (that is the coupling's, tested in couple_heat). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include "closure/sb_closure.h"
#include "gas_common.h"
#include "spray/sb_spray.h"
#include "track/sb_film.h"
#include <petscsys.h>

typedef struct {
  double u[3], T, y, rho, mu, D, alpha;
} Gas;

/* The reference rate, written out from the paper's formulas (with DESIGN.md's
 * corrections) instead of calling the closures it checks: Gunn's (5) with Sc for Pr (the
 * Sherwood analogy (7)), beta = Sh D/d, Kariuki's (9)-(10) with N = M/M_d, and y* of (21)
 * from Antoine (NIST/Stull) at the film temperature, the gas density taken there by the
 * ideal-gas law at the gas' pressure (rho_s = rho_g T_g / T_s).  Constants: CODATA R,
 * M_H2O = 18.01528 g/mol. */
static double film_rate(double M, double Tp, const Gas *g, double dp, double cg3, double d50,
                        const double v[3]) {
  double slip = sqrt((g->u[0] - v[0]) * (g->u[0] - v[0]) + (g->u[1] - v[1]) * (g->u[1] - v[1]) +
                     (g->u[2] - v[2]) * (g->u[2] - v[2]));
  double e = g->alpha, re = e * g->rho * slip * dp / g->mu, sc = g->mu / (g->rho * g->D);
  double sh = (7 - 10 * e + 5 * e * e) * (1 + 0.7 * pow(re, 0.2) * pow(sc, 0.33)) +
              (1.33 - 2.4 * e + 1.2 * e * e) * pow(re, 0.7) * pow(sc, 0.33);
  double m_drop = 1000.0 * M_PI * d50 * d50 * d50 / 6, n_imp = (M / cg3) / m_drop;
  double f = (d50 / (2 * dp)) * (d50 / (2 * dp)), phi = 1 - pow(1 - f, n_imp);
  double p_sat = 1e5 * pow(10.0, 4.6543 - 1435.264 / (Tp - 64.848));
  double rho_s = g->rho * g->T / Tp, y_sat = p_sat * 0.01801528 / (rho_s * 8.314462618 * Tp);
  return cg3 * sh * g->D / dp * M_PI * dp * dp * phi * g->rho * (y_sat - g->y);
}

typedef struct {
  double worst_M, worst_T; /* largest |M_s - M_ref| / M_0, |T_p - T_ref| (K) */
  double vapour_rel;       /* |vapour gained / water lost - 1| */
  double t_dry, M_end_cg3, M_ref_cg3, threshold;
} FilmResult;

static PetscErrorCode film_run(FilmResult *res) {
  PetscFunctionBeginUser;
  const double h = 7.8e-3, dt = 5e-4, dp = 650e-6, cg = 4, cg3 = cg * cg * cg, cp = 1250;
  const double cl = 4186, L = 2.25e6, d50 = 32e-6;
  SbApparatus app = gas_test_box(3 * h, 3 * h, 6 * h);
  SbGrid grid;
  PetscCall(sb_grid_create(PETSC_COMM_WORLD, &app, h, &grid));
  PetscCall(sb_grid_finalize(grid));
  SbGasConfig gc = gas_test_config(1.0 * 0.5 * 9 * h * h); /* ~0.5 m/s upwards */
  gc.inlet_T = gc.initial_T = 358.15;
  SbGas gas;
  PetscCall(sb_gas_create(grid, &gc, &gas));
  for (int n = 0; n < 200; n++) /* a developed stream */
    PetscCall(sb_gas_step(gas, dt));

  SbDemOptions dopt;
  memset(&dopt, 0, sizeof dopt);
  SbDemParams dpar = {.dt = 1e-4, .skin = 1e-3};
  SbDem dem;
  PetscCall(sb_dem_create(&dpar, &dem));
  double x[3] = {0.3 * h, 3.2 * h, -0.2 * h};
  int idx;
  PetscCall(sb_dem_add(dem, x, 0.5 * cg * dp, 1400, &idx));
  SbParticles *p = sb_dem_particles(dem);
  p->temperature[0] = 330;
  double M0 = 20 * 1000 * M_PI * pow(d50, 3) / 6 * cg3 / 16; /* 1.25 droplets per particle */

  SbSprayOptions so;
  memset(&so, 0, sizeof so);
  so.solids_fraction = 0.3, so.saturation = 0.386, so.dry_limit = 0.95;
  so.solute_density = 1440, so.solute_heat_capacity = 1250, so.crust_factor = 0.5;
  so.droplets_per_parcel = 4, so.temperature = 293.15;
  so.n_nozzles = so.n_active = 1;
  so.active[0] = 0;
  so.nozzles[0] = (SbNozzle){.position = {0, h, 0},
                             .direction = {0, 1, 0},
                             .cone_half_angle = 0.3,
                             .droplet_median = d50,
                             .droplet_spread = 2.5,
                             .injection_speed = 10};
  SbLiquid liq = {.density = 1000, .heat_capacity = cl, .latent_heat = L};
  double thr = sb_track_dry_threshold_mass(0.01, d50, 1000, 0.3);
  SbSprayConfig sc = {
      .spray = &so, .liquid = &liq, .d_p = dp, .cg = cg, .cp_p = cp, .threshold = thr, .seed = 1};
  SbSpray spray;
  PetscCall(sb_spray_create(gas, dem, &sc, &spray));
  /* the film: the spray's fields of the store (registered by sb_spray_create) */
  double *ms = sb_particles_doubles(p, "m_surface");
  int *wet = sb_particles_field(p, sb_particles_lookup(p, "wet"));
  ms[0] = M0;
  sb_particles_doubles(p, "time_wetted")[0] = 0;
  wet[0] = 1;

  /* the reference: RK4 with 10 sub-steps per step on the step's gas */
  double M = M0, T = p->temperature[0], t = 0, worst = 0, worstT = 0, t_dry = -1;
  double m_p = p->mass[0], gain = 0, v0[3] = {0, 0, 0};
  SbGasMonitor g0, g1;
  PetscCall(sb_gas_monitor(gas, &g0));
  int n;
  for (n = 1; n <= 8000 && wet[0]; n++) {
    SbGasSource ***Q;
    PetscCall(sb_gas_sources_zero(gas));
    PetscCall(sb_gas_sources_get(gas, &Q));
    PetscCall(sb_spray_sources(spray, Q, t, dt));
    PetscCall(sb_gas_sources_restore(gas, &Q));
    PetscCall(sb_gas_step(gas, dt));
    double Ms_before = ms[0];
    PetscCall(sb_spray_after_step(spray, t + dt));
    gain += Ms_before - ms[0];
    /* the gas of the parcel's cell after the step, as the film saw it */
    SbGasSample s;
    PetscInt c[3];
    double xc[3];
    sb_grid_locate(grid, x, c);
    sb_grid_cell_center(grid, c[0], c[1], c[2], xc);
    PetscCheck(sb_gas_sample(gas, xc, PETSC_TRUE, &s), PETSC_COMM_SELF, PETSC_ERR_PLIB,
               "the parcel's cell cannot be sampled");
    Gas g = {.u = {s.u[0], s.u[1], s.u[2]},
             .T = s.T,
             .y = s.y,
             .rho = s.rho,
             .mu = s.mu,
             .D = s.D,
             .alpha = s.alpha};
    const int K = 10;
    const double hk = dt / K;
    for (int k = 0; k < K; k++) {
      double kM[4], kT[4], Ms = M, Ts = T;
      for (int st = 0; st < 4; st++) {
        double md = film_rate(Ms, Ts, &g, dp, cg3, d50, v0);
        double C = m_p * cp + Ms * cl;
        kM[st] = -md;
        kT[st] = -md * (L + sb_thermo_enthalpy_h2o(Ts) - cl * (Ts - SB_T_REF)) / C;
        double f = st < 2 ? 0.5 : 1.0;
        if (st < 3) Ms = M + f * hk * kM[st], Ts = T + f * hk * kT[st];
      }
      M += hk / 6 * (kM[0] + 2 * kM[1] + 2 * kM[2] + kM[3]);
      T += hk / 6 * (kT[0] + 2 * kT[1] + 2 * kT[2] + kT[3]);
    }
    t += dt;
    double e = fabs(ms[0] - M) / M0, eT = fabs(p->temperature[0] - T);
    worst = fmax(worst, e), worstT = fmax(worstT, eT);
    if (t_dry < 0 && !wet[0]) t_dry = t;
    if (n % 1000 == 0)
      printf("  t %.2f s: M_s %.6e kg (reference %.6e), T_p %.4f K (reference %.4f), gas y %.3e\n",
             t, ms[0], M, p->temperature[0], T, g.y);
  }
  PetscCall(sb_gas_monitor(gas, &g1));
  double vap = g1.vapour_source - g0.vapour_source;
  printf("  after %.3f s: M_s %.4e kg = %.1f %% of M_0; largest |M_s - M_ref| / M_0 = %.2e, "
         "largest |T_p - T_ref| = %.2e K\n",
         t, ms[0], 100 * ms[0] / M0, worst, worstT);
  printf("  dry (M_s/cg^3 < %.3e kg) at t = %.4f s; reference M/cg^3 at that time %.3e kg\n", thr,
         t_dry, M / cg3);
  printf("  water the film lost %.10e kg, vapour the gas gained %.10e kg (rel. %.1e)\n", gain, vap,
         fabs(vap / gain - 1));
  *res = (FilmResult){.worst_M = worst,
                      .worst_T = worstT,
                      .vapour_rel = fabs(vap / gain - 1),
                      .t_dry = t_dry,
                      .M_end_cg3 = ms[0] / cg3,
                      .M_ref_cg3 = M / cg3,
                      .threshold = thr};
  PetscCall(sb_spray_destroy(&spray));
  PetscCall(sb_dem_destroy(&dem));
  PetscCall(sb_gas_destroy(&gas));
  PetscCall(sb_grid_destroy(&grid));
  PetscFunctionReturn(0);
}

static void test_film_drying(void **state) {
  FilmResult r;
  assert_int_equal(film_run(&r), 0);
  /* docs/model.md's figures (1.2e-4 of M_0, 2e-5 K over 4 s), with 10 % of margin: the
   * run's film step on each CFD step's gas against the sub-stepped RK4 on the same gas */
  assert_true(r.worst_M < 1.35e-4);
  assert_true(r.worst_T < 2.5e-5);        /* K */
  assert_true(r.vapour_rel < 1e-10);      /* the gas gains the water the film lost */
  assert_true(r.t_dry > 0);               /* it dried, */
  assert_true(r.M_end_cg3 < r.threshold); /* below the threshold, */
  assert_true(r.M_ref_cg3 < 1.05 * r.threshold &&
              r.M_ref_cg3 > 0.95 * r.threshold); /* as the reference did */
}

int main(int argc, char **argv) {
  PetscInitialize(&argc, &argv, NULL, NULL);
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_film_drying)};
  int r = cmocka_run_group_tests(tests, NULL, NULL);
  PetscFinalize();
  return r;
}
