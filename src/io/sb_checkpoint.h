/* Checkpoints: the complete state of a run in one HDF5 file, for a bitwise restart.
 *
 * A checkpoint is <dir>/checkpoint_<step>.h5 (step: the run's own step counter, coupled
 * or DEM steps).  It is written as <dir>/checkpoint_<step>.h5.tmp, closed, fsync'ed and
 * renamed, so a checkpoint either exists complete or not at all; the root attribute
 * `complete` = 1 is written last.  Each module serialises its own state into named
 * datasets ("dem/x", "gas/C", ...; a '/' makes groups), one-dimensional arrays of
 * doubles, 64-bit integers, ints or bytes, written exactly (no conversion), so that
 * reading them back gives the same bits.  Scalars are arrays of length 1.  Every
 * dataset carries the checksum of its bytes (attribute `sum`), verified when it is read.
 *
 * On N ranks each rank writes its own state into its own file: rank 0 into
 * checkpoint_<step>.h5, rank r > 0 into checkpoint_<step>.rank<r>.h5 (each .tmp, fsync,
 * rename).  Rank 0's file is committed last, once every part is on disk, and holds the
 * manifest: the rank count and each part's digest (a checksum of its datasets'
 * checksums), so a checkpoint exists exactly when rank 0's file is complete, and a part
 * left by another writing of the same step is recognised.  Opening, closing and pruning
 * are collective on PETSC_COMM_WORLD; a failure on one rank fails every rank with that
 * rank's message.  docs/checkpoint.md lists the datasets of each module and how a new
 * module adds its own.
 */
#pragma once
#include <petscsys.h>
#include <stdint.h>

typedef struct SbCheckpoint_ *SbCheckpoint;

/* The checksum of `bytes` bytes (the datasets' `sum`). */
uint64_t sb_checkpoint_checksum(const void *data, size_t bytes);
/* Collective: 0 when ierr is 0 on every rank; else every rank fails with the message of
 * the lowest rank that failed (a user error when that one was). */
PetscErrorCode sb_checkpoint_agree(MPI_Comm comm, PetscErrorCode ierr);

/* Begin checkpoint `step` in dir (as the .tmp name).  Collective. */
PetscErrorCode sb_checkpoint_open_write(const char *dir, long long step, SbCheckpoint *ck);
/* The latest complete checkpoint of dir: the highest step whose manifest and parts are
 * complete and whose every dataset matches its checksum (each skipped one is named in a
 * warning); a user error naming the newest one's fault when there is none.  Collective.
 * Opens this rank's part when the checkpoint was written on as many ranks as run now,
 * else rank 0's file (sb_checkpoint_ranks says how many wrote it; the caller opens the
 * parts it needs with sb_checkpoint_open_part). */
PetscErrorCode sb_checkpoint_open_latest(const char *dir, SbCheckpoint *ck);
/* The ranks that wrote checkpoint ck. */
int sb_checkpoint_ranks(SbCheckpoint ck);
/* Part r of the checkpoint ck was opened from (by open_latest), for reading.  Local. */
PetscErrorCode sb_checkpoint_open_part(SbCheckpoint ck, int r, SbCheckpoint *part);
PetscErrorCode sb_checkpoint_open_read(const char *path, SbCheckpoint *ck);
/* Writing: mark complete, close, rename to the final name (collective: the parts, then
 * rank 0's file with the manifest).  Reading: close.  Sets NULL. */
PetscErrorCode sb_checkpoint_close(SbCheckpoint *ck);
/* Give up a checkpoint being written (after a failed write): close it, remove the .tmp
 * file; never fails.  Reading: close.  Sets NULL. */
void sb_checkpoint_abandon(SbCheckpoint *ck);
/* Keep the `keep` newest complete checkpoints of dir; remove the others, incomplete or
 * unreadable checkpoint_<step>.h5 files and stale .tmp files. */
PetscErrorCode sb_checkpoint_prune(const char *dir, int keep);

long long sb_checkpoint_step(SbCheckpoint ck);
const char *sb_checkpoint_path(SbCheckpoint ck);

PetscErrorCode sb_checkpoint_write_doubles(SbCheckpoint ck, const char *name, size_t n,
                                           const double *v);
PetscErrorCode sb_checkpoint_write_int64(SbCheckpoint ck, const char *name, size_t n,
                                         const int64_t *v);
PetscErrorCode sb_checkpoint_write_ints(SbCheckpoint ck, const char *name, size_t n, const int *v);
PetscErrorCode sb_checkpoint_write_bytes(SbCheckpoint ck, const char *name, size_t n,
                                         const void *v);
PetscErrorCode sb_checkpoint_write_double(SbCheckpoint ck, const char *name, double v);
PetscErrorCode sb_checkpoint_write_long(SbCheckpoint ck, const char *name, long long v);
/* A NUL-terminated string (stored as bytes). */
PetscErrorCode sb_checkpoint_write_string(SbCheckpoint ck, const char *name, const char *s);

/* Whether dataset `name` exists. */
PetscBool sb_checkpoint_has(SbCheckpoint ck, const char *name);
/* Number of elements of dataset `name` (user error when missing). */
PetscErrorCode sb_checkpoint_size(SbCheckpoint ck, const char *name, size_t *n);
/* Read exactly n elements (user error when the dataset is missing or of another length
 * or type: the checkpoint belongs to another case or version). */
PetscErrorCode sb_checkpoint_read_doubles(SbCheckpoint ck, const char *name, size_t n, double *v);
PetscErrorCode sb_checkpoint_read_int64(SbCheckpoint ck, const char *name, size_t n, int64_t *v);
PetscErrorCode sb_checkpoint_read_ints(SbCheckpoint ck, const char *name, size_t n, int *v);
PetscErrorCode sb_checkpoint_read_bytes(SbCheckpoint ck, const char *name, size_t n, void *v);
PetscErrorCode sb_checkpoint_read_double(SbCheckpoint ck, const char *name, double *v);
PetscErrorCode sb_checkpoint_read_long(SbCheckpoint ck, const char *name, long long *v);
PetscErrorCode sb_checkpoint_read_string(SbCheckpoint ck, const char *name, char *s, size_t cap);
