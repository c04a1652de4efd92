#include "workflow/sb_estimate.h"
#include "closure/sb_closure.h"
#include "closure/sb_contact.h"
#include "core/sb_log.h"
#include "grid/sb_grid.h"
#include "thermo/sb_thermo.h"
#include <math.h>

void sb_estimate_compute(const SbSetup *s, SbEstimate *e) {
  const SbBed *b = &s->bed;
  const SbGasOptions *g = &s->gas;
  e->n_parcels = sb_bed_parcel_count(b);
  e->parcel_diameter = sb_bed_parcel_diameter(b);
  e->parcel_mass = sb_bed_parcel_mass(b);
  e->particles_per_parcel = pow((double)b->coarse_graining, 3);
  e->base_area = sb_apparatus_base_area(&s->apparatus);
  e->rho_in = sb_thermo_density(g->inlet_temperature, g->pressure, g->inlet_humidity);
  e->mu_in = sb_thermo_viscosity(g->inlet_temperature, g->inlet_humidity);
  e->cp_in = sb_thermo_cp(g->inlet_temperature, g->inlet_humidity);
  e->u_superficial = g->mass_flow / (e->rho_in * e->base_area);
  e->grid_area = sb_grid_layout_base_area(&s->apparatus, g->cell_size);
  e->u_grid = e->grid_area > 0 ? g->mass_flow / (e->rho_in * e->grid_area) : 0;
  e->u_mf = sb_closure_umf_wenyu(b->particle_diameter, b->particle_density, e->rho_in, e->mu_in);
  e->u_terminal =
      sb_closure_terminal_velocity(b->particle_diameter, b->particle_density, e->rho_in, e->mu_in);
  /* the softest material: particles, walls, a box's front and back walls */
  double Y = s->dem.pp.youngs_modulus, nu = s->dem.pp.poisson_ratio;
  const SbMaterial *walls[2] = {&s->dem.pw, &s->dem.fb};
  for (int k = 0; k < 2; k++)
    if (walls[k]->youngs_modulus < Y) Y = walls[k]->youngs_modulus, nu = walls[k]->poisson_ratio;
  e->dt_rayleigh = sb_closure_rayleigh_dt(0.5 * e->parcel_diameter, b->particle_density, Y, nu);
  e->dt_ratio = s->dem.timestep / e->dt_rayleigh;
  e->cells_per_parcel = g->cell_size / e->parcel_diameter;
  double lo[3], hi[3];
  sb_apparatus_bounds(&s->apparatus, lo, hi);
  e->nx = (long long)ceil((hi[0] - lo[0]) / g->cell_size - 1e-9);
  e->ny = (long long)ceil((hi[1] - lo[1]) / g->cell_size - 1e-9);
  e->nz = (long long)ceil((hi[2] - lo[2]) / g->cell_size - 1e-9);
  e->water_rate = sb_spray_water_rate(&s->spray);
  e->delta_T = g->mass_flow > 0
                   ? sb_closure_delta_T_evap(s->spray.rate, s->spray.solids_fraction,
                                             s->liquid.latent_heat, g->mass_flow, e->cp_in)
                   : 0;
  e->bed_height = b->mass / (b->particle_density * (1 - SB_EPS_REST) * e->base_area);
  e->nozzle_air = 0;
  for (int i = 0; i < s->spray.n_active; i++)
    e->nozzle_air += s->spray.nozzles[s->spray.active[i]].air_rate;
}

int sb_estimate_warn(const SbSetup *s, const SbEstimate *e) {
  int n = 0;
  if (e->dt_ratio > 0.3) {
    sb_warn("dem.timestep = %g s is %.2f x the Rayleigh time step %.3g s (above 0.3): parcels at "
            "rest jitter (a defluidised bed compacts, a deep one may blow up; docs/dem.md); its "
            "packing converges at 0.1 of it, %.3g s",
            s->dem.timestep, e->dt_ratio, e->dt_rayleigh, 0.1 * e->dt_rayleigh);
    n++;
  }
  if (s->gas.enabled && e->u_superficial < e->u_mf) {
    sb_warn("superficial velocity %.3g m/s is below u_mf = %.3g m/s: the bed will not fluidise",
            e->u_superficial, e->u_mf);
    n++;
  }
  if (s->gas.enabled && e->u_superficial > e->u_terminal) {
    sb_warn("superficial velocity %.3g m/s exceeds the terminal velocity %.3g m/s: particles will "
            "be blown out",
            e->u_superficial, e->u_terminal);
    n++;
  }
  if (s->gas.enabled && e->grid_area > 0 && fabs(e->grid_area / e->base_area - 1) > 0.05) {
    sb_warn("the grid's gas section %.4g m2 is %+.1f %% of the distributor area %.4g m2 (staircase "
            "walls of %g mm cells): the gas flows at %.3g m/s instead of %.3g m/s",
            e->grid_area, 100 * (e->grid_area / e->base_area - 1), e->base_area,
            s->gas.cell_size * 1e3, e->u_grid, e->u_superficial);
    n++;
  }
  if (s->gas.enabled && e->cells_per_parcel < 3 - 1e-9) {
    sb_warn(
        "gas.cell_size = %g m is %.2f parcel diameters (below 3): the void fraction will be noisy",
        s->gas.cell_size, e->cells_per_parcel);
    n++;
  }
  double r = s->gas.timestep / s->dem.timestep;
  if (s->gas.enabled && fabs(r - round(r)) > 1e-6) {
    sb_warn("gas.timestep / dem.timestep = %g is not an integer: the DEM sub-steps will not fill a "
            "CFD step",
            r);
    n++;
  }
  if (e->bed_height > 0.8 * s->apparatus.height) {
    sb_warn("the settled bed (about %.3g m) fills more than 80 %% of apparatus.height = %g m",
            e->bed_height, s->apparatus.height);
    n++;
  }
  for (int i = 0; i < s->spray.n_active; i++) {
    const SbNozzle *nz = &s->spray.nozzles[s->spray.active[i]];
    if (!sb_apparatus_inside(&s->apparatus, nz->position)) {
      sb_warn("nozzle %d at (%g, %g, %g) m lies outside the apparatus", (int)s->spray.active[i],
              nz->position[0], nz->position[1], nz->position[2]);
      n++;
    }
  }
  /* the windows matter only where events are recorded: tracking on and a spray */
  if (s->track.enabled && s->spray.rate > 0 &&
      (s->time.end < s->track.t_evap_window || s->time.end < s->track.impact_window)) {
    sb_warn("time.end = %g s is shorter than a sampling window (track.*_window): every event is "
            "sampled",
            s->time.end);
    n++;
  }
  return n;
}
