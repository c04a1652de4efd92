#define _XOPEN_SOURCE 700
#include "io/sb_checkpoint.h"
#include "io/sb_h5files.h"
#include "core/sb_error.h"
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <hdf5.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define SB_CK_FORMAT 1

struct SbCheckpoint_ {
  hid_t file;
  int writing;
  long long step;
  char path[PETSC_MAX_PATH_LEN], tmp[PETSC_MAX_PATH_LEN + 8];
};

static void sb_ck_quiet(void) {
  H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}

PetscErrorCode sb_checkpoint_open_write(const char *dir, long long step, SbCheckpoint *out) {
  SbCheckpoint ck;
  PetscFunctionBegin;
  sb_ck_quiet();
  PetscCall(PetscNew(&ck));
  ck->writing = 1;
  ck->step = step;
  snprintf(ck->path, sizeof ck->path, "%s/checkpoint_%lld.h5", dir, step);
  snprintf(ck->tmp, sizeof ck->tmp, "%s.tmp", ck->path);
  ck->file = H5Fcreate(ck->tmp, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (ck->file < 0) {
    PetscCall(PetscFree(ck));
    SB_USER_ERROR("cannot create checkpoint %s/checkpoint_%lld.h5.tmp; check space and "
                  "permissions of the run directory",
                  dir, step);
  }
  PetscCall(sb_checkpoint_write_long(ck, "format", SB_CK_FORMAT));
  PetscCall(sb_checkpoint_write_long(ck, "step", step));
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

PetscErrorCode sb_checkpoint_open_read(const char *path, SbCheckpoint *out) {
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
  snprintf(ck->path, sizeof ck->path, "%s", path);
  long long fmt;
  PetscErrorCode ierr = sb_checkpoint_read_long(ck, "format", &fmt);
  if (!ierr) ierr = sb_checkpoint_read_long(ck, "step", &ck->step);
  if (!ierr && fmt != SB_CK_FORMAT) {
    H5Fclose(f);
    PetscCall(PetscFree(ck));
    SB_USER_ERROR("checkpoint %s has format %lld, this spraybed reads format %d", path, fmt,
                  SB_CK_FORMAT);
  }
  if (ierr) {
    H5Fclose(f);
    PetscCall(PetscFree(ck));
    PetscCall(ierr);
  }
  *out = ck;
  PetscFunctionReturn(0);
}

/* Steps of the final-named checkpoints of dir, ascending; *n of them (caller frees). */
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
    if (e->d_name[len] || s < 0) continue; /* .tmp or other suffixes */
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

PetscErrorCode sb_checkpoint_open_latest(const char *dir, SbCheckpoint *ck) {
  long long *steps;
  int n;
  PetscFunctionBegin;
  sb_ck_quiet();
  PetscCall(sb_ck_list(dir, &steps, &n));
  *ck = NULL;
  for (int i = n - 1; i >= 0 && !*ck; i--) {
    char path[PETSC_MAX_PATH_LEN];
    snprintf(path, sizeof path, "%s/checkpoint_%lld.h5", dir, steps[i]);
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    int ok = f >= 0 && sb_ck_complete(f);
    if (f >= 0) H5Fclose(f);
    if (ok) PetscCall(sb_checkpoint_open_read(path, ck));
  }
  PetscCall(PetscFree(steps));
  SB_USER_CHECK(*ck,
                "%s holds no complete checkpoint (checkpoint_<step>.h5); it cannot be "
                "restarted, run the case again",
                dir);
  PetscFunctionReturn(0);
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
  int one = 1, bad = 0;
  hid_t sp = H5Screate(H5S_SCALAR);
  hid_t a = H5Acreate2(ck->file, "complete", H5T_NATIVE_INT, sp, H5P_DEFAULT, H5P_DEFAULT);
  bad |= a < 0 || H5Awrite(a, H5T_NATIVE_INT, &one) < 0;
  if (a >= 0) H5Aclose(a);
  H5Sclose(sp);
  bad |= H5Fclose(ck->file) < 0;
  if (!bad) {
    int fd = open(ck->tmp, O_RDONLY);
    bad |= fd < 0 || fsync(fd) != 0;
    if (fd >= 0) close(fd);
  }
  if (!bad) bad |= rename(ck->tmp, ck->path) != 0;
  if (bad) unlink(ck->tmp);
  char path[PETSC_MAX_PATH_LEN];
  snprintf(path, sizeof path, "%s", ck->path);
  PetscCall(PetscFree(ck));
  SB_USER_CHECK(!bad,
                "writing checkpoint %s failed (disk full?); free space and restart from the "
                "previous checkpoint",
                path);
  PetscFunctionReturn(0);
}

void sb_checkpoint_abandon(SbCheckpoint *pck) {
  SbCheckpoint ck = *pck;
  if (!ck) return;
  *pck = NULL;
  sb_ck_quiet();
  if (ck->writing)
    sb_h5_lost(ck->file); /* HDF5 cannot close a file whose write failed */
  else
    H5Fclose(ck->file);
  if (ck->writing) unlink(ck->tmp);
  PetscFree(ck);
}

PetscErrorCode sb_checkpoint_prune(const char *dir, int keep) {
  long long *steps;
  int n;
  PetscFunctionBegin;
  PetscCall(sb_ck_list(dir, &steps, &n));
  sb_ck_quiet();
  /* newest first: keep `keep` complete ones; incomplete or unreadable files go */
  int kept = 0;
  if (keep < 1) keep = 1;
  for (int i = n - 1; i >= 0; i--) {
    char path[PETSC_MAX_PATH_LEN];
    snprintf(path, sizeof path, "%s/checkpoint_%lld.h5", dir, steps[i]);
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    int ok = f >= 0 && sb_ck_complete(f);
    if (f >= 0) H5Fclose(f);
    if (ok && kept < keep)
      kept++;
    else
      unlink(path);
  }
  PetscCall(PetscFree(steps));
  /* .tmp files of interrupted writes */
  DIR *d = opendir(dir);
  struct dirent *e;
  while (d && (e = readdir(d))) {
    long long s;
    int len = 0;
    if (sscanf(e->d_name, "checkpoint_%lld.h5%n", &s, &len) == 1 &&
        !strcmp(e->d_name + len, ".tmp")) {
      char path[PETSC_MAX_PATH_LEN + 300];
      snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
      unlink(path);
    }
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
  if (ds >= 0) H5Dclose(ds);
  H5Pclose(dcpl);
  H5Sclose(sp);
  SB_USER_CHECK(!bad, "cannot write %s into checkpoint %s (disk full?)", name, ck->tmp);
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
                "belongs to another case",
                ck->path, name, m, n);
  int bad = n > 0 && H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) < 0;
  H5Dclose(ds);
  SB_USER_CHECK(!bad, "checkpoint %s: cannot read %s (damaged file?)", ck->path, name);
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
