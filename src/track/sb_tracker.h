/* The tracker: every droplet impact and every film dry-out of a run, recorded
 * (paper 2.2; DESIGN 2 "Data").
 *
 * Records go to a buffer of track.buffer entries per table; a full buffer is appended
 * to a chunked, extensible, compressed HDF5 table of the rank's file
 * <rundir>/track_<rank>.h5 (one file per rank, rank with 4 digits; `stats` reads them
 * all), as packed version-2 records (sb_track_h5.h).  What is written: the events inside
 * the sampling windows (track.record = windows) or of the whole run (all), every
 * track.impact_stride-th impact; every event counts in the summaries and in the totals
 * (events, water, solids) written as attributes.  Nothing per event stays in memory
 * beyond the buffers.  Alongside, for each tracked quantity
 *   t_evap  (s)   film lifetime of a dry-out, sampled at its time dry t_dry,
 *   x_s_imp (-)   solids mass fraction of the droplet at impact, sampled at t,
 *   v_imp   (m/s) droplet-particle relative speed at impact, sampled at t,
 * the tracker keeps exact streaming moments (sb_moments.h) of every event and of the
 * events in the quantity's sampling window, [max(t_start, t_end - window), t_end]
 * (window 0: the whole run), and a fixed-bin histogram of the window's events.  The
 * windows, moments and histograms are written as the file's summary when the tracker
 * is destroyed, with the table of the films still wet at the end (open_films, every one
 * whatever is recorded of the impacts) and the attribute complete = 1; the layout is in
 * docs/tracking.md.
 * The water and solids an impact brings are n_droplet x mass x (1 - x_s) and
 * n_droplet x mass x x_s (mass: one droplet's mass at impact).
 */
#pragma once
#include "core/sb_error.h"
#include "track/sb_film.h"
#include "track/sb_moments.h"
#include "track/sb_track_options.h"
#include <stdint.h>

typedef enum {
  SB_TRACK_T_EVAP = 0,
  SB_TRACK_X_S_IMP = 1,
  SB_TRACK_V_IMP = 2,
  SB_TRACK_NQ = 3
} SbTrackQuantity;

/* "t_evap", "x_s_imp", "v_imp" and their SI units "s", "1", "m/s". */
const char *sb_track_quantity_name(SbTrackQuantity q);
const char *sb_track_quantity_unit(SbTrackQuantity q);

/* One droplet parcel deposited on a particle (the file keeps mass and x in single
 * precision and the particle id in 32 bits; docs/tracking.md "Disk"). */
typedef struct {
  double t;         /* s */
  int64_t particle; /* stable id of the particle hit */
  double x_s;       /* solids mass fraction of the droplet at impact */
  double v;         /* |u_droplet - u_particle| at impact, m/s */
  double mass;      /* mass of one droplet at impact (water + solids), kg */
  double x[3];      /* position of the impact, m */
  int32_t wetting;  /* 1 when the deposit wetted a dry particle (sb_track_film_deposit) */
} SbImpact;

typedef struct {
  const char *rundir;
  int rank;   /* file track_<rank>.h5 */
  int nranks; /* ranks writing (0 is taken as 1): stale files are detected */
  const SbTrackOptions *options;
  double t_start, t_end; /* s: simulated time of the run */
  double n_droplet;      /* droplets per parcel */
  double threshold;      /* kg: the absolute dry threshold (recorded only) */
} SbTrackerSetup;

typedef struct SbTracker_ *SbTracker;

/* Creates (truncates) the rank's file. */
PetscErrorCode sb_tracker_create(const SbTrackerSetup *setup, SbTracker *tr);
PetscErrorCode sb_tracker_impact(SbTracker tr, const SbImpact *e);
PetscErrorCode sb_tracker_dryout(SbTracker tr, const SbDryout *e);
/* A film still wet when the run ends (a censored lifetime): particle id, time wetted and
 * what it received so far (the fields of the particle's SbFilmState). */
typedef struct {
  int64_t particle;
  double t_wet;    /* s */
  double water;    /* water received since t_wet, kg */
  int64_t impacts; /* deposits received since t_wet */
} SbOpenFilm;

/* Records one film still wet at the end of the run (call for each of the rank's wet
 * particles once, after the last step).  They are kept in memory and written as the table
 * open_films when the tracker is destroyed; the attribute open_films counts them.  A
 * checkpoint holds none: a resumed run writes the films open at its own end. */
PetscErrorCode sb_tracker_open_film(SbTracker tr, const SbOpenFilm *f);
/* Write the buffers out now (e.g. before a checkpoint). */
PetscErrorCode sb_tracker_flush(SbTracker tr);
/* Flush, write the summary, mark the file complete, close. */
PetscErrorCode sb_tracker_destroy(SbTracker *tr);
/* The moments of the window's events so far (for monitors). */
SbMoments sb_tracker_moments(SbTracker tr, SbTrackQuantity q);
/* Collective over comm: the window moments of every rank's tracker merged in rank order
 * (the same numbers on every rank; for monitors while the run goes). */
PetscErrorCode sb_tracker_moments_global(SbTracker tr, MPI_Comm comm, SbTrackQuantity q,
                                         SbMoments *m);
/* The sampling window [t0, t1] of quantity q. */
void sb_tracker_window(SbTracker tr, SbTrackQuantity q, double w[2]);

/* Checkpoints (io/sb_checkpoint.h), under "track/": the rows already in the file, the
 * buffered rows, the windows, moments and histograms, the counters.  Nothing is flushed:
 * writing a checkpoint does not change the run.  Resume opens the rank's existing file
 * (written by the interrupted run), cuts its tables back to the checkpoint's rows, drops
 * a summary and an open_films table written at its end, and continues as the checkpointed tracker
 * would; the setup must give the same windows (time.end and the track windows unchanged). */
typedef struct SbCheckpoint_ *SbCheckpoint;
PetscErrorCode sb_tracker_checkpoint_write(SbTracker tr, SbCheckpoint ck);
PetscErrorCode sb_tracker_resume(const SbTrackerSetup *setup, SbCheckpoint ck, SbTracker *tr);
/* The same from a checkpoint written on N ranks other than setup->nranks = M
 * (docs/checkpoint.md): rank r < N resumes track_<r>; the files of writers w >= M are
 * completed (their buffered rows written, their summary closed) by rank w % M; a rank
 * r >= N starts a new file after the ones in the directory.  Every file then names the
 * number of track files in the directory (`nranks`), which the readers check.  ck0 is
 * the checkpoint's rank-0 file (the parts are opened from it); nfiles the track files in
 * the directory before any rank adds one (the same on every rank). */
PetscErrorCode sb_tracker_resume_parts(const SbTrackerSetup *setup, SbCheckpoint ck0, int nfiles,
                                       SbTracker *tr);
