/* The granulator's walls for the DEM, built from the case's apparatus and nozzles.
 *
 *   distributor plate: the plane y = 0 (paper 2.9), normal +y;
 *   lid: the plane y = height, normal -y (the outlet is a filter for the particles);
 *   cylinder: one revolved segment of radius base_diameter/2;
 *   frustum: the cone from base_diameter/2 at y = 0 to top_diameter/2 at taper_height, a
 *            cylinder above;
 *   box: four side rects (inclined ones below taper_height when the box widens, vertical
 *        above); a widening side is a parallelogram as wide as the top, the part beyond
 *        the base lies outside the neighbouring walls; the two normal to z ("side-z-",
 *        "side-z+": front and back) have contact material 1 (dem.front_back_wall), every
 *        other wall material 0 (dem.particle_wall);
 *   nozzle shafts: each nozzle with shaft_diameter > 0 is a finite vertical cylinder from
 *        y = 0 up to its tip, closed by a disk.
 */
#pragma once
#include "dem/sb_dem.h"
#include "grid/sb_apparatus.h"
#include "spray/sb_spray_options.h"

typedef struct {
  const SbApparatus *apparatus;
  const SbSprayOptions *spray; /* may be NULL */
} SbWallsGeometry;

PetscErrorCode sb_walls_build(const SbWallsGeometry *g, SbDem dem);
/* Insertion test (SbDemInside): a sphere of radius r at x lies in the apparatus, clear of
 * the plate, the lid and every nozzle shaft. ctx: const SbWallsGeometry *. */
int sb_walls_inside(void *ctx, const double x[3], double r);
