/* The DEM on several ranks: a domain decomposition by the cells of the grid (DESIGN 2).
 *
 * Ownership: a particle belongs to the rank owning the cell that holds its centre, in the
 * decomposition of a cell grid (low corner `origin`, cubic cells of edge h, n[d] cells per
 * direction) into m[0] x m[1] x m[2] boxes with the ownership ranges of a PETSc DMDA (l[d][k]
 * cells for the k-th box along d; ranks numbered x fastest, as DMDA numbers them): the
 * gas grid's decomposition, so that a particle and the gas cell around it live on one rank.
 * Positions outside the grid belong to the nearest box (the boxes at the edges reach to
 * infinity).
 * Halos: at every list rebuild each particle within r + r_max + skin of another rank's box
 * is copied there (r_max: the largest radius of all ranks); its position, velocity and spin
 * are refreshed every step after the drift.  Between rebuilds particles move less than
 * skin/2 (the Verlet criterion, taken over all ranks), so every contact of an owned
 * particle is with an owned particle or a halo copy of the local lists.
 * Pairs with a halo partner are computed by both ranks (LAMMPS' "newton off"): the inputs
 * are bitwise copies and the contact kernel is exactly antisymmetric in floating point
 * (negation is exact), so both ranks keep the same history and apply equal and opposite
 * forces to their own particle; the force summed on a halo copy is discarded.  No force is
 * sent back.
 * Migration: a rebuild happens on all ranks at once, when a particle of any rank has moved
 * more than skin/2.  Entries then move to their owners with every field of the store
 * registered with SB_FIELD_MOVE (dem/sb_particles.h: all of dem/'s, the spray's and the
 * coupling's), the wall-contact history included; the history of each touching pair goes, keyed by
 * the two ids, to the new owner of each owned partner and is restored in the rebuilt lists.
 * Monitors are sums and maxima over ranks (each contact counted once); sb_dem_mpi_gather
 * gives rank 0 every particle, sorted by id, to compare states across rank counts (the
 * tests: a run's files never gather, every rank writes its own particles).
 * Summation order of the forces on a particle depends on the decomposition, so results
 * agree with the serial run to round-off, which then grows as the bed's chaos allows.
 */
#pragma once
#include "dem/sb_dem.h"
#include <petscdmda.h>

typedef struct SbDemMpi_ *SbDemMpi;

typedef struct {
  double origin[3];     /* m, low corner of cell (0,0,0) */
  double h;             /* m, cell edge */
  PetscInt n[3];        /* cells per direction */
  PetscInt m[3];        /* boxes (ranks) per direction; their product is the rank count */
  const PetscInt *l[3]; /* cells of each box along d (m[d] entries); NULL: PETSc's even split */
} SbDemDecomp;

/* Decompose `dem` over comm (attaches itself to dem: the first sb_dem_run distributes).
 * replicated = 1: every rank holds the same particles (the same insertion on every rank),
 * each keeps its own; 0: ranks hold disjoint sets, moved to their owners. */
PetscErrorCode sb_dem_mpi_create(MPI_Comm comm, SbDem dem, const SbDemDecomp *dc, int replicated,
                                 SbDemMpi *m);
/* The decomposition of a DMDA of cells (the gas grid's: sb_grid's da, origin and h) on its
 * communicator.  The PETSc option -dem_processors MX,MY,MZ replaces it with an even split of
 * the same cells into MX x MY x MZ boxes (a DEM-only run: e.g. no cut across a settled bed). */
PetscErrorCode sb_dem_mpi_create_da(SbDem dem, DM da, const double origin[3], double h,
                                    int replicated, SbDemMpi *m);
/* Distributes the particles now, as the first sb_dem_run would (migration, halos, lists;
 * no forces): for a client that needs each rank's own parcels before the first step (the
 * coupling's void fraction).  Collective; nothing happens after the first distribution. */
PetscErrorCode sb_dem_mpi_distribute(SbDemMpi m);
/* Detaches from the DEM (which keeps its local entries). */
PetscErrorCode sb_dem_mpi_destroy(SbDemMpi *m);
/* The rank a halo copy came from (q: its index among the halos, 0 .. n_halo - 1). */
int sb_dem_mpi_halo_rank(SbDemMpi m, int q);
/* The rank owning position x. */
int sb_dem_mpi_owner(SbDemMpi m, const double x[3]);
/* sb_dem_stats over all ranks (collective; the same on every rank). */
PetscErrorCode sb_dem_mpi_stats(SbDemMpi m, SbDemStats *s);
/* Number of particles over all ranks (collective). */
PetscErrorCode sb_dem_mpi_count(SbDemMpi m, long long *n);

typedef struct {
  long long rebuilds;  /* migrations + halo rebuilds */
  long long migrated;  /* entries sent to another owner, this rank */
  long long halo_sent; /* halo copies sent at the last rebuild, this rank */
  long long refreshes; /* halo refreshes */
  double comm_time;    /* s, wall clock in the exchanges and refreshes, this rank */
  double comm_cpu;     /* s, CPU time of this process in them (MPI waits spin) */
} SbDemMpiCounters;
void sb_dem_mpi_counters(SbDemMpi m, SbDemMpiCounters *c);

/* Every particle on rank 0 (n = 0 elsewhere), sorted by id: a state that does not depend
 * on the number of ranks, for comparisons (it needs every particle in rank 0's memory: a
 * run's snapshots and final CSV are written by every rank instead: see
 * io/sb_snapshot_particles.h).  The fields of a snapshot: id, x, v, omega,
 * radius and, as scalars, every field registered with SB_FIELD_SNAPSHOT (dem/sb_particles.h)
 * in the order of the table.  Collective. */
typedef struct {
  const char *name, *unit, *description; /* the field's, as registered */
  double *v;                             /* n values */
} SbDemGatheredScalar;
typedef struct {
  int n;
  int64_t *id;
  double *x, *v, *omega; /* 3 per particle */
  double *radius;
  int nscalar;
  SbDemGatheredScalar scalar[SB_FIELD_MAX];
  int own; /* the arrays are the gather's own (sb_dem_gathered_free frees them) */
} SbDemGathered;
PetscErrorCode sb_dem_mpi_gather(SbDemMpi m, SbDemGathered *g);

/* Checkpoints (docs/checkpoint.md), group "dem_mpi/": the halo pattern of the last
 * rebuild (which owned entries are copied to which rank, which entries are copies), so
 * that a restart on as many ranks refreshes the same halo copies and continues bit for
 * bit.  Read after sb_dem_checkpoint_read (the entries, halo copies included). */
typedef struct SbCheckpoint_ *SbCheckpoint;
PetscErrorCode sb_dem_mpi_checkpoint_write(SbDemMpi m, SbCheckpoint ck);
PetscErrorCode sb_dem_mpi_checkpoint_read(SbDemMpi m, SbCheckpoint ck);
void sb_dem_gathered_free(SbDemGathered *g);
/* The same view of one rank's owned particles, as they lie in the store (no copy; valid
 * until the store changes; sb_dem_gathered_free only forgets it). */
void sb_dem_gathered_view(const SbParticles *p, SbDemGathered *g);
/* A gathered scalar by name, NULL when the run has no such field. */
const double *sb_dem_gathered_scalar(const SbDemGathered *g, const char *name);
