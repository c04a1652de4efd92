#include "cli/sb_cli.h"
#include "cli/sb_commands.h"
#include "core/sb_case.h"
#include "core/sb_error.h"
#include "core/sb_json.h"
#include "workflow/sb_estimate.h"
#include <stdio.h>

PetscErrorCode sb_cmd_estimate(int argc, char **argv) {
  const char *path = NULL;
  PetscBool json = PETSC_FALSE;
  SbSetList sets = {.n = 0};
  SbCase c;
  SbSetup s;
  PetscErrorCode err;
  PetscFunctionBegin;
  for (int i = 1; i < argc; i++) {
    if (sb_arg_flag(argv, i, "--json"))
      json = PETSC_TRUE;
    else if (sb_arg_set(argc, argv, &i, &sets, &err))
      PetscCall(err);
    else if (argv[i][0] != '-' && !path)
      path = argv[i];
    else
      PetscCall(sb_arg_unknown("estimate", argv[i]));
  }
  SB_USER_CHECK(path, "estimate needs a case file: spraybed estimate CASE [--json]");
  PetscCall(sb_cli_case_open(path, &sets, &c));
  PetscCall(sb_setup_read(c, &s));
  SbEstimate e;
  sb_estimate_compute(&s, &e);
  if (json) {
    SbJson j;
    PetscCall(sb_json_create(stdout, &j));
    sb_json_begin_object(j, NULL);
    sb_json_string(j, "case", path);
    sb_json_int(j, "n_parcels", e.n_parcels);
    sb_json_number(j, "parcel_diameter", e.parcel_diameter);
    sb_json_number(j, "particles_per_parcel", e.particles_per_parcel);
    sb_json_number(j, "gas_mass_flow", s.gas.mass_flow);
    sb_json_number(j, "rho_inlet", e.rho_in);
    sb_json_number(j, "u_superficial", e.u_superficial);
    sb_json_number(j, "distributor_area", e.base_area);
    sb_json_number(j, "grid_gas_section", e.grid_area);
    sb_json_number(j, "u_superficial_grid", e.u_grid);
    sb_json_number(j, "u_mf", e.u_mf);
    sb_json_number(j, "u_terminal", e.u_terminal);
    sb_json_number(j, "dt_rayleigh", e.dt_rayleigh);
    sb_json_number(j, "dt_dem_over_rayleigh", e.dt_ratio);
    sb_json_number(j, "bed_height", e.bed_height);
    sb_json_number(j, "water_rate", e.water_rate);
    sb_json_number(j, "delta_T_evaporation", e.delta_T);
    sb_json_end_object(j);
    PetscCall(sb_json_destroy(&j));
  } else {
    printf("n_parcels            %lld\n", e.n_parcels);
    printf("u_superficial        %.6g m/s\n", e.u_superficial);
    printf("u_superficial_grid   %.6g m/s (gas section of the grid %.6g m2)\n", e.u_grid,
           e.grid_area);
    printf("u_mf (Wen-Yu)        %.6g m/s\n", e.u_mf);
    printf("u_terminal           %.6g m/s\n", e.u_terminal);
    printf("dt_rayleigh          %.6g s\n", e.dt_rayleigh);
    printf("delta_T_evaporation  %.6g K\n", e.delta_T);
  }
  PetscCall(sb_case_destroy(&c));
  PetscFunctionReturn(0);
}
