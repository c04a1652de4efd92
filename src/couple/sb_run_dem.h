/* The DEM-only run (gas.enabled = false): insert the case's bed, then integrate to
 * time.end with gravity, walls and contacts only (settling; with dem.agitation > 0 the
 * parcels start with random velocities of that speed).
 *
 * Writes into `dir`: monitors.csv every time.monitor_interval (header row of names with
 * units: time, kinetic energy, contacts, maximum overlap, ...), particle snapshots
 * particles_<k>.h5 + particles.xmf every time.snapshot_interval (0: only the final state),
 * and reports progress; checkpoints, signals and guards as in sb_run_checkpoint.h.
 * sb_run_dem_build() is the part the coupled solver reuses.
 */
#pragma once
#include "couple/sb_setup.h"
#include "couple/sb_run_checkpoint.h"
#include "dem/sb_dem.h"
#include "dem/sb_dem_mpi.h"
#include "io/sb_snapshot_particles.h"

typedef struct {
  long long parcels, steps, list_builds;
  double t_end;      /* s simulated */
  double wall;       /* s */
  double bed_height; /* m, twice the mean parcel height */
  int snapshots;
  SbDemStats last;
  int interrupted;      /* the signal that stopped the run (a checkpoint was written), 0: none */
  long long checkpoint; /* step of the last checkpoint written, -1: none */
} SbRunDemResult;

/* Create the DEM of a case: parameters, walls (couple/sb_walls_build.h), the bed of
 * sb_bed_parcel_count() parcels inserted without overlaps, temperature and velocities. */
PetscErrorCode sb_run_dem_build(const SbSetup *s, SbDem *dem);
/* With `restart`, continue the run in dir from its latest checkpoint (same case):
 * monitors.csv and the snapshot series go on where the checkpoint left them. */
PetscErrorCode sb_run_dem(const SbSetup *s, const char *dir, PetscBool restart,
                          SbRunDemResult *res);
/* One particle snapshot at time t: positions, velocities, spins, radii, ids and the
 * per-particle temperature, surface water and deposited solids (both run loops). */
/* A particle snapshot at time t (the step count times the step, the time the gas snapshot
 * of that step carries): this rank's parcels (mp NULL), or every parcel gathered on rank 0
 * and sorted by id, written by rank 0 (collective); *count + 1. */
PetscErrorCode sb_run_dem_snapshot(SbParticleSnapshot snap, SbDem dem, SbDemMpi mp, double t,
                                   int *count);
/* The guards of sb_run_guard_dem (sb_run_checkpoint.h), on every rank together with mp. */
PetscErrorCode sb_run_dem_guard(const SbRunControl *rc, SbDem dem, SbDemMpi mp, long long n);
/* Twice the mean parcel height, m (bed height of a uniform bed). */
double sb_run_dem_bed_height(SbDem dem);
