/* Case section `track`: which tracked quantities are sampled when (paper 2.2, 3.1).
 *
 * Windows are the last `*_window` seconds of the run (the paper: t_evap over the last
 * 10 s, impact quantities over the last 2.5 s of 60 s).  A particle is wet from the
 * first deposit on a dry surface until its surface water falls below
 * dry_threshold x (water of the median droplet).  A window of 0 samples the whole run.
 * The summary histograms have hist_bins fixed bins over [0, 1] (x_s_imp),
 * [0, hist_t_evap_max] and [0, hist_v_imp_max]; values beyond are counted as overflow.
 */
#pragma once
#include "core/sb_case.h"

typedef struct {
  PetscBool enabled;    /* record events */
  double t_evap_window; /* s */
  double impact_window; /* s */
  double dry_threshold; /* fraction of the median droplet's water */
  PetscInt buffer;      /* records buffered before a write */
  PetscInt hist_bins;
  double hist_t_evap_max; /* s */
  double hist_v_imp_max;  /* m/s */
} SbTrackOptions;

PetscErrorCode sb_track_read_options(SbCase c, SbTrackOptions *o);
