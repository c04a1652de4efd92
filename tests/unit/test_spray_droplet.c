/* One droplet in flight (src/spray/sb_droplet.c) against the d^2-law, its own energy
 * bookkeeping, the terminal velocity of its drag law and the crust model; droplet sizes
 * (src/spray/sb_sizes.c) against the Rosin-Rammler mass distribution. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include "closure/sb_closure.h"
#include "core/sb_rng.h"
#include "spray/sb_droplet.h"
#include "spray/sb_sizes.h"
#include "thermo/sb_thermo.h"

#define P0 101325.0

static void check_rel(const char *what, double got, double ref, double tol) {
  double e = fabs(got / ref - 1.0);
  printf("  %-52s %.8g vs %.8g  rel. error %.2e (tol %.1e)\n", what, got, ref, e, tol);
  assert_true(e <= tol);
}

static SbDropletParams params(void) {
  SbDropletParams p = {.rho_l = 1000,
                       .rho_s = 1440,
                       .c_l = 4186,
                       .c_s = 1250,
                       .latent = 2.25e6,
                       .x_sat = 0.386,
                       .x_dry = 0.95,
                       .crust_factor = 0.5,
                       .gravity = {0, 0, 0}};
  return p;
}

static SbDropletGas still_gas(double T, double y) {
  SbDropletGas g = {.u = {0, 0, 0}, .T = T, .y = y};
  g.rho = sb_thermo_density(T, P0, y);
  g.mu = sb_thermo_viscosity(T, y);
  g.k = sb_thermo_conductivity(T, y);
  g.cp = sb_thermo_cp(T, y);
  g.D = sb_thermo_diffusivity(T, P0);
  return g;
}

/* The wet-bulb temperature of the model in still gas (Nu = Sh = 2): the T at which
 * pi d k 2 (T_g - T) = pi d rho D 2 (y*(T) - y) (L + h_v(T) - c_l (T - T_ref)), the latent
 * heat at T by Kirchhoff's law; bisection. */
static double wet_bulb(const SbDropletParams *p, const SbDropletGas *g) {
  double lo = 250, hi = g->T;
  for (int it = 0; it < 200; it++) {
    double T = 0.5 * (lo + hi);
    double f =
        g->k * (g->T - T) - g->rho * g->D * (sb_thermo_ysat_surface(T, g->T, g->rho) - g->y) *
                                (p->latent + sb_thermo_enthalpy_h2o(T) - p->c_l * (T - SB_T_REF));
    if (f > 0)
      lo = T;
    else
      hi = T;
  }
  return 0.5 * (lo + hi);
}

static double lifetime(double d0, double T0, const SbDropletParams *p, const SbDropletGas *g,
                       double dt) {
  SbDroplet d = {.m_w = p->rho_l * M_PI * d0 * d0 * d0 / 6, .m_s = 0, .T = T0};
  SbDropletExchange ex;
  double t = 0;
  while (t < 10) {
    double E0 = sb_droplet_energy(&d, p);
    SbDropletFate f = sb_droplet_step(&d, p, g, dt, &ex);
    t += dt;
    /* every step: the droplet's energy changes by exactly what it exchanged */
    double E1 = f == SB_DROPLET_GONE ? 0 : sb_droplet_energy(&d, p);
    double lhs = E1 - E0, rhs = ex.heat - ex.water * p->latent - ex.enthalpy;
    assert_true(fabs(lhs - rhs) <= 1e-12 * (fabs(E0) + fabs(ex.heat) + ex.water * p->latent));
    if (f == SB_DROPLET_GONE) {
      /* the last step ends when the water is gone: interpolate within it */
      return t;
    }
  }
  return NAN;
}

/* A 32 um water droplet in still dry air at 85 degC lives as long as the d^2-law says
 * at its wet-bulb temperature (issue: within 3 %); started at the wet bulb it matches
 * to the step. */
static void test_d2_law(void **state) {
  (void)state;
  SbDropletParams p = params();
  SbDropletGas g = still_gas(358.15, 0);
  double Tw = wet_bulb(&p, &g), dy = sb_thermo_ysat_surface(Tw, g.T, g.rho) - g.y;
  double t_ref = sb_closure_d2_lifetime(32e-6, p.rho_l, g.rho, g.D, dy, 2.0);
  printf("  wet bulb %.3f K (%.2f degC), y* %.5f, d^2-law lifetime %.4f s\n", Tw, Tw - 273.15, dy,
         t_ref);
  check_rel("lifetime from the wet bulb, dt 5e-4 s", lifetime(32e-6, Tw, &p, &g, 5e-4), t_ref,
            5e-3);
  check_rel("lifetime from 20 degC (heat-up), dt 5e-4 s", lifetime(32e-6, 293.15, &p, &g, 5e-4),
            t_ref, 3e-2);
  check_rel("lifetime of 10 um from the wet bulb, dt 5e-4 s", lifetime(10e-6, Tw, &p, &g, 5e-4),
            sb_closure_d2_lifetime(10e-6, p.rho_l, g.rho, g.D, dy, 2.0), 1e-2);
  /* humid gas: a smaller driving force, a longer life */
  SbDropletGas h = still_gas(358.15, 0.02);
  double Twh = wet_bulb(&p, &h);
  printf("  humid wet bulb %.4f K\n", Twh);
  check_rel("lifetime in humid gas (y = 0.02)", lifetime(32e-6, Twh, &p, &h, 5e-4),
            sb_closure_d2_lifetime(32e-6, p.rho_l, h.rho, h.D,
                                   sb_thermo_ysat_surface(Twh, h.T, h.rho) - 0.02, 2.0),
            5e-3);
}

