/* Gas-particle closures: drag, heat and mass transfer, wetting, bed estimates.
 *
 * Drag (force on a particle without the pressure-gradient/buoyancy part, CFDEMcoupling-PFM
 * "model A" forms): F = beta (u_g - u_p), with beta [N s/m] evaluated for ONE original
 * particle of diameter d and multiplied by cg^3 for a parcel of cg^3 particles (coarse
 * graining, DESIGN 3).  Re = eps_g rho_g |slip| d / mu_g.
 * Heat: Gunn (1978), the paper's (5), alpha = Nu k_g/d (corrected (5)-(6)), Q = alpha S dT.
 * Mass: the Sherwood analogy (7) with Sc for Pr, beta_m = Sh D/d (corrected (7)), film
 * evaporation (8) M' = beta_m pi d^2 phi_wet rho_g (y* - y).
 * Wetting: Kariuki et al. (2013), (9)-(10): f = (d_d/(2 d_p))^2, N = M_s/M_d,
 * phi_wet = 1 - (1 - f)^N.  Droplets: Ranz and Marshall (1952).
 * Bed: Wen and Yu (1966) minimum fluidisation; terminal velocity of a single sphere with
 * the Schiller-Naumann drag; the evaporative temperature drop (29).
 * Pure functions of SI numbers.  Forms and sources: docs/closures.md.
 */
#pragma once
#include <stddef.h>

#define SB_GRAVITY 9.81 /* m/s2 */

typedef struct {
  double eps_g; /* gas volume fraction (-) */
  double slip;  /* |u_g - u_p| (m/s) */
  double d;     /* ORIGINAL particle diameter (m) */
  double rho_g; /* gas density (kg/m3) */
  double mu_g;  /* gas dynamic viscosity (Pa s) */
  double cg;    /* coarse-graining factor delta_CG (1: no coarse graining) */
} SbDragInput;

/* beta [N s/m] for a parcel of cg^3 particles: F = beta * (u_g - u_p). */
typedef double (*SbDragLaw)(const SbDragInput *in);

double sb_closure_drag_beetstra(const SbDragInput *in);
double sb_closure_drag_gidaspow(const SbDragInput *in);
double sb_closure_drag_difelice(const SbDragInput *in);
double sb_closure_drag_kochhill(const SbDragInput *in);
double sb_closure_drag_schiller_naumann(const SbDragInput *in);
/* Beetstra et al. (2007) eq. 16: the normalised drag F(eps, Re) (F = 1 is Stokes). */
double sb_closure_beetstra_f(double eps_g, double re);

/* The law named `name` ("beetstra", "gidaspow", "difelice", "kochhill",
 * "schiller-naumann"); NULL if unknown. */
SbDragLaw sb_closure_drag_find(const char *name);
/* "beetstra|gidaspow|difelice|kochhill|schiller-naumann" */
const char *sb_closure_drag_names(void);
/* Gidaspow's switch between Ergun (eps_g <= 0.8) and Wen-Yu (eps_g > 0.8). */
#define SB_GIDASPOW_SWITCH 0.8

/* Re = eps_g rho_g |slip| d / mu_g (DESIGN 3). */
double sb_closure_reynolds(double eps_g, double rho_g, double slip, double d, double mu_g);
/* Gunn (1978), the paper's (5); also Sh with Sc in place of Pr. */
double sb_closure_gunn_nu(double eps_g, double re, double pr);
/* alpha = Nu k_g / d, W/(m2 K) (corrected (5)-(6)). */
double sb_closure_heat_coeff(double nu, double k_g, double d);
/* Ranz and Marshall (1952): Nu = 2 + 0.6 Re^0.5 Pr^(1/3) (Sh with Sc). */
double sb_closure_ranz_marshall_nu(double re, double pr);
/* beta_m = Sh D / d, m/s (corrected (7)). */
double sb_closure_mass_coeff(double sh, double D, double d);
/* (10): N = M_s / M_d, M_d = rho_l pi d_d^3/6. */
double sb_closure_wet_impacts(double m_s, double d_d, double rho_l);
/* (9): phi_wet = 1 - (1 - f)^N with f = (d_d/(2 d_p))^2 and N from (10). */
double sb_closure_wet_fraction(double m_s, double d_d, double d_p, double rho_l);

typedef struct {
  double beta;    /* mass transfer coefficient Sh D/d_p (m/s) */
  double d_p;     /* original particle diameter (m) */
  double phi_wet; /* wetted fraction of the surface (-), (9) */
  double rho_g;   /* gas density (kg/m3) */
  double y_sat;   /* saturation vapour mass fraction at the film temperature (-) */
  double y;       /* vapour mass fraction of the gas (-) */
} SbFilmInput;
/* (8) corrected: beta pi d_p^2 phi_wet rho_g (y* - y), kg/s for one original particle
 * (negative: condensation). */
double sb_closure_film_evap_rate(const SbFilmInput *in);

/* Wen and Yu (1966): Re_mf = sqrt(33.7^2 + 0.0408 Ar) - 33.7, u_mf = Re_mf mu/(rho_g d), m/s. */
double sb_closure_umf_wenyu(double d, double rho_p, double rho_g, double mu_g);
/* Archimedes number d^3 rho_g (rho_p - rho_g) g / mu^2. */
double sb_closure_archimedes(double d, double rho_p, double rho_g, double mu_g);
/* Terminal velocity of a single sphere, Schiller-Naumann drag with Cd >= 0.44, solved for
 * Cd Re^2 = 4 Ar/3 by bisection, m/s. */
double sb_closure_terminal_velocity(double d, double rho_p, double rho_g, double mu_g);
/* (29): dT = -m_spray (1 - x_s0) dh_lv / (m_gas cp_gas), K (negative for cooling);
 * m_spray and m_gas in kg/s. */
double sb_closure_delta_T_evap(double m_spray, double x_s0, double dh_lv, double m_gas,
                               double cp_gas);

/* Droplets in flight (spray/sb_droplet.h).
 * Schiller and Naumann (1933): Cd = 24/Re (1 + 0.15 Re^0.687) for Re <= 1000, 0.44 beyond;
 * returns the factor f = Cd Re/24 of the Stokes drag (relaxation time rho_d d^2/(18 mu f)). */
double sb_closure_schiller_naumann_f(double re);
/* The d^2-law lifetime of a pure droplet at constant surface conditions:
 * d^2(t) = d0^2 - 4 Sh D rho_g dy t/rho_l, so t = rho_l d0^2/(4 Sh D rho_g dy), s
 * (Sh = 2 in still gas; dy = y* - y_inf). */
double sb_closure_d2_lifetime(double d0, double rho_l, double rho_g, double D, double dy,
                              double sh);
/* Rosin-Rammler mass (volume) fraction of droplets smaller than d, with mass median d50
 * and spread n: Q3(d) = 1 - exp(-ln 2 (d/d50)^n). */
double sb_closure_rosin_rammler_q3(double d, double d50, double n);
/* Its inverse: the diameter below which the mass fraction q lies. */
double sb_closure_rosin_rammler_d(double q, double d50, double n);
