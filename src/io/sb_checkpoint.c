#define _XOPEN_SOURCE 700
#include "io/sb_checkpoint.h"
#include "io/sb_h5files.h"
#include "core/sb_error.h"
#include "core/sb_log.h"
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <hdf5.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define SB_CK_FORMAT 2
#define SB_CK_MSG    (PETSC_MAX_PATH_LEN + 1024)

struct SbCheckpoint_ {
  hid_t file;
  int writing;
  long long step;
  int rank, size;  /* this process, and the ranks of the run (writing: of the world) */
  int ranks;       /* reading: the ranks that wrote the checkpoint */
  int bad;         /* writing: a write failed (msg); the rest are skipped */
  uint64_t digest; /* the checksums of the datasets so far, in the order written */
  char msg[SB_CK_MSG];
  char dir[PETSC_MAX_PATH_LEN];
  char path[PETSC_MAX_PATH_LEN + 40], tmp[PETSC_MAX_PATH_LEN + 48];
};

static void sb_ck_quiet(void) {
  H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}

/* The checksum of a dataset's bytes: 64-bit words folded in by xor and multiplication
 * with an odd constant (each step a bijection of the state, so a change of any one word
 * always changes the sum), the tail bytes likewise, the length last. */
uint64_t sb_checkpoint_checksum(const void *data, size_t bytes) {
  const unsigned char *b = data;
  uint64_t h = 0xcbf29ce484222325ULL;
  const uint64_t k = 0x100000001b3ULL * 0x9e3779b97f4a7c15ULL | 1ULL;
  size_t i = 0;
  for (; i + 8 <= bytes; i += 8) {
    uint64_t w;
    memcpy(&w, b + i, 8);
    h = (h ^ w) * k;
    h ^= h >> 29;
  }
  for (; i < bytes; i++)
    h = (h ^ b[i]) * k;
  h = (h ^ (uint64_t)bytes) * k;
  return h ^ (h >> 31);
}

static uint64_t sb_ck_mix(uint64_t digest, uint64_t sum) {
  return sb_checkpoint_checksum(&(uint64_t[2]){digest, sum}, 16);
}

/* Paths of rank r's file of checkpoint `step`: rank 0's holds the manifest. */
static void sb_ck_part_path(const char *dir, long long step, int r, char *path, size_t len) {
  if (r == 0)
    snprintf(path, len, "%s/checkpoint_%lld.h5", dir, step);
  else
    snprintf(path, len, "%s/checkpoint_%lld.rank%d.h5", dir, step, r);
}

static PetscErrorCode sb_ck_write(SbCheckpoint ck, const char *name, hid_t type, size_t n,
                                  const void *v);

PetscErrorCode sb_checkpoint_agree(MPI_Comm comm, PetscErrorCode ierr) {
  int rank, who, first;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  who = ierr ? rank : INT_MAX;
  PetscCallMPI(MPI_Allreduce(&who, &first, 1, MPI_INT, MPI_MIN, comm));
  if (first == INT_MAX) PetscFunctionReturn(0);
  char msg[SB_CK_MSG] = {0};
  int code = (int)ierr;
  if (rank == first) snprintf(msg, sizeof msg, "%s", sb_error_message());
  PetscCallMPI(MPI_Bcast(msg, (int)sizeof msg, MPI_CHAR, first, comm));
  PetscCallMPI(MPI_Bcast(&code, 1, MPI_INT, first, comm));
  if (rank == first) return ierr; /* its message is recorded */
  if (code == SB_ERR_USER || code == PETSC_ERR_FILE_WRITE) SB_USER_ERROR("%s", msg);
  SETERRQ(PETSC_COMM_SELF, PETSC_ERR_PLIB, "on rank %d: %s", first, msg);
}

PetscErrorCode sb_checkpoint_open_write(const char *dir, long long step, SbCheckpoint *out) {
  SbCheckpoint ck;
  PetscFunctionBegin;
  sb_ck_quiet();
  *out = NULL;
  PetscCall(PetscNew(&ck));
  ck->writing = 1;
  ck->step = step;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &ck->rank));
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &ck->size));
  ck->ranks = ck->size;
  snprintf(ck->dir, sizeof ck->dir, "%s", dir);
  sb_ck_part_path(dir, step, ck->rank, ck->path, sizeof ck->path);
  snprintf(ck->tmp, sizeof ck->tmp, "%s.tmp", ck->path);
  ck->file = H5Fcreate(ck->tmp, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  PetscErrorCode ierr = 0;
  if (ck->file < 0)
    ierr = PetscError(PETSC_COMM_SELF, __LINE__, PETSC_FUNCTION_NAME, __FILE__, SB_ERR_USER,
                      PETSC_ERROR_INITIAL,
                      "cannot create checkpoint %s; check space and permissions of the run "
                      "directory",
                      ck->tmp);
  ierr = sb_checkpoint_agree(PETSC_COMM_WORLD, ierr); /* every rank opened its file */
  if (ierr) {
    if (ck->file >= 0) {
      H5Fclose(ck->file);
      unlink(ck->tmp);
    }
    PetscCall(PetscFree(ck));
    PetscCall(ierr);
  }
  PetscCall(sb_checkpoint_write_long(ck, "format", SB_CK_FORMAT));
  PetscCall(sb_checkpoint_write_long(ck, "step", step));
  PetscCall(sb_checkpoint_write_long(ck, "ranks", ck->size));
  PetscCall(sb_checkpoint_write_long(ck, "rank", ck->rank));
  *out = ck;
  PetscFunctionReturn(0);
}

