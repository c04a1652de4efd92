#include "couple/sb_walls_build.h"
#include <math.h>

static PetscErrorCode add(SbDem dem, SbWall w) {
  PetscFunctionBegin;
  PetscCall(sb_dem_add_wall(dem, &w));
  PetscFunctionReturn(0);
}

/* The four sides of a box section from (lx0, lz0) at y0 to (lx1, lz1) at y1. */
static PetscErrorCode box_sides(SbDem dem, double lx0, double lz0, double lx1, double lz1,
                                double y0, double y1) {
  PetscFunctionBegin;
  double h = y1 - y0, wz = fmax(lz0, lz1), wx = fmax(lx0, lx1);
  for (int s = -1; s <= 1; s += 2) {
    /* x = s lx/2 */
    PetscCall(add(dem, sb_dem_wall_rect((double[3]){s * 0.5 * lx0, y0, -0.5 * wz},
                                        (double[3]){s * 0.5 * (lx1 - lx0), h, 0},
                                        (double[3]){0, 0, wz}, s < 0 ? "side-x-" : "side-x+")));
    /* z = s lz/2: the front and back walls, their own contact material */
    SbWall front = sb_dem_wall_rect((double[3]){-0.5 * wx, y0, s * 0.5 * lz0},
                                    (double[3]){0, h, s * 0.5 * (lz1 - lz0)}, (double[3]){wx, 0, 0},
                                    s < 0 ? "side-z-" : "side-z+");
    front.material = SB_WALL_MAT_FRONT_BACK;
    PetscCall(add(dem, front));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode sb_walls_build(const SbWallsGeometry *g, SbDem dem) {
  const SbApparatus *a = g->apparatus;
  double H = a->height, ht = a->taper_height;
  PetscFunctionBegin;
  PetscCall(add(dem, sb_dem_wall_plane((double[3]){0, 0, 0}, (double[3]){0, 1, 0}, "plate")));
  PetscCall(add(dem, sb_dem_wall_plane((double[3]){0, H, 0}, (double[3]){0, -1, 0}, "lid")));
  switch (a->shape) {
  case SB_SHAPE_CYLINDER:
    PetscCall(add(dem, sb_dem_wall_cylinder(0, 0, 0.5 * a->base_diameter, 0, H, "side")));
    break;
  case SB_SHAPE_FRUSTUM:
    if (ht > 0 && ht < H) {
      PetscCall(add(dem, sb_dem_wall_frustum(0, 0, 0.5 * a->base_diameter, 0, 0.5 * a->top_diameter,
                                             ht, "cone")));
      PetscCall(add(dem, sb_dem_wall_cylinder(0, 0, 0.5 * a->top_diameter, ht, H, "side")));
    } else {
      PetscCall(add(dem, sb_dem_wall_frustum(0, 0, 0.5 * a->base_diameter, 0, 0.5 * a->top_diameter,
                                             H, "cone")));
    }
    break;
  case SB_SHAPE_BOX: {
    int tapered = ht > 0 && (a->top_length != a->base_length || a->top_width != a->base_width);
    if (tapered) {
      double y1 = fmin(ht, H);
      PetscCall(box_sides(dem, a->base_length, a->base_width, a->top_length, a->top_width, 0, y1));
      if (y1 < H)
        PetscCall(box_sides(dem, a->top_length, a->top_width, a->top_length, a->top_width, y1, H));
    } else {
      PetscCall(box_sides(dem, a->base_length, a->base_width, a->base_length, a->base_width, 0, H));
    }
    break;
  }
  }
  if (g->spray)
    for (int k = 0; k < g->spray->n_nozzles; k++) {
      const SbNozzle *nz = &g->spray->nozzles[k];
      if (nz->shaft_diameter <= 0 || nz->position[1] <= 0) continue;
      SbWall w[2];
      sb_dem_wall_finite_cylinder(nz->position[0], nz->position[2], 0.5 * nz->shaft_diameter, 0,
                                  nz->position[1], w);
      PetscCall(add(dem, w[0]));
      PetscCall(add(dem, w[1]));
    }
  PetscFunctionReturn(0);
}

int sb_walls_inside(void *ctx, const double x[3], double r) {
  const SbWallsGeometry *g = ctx;
  if (x[1] < r || x[1] > g->apparatus->height - r) return 0;
  if (!sb_apparatus_inside(g->apparatus, x)) return 0;
  if (g->spray)
    for (int k = 0; k < g->spray->n_nozzles; k++) {
      const SbNozzle *nz = &g->spray->nozzles[k];
      if (nz->shaft_diameter <= 0) continue;
      double dx = x[0] - nz->position[0], dz = x[2] - nz->position[2];
      double R = 0.5 * nz->shaft_diameter + r;
      if (dx * dx + dz * dz < R * R && x[1] < nz->position[1] + r) return 0;
    }
  return 1;
}
