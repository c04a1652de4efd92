/* One droplet of solution in flight: drag, heating and evaporation over a time step
 * (DESIGN 3 "Spray"; docs/model.md "Droplets").
 *
 * A droplet holds water m_w and solute m_s (kg), temperature T; x_s = m_s/(m_s + m_w).
 * Its diameter follows from the volumes of both, d = (6/pi (m_w/rho_l + m_s/rho_s))^(1/3),
 * until x_s reaches the saturation x_sat: then a crust forms and d stays at that value.
 * With frozen gas state (u, T_g, y, rho_g, mu, k, cp, D) over the step:
 *   motion   dv/dt = (u - v)/tau + g,  tau = rho_d d^2 / (18 mu f(Re)),  Re = rho_g |u - v| d/mu,
 *            f of Schiller-Naumann; integrated exactly for frozen tau (exponential);
 *   heat     Q = pi d k Nu (T_g - T),  Nu = 2 + 0.6 Re^1/2 Pr^1/3 (Ranz-Marshall);
 *   mass     m_w' = -A (y*(T) - y),  A = pi d rho_g D Sh, Sh = 2 + 0.6 Re^1/2 Sc^1/3, times
 *            crust_factor once x_s >= x_sat (the crust's resistance; docs/model.md);
 *            y* = sb_thermo_ysat(T, rho_g) (no Raoult lowering by the solute);
 *   energy   E = (m_w c_l + m_s c_s)(T - T_ref);  dE/dt = Q - m_w' (L + h_v(T))
 *            with L the latent heat at T_ref and h_v the vapour's sensible enthalpy, so the
 *            vapour enters the gas with h_v(T) and the balance of liquid, vapour and latent
 *            heat is exact (Kirchhoff's law makes the latent heat at T L + h_v - h_l).
 * Sub-steps: each sub-step is backward Euler in T (Newton on the energy equation with
 * the evaporation at the new temperature); Q, the water evaporated and the vapour
 * enthalpy are then computed from that T and E is updated from exactly those numbers, so
 * whatever the droplet loses the caller hands to the gas.  Sub-steps (at least dt/256):
 * at most half the thermal relaxation time C/H while the temperature is more than
 * 0.05 K from its quasi-steady value (|dT/dt| C/H bounds that distance; at the
 * quasi-steady temperature backward Euler follows it at any step); at most a quarter of
 * tc, the time the water left to the next regime takes at the present rate (the d^2-law
 * for a free surface, constant rate under a crust), while tc exceeds the sub-step, and
 * tc itself once it does not.
 * The droplet ends as a dry fine when x_s >= x_dry, or is gone when pure water evaporates
 * completely.  Pure functions of SI numbers.
 */
#pragma once
#include <stdint.h>

typedef struct {
  double x[3], v[3]; /* m, m/s */
  double m_w, m_s;   /* kg of water and solute in ONE droplet */
  double T;          /* K */
  double d_crust;    /* m, diameter fixed at crusting; 0 before */
} SbDroplet;

typedef struct {
  double rho_l, rho_s; /* kg/m3, water and solute */
  double c_l, c_s;     /* J/(kg K), water and solute */
  double latent;       /* J/kg at SB_T_REF */
  double x_sat, x_dry; /* solute fractions of crusting and of a dry fine */
  double crust_factor; /* evaporation rate factor past saturation */
  double gravity[3];   /* m/s2 */
} SbDropletParams;

typedef struct {
  double u[3];
  double T, y, rho, mu, k, cp, D;
} SbDropletGas;

typedef enum { SB_DROPLET_FLYING = 0, SB_DROPLET_DRY = 1, SB_DROPLET_GONE = 2 } SbDropletFate;

/* What one droplet exchanged with the gas over the step (per droplet). */
typedef struct {
  double water;      /* kg evaporated (negative: condensed) */
  double heat;       /* J from the gas to the droplet */
  double enthalpy;   /* J of sensible vapour enthalpy given to the gas, sum m h_v(T) */
  double impulse[3]; /* N s, drag impulse on the droplet (the gas gets the opposite) */
  int substeps;
} SbDropletExchange;

double sb_droplet_diameter(const SbDroplet *d, const SbDropletParams *p);
double sb_droplet_solids_fraction(const SbDroplet *d);
/* Sensible energy (m_w c_l + m_s c_s)(T - T_ref), J. */
double sb_droplet_energy(const SbDroplet *d, const SbDropletParams *p);
/* Advance by dt; returns the fate at the end of the step. */
SbDropletFate sb_droplet_step(SbDroplet *d, const SbDropletParams *p, const SbDropletGas *g,
                              double dt, SbDropletExchange *ex);
