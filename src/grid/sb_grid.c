#include "grid/sb_grid.h"
#include "core/sb_error.h"
#include <math.h>

void sb_grid_layout(const SbApparatus *app, double h, PetscInt n[3], double origin[3],
                    PetscInt *ny_fluid) {
  double lo[3], hi[3];
  sb_apparatus_bounds(app, lo, hi);
  for (int d = 0; d < 3; d += 2) {
    n[d] = (PetscInt)ceil((hi[d] - lo[d]) / h - 1e-9) + 2;
    origin[d] = 0.5 * (lo[d] + hi[d]) - 0.5 * n[d] * h;
  }
  *ny_fluid = (PetscInt)ceil(app->height / h - 1e-9);
  n[1] = *ny_fluid + 1;
  origin[1] = 0;
}

/* The rule of sb_grid_create for a cell of the apparatus (before solid bodies). */
static int sb_grid_layout_fluid(const SbApparatus *app, const PetscInt n[3], PetscInt ny_fluid,
                                PetscInt i, PetscInt j, PetscInt k, double x[3]) {
  /* The top row may reach above apparatus.height (rows are ceil(height/h)): it has the
   * cross-section at that height, so that it always carries gas to the outlet. */
  if (x[1] > app->height) x[1] = app->height;
  return j < ny_fluid && i > 0 && i < n[0] - 1 && k > 0 && k < n[2] - 1 &&
         sb_apparatus_inside(app, x);
}

double sb_grid_layout_base_area(const SbApparatus *app, double h) {
  PetscInt n[3], ny;
  double o[3];
  long cells = 0;
  if (!(h > 0)) return 0;
  sb_grid_layout(app, h, n, o, &ny);
  for (PetscInt k = 0; k < n[2]; k++)
    for (PetscInt i = 0; i < n[0]; i++) {
      double x[3] = {o[0] + (i + 0.5) * h, 0.5 * h, o[2] + (k + 0.5) * h};
      cells += sb_grid_layout_fluid(app, n, ny, i, 0, k, x);
    }
  return cells * h * h;
}

