/* Case section `track`: which tracked quantities are sampled when (paper 2.2, 3.1).
 *
 * Windows are the last `*_window` seconds of the run (the paper: t_evap over the last
 * 10 s, impact quantities over the last 2.5 s of 60 s).  A particle is wet from the
 * first deposit on a dry surface until its surface water falls below
 * dry_threshold x (water of the median droplet).  A window of 0 samples the whole run.
 * The summary histograms have hist_bins fixed bins over [0, 1] (x_s_imp),
 * [0, hist_t_evap_max] and [0, hist_v_imp_max]; values beyond are counted as overflow.
 * What goes to the files (docs/tracking.md "Disk"): the raw events inside the sampling
 * windows (record = windows) or of the whole run (all), every impact_stride-th impact,
 * in chunks compressed by HDF5's shuffle + deflate at level `deflate` (0: none).  The
 * summaries (moments, histograms) always see every event.  A zeroed struct (options
 * built by hand) records everything, unthinned and uncompressed.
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
  double hist_t_evap_max;   /* s */
  double hist_v_imp_max;    /* m/s */
  PetscBool record_windows; /* write only the events inside the sampling windows */
  PetscInt impact_stride;   /* write every this-th impact (0 or 1: every impact) */
  PetscInt deflate;         /* deflate level 0-9 of the tables (with shuffle), 0: none */
} SbTrackOptions;

PetscErrorCode sb_track_read_options(SbCase c, SbTrackOptions *o);
