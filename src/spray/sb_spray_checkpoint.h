/* The spray's state in a checkpoint (docs/checkpoint.md), group "spray/": the droplet
 * parcels in flight and their first-step fractions, each nozzle's mass budget and next
 * diameter, the random generator, the cumulative totals and the energy-balance
 * reference.  Written after sb_spray_after_step (no film exchange pending). */
#pragma once
#include "io/sb_checkpoint.h"
#include "spray/sb_spray.h"

PetscErrorCode sb_spray_checkpoint_write(SbSpray s, SbCheckpoint ck);
PetscErrorCode sb_spray_checkpoint_read(SbSpray s, SbCheckpoint ck);
/* The same from a checkpoint written on another rank count (ck0: its rank-0 file, the
 * parts opened from it): droplets by owner, totals summed onto rank 0. */
PetscErrorCode sb_spray_checkpoint_read_parts(SbSpray s, SbCheckpoint ck0);
