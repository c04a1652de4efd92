/* The run's time-averaged fields on the gas grid (issue 25; docs/snapshots.md "Time
 * averages"): every coupled run averages over the window (t_from, time.end] — from the
 * end of step n_from = round(t_from/dt) on, each later step's end state weighted with dt —
 *   gas:       void_fraction, velocity, temperature, vapour_mass_fraction,
 *              pressure_rel_outlet, density (the gas solver's running averages,
 *              gas/sb_gas.h sb_gas_get_average);
 *   particles: solid_fraction eps_s = sum_p w_pc V_p / V_c with the void fraction's
 *              kernel weights (so eps_s = 1 - alpha_g before the clip at alpha_min), and
 *              particle_velocity, the solid-volume-weighted mean <sum_p w_pc V_p v_p> /
 *              <sum_p w_pc V_p> (NaN in cells that no parcel reached in the window);
 * and writes them as DIR/average.h5 + DIR/average.xmf (io/sb_snapshot_gas.h: the gas
 * snapshots' names, units, cell_type and NaN outside the gas) at every checkpoint and at
 * the end.  The particles' sums live with the gas' (sb_gas_average_add_extra), so the
 * checkpoint holds them all and a restarted run continues the window exactly. */
#pragma once
#include "couple/sb_exchange.h"

typedef struct SbAverage_ *SbAverage;

/* For the run of coupling c writing into dir; n0 the step the run starts from (0, or the
 * checkpoint's: then the window's state is the checkpoint's).  Collective. */
PetscErrorCode sb_average_create(SbCouple c, const char *dir, double t_from, long long n0,
                                 SbAverage *a);
/* After step n (collective): the window opens after step n_from; the later steps add the
 * particles' moments at the step's end positions. */
PetscErrorCode sb_average_after_step(SbAverage a, long long n);
/* average.h5 + average.xmf with the means so far, at time t (the step count times dt);
 * nothing before the window holds a step.  Collective. */
PetscErrorCode sb_average_write(SbAverage a, double t);
PetscErrorCode sb_average_destroy(SbAverage *a);
