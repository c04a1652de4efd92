#include "spray/sb_droplet.h"
#include "closure/sb_closure.h"
#include "thermo/sb_thermo.h"
#include <math.h>

/* The distance from the quasi-steady temperature below which a droplet's sub-step is not
 * limited by its thermal time (K). */
#define SB_DROPLET_TRANSIENT_K 0.05

double sb_droplet_diameter(const SbDroplet *d, const SbDropletParams *p) {
  if (d->d_crust > 0) return d->d_crust;
  return cbrt(6.0 / M_PI * (d->m_w / p->rho_l + d->m_s / p->rho_s));
}

double sb_droplet_solids_fraction(const SbDroplet *d) {
  double m = d->m_w + d->m_s;
  return m > 0 ? d->m_s / m : 0;
}

double sb_droplet_energy(const SbDroplet *d, const SbDropletParams *p) {
  return (d->m_w * p->c_l + d->m_s * p->c_s) * (d->T - SB_T_REF);
}

/* Water left when x_s reaches x: m_s (1 - x)/x. */
static double sb_water_at(double m_s, double x) {
  return m_s * (1.0 - x) / x;
}

typedef struct {
  double C, E, H, A, dts, y, rho, Tg, m_w, m_s, cap;
  const SbDropletParams *p;
} SbImplicitT;

/* Water evaporated in the sub-step at surface temperature T, capped at the water left to
 * the next regime, and (dm not NULL) its derivative in T: A dts y*' with y*' = y* d ln
 * p_sat/dT (y* is p_sat M/(rho_g T_g R) at the surface), 0 where the cap holds. */
static double sb_evap(const SbImplicitT *s, double T, double *dm) {
  const double ys = sb_thermo_ysat_surface(T, s->Tg, s->rho);
  const double m = s->A * (ys - s->y) * s->dts;
  if (dm) *dm = m > s->cap ? 0 : s->A * s->dts * ys * sb_thermo_psat_dlog(T);
  return m > s->cap ? s->cap : m;
}

/* Residual of the backward-Euler energy equation at T1 and, in *df, its derivative in T1:
 * C1 + H dts + m' (L + h_v - c_l (T1 - T_ref)) + m c_p,v (the analytic derivative: one
 * residual per Newton iteration, not two for a difference quotient). */
static double sb_energy_residual(const SbImplicitT *s, double T1, double *df) {
  double dm;
  const double m = sb_evap(s, T1, &dm);
  const double hv = sb_thermo_enthalpy_h2o(T1), L = s->p->latent + hv;
  const double C1 = (s->m_w - m) * s->p->c_l + s->m_s * s->p->c_s;
  *df = C1 + s->H * s->dts + dm * (L - s->p->c_l * (T1 - SB_T_REF)) + m * sb_thermo_cp_h2o(T1);
  return C1 * (T1 - SB_T_REF) - (s->E + s->H * (s->Tg - T1) * s->dts - m * L);
}

