/* PETSc log events of the coupled step's phases.
 *
 * Every phase of the gas step, the DEM sub-steps and the coupling is bracketed by one of
 * these events (PetscLogEventBegin/End), so that `-log_view` shows where a run spends
 * its time, under the names below ("sb:" prefix), and the run drivers fill timings.json
 * from the same numbers (sb_events_time).  sb_events_register() is idempotent; the
 * modules that use the events call it from their create functions.
 */
#pragma once
#include <petscsys.h>
#include <stdio.h>

typedef enum {
  SB_EV_GAS_STEP,      /* the whole sb_gas_step */
  SB_EV_GAS_MOMENTUM,  /* sources, turbulence, momentum predictor */
  SB_EV_GAS_PSETUP,    /* pressure matrix and right-hand side assembly */
  SB_EV_GAS_PSOLVE,    /* pressure KSPSolve (including a preconditioner set-up) */
  SB_EV_GAS_CORRECT,   /* velocity and flux correction, continuity */
  SB_EV_GAS_SCALARS,   /* vapour and enthalpy transport, gas properties */
  SB_EV_DEM_RUN,       /* sb_dem_run: the DEM sub-steps of one coupled step */
  SB_EV_DEM_PAIRS,     /* particle-particle contact forces */
  SB_EV_DEM_WALLS,     /* particle-wall contact forces */
  SB_EV_DEM_LISTS,     /* neighbour list rebuilds (and, with ranks, migration) */
  SB_EV_DEM_INTEGRATE, /* velocity Verlet updates, force resets */
  SB_EV_DEM_HALO,      /* halo refresh of the decomposed DEM (every sub-step) */
  SB_EV_VOIDFRAC,      /* void fraction and kernel weights */
  SB_EV_EXCHANGE,      /* interpolation, source deposit, heat (once per step) */
  SB_EV_DRAG,          /* the coupling's drag and pressure force at every DEM sub-step */
  SB_EV_SPRAY,         /* droplet injection, flight and deposition */
  SB_EV_FILMS,         /* film sources and film update */
  SB_EV_TRACK,         /* impact records handed to the tracker */
  SB_EV_N
} SbEvent;

extern PetscLogEvent sb_event[SB_EV_N];

PetscErrorCode sb_events_register(void);
const char *sb_event_name(SbEvent e);
/* Inclusive wall time (s) of event e on this rank since logging began (0 when PETSc
 * logging is off: start it with PetscLogDefaultBegin or -log_view). */
double sb_events_time(SbEvent e);
/* Turn PETSc's default logging on (if -log_view has not) so that sb_events_time counts. */
PetscErrorCode sb_events_start(void);
/* The inclusive times of all events now (s, this rank). */
void sb_events_snapshot(double t[SB_EV_N]);
/* Writes "\"phases_per_step_s\": {...}" (no trailing comma): (now - t0) / steps per event,
 * keyed by the event's name without its prefix. */
void sb_events_json(FILE *f, const double t0[SB_EV_N], double steps);
/* Begin/End that return an error code to PetscCall. */
#define SB_EV_BEGIN(e) PetscLogEventBegin(sb_event[e], 0, 0, 0, 0)
#define SB_EV_END(e)   PetscLogEventEnd(sb_event[e], 0, 0, 0, 0)