/* Solution droplet: the solute stays, x_s = m_s/(m_s + m_w) follows the water, the crust
 * forms at x_sat with the diameter of that moment, drying stops at x_dry. */
static void test_solute(void **state) {
  (void)state;
  SbDropletParams p = params();
  SbDropletGas g = still_gas(358.15, 0);
  double d0 = 32e-6, x0 = 0.3, rho = 1 / ((1 - x0) / p.rho_l + x0 / p.rho_s);
  double m = rho * M_PI * pow(d0, 3) / 6;
  SbDroplet d = {.m_w = (1 - x0) * m, .m_s = x0 * m, .T = 293.15};
  const double ms = d.m_s;
  SbDropletExchange ex;
  double t = 0, x_crust = -1, water = 0, t_crust = 0;
  SbDropletFate f = SB_DROPLET_FLYING;
  while (f == SB_DROPLET_FLYING && t < 10) {
    double mw0 = d.m_w;
    f = sb_droplet_step(&d, &p, &g, 5e-4, &ex);
    t += 5e-4;
    water += ex.water;
    assert_true(d.m_s == ms);                                 /* only water leaves */
    assert_true(fabs(mw0 - d.m_w - ex.water) <= 1e-15 * mw0); /* exactly what evaporated */
    if (x_crust < 0 && d.d_crust > 0) x_crust = sb_droplet_solids_fraction(&d), t_crust = t;
  }
  double x = sb_droplet_solids_fraction(&d);
  printf("  crust in the step ending at x_s = %.6f (t = %.4f s), dry fine at x_s = %.9f after %.4f "
         "s\n",
         x_crust, t_crust, x, t);
  assert_int_equal(f, SB_DROPLET_DRY);
  assert_true(x_crust >= p.x_sat);
  check_rel("x_s of the dry fine", x, p.x_dry, 1e-12);
  check_rel("water evaporated = water fed - water left", water, (1 - x0) * m - d.m_w, 1e-12);
  assert_true(d.d_crust > 0 && d.d_crust < d0);
  check_rel("crust diameter = diameter at saturation", d.d_crust,
            cbrt(6 / M_PI * (ms * (1 - p.x_sat) / p.x_sat / p.rho_l + ms / p.rho_s)), 1e-12);
  /* past the crust the rate is crust_factor of the free rate: the second stage takes
     longer than a free surface of the crust diameter would need */
  double free_rate =
      M_PI * d.d_crust * g.rho * g.D * 2 * (sb_thermo_ysat_surface(d.T, g.T, g.rho) - g.y);
  double w2 = ms * (1 - p.x_sat) / p.x_sat - d.m_w;
  assert_true(t - t_crust > 0.9 * w2 / free_rate / p.crust_factor);
}

/* Released at rest in still, saturated gas at its own temperature (no evaporation, no
 * heat), a 100 um droplet falls at the terminal velocity of the Schiller-Naumann law. */
static void test_terminal_velocity(void **state) {
  (void)state;
  SbDropletParams p = params();
  p.gravity[1] = -SB_GRAVITY;
  SbDropletGas g = still_gas(333.15, 0);
  g.y = sb_thermo_ysat(333.15, g.rho);
  double d0 = 100e-6;
  SbDroplet d = {.m_w = p.rho_l * M_PI * pow(d0, 3) / 6, .T = 333.15};
  SbDropletExchange ex;
  for (int n = 0; n < 2000; n++)
    sb_droplet_step(&d, &p, &g, 5e-4, &ex);
  /* the model has no buoyancy: 1e-3 of the weight */
  double vt = sb_closure_terminal_velocity(d0, p.rho_l, g.rho, g.mu);
  check_rel("terminal velocity of 100 um (m/s)", -d.v[1], vt, 2e-3);
  check_rel("water unchanged in saturated gas", d.m_w, p.rho_l * M_PI * pow(d0, 3) / 6, 1e-9);
}

/* A 30 % solution droplet from the nozzle (30 m/s into still gas at 85 degC) integrated
 * with the gas step of the paper's cases and with steps 128 times shorter: x_s and T at
 * fixed times, the step of the crust and of the dry fine agree; the sub-step control
 * spends few sub-steps (the thermal time limits only a heat-up or cool-down, the water
 * left to the next regime goes in one sub-step once it fits: 1.8 sub-steps a step here,
 * 4.4 with the former geometric approach and the thermal limit everywhere). */
typedef struct {
  double x[4], T[4], t_crust, t_dry;
  long long substeps, steps;
} SbFlight;

