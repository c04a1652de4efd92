/* Gas-particle exchange: one coupled CFD step (DESIGN 2, "The time loop").
 *
 * For a parcel p of cg^3 original particles of diameter d (coarse graining, DESIGN 3),
 * volume V_p, mass m_p, at x_p with velocity v_p and temperature T_p:
 *   drag      F_d = beta_p (u~(x_p) - s(x_p) v_p) per direction: the adjoint of the gas'
 *             face exchange (sb_gas_get_exchange_view; = beta_p (u_g(x_p) - v_p) where
 *             alpha is uniform), beta_p of the drag law named in the case (closure/: one
 *             original particle times cg^3), Re = alpha rho |u_g - v_p| d/mu with the
 *             cell-centred u_g;
 *   pressure  F_p = -V_p grad p (with the gas' -alpha grad p: "model A", the two add to
 *             -grad p);
 *   heat      Q_p = H_p (T_g(x_p) - T_p), H_p = cg^3 pi d^2 Nu k_g/d, Nu of Gunn (5) at the
 *             same Re and Pr = cp mu/k (alpha = Nu k/d, the corrected (5)-(6)).
 * The gas fields at x_p (u, T, y, rho, alpha) are interpolated with the void-fraction
 * kernel (sb_voidfrac.h), mu, k, cp from thermo/ at the interpolated T and y.
 * Step n -> n+1 of dt = dt_CFD:
 *   1. interpolate; beta_p, H_p, u_g(x_p), grad p(x_p) are frozen for the step;
 *   2. DEM sub-steps (dt/dt_DEM of them) with F_d + F_p added at every sub-step (the
 *      particle side is explicit: beta_p dt_DEM/m_p << 1);
 *   3. the source hook (the spray: nozzle air, droplets, films) adds its own sources;
 *   4. deposit at the new positions with the same kernel: alpha_g^{n+1}, and
 *        K_c    = sum_p w_pc beta_p / V_c          (implicit: the gas sees -K u^{n+1})
 *        f_c    = sum_p w_pc beta_p <v_p> / V_c    (<v_p>: mean of the velocities the
 *                                                   drag saw over the sub-steps)
 *        h_im,c = sum_p w_pc H_p / V_c,  h_ex,c = sum_p w_pc H_p T_p^n / V_c;
 *   5. gas step (semi-implicit drag, implicit heat sink);
 *   6. particle heat with the new gas temperature at the same weights:
 *        T_p^{n+1} = T_p^n + dt H_p (T_g^{n+1}(x_p) - T_p^n) / C_p,
 *      C_p = m_p c_p + M_solid c_s + M_s c_l (sb_spray_heat_capacity: the spray's films
 *      and deposits heat with the particle),
 *      which is exactly the heat the gas lost in 5: the exchange conserves energy to
 *      round-off while the stiff gas side (its heat capacity per cell is far below the
 *      particles') stays implicit; the particle side is explicit with
 *      dt H_p/(m_p c_p) ~ 1e-3.
 * Momentum taken from the gas in 5 (its face sum of K_f u_f - f_f) is what the parcels
 * receive in 2 of the next step (s, u~ of the gas' new state at the same weights), up to
 * the refrozen beta_p and v_p against <v_p> (the semi-implicit lag); the parcels also feel
 * the strip y < h/2 under the first momentum faces, which no gas momentum equation holds
 * (its drag is the totals' drag_low, added by the monitors to the distributor pressure).
 * Several ranks: the DEM is decomposed with the gas grid (dem/sb_dem_mpi.h), so a parcel
 * lives on the rank owning the cell of its centre; its kernel stencil reaches the ghost
 * layer (the gas fields are read from ghosted local copies, the sources and the void
 * fraction deposited into ghost cells are added to their owners).  The per-parcel state
 * of a step (frozen beta_p, H_p, u_g, grad p and the velocity sums) lives in the DEM
 * store's aux values and migrates with the parcel.  Sums over parcels (heat, impulse, the
 * drag below the first faces) are reduced over the ranks every step; their order, and
 * that of the deposits, differ from the serial run's by round-off.
 */