static int sb_ck_complete(hid_t file) {
  int v = 0;
  if (H5Aexists(file, "complete") <= 0) return 0;
  hid_t a = H5Aopen(file, "complete", H5P_DEFAULT);
  if (a < 0) return 0;
  if (H5Aread(a, H5T_NATIVE_INT, &v) < 0) v = 0;
  H5Aclose(a);
  return v == 1;
}

/* Reads a scalar int64 dataset without the checks (the header of a file being probed). */
static int sb_ck_peek_long(hid_t file, const char *name, long long *v) {
  int64_t w = 0;
  if (H5Lexists(file, name, H5P_DEFAULT) <= 0) return 0;
  hid_t ds = H5Dopen2(file, name, H5P_DEFAULT);
  if (ds < 0) return 0;
  int ok = H5Dread(ds, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, &w) >= 0;
  H5Dclose(ds);
  *v = (long long)w;
  return ok;
}

static int sb_ck_sum_attr(hid_t ds, uint64_t *sum) {
  if (H5Aexists(ds, "sum") <= 0) return 0;
  hid_t a = H5Aopen(ds, "sum", H5P_DEFAULT);
  if (a < 0) return 0;
  int ok = H5Aread(a, H5T_NATIVE_UINT64, sum) >= 0;
  H5Aclose(a);
  return ok;
}

/* Visiting every dataset of a file: read it, compare its checksum. */
typedef struct {
  int bad;
  char what[SB_CK_MSG / 2];
  uint64_t digest; /* in name order (not the write order): compared with itself only */
} SbCkVerify;

