/* Calibration campaigns as data: the plan, the state of its runs, the joined table.
 *
 * A plan (like the paper's Table 2, cases/gf3/plan.csv) is a CSV table: an optional
 * column `id` naming each row's run, every other column a case key whose cells are
 * values with units, applied to the base case like `--set KEY=VALUE`.  Row r runs in
 * DIR/run-<id> (ids: letters, digits, '.', '_', '-'; unique; without an id column the
 * row number 1, 2, ...).  A run is done when its run.json says status "finished"; a
 * run directory without run.json, or with "running" or "failed", is to be (re)done.
 * The joined table DIR/stats.csv has the header of the runs' stats.csv files
 * (sb_stats.h: id, n_<q>, mu0_<q>, mu1_<q>, mu2_<q>) and one row per finished plan row
 * in plan order, its `id` cell the plan's id.  Nothing here runs a simulation.
 */
#pragma once
#include <petscsys.h>

typedef struct {
  char *path;   /* plan file */
  int nrow;     /* runs */
  int nkey;     /* case keys (columns other than id) */
  char **key;   /* nkey */
  char **id;    /* nrow */
  char **value; /* nrow*nkey, row major */
  int *line;    /* nrow: source line of each row */
} SbPlan;

typedef enum {
  SB_RUN_ABSENT = 0,     /* no run directory or no run.json */
  SB_RUN_RUNNING = 1,    /* status "running": interrupted, or going elsewhere */
  SB_RUN_FINISHED = 2,   /* status "finished" */
  SB_RUN_FAILED = 3,     /* status "failed", or a run.json that cannot be read */
  SB_RUN_INTERRUPTED = 4 /* status "interrupted": stopped by a signal after a checkpoint */
} SbRunState;

/* Read and check a plan: user errors name the file and line (bad id, duplicate id,
 * empty cell, a column that is not a key path). */
PetscErrorCode sb_campaign_plan_read(const char *path, SbPlan **plan);
PetscErrorCode sb_campaign_plan_destroy(SbPlan **plan);
/* "KEY=VALUE" of row r, column k, into buf (size n); 0 when it did not fit. */
int sb_campaign_assignment(const SbPlan *plan, int r, int k, char *buf, size_t n);
/* DIR/run-<id>. */
void sb_campaign_run_dir(const char *dir, const char *id, char *buf, size_t n);
/* The state of a run directory from its run.json. */
SbRunState sb_campaign_run_state(const char *rundir);
const char *sb_campaign_state_name(SbRunState s);
/* Whether `spraybed run --restart rundir` can continue the run: it was interrupted (or
 * stopped without a word: "running" and nobody at it) and the directory holds its
 * restart.cfg and at least one checkpoint_<step>.h5 (the run picks the newest complete). */
int sb_campaign_can_restart(const char *rundir, SbRunState s);
/* Join the stats.csv of every finished run of the plan into `out` (written atomically:
 * out.tmp, then rename; not written while no run has finished).  A finished run without
 * stats.csv gets one from its track files first (sb_stats_write_run_csv).  Runs not
 * finished are left out; so are finished runs whose statistics cannot be had (no track
 * files, a header unlike the first run's): counted in nbad, the first one's reason kept. */
typedef struct {
  int nrows, nbad;
  char first_bad[1024];
} SbJoinResult;
PetscErrorCode sb_campaign_join(const SbPlan *plan, const char *dir, const char *out,
                                SbJoinResult *res);
