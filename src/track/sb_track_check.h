/* Consistency of a run's tracked events (the acceptance checks of a spray run).
 *
 * Mass: the impact records account for what was deposited,
 *   water  = sum over impacts of n_droplet mass (1 - x_s),
 *   solids = sum over impacts of n_droplet mass x_s,
 * summed with compensation, so they equal the particle store's totals to rounding.
 * Files that hold a part of the run (track.record = windows, track.impact_stride > 1)
 * carry the totals of every event as attributes (sb_track_run_totals): those totals
 * must account for the deposits, and the records held must add up to the attributes
 * of what was written (water_recorded, solids_recorded, wettings_recorded).
 * Films: every dry-out closes a wet interval opened by a wetting impact of the same
 * particle at exactly its t_wet (checked for the dry-outs whose t_wet lies where every
 * impact is held); one wetting closes at most one interval; a particle's intervals do
 * not overlap; and wettings = dry-outs + films still open at the end
 * (sb_tracker_open_film), so dry-outs never exceed wettings.
 */
#pragma once
#include "track/sb_track_read.h"

typedef struct {
  /* the run's events (the totals attributes; files without them: the records) */
  long long impacts, wettings, dryouts, open_films; /* wettings: impacts flagged wetting */
  long long particles;                              /* distinct particles in impact records */
  long long unmatched;          /* checked dry-outs without their wetting impact */
  long long unchecked;          /* dry-outs whose wetting falls where impacts are not held */
  long long overlapping;        /* dry-outs starting before the particle's previous one ended */
  long long impacts_in_dryouts; /* sum of the recorded dry-outs' impact counts */
  double n_droplet;
  double water, solids; /* deposited according to the tracker (every impact), kg */
  /* the records the files hold */
  long long impacts_recorded, wettings_recorded, dryouts_recorded;
  double water_recorded, solids_recorded; /* summed from the records, kg */
  PetscBool complete;                     /* every file closed (open_films known) */
  PetscBool totals;                       /* the files carry the totals attributes */
  SbTrackTotals attr;                     /* those attributes (totals) */
  SbTrackRecording recording;
} SbTrackBalance;

PetscErrorCode sb_track_balance(const char *rundir, SbTrackBalance *b);
/* The checks above against the water and solids the caller deposited (kg), to a
 * relative tolerance rtol of their sum.  *ok 0 with a one-line reason in why. */
PetscErrorCode sb_track_check_run(const char *rundir, double water, double solids, double rtol,
                                  SbTrackBalance *b, PetscBool *ok, char *why, size_t n);