#pragma once
#include "closure/sb_closure.h"
#include "couple/sb_voidfrac.h"
#include "dem/sb_dem.h"
#include "gas/sb_gas.h"

typedef struct SbCouple_ *SbCouple;

/* Called after the DEM sub-steps with the gas sources open for adding (spray, droplets). */
typedef PetscErrorCode (*SbCoupleSourceHook)(void *ctx, SbCouple c, SbGasSource ***src, double t,
                                             double dt);

typedef struct {
  SbDragLaw drag;      /* closure/ law */
  SbKernelKind kernel; /* void fraction, interpolation and sources */
  double d_p;          /* m, ORIGINAL particle diameter */
  double cg;           /* coarse-graining factor delta_CG */
  double cp_p;         /* J/(kg K), particle heat capacity */
  double cp_solid;     /* J/(kg K), deposited solids (spray; any value without) */
  double cp_liquid;    /* J/(kg K), surface liquid (spray; any value without) */
  double alpha_min;    /* void fraction clip */
  double dt;           /* s, CFD step (= coupling interval) */
  int substeps;        /* DEM steps per CFD step */
  PetscBool heat;      /* gas-particle heat transfer */
  PetscBool two_way;   /* the gas feels the particles (false: one-way, for tests) */
} SbCoupleConfig;

/* Cumulative since creation. */
typedef struct {
  double time;                   /* s, simulated */
  long long steps;               /* CFD steps */
  double heat_to_particles;      /* J, sum m_p c_p dT_p */
  double heat_from_gas;          /* J, what the gas lost to the particles (from its sources) */
  double impulse_particles[3];   /* N s, drag + pressure given to the parcels */
  double t_dem, t_couple, t_gas; /* s of wall clock */
  int uncoupled;                 /* parcels outside the gas, last step */
  double drag_low;       /* N, vertical drag of the last step in the half cell below the first gas
                            momentum faces (y < h/2), which the gas momentum does not hold */
  double alpha_min_seen; /* smallest alpha_g before clipping, last step */
  double energy_other;   /* J of enthalpy the source hook gave the gas (spray, nozzle air) */
} SbCoupleTotals;

PetscErrorCode sb_couple_create(SbGas gas, SbDem dem, const SbCoupleConfig *cfg, SbCouple *c);
PetscErrorCode sb_couple_destroy(SbCouple *c);
/* The void fraction of the current particles into the gas (before the first step; done
 * by create, again after adding particles by hand). */
PetscErrorCode sb_couple_update_voidfrac(SbCouple c);
/* One CFD step of cfg->dt. */
PetscErrorCode sb_couple_step(SbCouple c);
void sb_couple_set_source_hook(SbCouple c, SbCoupleSourceHook hook, void *ctx);
/* The hook reports the enthalpy (J) it gave the gas this step, so that the exchange's
 * energy check (monitor energy_error) can tell it from the particles' heat. */
void sb_couple_note_source_energy(SbCouple c, double J);
double sb_couple_other_reference(SbCouple c);
void sb_couple_totals(SbCouple c, SbCoupleTotals *t);
const SbCoupleConfig *sb_couple_config(SbCouple c);
SbGas sb_couple_gas(SbCouple c);
/* The gas monitor and particle heat after the first step (the gas adopts the initial void
 * fraction in its first step, so balances start there). */
const SbGasMonitor *sb_couple_gas_reference(SbCouple c);
double sb_couple_heat_reference(SbCouple c);
SbDem sb_couple_dem(SbCouple c);
/* The kernel weights of parcel i (owned index) at its current position. */
const SbKernelWeights *sb_couple_weights(SbCouple c, int i);
/* Checkpoints: the totals, the reference monitor and heat of the first step under
 * "couple/" (io/sb_checkpoint.h).  Read after the DEM's: recomputes the kernel weights
 * and the void fraction of the restored particles. */
PetscErrorCode sb_couple_checkpoint_write(SbCouple c, SbCheckpoint ck);
PetscErrorCode sb_couple_checkpoint_read(SbCouple c, SbCheckpoint ck);
