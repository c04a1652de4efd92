/* Particle snapshots for ParaView: one HDF5 file per snapshot and XDMF descriptions.
 *
 * DIR/<stem>_<index>.h5 holds the datasets /position (n x 3, m), /velocity (n x 3, m/s),
 * /omega (n x 3, rad/s), /diameter (n, m), /id (n, int64) and any extra per-particle
 * scalars (n).  DIR/<stem>.xmf is a temporal collection of all snapshots written so far,
 * each a Polyvertex grid: open it in ParaView (Xdmf3 reader), glyph by diameter.  Knows
 * nothing of the DEM: the caller passes plain arrays.  Serial (rank 0) for now.
 */
#pragma once
#include <petscsys.h>
#include <stdint.h>

typedef struct {
  const char *name; /* dataset name, e.g. "temperature" */
  const double *v;  /* n values */
} SbParticleScalar;

typedef struct {
  int n;
  const double *x, *v, *omega; /* 3 per particle */
  const double *radius;
  const int64_t *id;
  int nscalar;
  const SbParticleScalar *scalar;
} SbParticleFrame;

typedef struct SbParticleSnapshot_ *SbParticleSnapshot;

PetscErrorCode sb_snapshot_particles_create(const char *dir, const char *stem,
                                            SbParticleSnapshot *s);
PetscErrorCode sb_snapshot_particles_write(SbParticleSnapshot s, double t,
                                           const SbParticleFrame *f);
int sb_snapshot_particles_count(SbParticleSnapshot s);
PetscErrorCode sb_snapshot_particles_destroy(SbParticleSnapshot *s);
/* Checkpoints: the series written so far under "<prefix>/" (io/sb_checkpoint.h); a
 * restarted run's series continues it (the next index, the whole collection in the
 * .xmf). */
typedef struct SbCheckpoint_ *SbCheckpoint;
PetscErrorCode sb_snapshot_particles_checkpoint_write(SbParticleSnapshot s, SbCheckpoint ck,
                                                      const char *prefix);
PetscErrorCode sb_snapshot_particles_checkpoint_read(SbParticleSnapshot s, SbCheckpoint ck,
                                                     const char *prefix);
