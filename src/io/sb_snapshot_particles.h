/* Particle snapshots for ParaView: one HDF5 file per snapshot and XDMF descriptions.
 *
 * DIR/<stem>_<index>.h5 holds the datasets /position (n x 3, m), /velocity (n x 3, m/s),
 * /omega (n x 3, rad/s), /diameter (n, m), /id (n, int64), any extra per-particle
 * scalars (n) and /vertices (n, int32: 0 ... n-1, the connectivity of the XDMF topology).
 * Every dataset carries the string attributes "units" (udunits spelling, "1" when
 * dimensionless) and "description"; the root carries "time" (s: the time the caller gives,
 * computed from the step count, the same number as the gas snapshot of that step),
 * "time_units" ("s") and "particles" (n).  DIR/<stem>.xmf is a temporal collection of all
 * snapshots written so far, each a grid of n vertex cells (Polyvertex, one node per
 * element, with its connectivity), so every ParaView reader (Xdmf3, Xdmf3 top level
 * partitioned, legacy Xdmf) draws the particles as points in the default view; glyph by
 * diameter for spheres.  The XDMF repeats the units as <Information>.  Knows nothing of
 * the DEM: the caller passes plain arrays.
 *
 * On several ranks every rank passes its own particles and writes them into the one file
 * (parallel HDF5: the MPI-IO driver, collective writes, each rank's rows after those of
 * the ranks before it, an exclusive prefix sum of the counts): the rows are in rank order
 * (rank 0's particles in the order it passed them, then rank 1's, ...), not in id order;
 * /id names each row's particle, /vertices stays 0 ... n-1 over the whole file.  No rank
 * holds more than its own particles.  Rank 0 keeps the series and writes the XDMF.  One
 * rank writes through the POSIX driver.
 */
#pragma once
#include <petscsys.h>
#include <stdint.h>

typedef struct {
  const char *name;        /* dataset name, e.g. "temperature" */
  const double *v;         /* n values */
  const char *units;       /* udunits spelling, "1" when dimensionless; NULL: none given */
  const char *description; /* one line; NULL: none */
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

/* A series of snapshots written by the ranks of comm (PETSC_COMM_SELF: one rank alone). */
PetscErrorCode sb_snapshot_particles_create(MPI_Comm comm, const char *dir, const char *stem,
                                            SbParticleSnapshot *s);
/* The snapshot at time t (s) of this rank's f->n particles; collective on the series'
 * communicator (every rank passes the same t and the same scalars, by name and order). */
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

/* Reading back (plain HDF5): the time of an open snapshot file (its root attribute
 * "time"); 0 when found. */
#include <hdf5.h>
int sb_snapshot_particles_time(hid_t file, double *t);
