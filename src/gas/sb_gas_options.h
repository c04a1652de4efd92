/* Case section `gas`: fluidisation gas (N2 + water vapour) and its numerics.
 *
 * The inlet flow may be given as a mass flow or in normal cubic metres ("105 Nm3/h",
 * 273.15 K and 101325 Pa), converted with the normal density of the inlet gas at its
 * humidity (ideal gas, thermo/).
 */
#pragma once
#include "core/sb_case.h"

typedef struct {
  PetscBool enabled;
  double mass_flow;         /* kg/s through the distributor */
  double inlet_temperature; /* K */
  double inlet_humidity;    /* kg vapour / kg gas (mass fraction) */
  double pressure;          /* Pa, thermodynamic (outlet) pressure */
  double initial_temperature, initial_humidity;
  double cell_size;    /* m */
  double timestep;     /* s, CFD step */
  double alpha_min;    /* lowest gas volume fraction allowed */
  char drag[32];       /* drag law name, closure/ */
  char turbulence[16]; /* laminar | smagorinsky */
  double smagorinsky_cs;
  double ksp_rtol;                  /* relative tolerance of the pressure solve */
  double distributor_pressure_drop; /* Pa at the mean inlet flux; 0: uniform inflow */
} SbGasOptions;

PetscErrorCode sb_gas_read_options(SbCase c, SbGasOptions *o);
