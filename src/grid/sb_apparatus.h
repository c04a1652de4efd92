/* The granulator's shape, read from the case section `apparatus`.
 *
 * Coordinates: y is vertical (up), the distributor plate lies at y = 0 (paper 2.9),
 * x is the long horizontal axis of a box apparatus (GF25: 1 m), z the short one; the
 * mid-plane is z = 0 and the axis of a round apparatus is x = z = 0.
 *   box:      a rectangular duct, base_length (x) by base_width (z); optionally widening
 *             linearly to top_length by top_width at taper_height, straight above.
 *   cylinder: base_diameter, straight.
 *   frustum:  base_diameter at y = 0 widening linearly to top_diameter at taper_height,
 *             straight above (the Glatt GF3 product container).
 * The domain ends at y = height with a pressure outlet.
 */
#pragma once
#include "core/sb_case.h"

typedef enum { SB_SHAPE_BOX, SB_SHAPE_CYLINDER, SB_SHAPE_FRUSTUM } SbShape;

typedef struct {
  SbShape shape;
  double base_diameter, top_diameter; /* m, cylinder and frustum */
  double base_length, base_width;     /* m, box */
  double top_length, top_width;       /* m, box */
  double taper_height;                /* m, frustum and box */
  double height;                      /* m, domain height (outlet) */
} SbApparatus;

PetscErrorCode sb_apparatus_read(SbCase c, SbApparatus *a);
/* Area of the distributor (y = 0), m2. */
double sb_apparatus_base_area(const SbApparatus *a);
/* Horizontal cross-section at height y, m2. */
double sb_apparatus_area_at(const SbApparatus *a, double y);
/* Volume below height y, m3 (numerical for tapered shapes). */
double sb_apparatus_volume_below(const SbApparatus *a, double y);
/* Axis-aligned bounding box of the whole domain [lo, hi], m. */
void sb_apparatus_bounds(const SbApparatus *a, double lo[3], double hi[3]);
/* 1 when the point lies inside the apparatus (gas side). */
int sb_apparatus_inside(const SbApparatus *a, const double x[3]);
/* 1 when cells of edge h fit the apparatus' base: a box whose base length and width are
 * whole multiples of h (within 1e-6), or any round shape (whose walls are staircases
 * anyway).  A box base that is not leaves a strip of gas cells beyond the particle
 * walls, where the gas bypasses the bed. */
int sb_apparatus_cells_fit(const SbApparatus *a, double h);
/* The cell size nearest to h that fits (h itself when it does; a box: L/n for the longer
 * base side L that divides the other side too, between h/4 and 2 h), 0 if none. */
double sb_apparatus_fitting_cell(const SbApparatus *a, double h);
