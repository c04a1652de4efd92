/* The whole case: every module's section read once, in one place.
 *
 * sb_setup_read() calls each module's reader, then rejects keys no module declared.
 * With an explain-mode case it fills the registry for `spraybed check --explain`.
 */
#pragma once
#include "core/sb_case.h"
#include "dem/sb_dem_options.h"
#include "gas/sb_gas_options.h"
#include "grid/sb_apparatus.h"
#include "spray/sb_spray_options.h"
#include "track/sb_track_options.h"

typedef struct {
  double end;                 /* s, simulated */
  double monitor_interval;    /* s */
  double snapshot_interval;   /* s, 0: none */
  double checkpoint_interval; /* s simulated, 0: none */
  double checkpoint_wall;     /* s wall clock, 0: none */
  PetscInt checkpoint_keep;   /* newest checkpoints kept */
  double walltime;            /* s wall clock of the command, 0: no limit */
  double max_overlap;         /* guard: overlap / diameter */
  double max_cfl;             /* guard: gas outflow Courant number */
  double average_from;        /* s: the time averages cover (average_from, end] (resolved:
                                 the default, a quarter of end, replaces a negative value) */
} SbTimeOptions;

typedef struct {
  char name[128];
  PetscInt seed;
  SbApparatus apparatus;
  SbBed bed;
  SbDemOptions dem;
  SbGasOptions gas;
  SbLiquid liquid;
  SbSprayOptions spray;
  SbTrackOptions track;
  SbTimeOptions time;
} SbSetup;

PetscErrorCode sb_setup_read(SbCase c, SbSetup *s);
