/* The gas solver's private state, shared by sb_gas.c and sb_gas_checkpoint.c only. */
#pragma once
#include "gas/sb_gas.h"
#include <petscksp.h>

/* Cell state; m_old is m at the start of the step. */
typedef struct {
  PetscScalar T, y, m, m_old, alpha, an, rho_eos, mu, k, D, cp, mut, h; /* an: alpha of step end */
} SbGasCell;
#define SB_NCELL ((PetscInt)(sizeof(SbGasCell) / sizeof(PetscScalar)))
#define SB_NSRC  ((PetscInt)(sizeof(SbGasSource) / sizeof(PetscScalar)))
#define SB_NAVG  8

struct SbGas_ {
  SbGrid grid;
  SbGasConfig cfg;
  DM dmC, dmV, dmQ, dmP; /* cell state, face vectors, sources, pressure (star) */
  Vec C, U, F, Us, Dc;   /* local (ghosted) */
  Vec Q, Qw;             /* sources: global (filled by the coupling), local work */
  Vec Ql;                /* local, for sources_get */
  Vec P, Pl, b;          /* pressure global and local, right-hand side */
  Vec alpha;             /* global on grid->da */
  Mat A;
  KSP ksp;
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
  PetscBool averaging;
  Mat Apc; /* copy of the matrix the preconditioner was last set up from (checkpoints) */
};
