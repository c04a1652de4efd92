#include "dem/sb_dem_options.h"
#include "core/sb_geom.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

PetscErrorCode sb_dem_read_bed(SbCase c, SbBed *b) {
  PetscFunctionBegin;
  memset(b, 0, sizeof *b);
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "bed.mass",
                                  .unit = "kg",
                                  .range = SB_POSITIVE,
                                  .help = "bed inventory (paper Table 3)"},
                         &b->mass));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "bed.particle_diameter",
                                  .unit = "m",
                                  .def = "650 um",
                                  .range = SB_POSITIVE,
                                  .help = "diameter of one original particle (Table 4)"},
                         &b->particle_diameter));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "bed.particle_density",
                                  .unit = "kg/m3",
                                  .def = "1400 kg/m3",
                                  .range = SB_POSITIVE,
                                  .help = "particle density (Table 4)"},
                         &b->particle_density));
  PetscCall(sb_case_int(
      c,
      &(SbKey){.key = "bed.coarse_graining",
               .def = "4",
               .range = SB_GE_MIN | SB_LE_MAX,
               .min = 1,
               .max = 64,
               .help = "coarse-graining factor delta_CG: a parcel is delta_CG^3 particles"},
      &b->coarse_graining));
  PetscCall(sb_case_real(
      c,
      &(SbKey){.key = "bed.heat_capacity",
               .unit = "J/(kg K)",
               .def = "1250 J/(kg K)",
               .range = SB_POSITIVE,
               .help = "particle heat capacity (microcrystalline cellulose; docs/cases.md)"},
      &b->heat_capacity));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "bed.initial_temperature",
                                  .unit = "K",
                                  .def = "20 degC",
                                  .range = SB_POSITIVE,
                                  .help = "particle temperature at the start"},
                         &b->initial_temperature));
  PetscFunctionReturn(0);
}

static const char *const sb_material_names[5] = {"youngs_modulus", "poisson_ratio", "restitution",
                                                 "friction", "rolling_friction"};

/* The shortest text of x that reads back as x (a default that is another key's value). */
static void sb_exact_text(char *buf, size_t n, double x, const char *unit) {
  for (int prec = 6; prec <= 17; prec++) {
    snprintf(buf, n, "%.*g", prec, x);
    if (strtod(buf, NULL) == x) break;
  }
  if (unit && *unit) {
    size_t l = strlen(buf);
    snprintf(buf + l, n - l, " %s", unit);
  }
}

/* The five keys of dem.<sec>; with `inherit`, each defaults to inherit's value (as
 * resolved: a key left out takes it exactly) and says so in its help. */
