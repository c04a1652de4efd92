/* Reading a run's track files back: <rundir>/track_*.h5, one per rank (sb_tracker.h).
 *
 * Every HDF5 failure (a missing, truncated or foreign file, a damaged table) is a
 * one-line user error naming the file; HDF5's own error stack is silenced.  Records
 * are handed to a callback in chunks, file by file in rank order, each file in the
 * order it was written, so a run of any size is read in bounded memory.
 */
#pragma once
#include "track/sb_tracker.h"

typedef struct SbTrackRun_ *SbTrackRun;

typedef PetscErrorCode (*SbImpactFn)(void *ctx, const SbImpact *e, size_t n);
typedef PetscErrorCode (*SbDryoutFn)(void *ctx, const SbDryout *e, size_t n);
typedef PetscErrorCode (*SbOpenFilmFn)(void *ctx, const SbOpenFilm *f, size_t n);

/* Opens every track_*.h5 of the directory (a user error when there is none). */
PetscErrorCode sb_track_run_open(const char *rundir, SbTrackRun *run);
PetscErrorCode sb_track_run_close(SbTrackRun *run);
/* Whether the directory holds any track_*.h5 (a run with a tracker). */
PetscBool sb_track_run_present(const char *rundir);
int sb_track_run_nfiles(SbTrackRun run);
const char *sb_track_run_file(SbTrackRun run, int i);
/* 1 when every file was closed by its tracker (summary present). */
PetscBool sb_track_run_complete(SbTrackRun run);
/* Droplets per parcel (the same in every file, else a user error). */
PetscErrorCode sb_track_run_n_droplet(SbTrackRun run, double *n_droplet);
/* Number of records of each table over all files. */
PetscErrorCode sb_track_run_counts(SbTrackRun run, long long *impacts, long long *dryouts);
/* The recorded sampling window of quantity q; *found 0 when the files carry none
 * (incomplete files) or disagree. */
PetscErrorCode sb_track_run_window(SbTrackRun run, SbTrackQuantity q, double w[2],
                                   PetscBool *found);
/* The summary of q merged over the files: moments of the window's events (and of all
 * events) and the fixed-bin histogram (initialised here, free with sb_histogram_free;
 * NULL: not wanted).  *found 0 (and nothing set) when some file has no summary. */
PetscErrorCode sb_track_run_summary(SbTrackRun run, SbTrackQuantity q, SbMoments *window,
                                    SbMoments *all, SbHistogram *hist, PetscBool *found);
/* Sums of the file attributes "wettings" and "open_films" (complete runs). */
PetscErrorCode sb_track_run_films(SbTrackRun run, long long *wettings, long long *open_films,
                                  PetscBool *found);
/* Records are handed over as SbImpact / SbDryout of the values the files hold (the
 * single-precision fields of version 2 converted exactly to double; docs/tracking.md). */
PetscErrorCode sb_track_run_impacts(SbTrackRun run, SbImpactFn fn, void *ctx);
PetscErrorCode sb_track_run_dryouts(SbTrackRun run, SbDryoutFn fn, void *ctx);
/* The films still wet at the end of the run (table open_films of every file, written
 * when the tracker closed the file).  *found 0, and fn never called, when some file has
 * no such table: incomplete files, version 1, or version 2 written before the table was
 * added (the cohort of films open at the end is then unknown). */
PetscErrorCode sb_track_run_open_films(SbTrackRun run, SbOpenFilmFn fn, void *ctx,
                                       PetscBool *found);

/* What the files hold (attributes `recorded`, `stride` of the tables; version-1 files hold
 * every event): impacts with t in impacts[], every stride-th of them, and dry-outs with
 * t_dry in dryouts[].  all: every event of the run (stride 1, both from the start). */
typedef struct {
  double impacts[2], dryouts[2]; /* s */
  long long stride;
  PetscBool all;
} SbTrackRecording;
PetscErrorCode sb_track_run_recording(SbTrackRun run, SbTrackRecording *r);
/* Totals over every event of the run, written or not, summed over the files (complete
 * version-2 files; *found 0 otherwise): impacts, dry-outs, wettings; the water and solids
 * every impact deposited (kg, from the simulation's double values); and those of the
 * written impacts (from their stored values), with their wettings. */
typedef struct {
  long long impacts, dryouts, wettings, wettings_recorded;
  double water, solids, water_recorded, solids_recorded;
} SbTrackTotals;
PetscErrorCode sb_track_run_totals(SbTrackRun run, SbTrackTotals *t, PetscBool *found);
/* A user error when window w of quantity q reaches into times whose events the files do
 * not hold (track.record = windows and a window beginning before the recorded one). */
PetscErrorCode sb_track_run_check_window(SbTrackRun run, SbTrackQuantity q, const double w[2]);
