/* Case sections `liquid` (water, Table 4) and `spray` (solution and two-fluid nozzles).
 *
 * `spray.rate` is the net rate of solution, split evenly over the active nozzles.  The
 * solution is water with solute at mass fraction x_s,0; only water evaporates.  Each
 * nozzle is a point with a direction and a cone half-angle; its atomisation air
 * (Table 5: rate and temperature) enters the gas at the tip; droplet diameters follow
 * a Rosin-Rammler distribution with the median of Table 5 and spread exponent n.
 */
#pragma once
#include "core/sb_case.h"

#define SB_MAX_NOZZLES 16

typedef struct {
  double density, heat_capacity, latent_heat; /* kg/m3, J/(kg K), J/kg */
} SbLiquid;

typedef struct {
  double position[3];     /* m, the tip */
  double direction[3];    /* unit vector of the cone axis */
  double cone_half_angle; /* rad */
  double air_rate;        /* kg/s atomisation air */
  double air_temperature; /* K */
  double droplet_median;  /* m, mass median diameter */
  double droplet_spread;  /* Rosin-Rammler exponent n */
  double shaft_diameter;  /* m, 0: no shaft wall */
  double injection_speed; /* m/s, droplets and atomisation air at the injection point */
  double air_radius;      /* m, the air enters the gas cells within this radius */
} SbNozzle;

typedef struct {
  double rate;                 /* kg/s of solution, net over all active nozzles */
  double solids_fraction;      /* x_s,0 */
  double saturation;           /* x_s at which the droplet crusts */
  double dry_limit;            /* x_s at which a droplet is a dry fine */
  double solute_density;       /* kg/m3 */
  double solute_heat_capacity; /* J/(kg K), also of the deposited solids */
  double crust_factor;         /* evaporation rate factor of a crusted droplet */
  double temperature;          /* K, solution feed */
  double start;                /* s, spray starts at this simulated time */
  PetscInt droplets_per_parcel;
  int n_nozzles, n_active;
  SbNozzle nozzles[SB_MAX_NOZZLES];
  PetscInt active[SB_MAX_NOZZLES];
} SbSprayOptions;

PetscErrorCode sb_spray_read_liquid(SbCase c, SbLiquid *l);
PetscErrorCode sb_spray_read_options(SbCase c, SbSprayOptions *o);
/* Water mass rate of the spray, kg/s. */
double sb_spray_water_rate(const SbSprayOptions *o);
