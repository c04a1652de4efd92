#include "cli/sb_cli.h"
#include "cli/sb_commands.h"
#include "core/sb_case.h"
#include "core/sb_error.h"
#include "core/sb_log.h"
#include "thermo/sb_thermo.h"
#include "workflow/sb_estimate.h"
#include <math.h>
#include <stdio.h>

/* The range of temperatures the property correlations cover (docs/closures.md: NASA
 * polynomials from 200/300 K to 1000 K; the saturation pressure from 255.9 K). */
#define SB_T_MIN 255.9
#define SB_T_MAX 1000.0

static PetscErrorCode sb_check_temperature(const char *path, const char *key, double T) {
  PetscFunctionBegin;
  SB_USER_CHECK(T >= SB_T_MIN && T <= SB_T_MAX,
                "%s: %s = %g K (%.4g degC) is outside the range of the gas and water "
                "property correlations, %g to %g K; give a temperature in it",
                path, key, T, T - 273.15, SB_T_MIN, SB_T_MAX);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_cli_case_physical(const char *path, const SbSetup *s) {
  SbEstimate e;
  PetscFunctionBegin;
  sb_estimate_compute(s, &e);
  /* a bed with parcels that fit the apparatus */
  SB_USER_CHECK(e.n_parcels >= 1 && e.parcel_diameter < 0.5 * sqrt(e.base_area),
                "%s: parcels of %.4g m (bed.particle_diameter %g m x delta_CG %d) %s; use smaller "
                "particles or a smaller bed.coarse_graining",
                path, e.parcel_diameter, s->bed.particle_diameter, (int)s->bed.coarse_graining,
                e.n_parcels < 1 ? "give no parcel for bed.mass"
                                : "do not fit the apparatus' base (half its width or less)");
  PetscCall(sb_check_temperature(path, "bed.initial_temperature", s->bed.initial_temperature));
  if (s->gas.enabled) {
    long long nmin = e.nx < e.nz ? e.nx : e.nz;
    if (e.ny < nmin) nmin = e.ny;
    SB_USER_CHECK(nmin >= 3,
                  "%s: gas.cell_size = %g m gives %lld x %lld x %lld cells: fewer than 3 across "
                  "the apparatus; use smaller cells (a few parcel diameters, e.g. %.3g m)",
                  path, s->gas.cell_size, e.nx, e.ny, e.nz, 3 * e.parcel_diameter);
    double ncell = (double)e.nx * (double)e.ny * (double)e.nz;
    SB_USER_CHECK(ncell <= 1e8,
                  "%s: gas.cell_size = %g m gives %lld x %lld x %lld = %.3g cells, more than 1e8 "
                  "(some %.0f GB of memory, beyond the grid's 32-bit indices' reach for the "
                  "pressure matrix); use larger cells (a few parcel diameters, e.g. %.3g m)",
                  path, s->gas.cell_size, e.nx, e.ny, e.nz, ncell, ncell * 2e-6,
                  3 * e.parcel_diameter);
    PetscCall(sb_check_temperature(path, "gas.inlet_temperature", s->gas.inlet_temperature));
    PetscCall(sb_check_temperature(path, "gas.initial_temperature", s->gas.initial_temperature));
    /* the inlet gas can hold its vapour: at or above its dew point */
    SbGasState g = {.T = s->gas.inlet_temperature, .p = s->gas.pressure, .y = 0};
    SbGasProps pr;
    sb_thermo_gas_props(&g, &pr);
    SB_USER_CHECK(s->gas.inlet_humidity <= pr.y_sat,
                  "%s: gas.inlet_humidity = %g kg/kg is above saturation at gas.inlet_temperature "
                  "= %.4g degC (%.3g kg/kg): the inlet is below its dew point and water would "
                  "condense; lower the humidity or raise the temperature",
                  path, s->gas.inlet_humidity, s->gas.inlet_temperature - 273.15, pr.y_sat);
    if (s->spray.rate > 0 && s->gas.inlet_temperature - fabs(e.delta_T) < 273.15)
      sb_warn("%s: the evaporative cooling estimate (29) is %.4g K for a %.4g degC inlet: the gas "
              "cannot evaporate the spray and the bed cannot dry (it wets out); lower spray.rate "
              "or raise gas.flow_rate or gas.inlet_temperature",
              path, e.delta_T, s->gas.inlet_temperature - 273.15);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode sb_cmd_check(int argc, char **argv) {
  const char *path = NULL;
  PetscBool explain = PETSC_FALSE, json = PETSC_FALSE;
  SbSetList sets = {.n = 0};
  SbCase c;
  SbSetup s;
  PetscErrorCode err;
  PetscFunctionBegin;
  for (int i = 1; i < argc; i++) {
    if (sb_arg_flag(argv, i, "--explain"))
      explain = PETSC_TRUE;
    else if (sb_arg_flag(argv, i, "--json"))
      json = PETSC_TRUE;
    else if (sb_arg_set(argc, argv, &i, &sets, &err))
      PetscCall(err);
    else if (argv[i][0] != '-' && !path)
      path = argv[i];
    else
      PetscCall(sb_arg_unknown("check", argv[i]));
  }
  if (explain) {
    PetscCall(sb_case_create_explain(&c));
    PetscCall(sb_setup_read(c, &s));
    PetscCall(sb_case_explain(c, stdout, json));
    PetscCall(sb_case_destroy(&c));
    PetscFunctionReturn(0);
  }
  SB_USER_CHECK(path, "check needs a case file: spraybed check CASE (or --explain)");
  PetscCall(sb_cli_case_open(path, &sets, &c));
  PetscCall(sb_setup_read(c, &s));
  PetscCall(sb_cli_case_physical(path, &s));
  SbEstimate e;
  sb_estimate_compute(&s, &e);
  printf("case %s (%s): valid\n", s.name, path);
  printf("  bed               %g kg of %g um particles, rho_p %g kg/m3\n", s.bed.mass,
         s.bed.particle_diameter * 1e6, s.bed.particle_density);
  printf("  parcels           %lld of %.4g mm (delta_CG = %d, %g particles each)\n", e.n_parcels,
         e.parcel_diameter * 1e3, (int)s.bed.coarse_graining, e.particles_per_parcel);
  printf("  bed height        %.3g m at rest (gas fraction %.2f)\n", e.bed_height, SB_EPS_REST);
  printf("  distributor area  %.5g m2\n", e.base_area);
  if (s.gas.enabled) {
    printf("  gas               %.5g kg/s at %.2f K, rho %.4g kg/m3\n", s.gas.mass_flow,
           s.gas.inlet_temperature, e.rho_in);
    printf("  u superficial     %.4g m/s = %.2f u_mf (u_mf %.4g m/s, Wen-Yu; u_t %.3g m/s)\n",
           e.u_superficial, e.u_superficial / e.u_mf, e.u_mf, e.u_terminal);
    double dp_bed = s.bed.mass * s.dem.gravity / e.base_area; /* the bed's weight per area */
    if (s.gas.distributor_pressure_drop > 0)
      printf("  distributor       porous plate, %.4g Pa at the mean flux = %.3g of the bed's "
             "weight over the distributor area (%.4g Pa; rule: >= 0.1-0.3)\n",
             s.gas.distributor_pressure_drop, s.gas.distributor_pressure_drop / dp_bed, dp_bed);
    else
      printf("  distributor       uniform inflow (gas.distributor_pressure_drop = 0)\n");
    printf("  gas section       %.5g m2 in the grid (%+.2f %% of the distributor), u %.4g m/s\n",
           e.grid_area, 100 * (e.grid_area / e.base_area - 1), e.u_grid);
    printf("  grid              %lld x %lld x %lld cells of %g mm (%.2f parcel diameters)\n", e.nx,
           e.ny, e.nz, s.gas.cell_size * 1e3, e.cells_per_parcel);
    printf("  time steps        CFD %g s, DEM %g s (%g sub-steps)\n", s.gas.timestep,
           s.dem.timestep, s.gas.timestep / s.dem.timestep);
  } else {
    printf("  gas               disabled (DEM only)\n");
  }
  printf("  Rayleigh step     %.3g s; dem.timestep is %.3f of it\n", e.dt_rayleigh, e.dt_ratio);
  if (s.spray.rate > 0) {
    printf("  spray             %.4g g/min solution (%.4g g/min water) through %d nozzle%s\n",
           s.spray.rate * 6e4, e.water_rate * 6e4, s.spray.n_active,
           s.spray.n_active == 1 ? "" : "s");
    printf("  nozzle air        %.4g kg/h in all\n", e.nozzle_air * 3600);
    if (s.gas.enabled) printf("  evaporative dT    %.3g K (shortcut (29))\n", e.delta_T);
  } else {
    printf("  spray             none\n");
  }
  printf("  run               %g s simulated\n", s.time.end);
  if (s.gas.enabled)
    printf("  time averages     %g to %g s (average.h5)\n", s.time.average_from, s.time.end);
  int nw = sb_estimate_warn(&s, &e);
  printf("%d warning%s\n", nw, nw == 1 ? "" : "s");
  PetscCall(sb_case_destroy(&c));
  PetscFunctionReturn(0);
}