static SbFlight fly(double d0, double y, double dt) {
  SbDropletParams p = params();
  SbDropletGas g = still_gas(358.15, y);
  double x0 = 0.3, rho = 1 / ((1 - x0) / p.rho_l + x0 / p.rho_s), m = rho * M_PI * pow(d0, 3) / 6;
  SbDroplet d = {.m_w = (1 - x0) * m, .m_s = x0 * m, .T = 293.15, .v = {30, 0, 0}};
  const double t_obs[4] = {0.001, 0.002, 0.004, 0.008};
  SbFlight r = {.t_crust = -1, .t_dry = -1};
  SbDropletExchange ex;
  SbDropletFate f = SB_DROPLET_FLYING;
  int k = 0;
  for (long long n = 1; k < 4 || f == SB_DROPLET_FLYING; n++) {
    if (f == SB_DROPLET_FLYING) {
      f = sb_droplet_step(&d, &p, &g, dt, &ex);
      r.substeps += ex.substeps;
      r.steps++;
    }
    double t = n * dt;
    if (r.t_crust < 0 && d.d_crust > 0) r.t_crust = t;
    if (r.t_dry < 0 && f == SB_DROPLET_DRY) r.t_dry = t;
    for (; k < 4 && t >= t_obs[k] - 1e-12; k++)
      r.x[k] = sb_droplet_solids_fraction(&d), r.T[k] = d.T;
    assert_true(t < 1);
  }
  return r;
}

static void test_substeps(void **state) {
  (void)state;
  const double dt = 5e-4;
  for (int c = 0; c < 2; c++) {
    double d0 = c ? 10e-6 : 5e-6;
    SbFlight a = fly(d0, 0.0, dt), ref = fly(d0, 0.0, dt / 128);
    printf("  %2.0f um: crust in step %.4f s (ref. %.5f), dry %.4f s (ref. %.5f), %.2f sub-steps "
           "a step\n",
           d0 * 1e6, a.t_crust, ref.t_crust, a.t_dry, ref.t_dry, (double)a.substeps / a.steps);
    for (int k = 0; k < 4; k++) {
      printf("    x_s %.5f (ref. %.5f), T %.3f K (ref. %.3f K)\n", a.x[k], ref.x[k], a.T[k],
             ref.T[k]);
      assert_true(fabs(a.x[k] - ref.x[k]) <= 1.5e-2);
      assert_true(fabs(a.T[k] - ref.T[k]) <= 0.25);
    }
    /* each within one gas step of the fine integration's event */
    assert_true(fabs(a.t_crust - ref.t_crust) <= dt && fabs(a.t_dry - ref.t_dry) <= dt);
    assert_true((double)a.substeps / a.steps <= (c ? 2.5 : 5.0));
  }
}

/* Parcels drawn from the number table carry the Rosin-Rammler mass distribution. */
static void test_sizes(void **state) {
  (void)state;
  SbSizeTable t;
  SbRng r;
  double d50 = 32e-6, n = 2.5;
  sb_spray_sizes_init(&t, d50, n);
  sb_rng_seed(&r, 1, 0);
  enum { N = 400000 };
  static double dd[N];
  double mass = 0, below15 = 0, below05 = 0;
  for (int i = 0; i < N; i++) {
    dd[i] = sb_spray_sizes_draw(&t, sb_rng_uniform(&r));
    double m = dd[i] * dd[i] * dd[i];
    mass += m;
    if (dd[i] < 1.5 * d50) below15 += m;
    if (dd[i] < 0.5 * d50) below05 += m;
  }
  /* mass fractions below 0.5 d50 and 1.5 d50 against Q3 renormalised to the truncation */
  double q15 = (sb_closure_rosin_rammler_q3(1.5 * d50, d50, n) - 0.005) / 0.99;
  double q05 = (sb_closure_rosin_rammler_q3(0.5 * d50, d50, n) - 0.005) / 0.99;
  check_rel("mass fraction below 1.5 d50", below15 / mass, q15, 1e-2);
  check_rel("mass fraction below 0.5 d50", below05 / mass, q05, 3e-2);
  /* mass median by bisection on the sample */
  double lo = t.d[0], hi = t.d[SB_SIZE_POINTS - 1];
  for (int it = 0; it < 60; it++) {
    double mid = 0.5 * (lo + hi), b = 0;
    for (int i = 0; i < N; i++)
      if (dd[i] < mid) b += dd[i] * dd[i] * dd[i];
    if (b < 0.5 * mass)
      lo = mid;
    else
      hi = mid;
  }
  check_rel("mass median diameter", 0.5 * (lo + hi), d50, 1e-2);
  check_rel("inverse of Q3",
            sb_closure_rosin_rammler_q3(sb_closure_rosin_rammler_d(0.3, d50, n), d50, n), 0.3,
            1e-14);
}

int main(void) {
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_d2_law), cmocka_unit_test(test_solute),
                                     cmocka_unit_test(test_terminal_velocity),
                                     cmocka_unit_test(test_substeps), cmocka_unit_test(test_sizes)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
