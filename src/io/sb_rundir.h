/* Run directories: where a run writes everything.
 *
 * A run directory is never overwritten without --force, and --force only ever deletes
 * a directory that holds a run.json (a spraybed run directory).  run.json records the
 * version, the command line, the case file, start and end times and the status
 * ("running", "finished", "failed" with the reason); it is rewritten atomically
 * (temporary name + rename) at every change.  The case as given is copied to
 * case.cfg and the fully resolved case (every key with the value used, SI) to
 * resolved.cfg.  Only rank 0 writes these files.
 */
#pragma once
#include "core/sb_case.h"

typedef struct SbRunDir_ *SbRunDir;

PetscErrorCode sb_rundir_create(const char *dir, PetscBool force, SbRunDir *rd);
/* Full path of a file inside the run directory (valid until 8 more calls). */
const char *sb_rundir_file(SbRunDir rd, const char *name);
const char *sb_rundir_path(SbRunDir rd);
/* An existing run directory (it must hold run.json), to continue its run: nothing is
 * removed; sb_rundir_start then rewrites run.json and resolved.cfg (case.cfg stays). */
PetscErrorCode sb_rundir_reopen(const char *dir, SbRunDir *rd);
/* Record the case and the command line, status "running". */
PetscErrorCode sb_rundir_start(SbRunDir rd, SbCase c, int argc, char **argv);
/* Status "finished" or "failed" (with reason). */
PetscErrorCode sb_rundir_finish(SbRunDir rd, const char *status, const char *reason);
PetscErrorCode sb_rundir_destroy(SbRunDir *rd);
/* Write `text` to `path` atomically: PATH.tmp, fsync, rename.  A full disk leaves the
 * old file (or none) and gives a one-line error. */
PetscErrorCode sb_file_write_atomic(const char *path, const char *text, size_t len);
