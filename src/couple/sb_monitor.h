/* Monitors of a coupled run: one row of monitors.csv.
 *
 *   dp_bed      p at the distributor minus p at the outlet (0), Pa: the area-mean p_0 of
 *               the bottom gas row (its centres lie h/2 above the plate) plus the drag in
 *               the strip y < h/2 below the first gas momentum faces, divided by
 *               alpha_0 A (model A: alpha dp/dy balances the drag there); includes the
 *               weight of the gas column (rho_g g H, a few Pa).  The linear extrapolation
 *               1.5 p_0 - 0.5 p_1 overshoots by a few % in a shallow bed (dp_extrapolated);
 *   dp_gas      the gas column's part of it: gas mass in the domain times g / inlet area;
 *   dp_weight   what a fluidised bed's dp_bed - dp_gas should be: the buoyant weight of
 *               each parcel, m g (1 - rho_g/rho_p), over the gas area of the grid row it is
 *               in, summed (W / A in a duct; less in a frustum widening upwards, where the
 *               bed's weight per height grows with the section), rho_g the domain's mean;
 *   bed_height  twice the mean parcel height (exact for a uniform bed), m;
 *   T_p         mass-mean particle temperature, K;  T_out the gas leaving, K.
 */
#pragma once
#include "couple/sb_exchange.h"

/* The particles' heat gain is the energy_error's denominator only above this fraction of
 * the gas' enthalpy through-flow (|inlet| + |outlet|, J, from the first step). */
#define SB_MONITOR_GAIN_MIN 1e-6

typedef struct {
  double t;               /* s */
  double dp_bed;          /* Pa */
  double dp_gas;          /* Pa */
  double dp_weight;       /* Pa */
  double p_row0;          /* Pa, area-mean p of the bottom gas row (at h/2) */
  double dp_extrapolated; /* Pa, 1.5 p_0 - 0.5 p_1 */
  double bed_height;      /* m */
  double T_p;             /* K */
  double T_p_min, T_p_max;
  double T_out;           /* K */
  double alpha_min;       /* smallest gas fraction before clipping */
  double heat;            /* J, to the particles since the start */
  double energy_error;    /* gas energy lost - particle gain (from the first step), relative to
                             the gain; where the gain is below SB_MONITOR_GAIN_MIN of the
                             enthalpy the gas carried through (an isothermal bed: round-off)
                             relative to that through-flow instead, in J where it is 0 too */
  double energy_scale;    /* J: the denominator used (0: energy_error is in J) */
  double energy_residual; /* J: gas energy lost - particle gain */
  double cfl;
  int ksp_its;
  int uncoupled;
} SbCoupleMonitor;

PetscErrorCode sb_couple_monitor(SbCouple c, SbCoupleMonitor *m);
/* The header row (names with units) and one data row of monitors.csv, each followed by
 * `end` ("\n", or "" when the spray appends its columns). */
void sb_couple_monitor_header(FILE *f, const char *end);
void sb_couple_monitor_row(FILE *f, const SbCoupleMonitor *m, const char *end);
