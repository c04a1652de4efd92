/* The gas solver's private state, shared by sb_gas.c and sb_gas_checkpoint.c only. */
#pragma once
#include "gas/sb_gas.h"
#include <petscksp.h>

/* Cell state: T (K), y (vapour mass fraction), m = alpha rho (kg/m3 of cell) and m_old,
 * its value at the start of the step; alpha and alpha_new, the gas fraction at the start
 * and at the end of the step (the coupling's new void fraction); rho_eos, the ideal-gas
 * density at (p0, T, y); mu, k, D, cp, the properties; mut, the eddy viscosity; h, the
 * mixture's enthalpy (J/kg). */
typedef struct {
  PetscScalar T, y, m, m_old, alpha, alpha_new, rho_eos, mu, k, D, cp, mut, h;
} SbGasCell;
#define SB_NCELL ((PetscInt)(sizeof(SbGasCell) / sizeof(PetscScalar)))
#define SB_NSRC  ((PetscInt)(sizeof(SbGasSource) / sizeof(PetscScalar)))
#define SB_NAVG  (8 + SB_GAS_AVG_EXTRA) /* P, T, Y, RHO, ALPHA, UX, UY, UZ, then the extra ones */

struct SbGas_ {
  SbGrid grid;
  SbGasConfig cfg;
  DM dmC, dmV, dmQ, dmP; /* cell state, face vectors, sources, pressure (star) */
  /* local (ghosted): cell state C, face velocities U and mass fluxes F (phi), the
   * predicted face velocities Ustar (u* of the momentum predictor) and the correction's
   * coefficients Dcorr = alpha_f / a_f (u = u* - Dcorr grad p) */
  Vec C, U, F, Ustar, Dcorr;
  Vec Q, Qwork; /* sources: global (filled by the coupling), its ghosted copy for the step */
  Vec Ql;       /* local, for sources_get */
  Vec P, Pl, b; /* pressure global and local, right-hand side */
  Vec alpha;    /* global on grid->da */
  Mat A;
  KSP ksp;
  unsigned char *ftab; /* face types and fluid sides, tabulated (sb_face_table_create) */
  double phi_in, h_in; /* inlet mass flux kg/(m2 s), enthalpy */
  double time;
  SbGasMonitor mon; /* cumulative totals (local parts summed in sb_gas_monitor) */
  SbGasPointSource *ps;
  PetscInt *ps_cells; /* gas cells each point source is spread over (global count) */
  PetscInt nps, cps;
  PetscBool warned;
  PetscInt nsteps;
  double cfl_out; /* max over cells of (outflow in one step)/(mass held), this rank */
  PetscInt pc_age, pc_its0, pc_lag; /* preconditioner reuse: steps since setup, its then */
  Vec avg;                          /* dof SB_NAVG on dmAvg, global */
  DM dmAvg;
  double avg_time;
  double avg_dt; /* weight of the last step added (the extra fields' weight) */
  PetscBool averaging;
  Mat Apc; /* copy of the matrix the preconditioner was last set up from (checkpoints) */
  /* porous-plate distributor (cfg.distributor_dp > 0): the pressure operator Adist =
   * A - (c/N) w w^T (a shell; A carries c on the inlet cells' diagonal), w the indicator of
   * the inlet cells (global on dmP), N their number in the grid, c = phi_in h^2/dp_d; the
   * inlet faces' mass fluxes of the step, kg/(m2 s), for this rank's inlet faces (index
   * (k - xs[2]) xm[0] + i - xs[0]; xs[1] == 0 only); faces clipped in the last step */
  Mat Adist;
  Vec win;
  PetscInt n_in;
  double dist_c;
  double *phi_face;
  PetscInt n_clipped;
  PetscBool warned_clip;
  /* the faces closed in this step's pressure solve (backflow), the number open and their
   * uniform part phi_in n_in/n_open */
  PetscBool *closed;
  PetscInt n_open;
  double phi_open;
};
