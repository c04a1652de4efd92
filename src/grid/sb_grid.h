/* The Cartesian CFD grid and the apparatus as a solid mask on it.
 *
 * Cubic cells of edge h cover the apparatus' bounding box, padded by one solid cell on
 * each side in x and z; in y the cells j = 0..ny-1 span [0, ny h] (ny = ceil(height/h))
 * above the distributor and one extra row j = ny lies above the outlet.  A cell is
 *   SB_CELL_FLUID   its centre lies inside the apparatus (sb_apparatus_inside; the top
 *                   row, which may reach above apparatus.height by less than a cell, takes
 *                   the cross-section at that height) and in no
 *                   added solid body (nozzle shafts, inserts);
 *   SB_CELL_SOLID   otherwise (walls are the faces between fluid and solid cells:
 *                   staircase boundaries, exact for a box whose sides are multiples of h;
 *                   a coupled case with a box base that is not is refused, couple/sb_setup.c);
 *   SB_CELL_OUTLET  the row j = ny above a fluid cell of the top row: its low face is
 *                   the pressure outlet at y = ny h.
 * The inlet is the low face (y = 0) of every fluid cell of row j = 0.
 * Staggered (MAC) storage on DMDAs: the value stored at cell (i,j,k) for a face
 * quantity is the one of its LOW face in that direction (u at x_{i-1/2}, v at y_{j-1/2},
 * w at z_{k-1/2}); the high faces of the last cells are walls, or the outlet face
 * stored in row ny.  Fluid cells not connected to the inlet are made solid.
 * The decomposition is PETSc's (DMDA, box stencil of width 1); every DMDA of the grid
 * has the same ownership ranges, so cell (i,j,k) is owned by one rank for all of them.
 */
#pragma once
#include "grid/sb_apparatus.h"
#include <petscdmda.h>

typedef enum { SB_CELL_SOLID = 0, SB_CELL_FLUID = 1, SB_CELL_OUTLET = 2 } SbCellType;

typedef struct SbGrid_ *SbGrid;
struct SbGrid_ {
  MPI_Comm comm;
  SbApparatus app;
  double h;              /* cell edge, m */
  double origin[3];      /* low corner of cell (0,0,0), m */
  PetscInt n[3];         /* cells in x, y (including the outlet row), z */
  PetscInt ny_fluid;     /* rows below the outlet (n[1] - 1) */
  DM da;                 /* dof 1, box stencil width 1: cell scalars */
  unsigned char *cell;   /* SbCellType per ghosted cell, index sb_grid_gidx() */
  PetscInt xs[3], xm[3]; /* owned cells: start and count per direction */
  PetscInt gxs[3], gxm[3];
  PetscInt n_fluid; /* fluid cells, global */
  PetscBool finalized;
};

/* The layout sb_grid_create gives an apparatus with cells of edge h: cells per direction
 * (with the solid ring and the outlet row), the low corner, the rows below the outlet. */
void sb_grid_layout(const SbApparatus *app, double h, PetscInt n[3], double origin[3],
                    PetscInt *ny_fluid);
/* The gas section of that layout's bottom row (its fluid cells times h^2, before solid
 * bodies such as nozzle shafts), m2: what the inlet really has.  It equals the
 * apparatus' base area for a box whose base sides are whole multiples of h
 * (sb_apparatus_cells_fit); round and tapered walls are staircases. */
double sb_grid_layout_base_area(const SbApparatus *app, double h);
/* The grid for an apparatus with cells of edge h; masks are not final until
 * sb_grid_finalize (after adding solid bodies). */
PetscErrorCode sb_grid_create(MPI_Comm comm, const SbApparatus *app, double h, SbGrid *g);
PetscErrorCode sb_grid_destroy(SbGrid *g);
/* A solid cylinder (nozzle shaft) from p0 to p1 with radius r: cells whose centre lies
 * in it become solid. */
PetscErrorCode sb_grid_add_solid_cylinder(SbGrid g, const double p0[3], const double p1[3],
                                          double r);
/* A solid axis-aligned box [lo, hi]. */
PetscErrorCode sb_grid_add_solid_box(SbGrid g, const double lo[3], const double hi[3]);
/* Remove fluid cells unreachable from the inlet, count fluid cells, update ghosts. */
PetscErrorCode sb_grid_finalize(SbGrid g);
/* Index of ghosted cell (i,j,k) in g->cell. */
static inline PetscInt sb_grid_gidx(SbGrid g, PetscInt i, PetscInt j, PetscInt k) {
  return ((k - g->gxs[2]) * g->gxm[1] + (j - g->gxs[1])) * g->gxm[0] + (i - g->gxs[0]);
}
/* Cell centre of (i,j,k). */
void sb_grid_cell_center(SbGrid g, PetscInt i, PetscInt j, PetscInt k, double x[3]);
/* Cell holding point x (may lie outside [0,n)); returns 1 when inside the grid. */
int sb_grid_locate(SbGrid g, const double x[3], PetscInt ijk[3]);
/* Type of cell (i,j,k) within the ghosted range of this rank (solid outside it). */
static inline SbCellType sb_grid_cell_type(SbGrid g, PetscInt i, PetscInt j, PetscInt k) {
  if (i < g->gxs[0] || j < g->gxs[1] || k < g->gxs[2] || i >= g->gxs[0] + g->gxm[0] ||
      j >= g->gxs[1] + g->gxm[1] || k >= g->gxs[2] + g->gxm[2])
    return SB_CELL_SOLID;
  return (SbCellType)g->cell[sb_grid_gidx(g, i, j, k)];
}
/* 1 when (i,j,k) is owned by this rank. */
int sb_grid_owns(SbGrid g, PetscInt i, PetscInt j, PetscInt k);
/* Another DMDA with the same layout and decomposition and `dof` components. */
PetscErrorCode sb_grid_create_dm(SbGrid g, PetscInt dof, DMDAStencilType st, DM *dm);
/* Discrete distributor area (fluid cells of row 0 times h^2), m2, and fluid volume, m3. */
double sb_grid_inlet_area(SbGrid g);
double sb_grid_fluid_volume(SbGrid g);
