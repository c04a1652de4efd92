/* The DEM's part of a run (sb_run.h): the bed of a case, particle snapshots.  A DEM-only
 * run (gas.enabled = false) integrates the bed with gravity, walls and contacts only
 * (settling; with dem.agitation > 0 the parcels start with random velocities of that
 * speed).  sb_run_dem_build() is also the coupled run's bed. */
#pragma once
#include "couple/sb_setup.h"
#include "couple/sb_run_checkpoint.h"
#include "dem/sb_dem.h"
#include "dem/sb_dem_mpi.h"
#include "io/sb_snapshot_particles.h"

/* Create the DEM of a case: parameters, walls (couple/sb_walls_build.h), the bed of
 * sb_bed_parcel_count() parcels inserted without overlaps, temperature and velocities.
 * On an error *dem holds what was built (the caller destroys it). */
PetscErrorCode sb_run_dem_build(const SbSetup *s, SbDem *dem);
/* A particle snapshot at time t (the step count times the step, the time the gas snapshot
 * of that step carries): positions, velocities, spins, radii, ids and the per-particle
 * temperature, surface water and deposited solids; every rank writes its own parcels
 * into the one file (io/sb_snapshot_particles.h: rank order, not id order; collective);
 * *count + 1. */
PetscErrorCode sb_run_dem_snapshot(SbParticleSnapshot snap, SbDem dem, double t, int *count);