static herr_t sb_ck_verify_one(hid_t obj, const char *name, const H5O_info_t *info, void *ctx) {
  SbCkVerify *v = ctx;
  if (info->type != H5O_TYPE_DATASET || v->bad) return 0;
  hid_t ds = H5Dopen2(obj, name, H5P_DEFAULT);
  if (ds < 0) {
    v->bad = 1;
    snprintf(v->what, sizeof v->what, "%s cannot be opened", name);
    return 0;
  }
  hid_t ft = H5Dget_type(ds), mt = H5Tget_native_type(ft, H5T_DIR_ASCEND);
  hid_t sp = H5Dget_space(ds);
  hssize_t n = H5Sget_simple_extent_npoints(sp);
  size_t es = H5Tget_size(mt), bytes = n > 0 ? (size_t)n * es : 0;
  uint64_t sum = 0;
  void *buf = malloc(bytes ? bytes : 1);
  if (!buf || n < 0)
    v->bad = 1, snprintf(v->what, sizeof v->what, "%s has a damaged size", name);
  else if (!sb_ck_sum_attr(ds, &sum))
    v->bad = 1, snprintf(v->what, sizeof v->what, "%s has no checksum", name);
  else if (bytes && H5Dread(ds, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0)
    v->bad = 1, snprintf(v->what, sizeof v->what, "%s cannot be read", name);
  else if (sb_checkpoint_checksum(buf, bytes) != sum)
    v->bad = 1, snprintf(v->what, sizeof v->what, "%s does not match its checksum", name);
  free(buf);
  H5Sclose(sp);
  H5Tclose(mt);
  H5Tclose(ft);
  H5Dclose(ds);
  return 0;
}

/* Whether file `path` is a complete checkpoint of `step` whose every dataset matches its
 * checksum; why not in `why`. */
static int sb_ck_verify(const char *path, long long step, int rank, char *why, size_t len) {
  hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  long long fmt = -1, st = -1, r = -1;
  if (f < 0) {
    snprintf(why, len, "%s cannot be opened (%s)", path,
             access(path, F_OK) ? "missing" : "not an HDF5 file, or cut short");
    return 0;
  }
  int ok = 0;
  if (!sb_ck_complete(f))
    snprintf(why, len, "%s is incomplete", path);
  else if (!sb_ck_peek_long(f, "format", &fmt) || fmt != SB_CK_FORMAT)
    snprintf(why, len, "%s has format %lld, this spraybed reads format %d", path, fmt,
             SB_CK_FORMAT);
  else if (!sb_ck_peek_long(f, "step", &st) || st != step || !sb_ck_peek_long(f, "rank", &r) ||
           r != rank)
    snprintf(why, len, "%s is not rank %d's part of checkpoint %lld", path, rank, step);
  else {
    SbCkVerify v = {0};
    if (H5Ovisit(f, H5_INDEX_NAME, H5_ITER_INC, sb_ck_verify_one, &v
#if H5_VERSION_GE(1, 12, 0)
                 ,
                 H5O_INFO_BASIC
#endif
                 ) < 0 &&
        !v.bad)
      v.bad = 1, snprintf(v.what, sizeof v.what, "its index cannot be read");
    if (v.bad)
      snprintf(why, len, "%s is damaged: %s", path, v.what);
    else
      ok = 1;
  }
  H5Fclose(f);
  return ok;
}

static PetscErrorCode sb_ck_open_file(const char *path, SbCheckpoint *out) {
  SbCheckpoint ck;
  PetscFunctionBegin;
  sb_ck_quiet();
  hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  SB_USER_CHECK(f >= 0, "cannot open checkpoint %s (not an HDF5 file?)", path);
  if (!sb_ck_complete(f)) {
    H5Fclose(f);
    SB_USER_ERROR("checkpoint %s is incomplete; remove it to restart from an older one", path);
  }
  PetscCall(PetscNew(&ck));
  ck->file = f;
  ck->ranks = 1;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &ck->rank));
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &ck->size));
  snprintf(ck->path, sizeof ck->path, "%s", path);
  long long fmt, ranks = 1;
  PetscErrorCode ierr = sb_checkpoint_read_long(ck, "format", &fmt);
  if (!ierr && fmt != SB_CK_FORMAT) {
    H5Fclose(f);
    PetscCall(PetscFree(ck));
    SB_USER_ERROR("checkpoint %s has format %lld, this spraybed reads format %d", path, fmt,
                  SB_CK_FORMAT);
  }
  if (!ierr) ierr = sb_checkpoint_read_long(ck, "step", &ck->step);
  if (!ierr) ierr = sb_checkpoint_read_long(ck, "ranks", &ranks);
  if (ierr) {
    H5Fclose(f);
    PetscCall(PetscFree(ck));
    PetscCall(ierr);
  }
  ck->ranks = (int)ranks;
  *out = ck;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_checkpoint_open_read(const char *path, SbCheckpoint *out) {
  PetscFunctionBegin;
  PetscCall(sb_ck_open_file(path, out));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_checkpoint_open_part(SbCheckpoint ck, int r, SbCheckpoint *part) {
  char path[PETSC_MAX_PATH_LEN + 40];
  PetscFunctionBegin;
  PetscCheck(r >= 0 && r < ck->ranks, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
             "part %d of a checkpoint of %d ranks", r, ck->ranks);
  sb_ck_part_path(ck->dir, ck->step, r, path, sizeof path);
  PetscCall(sb_ck_open_file(path, part));
  snprintf((*part)->dir, sizeof(*part)->dir, "%s", ck->dir);
  PetscFunctionReturn(0);
}

int sb_checkpoint_ranks(SbCheckpoint ck) {
  return ck->ranks;
}

/* Steps of the final-named checkpoints of dir (rank 0's files), ascending; *n of them
 * (caller frees). */
static PetscErrorCode sb_ck_list(const char *dir, long long **steps, int *n) {
  int cap = 16;
  PetscFunctionBegin;
  *n = 0;
  PetscCall(PetscMalloc1(cap, steps));
  DIR *d = opendir(dir);
  SB_USER_CHECK(d, "cannot read run directory %s (%s)", dir, strerror(errno));
  struct dirent *e;
  while ((e = readdir(d))) {
    long long s;
    int len = 0;
    if (sscanf(e->d_name, "checkpoint_%lld.h5%n", &s, &len) != 1) continue;
    if (!len || e->d_name[len] || s < 0) continue; /* .tmp, parts or other suffixes */
    if (*n == cap) {
      long long *m;
      cap *= 2;
      PetscCall(PetscMalloc1(cap, &m));
      PetscCall(PetscArraycpy(m, *steps, *n));
      PetscCall(PetscFree(*steps));
      *steps = m;
    }
    (*steps)[(*n)++] = s;
  }
  closedir(d);
  for (int i = 1; i < *n; i++) /* insertion sort: a handful of files */
    for (int j = i; j > 0 && (*steps)[j - 1] > (*steps)[j]; j--) {
      long long t = (*steps)[j];
      (*steps)[j] = (*steps)[j - 1];
      (*steps)[j - 1] = t;
    }
  PetscFunctionReturn(0);
}

/* The manifest of checkpoint `step` (rank 0's file): the ranks that wrote it and the
 * digest of each part; 0 when the file is not a complete checkpoint. */
static int sb_ck_manifest(const char *dir, long long step, int *ranks, uint64_t **digest) {
  char path[PETSC_MAX_PATH_LEN + 40];
  long long nr = 0;
  *digest = NULL;
  sb_ck_part_path(dir, step, 0, path, sizeof path);
  hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return 0;
  int ok = sb_ck_complete(f) && sb_ck_peek_long(f, "ranks", &nr) && nr >= 1 && nr < (1 << 24);
  if (ok) {
    *digest = calloc((size_t)nr, sizeof **digest);
    hid_t ds = H5Dopen2(f, "manifest/digest", H5P_DEFAULT);
    ok = *digest && ds >= 0 &&
         H5Dread(ds, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, *digest) >= 0;
    if (ds >= 0) H5Dclose(ds);
  }
  H5Fclose(f);
  *ranks = (int)nr;
  if (!ok) free(*digest), *digest = NULL;
  return ok;
}

/* The digest a part file records of itself (the checksums of its datasets in the order
 * they were written). */
static int sb_ck_part_digest(const char *path, uint64_t *dg) {
  hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return 0;
  int ok = 0;
  if (H5Aexists(f, "digest") > 0) {
    hid_t a = H5Aopen(f, "digest", H5P_DEFAULT);
    ok = a >= 0 && H5Aread(a, H5T_NATIVE_UINT64, dg) >= 0;
    if (a >= 0) H5Aclose(a);
  }
  H5Fclose(f);
  return ok;
}

PetscErrorCode sb_checkpoint_open_latest(const char *dir, SbCheckpoint *ck) {
  long long *steps = NULL;
  int n = 0, rank, size;
  char why[SB_CK_MSG] = "", first_skip[SB_CK_MSG] = "";
  PetscFunctionBegin;
  sb_ck_quiet();
  *ck = NULL;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  PetscCall(sb_checkpoint_agree(PETSC_COMM_WORLD, sb_ck_list(dir, &steps, &n)));
  /* Newest first.  Rank 0 reads the manifest; the parts are verified (every dataset
   * against its checksum, the part's digest against the manifest) by rank r % size. */
  long long chosen = -1;
  for (int i = n - 1; i >= 0 && chosen < 0; i--) {
    int ranks = 0, ok;
    uint64_t *digest = NULL;
    ok = rank == 0 ? sb_ck_manifest(dir, steps[i], &ranks, &digest) : 1;
    PetscCallMPI(MPI_Bcast(&ranks, 1, MPI_INT, 0, PETSC_COMM_WORLD));
    PetscCallMPI(MPI_Bcast(&ok, 1, MPI_INT, 0, PETSC_COMM_WORLD));
    why[0] = 0;
    if (!ok) {
      /* rank 0 says why its file is not a checkpoint */
      char p0[PETSC_MAX_PATH_LEN + 40];
      sb_ck_part_path(dir, steps[i], 0, p0, sizeof p0);
      if (rank == 0 && sb_ck_verify(p0, steps[i], 0, why, sizeof why))
        snprintf(why, sizeof why, "%s has no manifest", p0);
      PetscCallMPI(MPI_Bcast(why, (int)sizeof why, MPI_CHAR, 0, PETSC_COMM_WORLD));
    } else {
      if (rank != 0) digest = calloc((size_t)ranks, sizeof *digest);
      PetscCheck(digest, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
      PetscCallMPI(MPI_Bcast(digest, ranks, MPI_UINT64_T, 0, PETSC_COMM_WORLD));
      int mine = 1;
      for (int r = rank; r < ranks && mine; r += size) {
        char pr[PETSC_MAX_PATH_LEN + 40];
        uint64_t dg;
        sb_ck_part_path(dir, steps[i], r, pr, sizeof pr);
        mine = sb_ck_verify(pr, steps[i], r, why, sizeof why);
        if (mine && (!sb_ck_part_digest(pr, &dg) || dg != digest[r])) {
          mine = 0;
          snprintf(why, sizeof why, "%s belongs to another writing of checkpoint %lld", pr,
                   steps[i]);
        }
      }
      /* the lowest rank that found a fault says which */
      int who = mine ? INT_MAX : rank, firstbad;
      PetscCallMPI(MPI_Allreduce(&who, &firstbad, 1, MPI_INT, MPI_MIN, PETSC_COMM_WORLD));
      if (firstbad != INT_MAX)
        PetscCallMPI(MPI_Bcast(why, (int)sizeof why, MPI_CHAR, firstbad, PETSC_COMM_WORLD));
      ok = firstbad == INT_MAX;
    }
    free(digest);
    if (ok)
      chosen = steps[i];
    else {
      if (!first_skip[0]) snprintf(first_skip, sizeof first_skip, "%s", why);
      if (i > 0) {
        /* out of the way (kept for a look): pruning would count it as complete */
        char p0[PETSC_MAX_PATH_LEN + 40], pd[PETSC_MAX_PATH_LEN + 50];
        sb_ck_part_path(dir, steps[i], 0, p0, sizeof p0);
        snprintf(pd, sizeof pd, "%s.damaged", p0);
        if (rank == 0) rename(p0, pd);
        sb_warn("skipping checkpoint %lld: %s; renamed to checkpoint_%lld.h5.damaged, trying "
                "the older one",
                steps[i], why, steps[i]);
      }
    }
  }
  PetscCall(PetscFree(steps));
  SB_USER_CHECK(chosen >= 0,
                "%s holds no usable checkpoint (checkpoint_<step>.h5)%s%s; it cannot be "
                "restarted, run the case again",
                dir, first_skip[0] ? ": " : "", first_skip);
  /* this rank's part when the rank count is the same, else rank 0's file (the caller
   * opens the parts it needs with sb_checkpoint_open_part) */
  char path[PETSC_MAX_PATH_LEN + 40];
  int ranks = 0;
  uint64_t *dg = NULL;
  if (rank == 0) {
    sb_ck_manifest(dir, chosen, &ranks, &dg);
    free(dg);
  }
  PetscCallMPI(MPI_Bcast(&ranks, 1, MPI_INT, 0, PETSC_COMM_WORLD));
  sb_ck_part_path(dir, chosen, ranks == size ? rank : 0, path, sizeof path);
  PetscCall(sb_checkpoint_agree(PETSC_COMM_WORLD, sb_ck_open_file(path, ck)));
  snprintf((*ck)->dir, sizeof(*ck)->dir, "%s", dir);
  PetscFunctionReturn(0);
}

static int sb_ck_fsync_path(const char *path) {
  int fd = open(path, O_RDONLY);
  int bad = fd < 0 || fsync(fd) != 0;
  if (fd >= 0) close(fd);
  return bad;
}

/* Root attributes of a file being written: the digest of its datasets, `complete`
 * (last).  Then close, fsync, rename.  Nonzero on failure. */
static int sb_ck_commit_file(SbCheckpoint ck) {
  int one = 1, bad = 0;
  hid_t sp = H5Screate(H5S_SCALAR);
  hid_t a = H5Acreate2(ck->file, "digest", H5T_NATIVE_UINT64, sp, H5P_DEFAULT, H5P_DEFAULT);
  bad |= a < 0 || H5Awrite(a, H5T_NATIVE_UINT64, &ck->digest) < 0;
  if (a >= 0) H5Aclose(a);
  a = bad ? -1 : H5Acreate2(ck->file, "complete", H5T_NATIVE_INT, sp, H5P_DEFAULT, H5P_DEFAULT);
  bad |= a < 0 || H5Awrite(a, H5T_NATIVE_INT, &one) < 0;
  if (a >= 0) H5Aclose(a);
  H5Sclose(sp);
  if (bad)
    sb_h5_lost(ck->file);
  else
    bad |= H5Fclose(ck->file) < 0;
  ck->file = -1;
  if (!bad) bad |= sb_ck_fsync_path(ck->tmp);
  if (!bad) bad |= rename(ck->tmp, ck->path) != 0;
  if (bad) unlink(ck->tmp);
  return bad;
}

PetscErrorCode sb_checkpoint_close(SbCheckpoint *pck) {
  SbCheckpoint ck = *pck;
  PetscFunctionBegin;
  if (!ck) PetscFunctionReturn(0);
  *pck = NULL;
  if (!ck->writing) {
    H5Fclose(ck->file);
    PetscCall(PetscFree(ck));
    PetscFunctionReturn(0);
  }
  /* The parts first (ranks > 0), then, once every part is on disk, rank 0's file with
   * the manifest: the checkpoint exists when rank 0's file does. */
  /* fault injection for the tests (tests/cli/restart_mpi.sh):
   * SPRAYBED_TEST_KILL_IN_CHECKPOINT=STEP:RANK kills that rank in the middle of writing
   * checkpoint STEP, its datasets written, nothing committed */
  const char *kill_at = getenv("SPRAYBED_TEST_KILL_IN_CHECKPOINT");
  long long kstep;
  int krank;
  if (kill_at && sscanf(kill_at, "%lld:%d", &kstep, &krank) == 2 && kstep == ck->step &&
      krank == ck->rank) {
    H5Fflush(ck->file, H5F_SCOPE_GLOBAL);
    raise(SIGKILL);
  }
  int bad = ck->bad;
  char msg[sizeof ck->msg];
  snprintf(msg, sizeof msg, "%s", ck->msg);
  if (ck->rank > 0 && !bad && sb_ck_commit_file(ck)) {
    bad = 1;
    snprintf(msg, sizeof msg,
             "writing checkpoint %s failed (disk full?); free space and "
             "restart from the previous checkpoint",
             ck->path);
  }
  if (bad && ck->file >= 0) {
    sb_h5_lost(ck->file);
    ck->file = -1;
    unlink(ck->tmp);
  }
  uint64_t *dg = NULL;
  if (ck->rank == 0) PetscCall(PetscCalloc1(ck->size, &dg));
  PetscCallMPI(MPI_Gather(&ck->digest, 1, MPI_UINT64_T, dg, 1, MPI_UINT64_T, 0, PETSC_COMM_WORLD));
  int who = bad ? ck->rank : INT_MAX, first;
  PetscCallMPI(MPI_Allreduce(&who, &first, 1, MPI_INT, MPI_MIN, PETSC_COMM_WORLD));
  if (first == INT_MAX && ck->rank == 0) {
    /* the manifest: each part's digest (rank 0's own as it stands before it) */
    uint64_t own = ck->digest; /* the manifest is not part of rank 0's own digest */
    PetscErrorCode e = sb_ck_write(ck, "manifest/digest", H5T_NATIVE_UINT64, (size_t)ck->size, dg);
    ck->digest = own;
    int b = e != 0;
    if (b || ck->bad) {
      sb_h5_lost(ck->file);
      ck->file = -1;
      unlink(ck->tmp);
      bad = 1;
    } else
      bad = sb_ck_commit_file(ck);
    if (bad)
      snprintf(msg, sizeof msg,
               "writing checkpoint %s failed (disk full?); free space and "
               "restart from the previous checkpoint",
               ck->path);
    if (!bad) {
      /* the rename itself on disk */
      int fd = open(ck->dir, O_RDONLY);
      if (fd >= 0) {
        fsync(fd);
        close(fd);
      }
    }
    first = bad ? 0 : INT_MAX;
  }
  PetscCallMPI(MPI_Bcast(&first, 1, MPI_INT, 0, PETSC_COMM_WORLD));
  PetscCall(PetscFree(dg));
  if (first != INT_MAX) {
    /* no checkpoint: the parts already renamed go */
    PetscCallMPI(MPI_Bcast(msg, (int)sizeof msg, MPI_CHAR, first, PETSC_COMM_WORLD));
    if (ck->rank > 0 && !bad) unlink(ck->path);
    PetscCall(PetscFree(ck));
    SB_USER_ERROR("%s", msg);
  }
  PetscCall(PetscFree(ck));
  PetscFunctionReturn(0);
}

void sb_checkpoint_abandon(SbCheckpoint *pck) {
  SbCheckpoint ck = *pck;
  if (!ck) return;
  *pck = NULL;
  sb_ck_quiet();
  if (ck->writing) {
    if (ck->file >= 0) sb_h5_lost(ck->file); /* HDF5 cannot close a file whose write failed */
    unlink(ck->tmp);
  } else
    H5Fclose(ck->file);
  PetscFree(ck);
}

/* Whether name is a file of checkpoint `step`'s (a part or a .tmp); *s its step. */
static int sb_ck_file_step(const char *name, long long *s, int *is_main) {
  int len = 0, r, l2 = 0;
  if (sscanf(name, "checkpoint_%lld%n", s, &len) != 1 || !len) return 0;
  const char *rest = name + len;
  *is_main = !strcmp(rest, ".h5");
  if (*is_main || !strcmp(rest, ".h5.tmp")) return 1;
  if (sscanf(rest, ".rank%d.h5%n", &r, &l2) == 1 && l2 && (!rest[l2] || !strcmp(rest + l2, ".tmp")))
    return 1;
  return 0;
}

PetscErrorCode sb_checkpoint_prune(const char *dir, int keep) {
  long long *steps;
  int n, rank;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  if (rank != 0) PetscFunctionReturn(0); /* one directory: rank 0 removes for all */
  PetscCall(sb_ck_list(dir, &steps, &n));
  sb_ck_quiet();
  /* newest first: keep `keep` complete ones (with their parts); the rest goes */
  int kept = 0, nk = 0;
  long long keepsteps[64];
  if (keep < 1) keep = 1;
  for (int i = n - 1; i >= 0; i--) {
    int ranks;
    uint64_t *dg;
    int ok = sb_ck_manifest(dir, steps[i], &ranks, &dg);
    free(dg);
    if (ok && kept < keep && nk < 64) {
      kept++;
      keepsteps[nk++] = steps[i];
    }
  }
  PetscCall(PetscFree(steps));
  DIR *d = opendir(dir);
  struct dirent *e;
  while (d && (e = readdir(d))) {
    long long s;
    int is_main, k;
    if (!sb_ck_file_step(e->d_name, &s, &is_main)) continue;
    for (k = 0; k < nk && keepsteps[k] != s; k++)
      ;
    if (k < nk && !strstr(e->d_name, ".tmp")) continue;
    char path[PETSC_MAX_PATH_LEN + 300];
    snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
    unlink(path);
  }
  if (d) closedir(d);
  PetscFunctionReturn(0);
}

long long sb_checkpoint_step(SbCheckpoint ck) {
  return ck->step;
}
const char *sb_checkpoint_path(SbCheckpoint ck) {
  return ck->path;
}

static PetscErrorCode sb_ck_write(SbCheckpoint ck, const char *name, hid_t type, size_t n,
                                  const void *v) {
  PetscFunctionBegin;
  PetscCheck(ck->writing, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONGSTATE,
             "checkpoint %s is open for reading", ck->path);
  /* A failed write is remembered and the rest skipped: the ranks agree when the
   * checkpoint is closed (a rank that stopped here alone would leave the others waiting). */
  if (ck->bad) PetscFunctionReturn(0);
  /* No modification times in the file: equal states give equal files (a restart test
   * compares checkpoints with cmp). */
  int bad = 0;
  char buf[512];
  snprintf(buf, sizeof buf, "%s", name);
  for (char *p = buf; !bad && (p = strchr(p, '/')); p++) {
    *p = 0;
    if (H5Lexists(ck->file, buf, H5P_DEFAULT) <= 0) {
      hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
      H5Pset_obj_track_times(gcpl, 0);
      hid_t gr = H5Gcreate2(ck->file, buf, H5P_DEFAULT, gcpl, H5P_DEFAULT);
      bad = gr < 0;
      if (gr >= 0) H5Gclose(gr);
      H5Pclose(gcpl);
    }
    *p = '/';
  }
  hsize_t dim = (hsize_t)n;
  hid_t sp = H5Screate_simple(1, &dim, NULL);
  hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_obj_track_times(dcpl, 0);
  hid_t ds = bad ? -1 : H5Dcreate2(ck->file, name, type, sp, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  bad = ds < 0;
  if (!bad && n > 0) bad = H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) < 0;
  if (!bad) {
    /* the checksum of the bytes, verified by every read */
    uint64_t sum = sb_checkpoint_checksum(v, n * H5Tget_size(type));
    hid_t ssp = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(ds, "sum", H5T_NATIVE_UINT64, ssp, H5P_DEFAULT, H5P_DEFAULT);
    bad = a < 0 || H5Awrite(a, H5T_NATIVE_UINT64, &sum) < 0;
    if (a >= 0) H5Aclose(a);
    H5Sclose(ssp);
    ck->digest = sb_ck_mix(ck->digest, sum);
  }
  if (ds >= 0) H5Dclose(ds);
  H5Pclose(dcpl);
  H5Sclose(sp);
  if (bad) {
    ck->bad = 1;
    snprintf(ck->msg, sizeof ck->msg,
             "cannot write %s into checkpoint %s (disk full?); free space and restart from the "
             "previous checkpoint",
             name, ck->tmp);
  }
  PetscFunctionReturn(0);
}

PetscBool sb_checkpoint_has(SbCheckpoint ck, const char *name) {
  /* every component of the path must exist before H5Lexists may look at the next */
  char buf[512];
  snprintf(buf, sizeof buf, "%s", name);
  for (char *p = buf; (p = strchr(p, '/')); p++) {
    *p = 0;
    if (H5Lexists(ck->file, buf, H5P_DEFAULT) <= 0) return PETSC_FALSE;
    *p = '/';
  }
  return H5Lexists(ck->file, buf, H5P_DEFAULT) > 0 ? PETSC_TRUE : PETSC_FALSE;
}

static PetscErrorCode sb_ck_open(SbCheckpoint ck, const char *name, hid_t *ds, size_t *n) {
  PetscFunctionBegin;
  SB_USER_CHECK(sb_checkpoint_has(ck, name),
                "checkpoint %s has no %s: it was written by another version or for another kind "
                "of run",
                ck->path, name);
  *ds = H5Dopen2(ck->file, name, H5P_DEFAULT);
  SB_USER_CHECK(*ds >= 0, "checkpoint %s: cannot read %s", ck->path, name);
  hid_t sp = H5Dget_space(*ds);
  hsize_t dim = 0;
  int nd = H5Sget_simple_extent_ndims(sp);
  if (nd == 1) H5Sget_simple_extent_dims(sp, &dim, NULL);
  H5Sclose(sp);
  if (nd != 1) H5Dclose(*ds);
  SB_USER_CHECK(nd == 1, "checkpoint %s: %s is not a one-dimensional array", ck->path, name);
  *n = (size_t)dim;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_checkpoint_size(SbCheckpoint ck, const char *name, size_t *n) {
  hid_t ds;
  PetscFunctionBegin;
  PetscCall(sb_ck_open(ck, name, &ds, n));
  H5Dclose(ds);
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_ck_read(SbCheckpoint ck, const char *name, hid_t type, size_t n, void *v) {
  hid_t ds;
  size_t m;
  PetscFunctionBegin;
  PetscCall(sb_ck_open(ck, name, &ds, &m));
  hid_t ft = H5Dget_type(ds);
  int same = H5Tget_class(ft) == H5Tget_class(type) && H5Tget_size(ft) == H5Tget_size(type);
  H5Tclose(ft);
  if (!same || m != n) H5Dclose(ds);
  SB_USER_CHECK(same, "checkpoint %s: %s has another type than expected (another version?)",
                ck->path, name);
  SB_USER_CHECK(m == n,
                "checkpoint %s: %s holds %zu values where this run has %zu: the checkpoint "
                "belongs to another case or was written by another version of spraybed; "
                "restart with the case and the spraybed that wrote it",
                ck->path, name, m, n);
  int bad = n > 0 && H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) < 0;
  uint64_t sum = 0;
  int has = sb_ck_sum_attr(ds, &sum);
  H5Dclose(ds);
  SB_USER_CHECK(!bad, "checkpoint %s: cannot read %s (damaged file?)", ck->path, name);
  SB_USER_CHECK(has && sum == sb_checkpoint_checksum(v, n * H5Tget_size(type)),
                "checkpoint %s is damaged: %s does not match its checksum; remove the file to "
                "restart from an older checkpoint",
                ck->path, name);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_checkpoint_write_doubles(SbCheckpoint ck, const char *name, size_t n,
                                           const double *v) {
  return sb_ck_write(ck, name, H5T_NATIVE_DOUBLE, n, v);
}
PetscErrorCode sb_checkpoint_write_int64(SbCheckpoint ck, const char *name, size_t n,
                                         const int64_t *v) {
  return sb_ck_write(ck, name, H5T_NATIVE_INT64, n, v);
}
PetscErrorCode sb_checkpoint_write_ints(SbCheckpoint ck, const char *name, size_t n, const int *v) {
  return sb_ck_write(ck, name, H5T_NATIVE_INT, n, v);
}
PetscErrorCode sb_checkpoint_write_bytes(SbCheckpoint ck, const char *name, size_t n,
                                         const void *v) {
  return sb_ck_write(ck, name, H5T_NATIVE_UCHAR, n, v);
}
PetscErrorCode sb_checkpoint_write_double(SbCheckpoint ck, const char *name, double v) {
  return sb_ck_write(ck, name, H5T_NATIVE_DOUBLE, 1, &v);
}
PetscErrorCode sb_checkpoint_write_long(SbCheckpoint ck, const char *name, long long v) {
  int64_t w = (int64_t)v;
  return sb_ck_write(ck, name, H5T_NATIVE_INT64, 1, &w);
}
PetscErrorCode sb_checkpoint_write_string(SbCheckpoint ck, const char *name, const char *s) {
  return sb_ck_write(ck, name, H5T_NATIVE_UCHAR, strlen(s) + 1, s);
}

PetscErrorCode sb_checkpoint_read_doubles(SbCheckpoint ck, const char *name, size_t n, double *v) {
  return sb_ck_read(ck, name, H5T_NATIVE_DOUBLE, n, v);
}
PetscErrorCode sb_checkpoint_read_int64(SbCheckpoint ck, const char *name, size_t n, int64_t *v) {
  return sb_ck_read(ck, name, H5T_NATIVE_INT64, n, v);
}
PetscErrorCode sb_checkpoint_read_ints(SbCheckpoint ck, const char *name, size_t n, int *v) {
  return sb_ck_read(ck, name, H5T_NATIVE_INT, n, v);
}
PetscErrorCode sb_checkpoint_read_bytes(SbCheckpoint ck, const char *name, size_t n, void *v) {
  return sb_ck_read(ck, name, H5T_NATIVE_UCHAR, n, v);
}
PetscErrorCode sb_checkpoint_read_double(SbCheckpoint ck, const char *name, double *v) {
  return sb_ck_read(ck, name, H5T_NATIVE_DOUBLE, 1, v);
}
PetscErrorCode sb_checkpoint_read_long(SbCheckpoint ck, const char *name, long long *v) {
  int64_t w;
  PetscFunctionBegin;
  PetscCall(sb_ck_read(ck, name, H5T_NATIVE_INT64, 1, &w));
  *v = (long long)w;
  PetscFunctionReturn(0);
}
PetscErrorCode sb_checkpoint_read_string(SbCheckpoint ck, const char *name, char *s, size_t cap) {
  size_t n;
  PetscFunctionBegin;
  PetscCall(sb_checkpoint_size(ck, name, &n));
  SB_USER_CHECK(n >= 1 && n <= cap, "checkpoint %s: %s is not a string of at most %zu bytes",
                ck->path, name, cap);
  PetscCall(sb_ck_read(ck, name, H5T_NATIVE_UCHAR, n, s));
  s[n - 1] = 0;
  PetscFunctionReturn(0);
}
