/* Engineering estimates of a case, before any simulation (`check`, `estimate`).
 *
 *   n_parcels    = M_bed / (rho_p pi (delta_CG d_p)^3 / 6)
 *   u_superficial = m_gas / (rho_g(T_in, p, y_in) A_distributor)
 *   u_grid        = m_gas / (rho_g A_grid): the gas section A_grid that the grid's bottom
 *                   row really has (its fluid cells; staircase walls of round shapes)
 *   u_mf (Wen-Yu), u_t (single sphere) for the ORIGINAL particle in the inlet gas
 *   dt_rayleigh for a parcel (radius delta_CG d_p / 2) of the softer material
 *   delta_T_evaporation by the shortcut (29) with the case's inlet mass flow and c_p(T_in)
 *   bed height at rest = M_bed / (rho_p (1 - eps_rest) A) for the round/box section
 */
#pragma once
#include "couple/sb_setup.h"

#define SB_EPS_REST 0.4 /* gas fraction of a packed bed at rest, for the bed-height estimate */

typedef struct {
  long long n_parcels;
  double parcel_diameter, particles_per_parcel, parcel_mass;
  double base_area, rho_in, mu_in, cp_in;
  double u_superficial, u_mf, u_terminal;
  double grid_area, u_grid;     /* the grid's gas section of the bottom row, m2, and its velocity */
  double dt_rayleigh, dt_ratio; /* dt_DEM / dt_rayleigh */
  double cells_per_parcel;      /* cell size / parcel diameter */
  long long nx, ny, nz;         /* grid of the bounding box */
  double water_rate;            /* kg/s */
  double delta_T;               /* K */
  double bed_height;            /* m, at rest */
  double nozzle_air;            /* kg/s, all active nozzles */
} SbEstimate;

void sb_estimate_compute(const SbSetup *s, SbEstimate *e);
/* Warnings a user should see before a run; each calls sb_warn and counts. */
int sb_estimate_warn(const SbSetup *s, const SbEstimate *e);
