/* Gas snapshots for ParaView: one HDF5 file per snapshot and XDMF descriptions.
 *
 * Fields are cell data on a uniform Cartesian grid (n[0] x n[1] x n[2] cells of edge h,
 * low corner `origin`), given as PETSc vectors of a DMDA (dof 1: scalars, dof 3: vectors)
 * and written with PETSc's HDF5 viewer in natural ordering, dataset "/<name>" of shape
 * [n2][n1][n0] (x fastest) or [n2][n1][n0][3].  Beside DIR/<stem>_<index>.h5 the writer
 * keeps DIR/<stem>_<index>.xmf (one snapshot, 3DCoRectMesh, Center="Cell") and
 * DIR/<stem>.xmf, a temporal collection of all snapshots written so far: open that one
 * in ParaView (Xdmf3 reader) to step through time.  Knows nothing of the gas model.
 *
 * Every dataset carries the HDF5 string attributes "units" (udunits spelling, "1" for a
 * dimensionless quantity) and "description"; the XDMF repeats them as <Information>.  The
 * file's root carries "time" (s; the caller computes it from the step count, the same
 * number the particle snapshots of that step carry), "time_units" ("s") and the grid:
 * "grid_cells" (3 ints: cells in x, y, z), "grid_origin" (3 doubles, m: the low corner)
 * and "grid_cell_size" (m).  sb_snapshot_gas_info reads them back.
 *
 * Cell types (sb_snapshot_gas_set_cells): the caller gives the grid's types (0 solid,
 * 1 fluid, 2 outlet: src/grid/sb_grid.h's SbCellType); the writer refines them into the
 * dataset "/cell_type" (SB_SNAP_CELL_*): 3 wall, a solid cell sharing a face with a fluid
 * cell (the apparatus' wall), and 4 inlet, a fluid cell of the bottom row j = 0 (its low
 * face is the gas inlet).  Every field is then blanked (NaN) in the cells that hold no gas
 * (solid, wall, outlet), so ParaView's colour ranges are those of the gas; threshold on
 * cell_type to draw the walls.
 */
#pragma once
#include <petscvec.h>

typedef struct {
  const char *name;
  Vec v;                   /* global vector of a DMDA on the snapshot's grid */
  int ncomp;               /* 1 or 3 */
  const char *units;       /* udunits spelling, "1" when dimensionless; NULL: none given */
  const char *description; /* one line for a reader of the file; NULL: none */
} SbSnapshotField;

/* The values of the dataset "/cell_type". */
enum {
  SB_SNAP_CELL_SOLID = 0,
  SB_SNAP_CELL_FLUID = 1,
  SB_SNAP_CELL_OUTLET = 2,
  SB_SNAP_CELL_WALL = 3,
  SB_SNAP_CELL_INLET = 4
};
/* 1 when a cell of type `type` holds gas (fluid or inlet). */
static inline int sb_snapshot_cell_is_gas(double type) {
  return type == SB_SNAP_CELL_FLUID || type == SB_SNAP_CELL_INLET;
}

typedef struct SbGasSnapshot_ *SbGasSnapshot;

PetscErrorCode sb_snapshot_gas_create(MPI_Comm comm, const char *dir, const char *stem,
                                      const PetscInt n[3], const double origin[3], double h,
                                      SbGasSnapshot *s);
/* One file instead of a series: every write replaces DIR/<stem>.h5 and DIR/<stem>.xmf
 * (one grid, not a collection; each written beside and renamed when complete), e.g. the
 * run's time averages (average.h5).  The window [t0, t1] (s) goes into the file as the
 * root attributes "average_from" and "average_to" and into the XDMF as the Information
 * "average_window". */
PetscErrorCode sb_snapshot_gas_create_single(MPI_Comm comm, const char *dir, const char *stem,
                                             const PetscInt n[3], const double origin[3], double h,
                                             SbGasSnapshot *s);
void sb_snapshot_gas_set_window(SbGasSnapshot s, double t0, double t1);
/* The grid's cell types (0 solid, 1 fluid, 2 outlet) in a global vector of the grid's
 * DMDA (dof 1, stencil width >= 1), copied: the following snapshots get "/cell_type" and
 * are blanked outside the gas (collective). */
PetscErrorCode sb_snapshot_gas_set_cells(SbGasSnapshot s, Vec types);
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

/* Reading back (serial, plain HDF5; for analysis and tests). */
#include <hdf5.h>
typedef struct {
  int n[3];         /* cells in x, y, z */
  double origin[3]; /* low corner (m) */
  double h;         /* cell edge (m) */
  double t;         /* time (s) */
} SbGasSnapInfo;
/* The grid and time of an open snapshot file from its root attributes; 0 when found. */
int sb_snapshot_gas_info(hid_t file, SbGasSnapInfo *g);
/* Layer k (z index) of dataset `name` ([n2][n1][n0] or [n2][n1][n0][ncomp]) into v
 * (n1*n0*ncomp doubles, x fastest); 0 on success, 1 when the dataset is absent, -1 when
 * its shape is wrong. */
int sb_snapshot_gas_read_layer(hid_t file, const char *name, const SbGasSnapInfo *g, int k,
                               int ncomp, double *v);
