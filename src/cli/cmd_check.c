#include "cli/sb_cli.h"
#include "cli/sb_commands.h"
#include "core/sb_case.h"
#include "core/sb_error.h"
#include "couple/sb_estimate.h"
#include <stdio.h>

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
  int nw = sb_estimate_warn(&s, &e);
  printf("%d warning%s\n", nw, nw == 1 ? "" : "s");
  PetscCall(sb_case_destroy(&c));
  PetscFunctionReturn(0);
}
