/* The DEM of a checkpoint written on another rank count (dem/sb_dem_remap.c). */
#pragma once
#include "dem/sb_dem.h"
#include "io/sb_checkpoint.h"

/* The entries of parts[0 .. nparts-1] of checkpoint ck0 (its rank-0 file; the parts are
 * opened from it) into this rank's store: their owned entries, then their halo copies,
 * with a list that holds every touching pair of the parts' lists (for the pair history);
 * the lists must be rebuilt before a step (need_build is set): by the decomposition's
 * migration (sb_dem_mpi_create_da + sb_dem_mpi_distribute), or sb_dem_remap_serial. */
PetscErrorCode sb_dem_checkpoint_read_parts(SbDem dem, SbCheckpoint ck0, const int *parts,
                                            int nparts);
/* On one rank: drop the halo copies, rebuild the lists and restore the pair history by
 * the particles' ids. */
PetscErrorCode sb_dem_remap_serial(SbDem dem);
