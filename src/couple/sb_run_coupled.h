/* The coupled CFD-DEM run (gas.enabled = true): the time loop of DESIGN 2.
 *
 * Grid of gas.cell_size over the apparatus with the nozzle shafts solid; gas from the
 * `gas` section; the bed of sb_run_dem_build() (walls, insertion, initial temperature);
 * then time.end / gas.timestep coupled steps (sb_exchange.h), each with
 * gas.timestep / dem.timestep DEM sub-steps (an integer ratio).
 * Writes into `dir`: monitors.csv every time.monitor_interval (sb_monitor.h: bed pressure
 * drop, bed height, mean particle temperature, outlet gas temperature, the energy
 * balance of the exchange, ...), particle snapshots particles_<k>.h5 + particles.xmf
 * every time.snapshot_interval (0: only the final state), and timings.json (wall time per
 * coupled step split into DEM, coupling and gas).
 * With active nozzles the spray (spray/sb_spray.h) joins through the source hook: the
 * nozzle air blows, droplets fly and deposit, films evaporate; monitors.csv gains the
 * spray's columns, the run writes balance.json (water, solids, energy) and, with
 * spray.rate > 0 and track.enabled, track_0000.h5 (the tracker), and checks at the end
 * that the recorded impacts account for the deposited water and solids.
 */
#pragma once
#include "couple/sb_monitor.h"
#include "couple/sb_setup.h"

typedef struct {
  long long parcels, steps, cells;
  long long steps_run;           /* steps of this process (fewer after a restart) */
  double t_end;                  /* s simulated */
  double wall;                   /* s */
  double t_dem, t_couple, t_gas; /* s of wall time in the three parts (this process; the
                                    coupling includes the spray: sources, films, deposition) */
  SbCoupleMonitor last;
  int snapshots;
  int interrupted;      /* the signal that stopped the run (a checkpoint was written), 0: none */
  long long checkpoint; /* step of the last checkpoint written, -1: none */
} SbRunCoupledResult;

/* With `restart`, continue the run in dir from its latest checkpoint (same case);
 * checkpoints, signals and guards as in sb_run_checkpoint.h. */
PetscErrorCode sb_run_coupled(const SbSetup *s, const char *dir, PetscBool restart,
                              SbRunCoupledResult *res);