PetscErrorCode sb_grid_create(MPI_Comm comm, const SbApparatus *app, double h, SbGrid *out) {
  SbGrid g;
  PetscFunctionBegin;
  SB_USER_CHECK(h > 0, "gas.cell_size: must be positive; set e.g. \"7.8 mm\"");
  PetscCall(PetscNew(&g));
  g->comm = comm;
  g->app = *app;
  g->h = h;
  sb_grid_layout(app, h, g->n, g->origin, &g->ny_fluid);
  SB_USER_CHECK(g->n[0] >= 3 && g->n[2] >= 3 && g->ny_fluid >= 1,
                "gas.cell_size: %g m is too coarse for the apparatus; use a smaller cell", h);
  /* Ranks split the cross-section, not the height: the bed lies at the bottom, and columns
   * give every rank its share of the parcels (docs/parallel.md); unless the section is too
   * small for them (boxes of fewer than 3 x 3 cells).  -da_processors_x/y/z override. */
  PetscMPIInt size;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscInt my = size <= g->n[0] * g->n[2] / 9 ? 1 : PETSC_DECIDE;
  PetscCall(DMDACreate3d(comm, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE,
                         DMDA_STENCIL_BOX, g->n[0], g->n[1], g->n[2], PETSC_DECIDE, my,
                         PETSC_DECIDE, 1, 1, NULL, NULL, NULL, &g->da));
  PetscCall(DMSetFromOptions(g->da));
  PetscCall(DMSetUp(g->da));
  PetscCall(
      DMDAGetCorners(g->da, &g->xs[0], &g->xs[1], &g->xs[2], &g->xm[0], &g->xm[1], &g->xm[2]));
  PetscCall(DMDAGetGhostCorners(g->da, &g->gxs[0], &g->gxs[1], &g->gxs[2], &g->gxm[0], &g->gxm[1],
                                &g->gxm[2]));
  PetscCall(PetscCalloc1(g->gxm[0] * g->gxm[1] * g->gxm[2], &g->cell));
  for (PetscInt k = g->gxs[2]; k < g->gxs[2] + g->gxm[2]; k++)
    for (PetscInt j = g->gxs[1]; j < g->gxs[1] + g->gxm[1]; j++)
      for (PetscInt i = g->gxs[0]; i < g->gxs[0] + g->gxm[0]; i++) {
        double x[3];
        sb_grid_cell_center(g, i, j, k, x);
        int in = sb_grid_layout_fluid(app, g->n, g->ny_fluid, i, j, k, x);
        g->cell[sb_grid_gidx(g, i, j, k)] = in ? SB_CELL_FLUID : SB_CELL_SOLID;
      }
  *out = g;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_grid_destroy(SbGrid *g) {
  PetscFunctionBegin;
  if (!*g) PetscFunctionReturn(0);
  PetscCall(PetscFree((*g)->cell));
  PetscCall(DMDestroy(&(*g)->da));
  PetscCall(PetscFree(*g));
  PetscFunctionReturn(0);
}

void sb_grid_cell_center(SbGrid g, PetscInt i, PetscInt j, PetscInt k, double x[3]) {
  x[0] = g->origin[0] + (i + 0.5) * g->h;
  x[1] = g->origin[1] + (j + 0.5) * g->h;
  x[2] = g->origin[2] + (k + 0.5) * g->h;
}

int sb_grid_locate(SbGrid g, const double x[3], PetscInt ijk[3]) {
  int in = 1;
  for (int d = 0; d < 3; d++) {
    ijk[d] = (PetscInt)floor((x[d] - g->origin[d]) / g->h);
    if (ijk[d] < 0 || ijk[d] >= g->n[d]) in = 0;
  }
  return in;
}

int sb_grid_owns(SbGrid g, PetscInt i, PetscInt j, PetscInt k) {
  return i >= g->xs[0] && j >= g->xs[1] && k >= g->xs[2] && i < g->xs[0] + g->xm[0] &&
         j < g->xs[1] + g->xm[1] && k < g->xs[2] + g->xm[2];
}

static void sb_grid_mark(SbGrid g, int (*solid)(const double x[3], const void *ctx),
                         const void *ctx) {
  for (PetscInt k = g->gxs[2]; k < g->gxs[2] + g->gxm[2]; k++)
    for (PetscInt j = g->gxs[1]; j < g->gxs[1] + g->gxm[1]; j++)
      for (PetscInt i = g->gxs[0]; i < g->gxs[0] + g->gxm[0]; i++) {
        double x[3];
        sb_grid_cell_center(g, i, j, k, x);
        if (solid(x, ctx)) g->cell[sb_grid_gidx(g, i, j, k)] = SB_CELL_SOLID;
      }
}

typedef struct {
  double p0[3], p1[3], r;
} SbCylinder;

static int sb_in_cylinder(const double x[3], const void *ctx) {
  const SbCylinder *c = ctx;
  double a[3], v[3], aa = 0, av = 0, vv = 0;
  for (int d = 0; d < 3; d++) {
    a[d] = c->p1[d] - c->p0[d];
    v[d] = x[d] - c->p0[d];
    aa += a[d] * a[d];
    av += a[d] * v[d];
    vv += v[d] * v[d];
  }
  if (aa <= 0) return 0;
  double s = av / aa;
  if (s < 0 || s > 1) return 0;
  return vv - av * av / aa <= c->r * c->r;
}

PetscErrorCode sb_grid_add_solid_cylinder(SbGrid g, const double p0[3], const double p1[3],
                                          double r) {
  SbCylinder c = {.r = r};
  PetscFunctionBegin;
  PetscCheck(!g->finalized, g->comm, PETSC_ERR_ORDER, "grid already finalized");
  for (int d = 0; d < 3; d++)
    c.p0[d] = p0[d], c.p1[d] = p1[d];
  sb_grid_mark(g, sb_in_cylinder, &c);
  PetscFunctionReturn(0);
}

static int sb_in_box(const double x[3], const void *ctx) {
  const double *b = ctx;
  return x[0] >= b[0] && x[1] >= b[1] && x[2] >= b[2] && x[0] <= b[3] && x[1] <= b[4] &&
         x[2] <= b[5];
}

PetscErrorCode sb_grid_add_solid_box(SbGrid g, const double lo[3], const double hi[3]) {
  double b[6] = {lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]};
  PetscFunctionBegin;
  PetscCheck(!g->finalized, g->comm, PETSC_ERR_ORDER, "grid already finalized");
  sb_grid_mark(g, sb_in_box, b);
  PetscFunctionReturn(0);
}

/* Flood fill from the inlet row through face neighbours, repeated with ghost updates
 * until no rank finds a new cell. */