static PetscErrorCode sb_dem_read_material(SbCase c, const char *sec, double Y, double mur,
                                           const SbMaterial *inherit, SbMaterial *m) {
  char key[5][96], dY[48], dmr[48], dnu[48], de[48], dmu[48], help[5][160];
  const char *const *names = sb_material_names;
  const char *base[5] = {"Young's modulus", "Poisson ratio", "coefficient of restitution",
                         "Coulomb friction coefficient", "rolling friction coefficient, epsd2"};
  const char *fbase[5] = {"Young's modulus", "Poisson ratio", "coefficient of restitution",
                          "Coulomb friction coefficient", "rolling friction coefficient (epsd2)"};
  PetscFunctionBegin;
  for (int i = 0; i < 5; i++) {
    snprintf(key[i], sizeof key[i], "dem.%s.%s", sec, names[i]);
    if (inherit)
      snprintf(help[i], sizeof help[i],
               "%s of the front and back walls of a box (normal to z); default: "
               "dem.particle_wall.%s",
               fbase[i], names[i]);
    else
      snprintf(help[i], sizeof help[i], "%s (Table 4)", base[i]);
  }
  if (inherit) {
    sb_exact_text(dY, sizeof dY, inherit->youngs_modulus, "Pa");
    sb_exact_text(dnu, sizeof dnu, inherit->poisson_ratio, "");
    sb_exact_text(de, sizeof de, inherit->restitution, "");
    sb_exact_text(dmu, sizeof dmu, inherit->friction, "");
    sb_exact_text(dmr, sizeof dmr, inherit->rolling_friction, "");
  } else {
    snprintf(dY, sizeof dY, "%g Pa", Y);
    snprintf(dnu, sizeof dnu, "0.22");
    snprintf(de, sizeof de, "0.051");
    snprintf(dmu, sizeof dmu, "0.3");
    snprintf(dmr, sizeof dmr, "%g", mur);
  }
  PetscCall(sb_case_real(
      c, &(SbKey){.key = key[0], .unit = "Pa", .def = dY, .range = SB_POSITIVE, .help = help[0]},
      &m->youngs_modulus));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = key[1],
                                  .unit = "",
                                  .def = dnu,
                                  .range = SB_GE_MIN | SB_LT_MAX,
                                  .min = 0,
                                  .max = 0.5,
                                  .help = help[1]},
                         &m->poisson_ratio));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = key[2],
                                  .unit = "",
                                  .def = de,
                                  .range = SB_GT_MIN | SB_LE_MAX,
                                  .min = 0,
                                  .max = 1,
                                  .help = help[2]},
                         &m->restitution));
  PetscCall(sb_case_real(
      c, &(SbKey){.key = key[3], .unit = "", .def = dmu, .range = SB_NONNEG, .help = help[3]},
      &m->friction));
  PetscCall(sb_case_real(
      c, &(SbKey){.key = key[4], .unit = "", .def = dmr, .range = SB_NONNEG, .help = help[4]},
      &m->rolling_friction));
  if (inherit) {
    /* a key left out takes particle_wall's value exactly, not its text read back */
    double *dst[5] = {&m->youngs_modulus, &m->poisson_ratio, &m->restitution, &m->friction,
                      &m->rolling_friction};
    const double src[5] = {inherit->youngs_modulus, inherit->poisson_ratio, inherit->restitution,
                           inherit->friction, inherit->rolling_friction};
    for (int i = 0; i < 5; i++)
      if (!sb_case_has(c, key[i])) *dst[i] = src[i];
  }
  PetscFunctionReturn(0);
}

PetscErrorCode sb_dem_read_options(SbCase c, SbDemOptions *o) {
  PetscFunctionBegin;
  memset(o, 0, sizeof *o);
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "dem.timestep",
                                  .unit = "s",
                                  .def = "1e-4 s",
                                  .range = SB_POSITIVE,
                                  .help = "DEM time step (Table 4)"},
                         &o->timestep));
  PetscCall(sb_case_real(
      c,
      &(SbKey){.key = "dem.skin",
               .unit = "m",
               .def = "1 mm",
               .range = SB_NONNEG,
               .help = "Verlet list skin: lists are rebuilt when a parcel moved half of it"},
      &o->skin));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "dem.gravity",
                                  .unit = "m/s2",
                                  .def = "9.81 m/s2",
                                  .range = SB_NONNEG,
                                  .help = "gravitational acceleration, along -y"},
                         &o->gravity));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "dem.agitation",
                                  .unit = "m/s",
                                  .def = "0 m/s",
                                  .range = SB_NONNEG,
                                  .help = "DEM-only runs: random initial parcel speed (0: the "
                                          "inserted bed settles at rest)"},
                         &o->agitation));
  PetscCall(sb_case_int(c,
                        &(SbKey){.key = "dem.sort_interval",
                                 .def = "20",
                                 .range = SB_NONNEG,
                                 .help = "re-sort parcels by cell every this many neighbour-list "
                                         "builds, for memory locality (0: never)"},
                        &o->sort_interval));
  PetscCall(sb_dem_read_material(c, "particle_particle", 1e6, 0.083, NULL, &o->pp));
  PetscCall(sb_dem_read_material(c, "particle_wall", 2e6, 0.028, NULL, &o->pw));
  PetscCall(sb_dem_read_material(c, "front_back_wall", 0, 0, &o->pw, &o->fb));
  PetscFunctionReturn(0);
}

double sb_bed_parcel_diameter(const SbBed *b) {
  return (double)b->coarse_graining * b->particle_diameter;
}

double sb_bed_parcel_mass(const SbBed *b) {
  double d = sb_bed_parcel_diameter(b);
  return b->particle_density * sb_sphere_volume(0.5 * d);
}

long long sb_bed_parcel_count(const SbBed *b) {
  return llround(b->mass / sb_bed_parcel_mass(b));
}