SbDropletFate sb_droplet_step(SbDroplet *d, const SbDropletParams *p, const SbDropletGas *g,
                              double dt, SbDropletExchange *ex) {
  *ex = (SbDropletExchange){0};
  double t_left = dt;
  SbDropletFate fate = SB_DROPLET_FLYING;
  while (t_left > 0 && fate == SB_DROPLET_FLYING) {
    double dia = sb_droplet_diameter(d, p), m = d->m_w + d->m_s;
    double rho_d = m / (M_PI * dia * dia * dia / 6.0);
    double s[3], slip = 0;
    for (int e = 0; e < 3; e++) {
      s[e] = g->u[e] - d->v[e];
      slip += s[e] * s[e];
    }
    slip = sqrt(slip);
    double re = g->rho * slip * dia / g->mu;
    double tau = rho_d * dia * dia / (18.0 * g->mu * sb_closure_schiller_naumann_f(re));
    double nu = sb_closure_ranz_marshall_nu(re, g->cp * g->mu / g->k);
    double sh = sb_closure_ranz_marshall_nu(re, g->mu / (g->rho * g->D));
    int crusted = d->d_crust > 0;
    double H = M_PI * dia * g->k * nu;
    double A = M_PI * dia * g->rho * g->D * sh * (crusted ? p->crust_factor : 1.0);
    double C = d->m_w * p->c_l + d->m_s * p->c_s;
    /* water that may evaporate before the next change of regime */
    double target = d->m_s <= 0 ? 0 : sb_water_at(d->m_s, crusted ? p->x_dry : p->x_sat);
    if (target > d->m_w) target = d->m_w; /* fed above the limit: the regime changes now */
    double mdot = A * (sb_thermo_ysat_surface(d->T, g->T, g->rho) - g->y);
    double dts = t_left;
    /* A heat-up or cool-down is resolved (half the thermal time C/H a sub-step) while the
     * droplet's temperature is away from its quasi-steady value by more than
     * SB_DROPLET_TRANSIENT_K; |dT/dt| C/H bounds that distance from above.  At the
     * quasi-steady temperature backward Euler follows it at any step (its lag behind a
     * drifting quasi-steady temperature is the exact one), so there the thermal time does
     * not limit the sub-step. */
    double Tdot = (H * (g->T - d->T) -
                   mdot * (p->latent + sb_thermo_enthalpy_h2o(d->T) - p->c_l * (d->T - SB_T_REF))) /
                  C;
    if (fabs(Tdot) * C / H > SB_DROPLET_TRANSIENT_K && 0.5 * C / H < dts) dts = 0.5 * C / H;
    /* The water left to the next regime (saturation, the end of a solute-free droplet, or
     * dryness under the crust), and tc, the time it takes at the present temperature and
     * gas: a free surface shrinks with the water (the rate goes with the diameter, the
     * d^2-law: tc = 3/2 rho_l V0^(1/3) (V0^(2/3) - Vt^(2/3)) / mdot), a crust does not
     * (tc = water / mdot).  A quarter of tc a sub-step while tc is longer than the
     * sub-step, and the rest in one sub-step once it is not: the cap of sb_evap ends the
     * regime exactly; a smaller evaporation at the new temperature leaves a remainder for
     * one more, far shorter, sub-step. */
    if (mdot > 0) {
      double tc = (d->m_w - target) / mdot;
      if (!crusted) {
        double vs = d->m_s / p->rho_s, c0 = cbrt(d->m_w / p->rho_l + vs),
               ct = cbrt(target / p->rho_l + vs);
        tc = 1.5 * p->rho_l * c0 * (c0 * c0 - ct * ct) / mdot;
      }
      if (tc <= dts)
        dts = tc;
      else if (0.25 * tc < dts)
        dts = 0.25 * tc;
    }
    if (dts < dt / 256) dts = dt / 256;
    if (dts > t_left) dts = t_left;

    /* motion, exact for frozen tau */
    double a = exp(-dts / tau);
    for (int e = 0; e < 3; e++) {
      double w = g->u[e] + p->gravity[e] * tau, v1 = w + (d->v[e] - w) * a;
      d->x[e] += w * dts + (d->v[e] - w) * tau * (1.0 - a);
      ex->impulse[e] += m * (v1 - d->v[e]) - m * p->gravity[e] * dts;
      d->v[e] = v1;
    }

    /* temperature and evaporation, backward Euler */
    SbImplicitT st = {.C = C,
                      .E = C * (d->T - SB_T_REF),
                      .H = H,
                      .A = A,
                      .dts = dts,
                      .y = g->y,
                      .rho = g->rho,
                      .Tg = g->T,
                      .m_w = d->m_w,
                      .m_s = d->m_s,
                      .cap = d->m_w - target,
                      .p = p};
    double T1 = d->T;
    for (int it = 0; it < 30; it++) {
      double df, f = sb_energy_residual(&st, T1, &df);
      if (!(df > 0)) break;
      double dT = -f / df;
      if (dT > 20) dT = 20;
      if (dT < -20) dT = -20;
      T1 += dT;
      if (fabs(dT) < 1e-10 * T1) break;
    }
    double mev = sb_evap(&st, T1, NULL), Q = H * (g->T - T1) * dts, hv = sb_thermo_enthalpy_h2o(T1);
    double E1 = st.E + Q - mev * (p->latent + hv);
    ex->water += mev;
    ex->heat += Q;
    ex->enthalpy += mev * hv;
    ex->substeps++;
    int reached = mev >= st.cap;
    d->m_w -= mev;
    double C1 = d->m_w * p->c_l + d->m_s * p->c_s;
    t_left -= dts;
    if (d->m_s <= 0 && d->m_w <= 0) {
      /* all water gone: what energy is left returns to the gas as heat */
      ex->heat -= E1;
      d->m_w = 0;
      fate = SB_DROPLET_GONE;
      break;
    }
    d->T = SB_T_REF + E1 / C1;
    if (d->m_s > 0 && reached) {
      if (!crusted)
        d->d_crust = sb_droplet_diameter(d, p); /* at saturation exactly */
      else
        fate = SB_DROPLET_DRY;
    }
  }
  return fate;
}
