#include "spray/sb_spray_options.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

PetscErrorCode sb_spray_read_liquid(SbCase c, SbLiquid *l) {
  PetscFunctionBegin;
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "liquid.density",
                                  .unit = "kg/m3",
                                  .def = "1000 kg/m3",
                                  .range = SB_POSITIVE,
                                  .help = "liquid water density (Table 4)"},
                         &l->density));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "liquid.heat_capacity",
                                  .unit = "J/(kg K)",
                                  .def = "4186 J/(kg K)",
                                  .range = SB_POSITIVE,
                                  .help = "liquid heat capacity (Table 4)"},
                         &l->heat_capacity));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "liquid.latent_heat",
                                  .unit = "J/kg",
                                  .def = "2.25e6 J/kg",
                                  .range = SB_POSITIVE,
                                  .help = "heat of evaporation (Table 4)"},
                         &l->latent_heat));
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_spray_read_nozzle(SbCase c, int i, SbNozzle *n) {
  char k[10][96];
  const char *names[10] = {"position",        "direction",      "cone_half_angle", "air_rate",
                           "air_temperature", "droplet_median", "droplet_spread",  "shaft_diameter",
                           "injection_speed", "air_radius"};
  PetscFunctionBegin;
  for (int j = 0; j < 10; j++)
    snprintf(k[j], sizeof k[j], "spray.nozzles.[%d].%s", i, names[j]);
  PetscCall(sb_case_real_array(
      c, &(SbKey){.key = k[0], .unit = "m", .help = "nozzle tip (x, y, z)"}, 3, n->position));
  PetscCall(sb_case_real_array(c,
                               &(SbKey){.key = k[1],
                                        .unit = "",
                                        .def = "0 1 0",
                                        .help = "direction of the spray cone axis (normalised)"},
                               3, n->direction));
  double len = sqrt(n->direction[0] * n->direction[0] + n->direction[1] * n->direction[1] +
                    n->direction[2] * n->direction[2]);
  if (!sb_case_explaining(c) && !(len > 0))
    PetscCall(sb_case_error(c, k[1], "is the zero vector; give a direction such as [0, 1, 0]"));
  for (int j = 0; j < 3 && len > 0; j++)
    n->direction[j] /= len;
  PetscCall(sb_case_real(
      c,
      &(SbKey){.key = k[2],
               .unit = "rad",
               .def = "20 deg",
               .range = SB_GT_MIN | SB_LT_MAX,
               .min = 0,
               .max = M_PI / 2,
               .help = "half-angle of the spray cone (not in the paper; docs/cases.md)"},
      &n->cone_half_angle));
  PetscCall(sb_case_real(
      c,
      &(SbKey){.key = k[3],
               .unit = "kg/s",
               .def = "4 kg/h",
               .range = SB_NONNEG,
               .help = "atomisation air mass rate (Table 5: 2, 4, 5 kg/h at 0.5, 1.8, 3.0 bar)"},
      &n->air_rate));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = k[4],
                                  .unit = "K",
                                  .def = "70 degC",
                                  .range = SB_POSITIVE,
                                  .help = "atomisation air temperature"},
                         &n->air_temperature));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = k[5],
                                  .unit = "m",
                                  .def = "32 um",
                                  .range = SB_POSITIVE,
                                  .help = "median droplet diameter (Table 5: 42, 32, 22 um)"},
                         &n->droplet_median));
  PetscCall(sb_case_real(
      c,
      &(SbKey){.key = k[6],
               .unit = "",
               .def = "2.5",
               .range = SB_POSITIVE,
               .help = "Rosin-Rammler spread exponent of droplet diameters (docs/cases.md)"},
      &n->droplet_spread));
  PetscCall(
      sb_case_real(c,
                   &(SbKey){.key = k[7],
                            .unit = "m",
                            .def = "0 m",
                            .range = SB_NONNEG,
                            .help = "diameter of the nozzle shaft below the tip (a wall); 0: none"},
                   &n->shaft_diameter));
  PetscCall(sb_case_real(
      c,
      &(SbKey){.key = k[8],
               .unit = "m/s",
               .def = "10 m/s",
               .range = SB_POSITIVE,
               .help = "speed of the droplets and the atomisation air where they enter the gas: "
                       "the jet at the grid scale, not the nozzle exit (docs/model.md)"},
      &n->injection_speed));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = k[9],
                                  .unit = "m",
                                  .def = "1 cm",
                                  .range = SB_NONNEG,
                                  .help = "the atomisation air enters the gas cells whose centres "
                                          "lie within this radius of the injection point (0: one "
                                          "cell)"},
                         &n->air_radius));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_spray_read_options(SbCase c, SbSprayOptions *o) {
  PetscFunctionBegin;
  memset(o, 0, sizeof *o);
  PetscCall(sb_case_real(
      c,
      &(SbKey){.key = "spray.rate",
               .unit = "kg/s",
               .def = "0 g/min",
               .range = SB_NONNEG,
               .help = "net solution spray rate, split evenly over the active nozzles"},
      &o->rate));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "spray.solids_fraction",
                                  .unit = "",
                                  .def = "0.3",
                                  .range = SB_GE_MIN | SB_LT_MAX,
                                  .min = 0,
                                  .max = 1,
                                  .help = "solute mass fraction of the sprayed solution x_s,0"},
                         &o->solids_fraction));
  PetscCall(sb_case_real(
      c,
      &(SbKey){.key = "spray.saturation",
               .unit = "",
               .def = "0.386",
               .range = SB_GT_MIN | SB_LT_MAX,
               .min = 0,
               .max = 1,
               .help = "solute mass fraction at saturation (sodium benzoate in water)"},
      &o->saturation));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "spray.dry_limit",
                                  .unit = "",
                                  .def = "0.95",
                                  .range = SB_GT_MIN | SB_LE_MAX,
                                  .min = 0,
                                  .max = 1,
                                  .help = "solute mass fraction at which a droplet is a dry fine"},
                         &o->dry_limit));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "spray.solute_density",
                                  .unit = "kg/m3",
                                  .def = "1440 kg/m3",
                                  .range = SB_POSITIVE,
                                  .help = "density of the solid solute (sodium benzoate)"},
                         &o->solute_density));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "spray.solute_heat_capacity",
                                  .unit = "J/(kg K)",
                                  .def = "1250 J/(kg K)",
                                  .range = SB_POSITIVE,
                                  .help = "heat capacity of the solute and of the solids it "
                                          "deposits (assumed; docs/cases.md)"},
                         &o->solute_heat_capacity));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "spray.crust_factor",
                                  .unit = "",
                                  .def = "0.5",
                                  .range = SB_GT_MIN | SB_LE_MAX,
                                  .min = 0,
                                  .max = 1,
                                  .help = "evaporation rate of a crusted droplet (x_s above "
                                          "saturation) over that of a free surface of the same "
                                          "diameter (docs/model.md)"},
                         &o->crust_factor));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "spray.temperature",
                                  .unit = "K",
                                  .def = "20 degC",
                                  .range = SB_POSITIVE,
                                  .help = "temperature of the solution fed to the nozzles"},
                         &o->temperature));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "spray.start",
                                  .unit = "s",
                                  .def = "0 s",
                                  .range = SB_NONNEG,
                                  .help = "simulated time at which spraying starts"},
                         &o->start));
  PetscCall(sb_case_int(c,
                        &(SbKey){.key = "spray.droplets_per_parcel",
                                 .def = "4",
                                 .range = SB_GE_MIN,
                                 .min = 1,
                                 .help = "droplets a droplet parcel stands for (Table 4)"},
                        &o->droplets_per_parcel));
  if (!sb_case_explaining(c) && o->saturation < o->solids_fraction)
    PetscCall(sb_case_error(c, "spray.saturation",
                            "is below spray.solids_fraction; the feed would be supersaturated"));
  if (!sb_case_explaining(c) && o->dry_limit < o->saturation)
    PetscCall(sb_case_error(c, "spray.dry_limit",
                            "is below spray.saturation; give a value between saturation and 1"));
  PetscCall(sb_case_list_length(c, "spray.nozzles",
                                "two-fluid nozzles, each a group { position = [...]; ... }",
                                &o->n_nozzles));
  if (o->n_nozzles > SB_MAX_NOZZLES)
    PetscCall(sb_case_error(c, "spray.nozzles", "has %d entries, at most %d", o->n_nozzles,
                            SB_MAX_NOZZLES));
  for (int i = 0; i < o->n_nozzles; i++)
    PetscCall(sb_spray_read_nozzle(c, i, &o->nozzles[i]));
  char def[128] = "[";
  for (int i = 0; i < o->n_nozzles; i++)
    snprintf(def + strlen(def), sizeof def - strlen(def), "%s%d", i ? ", " : "", i);
  strcat(def, "]");
  o->n_active = SB_MAX_NOZZLES;
  PetscCall(sb_case_int_list(
      c,
      &(SbKey){.key = "spray.active_nozzles",
               .def = def,
               .range = SB_GE_MIN,
               .min = 0,
               .help = "indices into spray.nozzles of the nozzles in use (default: all)"},
      &o->n_active, o->active));
  for (int i = 0; i < o->n_active && !sb_case_explaining(c); i++) {
    if (o->active[i] >= o->n_nozzles)
      PetscCall(sb_case_error(c, "spray.active_nozzles",
                              "names nozzle %d but spray.nozzles has %d entries (indices from 0)",
                              (int)o->active[i], o->n_nozzles));
    for (int j = 0; j < i; j++)
      if (o->active[j] == o->active[i])
        PetscCall(
            sb_case_error(c, "spray.active_nozzles", "names nozzle %d twice", (int)o->active[i]));
  }
  if (!sb_case_explaining(c) && o->rate > 0 && o->n_active == 0)
    PetscCall(sb_case_error(
        c, "spray.rate",
        "is positive but no nozzle is active; add spray.nozzles or set the rate to \"0 g/min\""));
  PetscFunctionReturn(0);
}

double sb_spray_water_rate(const SbSprayOptions *o) {
  return o->rate * (1 - o->solids_fraction);
}
