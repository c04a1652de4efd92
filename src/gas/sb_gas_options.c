#include "gas/sb_gas_options.h"
#include "closure/sb_closure.h"
#include "core/sb_units.h"
#include "thermo/sb_thermo.h"
#include <string.h>

PetscErrorCode sb_gas_read_options(SbCase c, SbGasOptions *o) {
  PetscFunctionBegin;
  memset(o, 0, sizeof *o);
  PetscCall(sb_case_bool(c,
                         &(SbKey){.key = "gas.enabled",
                                  .def = "true",
                                  .help = "solve the gas phase (false: DEM only)"},
                         &o->enabled));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "gas.inlet_humidity",
                                  .unit = "",
                                  .def = "0",
                                  .range = SB_GE_MIN | SB_LT_MAX,
                                  .min = 0,
                                  .max = 1,
                                  .help = "water vapour mass fraction of the inlet gas (kg/kg)"},
                         &o->inlet_humidity));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "gas.pressure",
                                  .unit = "Pa",
                                  .def = "101325 Pa",
                                  .range = SB_POSITIVE,
                                  .help = "thermodynamic pressure (low-Mach), at the outlet"},
                         &o->pressure));
  double rho_n = sb_thermo_density(SB_T_NORMAL, SB_P_NORMAL, o->inlet_humidity);
  PetscCall(sb_case_real(
      c,
      &(SbKey){.key = "gas.flow_rate",
               .unit = "kg/s",
               .def = o->enabled ? NULL : "0 kg/s",
               .range = SB_NONNEG,
               .normal_density = rho_n,
               .help = "fluidisation gas flow: mass flow or normal volume flow (Nm3/h)"},
      &o->mass_flow));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "gas.inlet_temperature",
                                  .unit = "K",
                                  .def = "85 degC",
                                  .range = SB_POSITIVE,
                                  .help = "fluidisation gas temperature at the distributor"},
                         &o->inlet_temperature));
  PetscCall(sb_case_real(
      c,
      &(SbKey){.key = "gas.distributor_pressure_drop",
               .unit = "Pa",
               .def = "0 Pa",
               .range = SB_NONNEG,
               .help = "pressure drop of a porous distributor plate at the mean inlet flux, linear "
                       "in the flux (0: uniform inflow, an infinitely resistive plate); a finite "
                       "one lets the inflow shift to loose columns; design rule: at least 0.1-0.3 "
                       "of the bed's weight over the distributor area (docs/gas.md)"},
      &o->distributor_pressure_drop));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "gas.initial_temperature",
                                  .unit = "K",
                                  .def = "20 degC",
                                  .range = SB_POSITIVE,
                                  .help = "gas temperature in the apparatus at the start"},
                         &o->initial_temperature));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "gas.initial_humidity",
                                  .unit = "",
                                  .def = "0",
                                  .range = SB_GE_MIN | SB_LT_MAX,
                                  .min = 0,
                                  .max = 1,
                                  .help = "vapour mass fraction in the apparatus at the start"},
                         &o->initial_humidity));
  PetscCall(
      sb_case_real(c,
                   &(SbKey){.key = "gas.cell_size",
                            .unit = "m",
                            .def = "7.8 mm",
                            .range = SB_POSITIVE,
                            .help = "edge of the cubic CFD cells (paper: 3 parcel diameters)"},
                   &o->cell_size));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "gas.timestep",
                                  .unit = "s",
                                  .def = "5e-4 s",
                                  .range = SB_POSITIVE,
                                  .help = "CFD time step = coupling interval (Table 4)"},
                         &o->timestep));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "gas.alpha_min",
                                  .unit = "",
                                  .def = "0.35",
                                  .range = SB_GT_MIN | SB_LT_MAX,
                                  .min = 0,
                                  .max = 1,
                                  .help = "lower clip of the gas volume fraction"},
                         &o->alpha_min));
  PetscCall(sb_case_string(c,
                           &(SbKey){.key = "gas.drag",
                                    .def = "beetstra",
                                    .choices = sb_closure_drag_names(),
                                    .help = "gas-particle drag law (closure/)"},
                           o->drag, sizeof o->drag));
  PetscCall(sb_case_string(c,
                           &(SbKey){.key = "gas.turbulence",
                                    .def = "laminar",
                                    .choices = "laminar|smagorinsky",
                                    .help = "eta_g,t of (11): none, or Smagorinsky eddy viscosity"},
                           o->turbulence, sizeof o->turbulence));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "gas.smagorinsky_cs",
                                  .unit = "",
                                  .def = "0.17",
                                  .range = SB_NONNEG,
                                  .help = "Smagorinsky constant"},
                         &o->smagorinsky_cs));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "gas.ksp_rtol",
                                  .unit = "",
                                  .def = "1e-9",
                                  .range = SB_GT_MIN | SB_LT_MAX,
                                  .min = 0,
                                  .max = 1,
                                  .help = "relative tolerance of the pressure solve (CG + "
                                          "BoomerAMG; -gas_ksp_* and -gas_pc_* options, e.g. "
                                          "-gas_pc_type pfmg, override)"},
                         &o->ksp_rtol));
  PetscFunctionReturn(0);
}