PetscErrorCode sb_grid_finalize(SbGrid g) {
  Vec reach, reach_l;
  PetscScalar ***r;
  PetscFunctionBegin;
  PetscCheck(!g->finalized, g->comm, PETSC_ERR_ORDER, "grid already finalized");
  PetscCall(DMCreateGlobalVector(g->da, &reach));
  PetscCall(DMCreateLocalVector(g->da, &reach_l));
  PetscCall(VecSet(reach_l, 0));
  PetscCall(DMDAVecGetArray(g->da, reach_l, &r));
  for (PetscInt k = g->gxs[2]; k < g->gxs[2] + g->gxm[2]; k++)
    for (PetscInt i = g->gxs[0]; i < g->gxs[0] + g->gxm[0]; i++)
      if (g->gxs[1] == 0 && sb_grid_cell_type(g, i, 0, k) == SB_CELL_FLUID) r[k][0][i] = 1;
  PetscCall(DMDAVecRestoreArray(g->da, reach_l, &r));
  const PetscInt off[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (;;) {
    PetscInt changed = 0, any;
    PetscCall(DMDAVecGetArray(g->da, reach_l, &r));
    for (PetscInt pass = 0, c = 1; c; pass++) {
      c = 0;
      for (PetscInt k = g->xs[2]; k < g->xs[2] + g->xm[2]; k++)
        for (PetscInt j = g->xs[1]; j < g->xs[1] + g->xm[1]; j++)
          for (PetscInt i = g->xs[0]; i < g->xs[0] + g->xm[0]; i++) {
            if (r[k][j][i] != 0 || sb_grid_cell_type(g, i, j, k) != SB_CELL_FLUID) continue;
            for (int q = 0; q < 6; q++) {
              PetscInt a = i + off[q][0], b = j + off[q][1], e = k + off[q][2];
              if (sb_grid_cell_type(g, a, b, e) == SB_CELL_FLUID && a >= g->gxs[0] &&
                  b >= g->gxs[1] && e >= g->gxs[2] && a < g->gxs[0] + g->gxm[0] &&
                  b < g->gxs[1] + g->gxm[1] && e < g->gxs[2] + g->gxm[2] && r[e][b][a] != 0) {
                r[k][j][i] = 1;
                c = 1;
                changed = 1;
                break;
              }
            }
          }
    }
    PetscCall(DMDAVecRestoreArray(g->da, reach_l, &r));
    PetscCall(DMLocalToGlobal(g->da, reach_l, INSERT_VALUES, reach));
    PetscCall(DMGlobalToLocal(g->da, reach, INSERT_VALUES, reach_l));
    PetscCall(MPIU_Allreduce(&changed, &any, 1, MPIU_INT, MPI_MAX, g->comm));
    if (!any) break;
  }
  PetscCall(DMDAVecGetArray(g->da, reach_l, &r));
  PetscInt nf = 0;
  for (PetscInt k = g->gxs[2]; k < g->gxs[2] + g->gxm[2]; k++)
    for (PetscInt j = g->gxs[1]; j < g->gxs[1] + g->gxm[1]; j++)
      for (PetscInt i = g->gxs[0]; i < g->gxs[0] + g->gxm[0]; i++) {
        unsigned char *c = &g->cell[sb_grid_gidx(g, i, j, k)];
        if (*c == SB_CELL_FLUID && r[k][j][i] == 0) *c = SB_CELL_SOLID;
      }
  for (PetscInt k = g->gxs[2]; k < g->gxs[2] + g->gxm[2]; k++)
    for (PetscInt i = g->gxs[0]; i < g->gxs[0] + g->gxm[0]; i++) {
      PetscInt j = g->ny_fluid;
      if (j < g->gxs[1] || j >= g->gxs[1] + g->gxm[1]) continue;
      /* The row below may be a ghost row: its reach value is valid there. */
      if (j - 1 >= g->gxs[1] && r[k][j - 1][i] != 0 &&
          sb_grid_cell_type(g, i, j - 1, k) == SB_CELL_FLUID)
        g->cell[sb_grid_gidx(g, i, j, k)] = SB_CELL_OUTLET;
    }
  for (PetscInt k = g->xs[2]; k < g->xs[2] + g->xm[2]; k++)
    for (PetscInt j = g->xs[1]; j < g->xs[1] + g->xm[1]; j++)
      for (PetscInt i = g->xs[0]; i < g->xs[0] + g->xm[0]; i++)
        if (sb_grid_cell_type(g, i, j, k) == SB_CELL_FLUID) nf++;
  PetscCall(DMDAVecRestoreArray(g->da, reach_l, &r));
  PetscCall(MPIU_Allreduce(&nf, &g->n_fluid, 1, MPIU_INT, MPI_SUM, g->comm));
  SB_USER_CHECK(g->n_fluid > 0,
                "apparatus: no fluid cell on the grid; check the dimensions against gas.cell_size");
  PetscCall(VecDestroy(&reach));
  PetscCall(VecDestroy(&reach_l));
  g->finalized = PETSC_TRUE;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_grid_create_dm(SbGrid g, PetscInt dof, DMDAStencilType st, DM *dm) {
  const PetscInt *lx, *ly, *lz;
  PetscInt m, n, p;
  PetscFunctionBegin;
  PetscCall(
      DMDAGetInfo(g->da, NULL, NULL, NULL, NULL, &m, &n, &p, NULL, NULL, NULL, NULL, NULL, NULL));
  PetscCall(DMDAGetOwnershipRanges(g->da, &lx, &ly, &lz));
  PetscCall(DMDACreate3d(g->comm, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, st, g->n[0],
                         g->n[1], g->n[2], m, n, p, dof, 1, lx, ly, lz, dm));
  PetscCall(DMSetUp(*dm));
  PetscFunctionReturn(0);
}

double sb_grid_inlet_area(SbGrid g) {
  PetscInt c = 0, all = 0;
  if (g->xs[1] == 0)
    for (PetscInt k = g->xs[2]; k < g->xs[2] + g->xm[2]; k++)
      for (PetscInt i = g->xs[0]; i < g->xs[0] + g->xm[0]; i++)
        if (sb_grid_cell_type(g, i, 0, k) == SB_CELL_FLUID) c++;
  MPI_Allreduce(&c, &all, 1, MPIU_INT, MPI_SUM, g->comm);
  return all * g->h * g->h;
}

double sb_grid_fluid_volume(SbGrid g) {
  return g->n_fluid * g->h * g->h * g->h;
}
