/* Gas snapshots for ParaView: one HDF5 file per snapshot and XDMF descriptions.
 *
 * Fields are cell data on a uniform Cartesian grid (n[0] x n[1] x n[2] cells of edge h,
 * low corner `origin`), given as PETSc vectors of a DMDA (dof 1: scalars, dof 3: vectors)
 * and written with PETSc's HDF5 viewer in natural ordering, dataset "/<name>" of shape
 * [n2][n1][n0] (x fastest) or [n2][n1][n0][3].  Beside DIR/<stem>_<index>.h5 the writer
 * keeps DIR/<stem>_<index>.xmf (one snapshot, 3DCoRectMesh, Center="Cell") and
 * DIR/<stem>.xmf, a temporal collection of all snapshots written so far: open that one
 * in ParaView (Xdmf3 reader) to step through time.  Knows nothing of the gas model.
 */
#pragma once
#include <petscvec.h>

typedef struct {
  const char *name;
  Vec v;     /* global vector of a DMDA on the snapshot's grid */
  int ncomp; /* 1 or 3 */
} SbSnapshotField;

typedef struct SbGasSnapshot_ *SbGasSnapshot;

PetscErrorCode sb_snapshot_gas_create(MPI_Comm comm, const char *dir, const char *stem,
                                      const PetscInt n[3], const double origin[3], double h,
                                      SbGasSnapshot *s);
/* Write one snapshot at time t (collective); returns its index in *index if not NULL. */
PetscErrorCode sb_snapshot_gas_write(SbGasSnapshot s, double t, int nf, const SbSnapshotField *f,
                                     PetscInt *index);
PetscErrorCode sb_snapshot_gas_destroy(SbGasSnapshot *s);
/* Checkpoints: the series so far under "<prefix>/" (io/sb_checkpoint.h); a restarted
 * run's series continues it.  Serial. */
typedef struct SbCheckpoint_ *SbCheckpoint;
PetscErrorCode sb_snapshot_gas_checkpoint_write(SbGasSnapshot s, SbCheckpoint ck,
                                                const char *prefix);
PetscErrorCode sb_snapshot_gas_checkpoint_read(SbGasSnapshot s, SbCheckpoint ck,
                                               const char *prefix);
