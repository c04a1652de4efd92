/* Scale-up of a lab case to a pilot geometry (paper 2.8).
 *
 * Gas velocity, net spray rate per distributor area and bed mass per distributor area
 * are kept: gas.flow_rate, spray.rate and bed.mass are multiplied by
 *   F = A_pilot / A_lab   (or a given factor; the paper used 8 for 0.25/0.0314 m2).
 * Temperatures, humidity, particles, contact model and numerics are kept.  The pilot
 * geometry file gives `apparatus` and `spray.nozzles` (positions, shafts); each pilot
 * nozzle takes the lab nozzle's settings (air rate, air temperature, droplet size and
 * spread, cone angle, direction) where the geometry file does not set them.  The net
 * spray rate is split evenly over the active nozzles (spray.rate is net, DESIGN 3).
 */
#pragma once
#include "core/sb_case.h"

typedef struct {
  double factor; /* F applied */
  double area_lab, area_pilot;
  int n_nozzles;      /* nozzles of the pilot geometry */
  char summary[2048]; /* the header comment: what was scaled and by how much */
} SbScaleup;

/* Build the pilot case `out` (a modified copy of the lab file at lab_path with the
 * overrides `sets`) for the nozzle set active[0..n_active) (0-based).  factor <= 0:
 * area ratio. */
PetscErrorCode sb_scaleup_make(const char *lab_path, const char *const *sets, int nsets,
                               const char *geometry_path, double factor, const PetscInt *active,
                               int n_active, const char *name, SbCase *out, SbScaleup *info);
