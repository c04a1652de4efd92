/* Static walls as geometric primitives; the contact is with the closest point of the
 * primitive (its edges and rims included), so composite walls need no special cases.
 *   plane:    half-space {(x - p).n >= 0}, inward unit normal n (the distributor at y = 0)
 *   rect:     a finite parallelogram p + s e1 + t e2, s, t in [0, 1] (two-sided): box sides,
 *             tapered box walls
 *   revolved: a line segment (rho0, y0)-(rho1, y1) in the meridian plane revolved about the
 *             vertical axis through (cx, cz) (two-sided): cylinder (rho0 = rho1), cone
 *             frustum, annulus or disk (y0 = y1)
 * Built from these: box (6 rects), cylinder, frustum, finite cylinder (nozzle shaft: side
 * and top disk).  The apparatus of a case is turned into walls by couple/sb_walls_build.h.
 */
#pragma once
#include <math.h>
#include <petscsys.h>

typedef enum { SB_WALL_PLANE, SB_WALL_RECT, SB_WALL_REVOLVED } SbWallKind;

/* The contact material of a wall (SbDemParams): 0 dem.particle_wall (every constructor's),
 * 1 dem.front_back_wall (a box's walls normal to z, set by couple/sb_walls_build.c). */
enum { SB_WALL_MAT_WALL = 0, SB_WALL_MAT_FRONT_BACK = 1, SB_WALL_MATERIALS = 2 };

typedef struct {
  SbWallKind kind;
  double p[3], n[3];         /* plane: point and inward normal; rect: origin */
  double e1[3], e2[3];       /* rect: edges */
  double cx, cz;             /* revolved: axis */
  double rho0, y0, rho1, y1; /* revolved: meridian segment */
  int material;              /* contact material: SB_WALL_MAT_WALL or SB_WALL_MAT_FRONT_BACK */
  char name[32];
} SbWall;

SbWall sb_dem_wall_plane(const double p[3], const double n[3], const char *name);
SbWall sb_dem_wall_rect(const double p[3], const double e1[3], const double e2[3],
                        const char *name);
/* Cylinder of radius r about the vertical axis through (cx, cz), from y0 to y1. */
SbWall sb_dem_wall_cylinder(double cx, double cz, double r, double y0, double y1, const char *name);
/* Cone frustum: radius r0 at y0 to r1 at y1. */
SbWall sb_dem_wall_frustum(double cx, double cz, double r0, double y0, double r1, double y1,
                           const char *name);
/* Horizontal disk (or annulus from r_in to r_out) at height y. */
SbWall sb_dem_wall_disk(double cx, double cz, double r_in, double r_out, double y,
                        const char *name);
/* The six faces of the box [lo, hi] as rects; returns the number written (6). */
int sb_dem_wall_box(const double lo[3], const double hi[3], SbWall w[6]);
/* Finite vertical cylinder (a nozzle shaft) from y0 up to y1: side and top disk (2). */
int sb_dem_wall_finite_cylinder(double cx, double cz, double r, double y0, double y1, SbWall w[2]);

/* Distance from x to the wall surface and the unit vector from x to its closest point
 * (for a plane, -n; a point behind the plane gives a negative distance). */
double sb_dem_wall_distance(const SbWall *w, const double x[3], double dir[3]);

/* The same, inlined into the wall-contact loop. */
static inline double sb_dem_clamp01(double t) {
  return t < 0 ? 0 : (t > 1 ? 1 : t);
}

static inline double sb_dem_wall_distance_inline(const SbWall *w, const double x[3],
                                                 double dir[3]) {
  double c[3];
  switch (w->kind) {
  case SB_WALL_PLANE: {
    double d = (x[0] - w->p[0]) * w->n[0] + (x[1] - w->p[1]) * w->n[1] + (x[2] - w->p[2]) * w->n[2];
    for (int k = 0; k < 3; k++)
      dir[k] = -w->n[k];
    return d;
  }
  case SB_WALL_RECT: {
    double d[3] = {x[0] - w->p[0], x[1] - w->p[1], x[2] - w->p[2]};
    double l1 = w->e1[0] * w->e1[0] + w->e1[1] * w->e1[1] + w->e1[2] * w->e1[2];
    double l2 = w->e2[0] * w->e2[0] + w->e2[1] * w->e2[1] + w->e2[2] * w->e2[2];
    double s = sb_dem_clamp01((d[0] * w->e1[0] + d[1] * w->e1[1] + d[2] * w->e1[2]) / l1);
    double t = sb_dem_clamp01((d[0] * w->e2[0] + d[1] * w->e2[1] + d[2] * w->e2[2]) / l2);
    for (int k = 0; k < 3; k++)
      c[k] = w->p[k] + s * w->e1[k] + t * w->e2[k];
    break;
  }
  default: {
    double dx = x[0] - w->cx, dz = x[2] - w->cz;
    double rho = sqrt(dx * dx + dz * dz);
    double ux = 1, uz = 0;
    if (rho > 0) {
      ux = dx / rho;
      uz = dz / rho;
    }
    double sr = w->rho1 - w->rho0, sy = w->y1 - w->y0, l = sr * sr + sy * sy;
    double t = l > 0 ? sb_dem_clamp01(((rho - w->rho0) * sr + (x[1] - w->y0) * sy) / l) : 0;
    double rc = w->rho0 + t * sr, yc = w->y0 + t * sy;
    c[0] = w->cx + rc * ux;
    c[1] = yc;
    c[2] = w->cz + rc * uz;
    break;
  }
  }
  double v[3] = {c[0] - x[0], c[1] - x[1], c[2] - x[2]};
  double dist = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (dist > 0)
    for (int k = 0; k < 3; k++)
      dir[k] = v[k] / dist;
  else
    dir[0] = 1, dir[1] = 0, dir[2] = 0;
  return dist;
}
