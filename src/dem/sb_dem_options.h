/* Case sections `bed` (the particles) and `dem` (contact model and numerics).
 *
 * A parcel of diameter delta_CG d_p stands for delta_CG^3 original particles
 * (coarse graining, DESIGN 3); contact parameters are those of the original material,
 * unchanged (Table 4 of the paper).
 */
#pragma once
#include "core/sb_case.h"

typedef struct {
  double youngs_modulus;   /* Pa */
  double poisson_ratio;    /* - */
  double restitution;      /* - */
  double friction;         /* Coulomb coefficient */
  double rolling_friction; /* rolling resistance coefficient (epsd2) */
} SbMaterial;

typedef struct {
  double mass;                /* kg, bed inventory */
  double particle_diameter;   /* m, original particle */
  double particle_density;    /* kg/m3 */
  PetscInt coarse_graining;   /* delta_CG */
  double heat_capacity;       /* J/(kg K), particle solid */
  double initial_temperature; /* K */
} SbBed;

typedef struct {
  double timestep;        /* s */
  double skin;            /* m, Verlet skin */
  double gravity;         /* m/s2, along -y */
  double agitation;       /* m/s, random initial speed of a DEM-only run */
  PetscInt sort_interval; /* list builds between re-sorts by cell */
  SbMaterial pp, pw;
  /* The front and back walls of a box apparatus (the walls normal to z, wall material 1);
   * by default the particle_wall values.  Hand-built options may leave it zero: then
   * sb_dem_params_from_options uses pw. */
  SbMaterial fb;
} SbDemOptions;

PetscErrorCode sb_dem_read_bed(SbCase c, SbBed *b);
PetscErrorCode sb_dem_read_options(SbCase c, SbDemOptions *o);
double sb_bed_parcel_diameter(const SbBed *b);
double sb_bed_parcel_mass(const SbBed *b);
/* Number of parcels that make up the bed mass (rounded to nearest). */
long long sb_bed_parcel_count(const SbBed *b);
