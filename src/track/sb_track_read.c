#include "track/sb_track_read.h"
#include "track/sb_track_h5.h"
#include <ctype.h>
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SB_TRACK_READ_CHUNK 65536

typedef struct {
  char path[PETSC_MAX_PATH_LEN];
  hid_t file;
  long long complete, version;
  double time[2];
} SbTrackFile;

struct SbTrackRun_ {
  int n;
  SbTrackFile *f;
};

#define SB_H5R(path, call)                                                                         \
  do {                                                                                             \
    if ((call) < 0)                                                                                \
      SB_USER_ERROR("%s: damaged or truncated track file, or one of another spraybed version; "    \
                    "rerun the case or remove the file",                                           \
                    path);                                                                         \
  } while (0)

/* track_<digits>.h5 */
static int is_track_name(const char *s) {
  if (strncmp(s, "track_", 6)) return 0;
  const char *p = s + 6;
  if (!isdigit((unsigned char)*p)) return 0;
  while (isdigit((unsigned char)*p))
    p++;
  return !strcmp(p, ".h5");
}

static int cmp_names(const void *a, const void *b) {
  return strcmp(*(char *const *)a, *(char *const *)b);
}

static PetscErrorCode list_files(const char *dir, int *n, char ***names) {
  PetscFunctionBegin;
  *n = 0;
  *names = NULL;
  DIR *d = opendir(dir);
  SB_USER_CHECK(d, "%s: cannot open the run directory; give the directory 'spraybed run' wrote",
                dir);
  int cap = 0;
  struct dirent *e;
  PetscErrorCode ierr = 0;
  while ((e = readdir(d))) {
    if (!is_track_name(e->d_name)) continue;
    if (*n == cap) {
      cap = cap ? 2 * cap : 8;
      char **t = realloc(*names, sizeof *t * (size_t)cap);
      if (!t) {
        ierr = PETSC_ERR_MEM;
        break;
      }
      *names = t;
    }
    (*names)[(*n)++] = strdup(e->d_name);
  }
  closedir(d);
  PetscCheck(!ierr, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory listing %s", dir);
  if (*n) qsort(*names, (size_t)*n, sizeof **names, cmp_names);
  PetscFunctionReturn(0);
}

static PetscErrorCode open_file(SbTrackFile *f) {
  PetscFunctionBegin;
  /* no file lock: a run still writing (it flushes after every append) can be read */
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  if (fapl >= 0) H5Pset_file_locking(fapl, 0, 1);
  f->file = H5Fopen(f->path, H5F_ACC_RDONLY, fapl >= 0 ? fapl : H5P_DEFAULT);
  if (fapl >= 0) H5Pclose(fapl);
  SB_USER_CHECK(f->file >= 0,
                "%s: not a readable HDF5 file (truncated, damaged, or still being written by a "
                "run?); let the run finish, rerun the case or remove the file",
                f->path);
  char fmt[64];
  long long version;
  SB_USER_CHECK(sb_track_h5_get_string(f->file, "format", fmt, sizeof fmt) >= 0 &&
                    !strcmp(fmt, SB_TRACK_FORMAT),
                "%s: not a spraybed track file (no format attribute '%s'); remove it from the run "
                "directory",
                f->path, SB_TRACK_FORMAT);
  SB_H5R(f->path, sb_track_h5_get_int64(f->file, "version", &version));
  SB_USER_CHECK(version >= 1 && version <= SB_TRACK_VERSION,
                "%s: track file version %lld, this spraybed reads versions 1 to %d; "
                "use the spraybed that wrote it",
                f->path, version, SB_TRACK_VERSION);
  f->version = version;
  SB_H5R(f->path, sb_track_h5_get_int64(f->file, "complete", &f->complete));
  if (f->complete && H5Lexists(f->file, SB_TRACK_SUMMARY, H5P_DEFAULT) <= 0) f->complete = 0;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_track_run_close(SbTrackRun *prun) {
  PetscFunctionBegin;
  SbTrackRun run = *prun;
  if (!run) PetscFunctionReturn(0);
  for (int i = 0; i < run->n; i++)
    if (run->f[i].file >= 0) H5Fclose(run->f[i].file);
  free(run->f);
  free(run);
  *prun = NULL;
  PetscFunctionReturn(0);
}

static PetscErrorCode run_fill(SbTrackRun run, const char *rundir) {
  PetscFunctionBegin;
  int n;
  char **names;
  PetscCall(list_files(rundir, &n, &names));
  PetscErrorCode ierr = 0;
  if (!n) {
    free(names);
    SB_USER_ERROR("%s: no track files (track_*.h5); is it a directory written by 'spraybed run'?",
                  rundir);
  }
  run->f = calloc((size_t)n, sizeof *run->f);
  if (!run->f) ierr = PETSC_ERR_MEM;
  for (int i = 0; i < n; i++) {
    if (!ierr) {
      run->f[i].file = -1;
      snprintf(run->f[i].path, sizeof run->f[i].path, "%s/%s", rundir, names[i]);
      run->n = i + 1;
    }
    free(names[i]);
  }
  free(names);
  PetscCheck(!ierr, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory opening %s", rundir);
  for (int i = 0; i < run->n; i++)
    PetscCall(open_file(&run->f[i]));
  /* one run: every file names the same number of ranks, one file for each, same times */
  double time0[2];
  SB_H5R(run->f[0].path, sb_track_h5_get_doubles(run->f[0].file, "time", 2, time0));
  for (int i = 0; i < run->n; i++) {
    long long nr, rank;
    double time[2];
    SB_H5R(run->f[i].path, sb_track_h5_get_int64(run->f[i].file, "nranks", &nr));
    SB_H5R(run->f[i].path, sb_track_h5_get_int64(run->f[i].file, "rank", &rank));
    SB_H5R(run->f[i].path, sb_track_h5_get_doubles(run->f[i].file, "time", 2, time));
    run->f[i].time[0] = time[0];
    run->f[i].time[1] = time[1];
    SB_USER_CHECK(
        nr == run->n && rank == i && time[0] == time0[0] && time[1] == time0[1],
        "%s: rank %lld of %lld ranks, but the directory holds %d track files, or their run times "
        "differ; remove the files left by an earlier run",
        run->f[i].path, rank, nr, run->n);
  }
  PetscFunctionReturn(0);
}

PetscBool sb_track_run_present(const char *rundir) {
  DIR *d = opendir(rundir);
  struct dirent *e;
  PetscBool found = PETSC_FALSE;
  while (d && !found && (e = readdir(d)))
    if (is_track_name(e->d_name)) found = PETSC_TRUE;
  if (d) closedir(d);
  return found;
}

PetscErrorCode sb_track_run_open(const char *rundir, SbTrackRun *out) {
  PetscFunctionBegin;
  *out = NULL;
  sb_track_h5_quiet();
  SbTrackRun run = calloc(1, sizeof *run);
  PetscCheck(run, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  PetscErrorCode ierr = run_fill(run, rundir);
  if (ierr) {
    PetscCall(sb_track_run_close(&run));
    PetscCall(ierr);
  }
  *out = run;
  PetscFunctionReturn(0);
}

int sb_track_run_nfiles(SbTrackRun run) {
  return run->n;
}

const char *sb_track_run_file(SbTrackRun run, int i) {
  return run->f[i].path;
}

PetscBool sb_track_run_complete(SbTrackRun run) {
  for (int i = 0; i < run->n; i++)
    if (!run->f[i].complete) return PETSC_FALSE;
  return PETSC_TRUE;
}

PetscErrorCode sb_track_run_n_droplet(SbTrackRun run, double *nd) {
  PetscFunctionBegin;
  for (int i = 0; i < run->n; i++) {
    double v;
    SB_H5R(run->f[i].path, sb_track_h5_get_doubles(run->f[i].file, "n_droplet", 1, &v));
    SB_USER_CHECK(i == 0 || v == *nd,
                  "%s: n_droplet differs from that of %s; the files come from different runs",
                  run->f[i].path, run->f[0].path);
    *nd = v;
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode table_length(const SbTrackFile *f, const char *name, hsize_t *n) {
  PetscFunctionBegin;
  hid_t d = H5Dopen2(f->file, name, H5P_DEFAULT);
  SB_H5R(f->path, d);
  hid_t s = H5Dget_space(d);
  int nd = s >= 0 ? H5Sget_simple_extent_ndims(s) : -1;
  herr_t e = nd == 1 ? H5Sget_simple_extent_dims(s, n, NULL) : -1;
  if (s >= 0) H5Sclose(s);
  H5Dclose(d);
  SB_H5R(f->path, e);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_track_run_counts(SbTrackRun run, long long *impacts, long long *dryouts) {
  PetscFunctionBegin;
  *impacts = *dryouts = 0;
  for (int i = 0; i < run->n; i++) {
    hsize_t a, b;
    PetscCall(table_length(&run->f[i], SB_TRACK_IMPACTS, &a));
    PetscCall(table_length(&run->f[i], SB_TRACK_DRYOUTS, &b));
    *impacts += (long long)a;
    *dryouts += (long long)b;
  }
  PetscFunctionReturn(0);
}

static hid_t open_summary(const SbTrackFile *f, SbTrackQuantity q) {
  char name[64];
  snprintf(name, sizeof name, "%s/%s", SB_TRACK_SUMMARY, sb_track_quantity_name(q));
  if (H5Lexists(f->file, SB_TRACK_SUMMARY, H5P_DEFAULT) <= 0 ||
      H5Lexists(f->file, name, H5P_DEFAULT) <= 0)
    return -1;
  return H5Gopen2(f->file, name, H5P_DEFAULT);
}

PetscErrorCode sb_track_run_window(SbTrackRun run, SbTrackQuantity q, double w[2],
                                   PetscBool *found) {
  PetscFunctionBegin;
  *found = PETSC_FALSE;
  if (!sb_track_run_complete(run)) PetscFunctionReturn(0);
  for (int i = 0; i < run->n; i++) {
    double wi[2];
    hid_t g = open_summary(&run->f[i], q);
    SB_H5R(run->f[i].path, g);
    herr_t e = sb_track_h5_get_doubles(g, "window", 2, wi);
    H5Gclose(g);
    SB_H5R(run->f[i].path, e);
    if (i && (wi[0] != w[0] || wi[1] != w[1])) PetscFunctionReturn(0);
    w[0] = wi[0];
    w[1] = wi[1];
  }
  *found = PETSC_TRUE;
  PetscFunctionReturn(0);
}

static void moments_from(const double v[6], SbMoments *m) {
  m->n = v[0];
  m->mean = v[1];
  m->m2 = v[2];
  m->m3 = v[3];
  m->min = v[4];
  m->max = v[5];
}

static PetscErrorCode read_hist(const SbTrackFile *f, hid_t g, SbHistogram *h, int first) {
  PetscFunctionBegin;
  hid_t d = H5Dopen2(g, "hist", H5P_DEFAULT);
  SB_H5R(f->path, d);
  double range[2] = {0, 0}, outside[2] = {0, 0};
  hsize_t nb = 0;
  hid_t s = H5Dget_space(d);
  herr_t e =
      s < 0 || H5Sget_simple_extent_ndims(s) != 1 ? -1 : H5Sget_simple_extent_dims(s, &nb, NULL);
  if (s >= 0) H5Sclose(s);
  if (e >= 0) e = sb_track_h5_get_doubles(d, "range", 2, range);
  if (e >= 0) e = sb_track_h5_get_doubles(d, "outside", 2, outside);
  SbHistogram t = {0};
  if (e >= 0 && (nb < 1 || nb > 100000000 || sb_histogram_init(&t, (int)nb, range[0], range[1])))
    e = -1;
  if (e >= 0) e = H5Dread(d, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, t.count);
  H5Dclose(d);
  if (e < 0) sb_histogram_free(&t);
  SB_H5R(f->path, e);
  t.underflow = (uint64_t)outside[0];
  t.overflow = (uint64_t)outside[1];
  if (first)
    *h = t;
  else {
    int bad = sb_histogram_merge(h, &t);
    sb_histogram_free(&t);
    SB_USER_CHECK(!bad,
                  "%s: summary histogram bins differ from %s; the files come from different runs",
                  f->path, "the first file");
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode summary_file(const SbTrackFile *f, SbTrackQuantity q, SbMoments *mw,
                                   SbMoments *ma, SbHistogram *hist, int first) {
  PetscFunctionBegin;
  hid_t g = open_summary(f, q);
  SB_H5R(f->path, g);
  double v[6], u[6];
  herr_t e = sb_track_h5_get_doubles(g, "moments", 6, v);
  if (e >= 0) e = sb_track_h5_get_doubles(g, "moments_all", 6, u);
  PetscErrorCode ierr = 0;
  if (e >= 0 && hist) ierr = read_hist(f, g, hist, first);
  H5Gclose(g);
  PetscCall(ierr);
  SB_H5R(f->path, e);
  SbMoments m;
  moments_from(v, &m);
  sb_moments_merge(mw, &m);
  moments_from(u, &m);
  sb_moments_merge(ma, &m);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_track_run_summary(SbTrackRun run, SbTrackQuantity q, SbMoments *win,
                                    SbMoments *all, SbHistogram *hist, PetscBool *found) {
  PetscFunctionBegin;
  *found = PETSC_FALSE;
  if (hist) memset(hist, 0, sizeof *hist);
  if (!sb_track_run_complete(run)) PetscFunctionReturn(0);
  SbMoments mw, ma;
  sb_moments_init(&mw);
  sb_moments_init(&ma);
  PetscErrorCode ierr = 0;
  for (int i = 0; i < run->n && !ierr; i++)
    ierr = summary_file(&run->f[i], q, &mw, &ma, hist, i == 0);
  if (ierr) {
    if (hist) sb_histogram_free(hist);
    PetscCall(ierr);
  }
  if (win) *win = mw;
  if (all) *all = ma;
  *found = PETSC_TRUE;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_track_run_films(SbTrackRun run, long long *wettings, long long *open_films,
                                  PetscBool *found) {
  PetscFunctionBegin;
  *wettings = *open_films = 0;
  *found = sb_track_run_complete(run);
  if (!*found) PetscFunctionReturn(0);
  for (int i = 0; i < run->n; i++) {
    long long a, b;
    SB_H5R(run->f[i].path, sb_track_h5_get_int64(run->f[i].file, "wettings", &a));
    SB_H5R(run->f[i].path, sb_track_h5_get_int64(run->f[i].file, "open_films", &b));
    *wettings += a;
    *open_films += b;
  }
  PetscFunctionReturn(0);
}

/* Reads table `name` of every file in chunks: version-2 files as packed records (no
 * conversion), unpacked by `unpack` into records of `size` bytes; version-1 files through
 * HDF5's conversion to the memory type `mtype1` of the same records. */
static PetscErrorCode read_table(SbTrackRun run, const char *name, size_t size, hid_t mtype1,
                                 hid_t rtype2, size_t rsize2,
                                 void (*unpack)(const unsigned char *, void *),
                                 PetscErrorCode (*fn)(void *, const void *, size_t), void *ctx) {
  PetscFunctionBegin;
  char *buf = malloc(size * SB_TRACK_READ_CHUNK);
  unsigned char *raw = malloc(rsize2 * SB_TRACK_READ_CHUNK);
  if (!buf || !raw) {
    free(buf);
    free(raw);
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory reading the track files");
  }
  PetscErrorCode ierr = 0;
  for (int i = 0; i < run->n && !ierr; i++) {
    const SbTrackFile *f = &run->f[i];
    int v2 = f->version >= 2;
    hsize_t n = 0;
    ierr = table_length(f, name, &n);
    if (ierr) break;
    hid_t d = H5Dopen2(f->file, name, H5P_DEFAULT);
    hid_t fspace = d >= 0 ? H5Dget_space(d) : -1;
    int bad = fspace < 0;
    if (!bad && v2) { /* the packed layout this spraybed writes, and nothing else */
      hid_t ft = H5Dget_type(d);
      bad = ft < 0 || H5Tequal(ft, rtype2) <= 0;
      if (ft >= 0) H5Tclose(ft);
    }
    /* the rows' checksum (complete version-2 files that carry one: a file still being
     * written may hold rows its sum does not count yet) */
    long long want = 0;
    int check = v2 && f->complete && d >= 0 && H5Aexists(d, "sum") > 0 &&
                sb_track_h5_get_int64(d, "sum", &want) >= 0;
    uint64_t sum = 0;
    for (hsize_t start = 0; start < n && !bad && !ierr; start += SB_TRACK_READ_CHUNK) {
      hsize_t count = PetscMin((hsize_t)SB_TRACK_READ_CHUNK, n - start);
      hid_t mspace = H5Screate_simple(1, &count, NULL);
      bad =
          mspace < 0 ||
          H5Sselect_hyperslab(fspace, H5S_SELECT_SET, &start, NULL, &count, NULL) < 0 ||
          H5Dread(d, v2 ? rtype2 : mtype1, mspace, fspace, H5P_DEFAULT, v2 ? (void *)raw : buf) < 0;
      if (mspace >= 0) H5Sclose(mspace);
      if (!bad && check) sum += sb_track_h5_rows_sum(raw, rsize2, start, (size_t)count);
      if (!bad && v2)
        for (hsize_t k = 0; k < count; k++)
          unpack(raw + k * rsize2, buf + k * size);
      if (!bad) ierr = fn(ctx, buf, (size_t)count);
    }
    if (fspace >= 0) H5Sclose(fspace);
    if (d >= 0) H5Dclose(d);
    if (!bad && !ierr && check && sum != (uint64_t)want) {
      free(buf);
      free(raw);
      SB_USER_ERROR("%s: table '%s' does not match its checksum: the track file is damaged; "
                    "rerun the case or remove the file",
                    f->path, name);
    }
    if (bad && !ierr) {
      free(buf);
      free(raw);
      SB_USER_ERROR(
          "%s: damaged or truncated track file (reading table '%s' failed); rerun the case or "
          "remove the file",
          f->path, name);
    }
  }
  free(buf);
  free(raw);
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

static void unpack_impact(const unsigned char *r, void *e) {
  sb_track_h5_unpack_impact(r, e);
}

static void unpack_dryout(const unsigned char *r, void *e) {
  sb_track_h5_unpack_dryout(r, e);
}

PetscErrorCode sb_track_run_impacts(SbTrackRun run, SbImpactFn fn, void *ctx) {
  PetscFunctionBegin;
  hid_t t1 = sb_track_h5_impact_type_v1(), t2 = sb_track_h5_impact_record_type();
  PetscErrorCode ierr = t1 < 0 || t2 < 0 ? PETSC_ERR_LIB : 0;
  if (!ierr)
    ierr = read_table(run, SB_TRACK_IMPACTS, sizeof(SbImpact), t1, t2, SB_TRACK_IMPACT_BYTES,
                      unpack_impact, (PetscErrorCode(*)(void *, const void *, size_t))fn, ctx);
  if (t1 >= 0) H5Tclose(t1);
  if (t2 >= 0) H5Tclose(t2);
  PetscCheck(ierr != PETSC_ERR_LIB, PETSC_COMM_SELF, PETSC_ERR_LIB,
             "cannot build the HDF5 impact types");
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_track_run_dryouts(SbTrackRun run, SbDryoutFn fn, void *ctx) {
  PetscFunctionBegin;
  hid_t t1 = sb_track_h5_dryout_type_v1(), t2 = sb_track_h5_dryout_record_type();
  PetscErrorCode ierr = t1 < 0 || t2 < 0 ? PETSC_ERR_LIB : 0;
  if (!ierr)
    ierr = read_table(run, SB_TRACK_DRYOUTS, sizeof(SbDryout), t1, t2, SB_TRACK_DRYOUT_BYTES,
                      unpack_dryout, (PetscErrorCode(*)(void *, const void *, size_t))fn, ctx);
  if (t1 >= 0) H5Tclose(t1);
  if (t2 >= 0) H5Tclose(t2);
  PetscCheck(ierr != PETSC_ERR_LIB, PETSC_COMM_SELF, PETSC_ERR_LIB,
             "cannot build the HDF5 dry-out types");
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

static void unpack_open(const unsigned char *r, void *f) {
  sb_track_h5_unpack_open(r, f);
}

PetscErrorCode sb_track_run_open_films(SbTrackRun run, SbOpenFilmFn fn, void *ctx,
                                       PetscBool *found) {
  PetscFunctionBegin;
  *found = PETSC_FALSE;
  for (int i = 0; i < run->n; i++) {
    const SbTrackFile *f = &run->f[i];
    if (!f->complete || f->version < 2 || H5Lexists(f->file, SB_TRACK_OPEN, H5P_DEFAULT) <= 0)
      PetscFunctionReturn(0);
  }
  hid_t t2 = sb_track_h5_open_record_type();
  PetscCheck(t2 >= 0, PETSC_COMM_SELF, PETSC_ERR_LIB, "cannot build the HDF5 open-film type");
  /* every file is of version 2: the version-1 memory type is never used */
  PetscErrorCode ierr =
      read_table(run, SB_TRACK_OPEN, sizeof(SbOpenFilm), t2, t2, SB_TRACK_OPEN_BYTES, unpack_open,
                 (PetscErrorCode(*)(void *, const void *, size_t))fn, ctx);
  H5Tclose(t2);
  PetscCall(ierr);
  *found = PETSC_TRUE;
  PetscFunctionReturn(0);
}

/* ---- what the files hold ---------------------------------------------------------- */

/* The attributes `recorded` and `stride` of a table (version 1: everything, stride 1). */
static PetscErrorCode table_recorded(const SbTrackFile *f, const char *name, double rec[2],
                                     long long *stride) {
  PetscFunctionBegin;
  rec[0] = f->time[0];
  rec[1] = f->time[1];
  if (stride) *stride = 1;
  if (f->version < 2) PetscFunctionReturn(0);
  hid_t d = H5Dopen2(f->file, name, H5P_DEFAULT);
  SB_H5R(f->path, d);
  herr_t e = sb_track_h5_get_doubles(d, "recorded", 2, rec);
  if (e >= 0 && stride) e = sb_track_h5_get_int64(d, "stride", stride);
  H5Dclose(d);
  SB_H5R(f->path, e);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_track_run_recording(SbTrackRun run, SbTrackRecording *r) {
  PetscFunctionBegin;
  memset(r, 0, sizeof *r);
  for (int i = 0; i < run->n; i++) {
    double a[2], b[2];
    long long k;
    PetscCall(table_recorded(&run->f[i], SB_TRACK_IMPACTS, a, &k));
    PetscCall(table_recorded(&run->f[i], SB_TRACK_DRYOUTS, b, NULL));
    SB_USER_CHECK(i == 0 || (a[0] == r->impacts[0] && a[1] == r->impacts[1] &&
                             b[0] == r->dryouts[0] && b[1] == r->dryouts[1] && k == r->stride),
                  "%s: records other times or another stride than %s; the files come from "
                  "different runs",
                  run->f[i].path, run->f[0].path);
    r->impacts[0] = a[0], r->impacts[1] = a[1], r->dryouts[0] = b[0], r->dryouts[1] = b[1];
    r->stride = k;
  }
  const SbTrackFile *f = &run->f[0];
  r->all = r->stride == 1 && r->impacts[0] <= f->time[0] && r->dryouts[0] <= f->time[0];
  PetscFunctionReturn(0);
}

PetscErrorCode sb_track_run_totals(SbTrackRun run, SbTrackTotals *t, PetscBool *found) {
  PetscFunctionBegin;
  memset(t, 0, sizeof *t);
  *found = PETSC_FALSE;
  if (!sb_track_run_complete(run)) PetscFunctionReturn(0);
  for (int i = 0; i < run->n; i++)
    if (run->f[i].version < 2) PetscFunctionReturn(0);
  for (int i = 0; i < run->n; i++) {
    const SbTrackFile *f = &run->f[i];
    long long ni, nd, w, wr;
    double v[4];
    hid_t di = H5Dopen2(f->file, SB_TRACK_IMPACTS, H5P_DEFAULT);
    hid_t dd = H5Dopen2(f->file, SB_TRACK_DRYOUTS, H5P_DEFAULT);
    herr_t e = di < 0 || dd < 0 ? -1 : 0;
    if (e >= 0) e = sb_track_h5_get_int64(di, "events", &ni);
    if (e >= 0) e = sb_track_h5_get_int64(dd, "events", &nd);
    if (e >= 0) e = sb_track_h5_get_int64(di, "wettings_recorded", &wr);
    if (e >= 0) e = sb_track_h5_get_doubles(di, "water", 1, &v[0]);
    if (e >= 0) e = sb_track_h5_get_doubles(di, "solids", 1, &v[1]);
    if (e >= 0) e = sb_track_h5_get_doubles(di, "water_recorded", 1, &v[2]);
    if (e >= 0) e = sb_track_h5_get_doubles(di, "solids_recorded", 1, &v[3]);
    if (e >= 0) e = sb_track_h5_get_int64(f->file, "wettings", &w);
    if (di >= 0) H5Dclose(di);
    if (dd >= 0) H5Dclose(dd);
    SB_H5R(f->path, e);
    t->impacts += ni;
    t->dryouts += nd;
    t->wettings += w;
    t->wettings_recorded += wr;
    t->water += v[0];
    t->solids += v[1];
    t->water_recorded += v[2];
    t->solids_recorded += v[3];
  }
  *found = PETSC_TRUE;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_track_run_check_window(SbTrackRun run, SbTrackQuantity q, const double w[2]) {
  PetscFunctionBegin;
  SbTrackRecording r;
  PetscCall(sb_track_run_recording(run, &r));
  const double *rec = q == SB_TRACK_T_EVAP ? r.dryouts : r.impacts;
  double t0 = PetscMax(w[0], run->f[0].time[0]); /* no event before the run's start */
  SB_USER_CHECK(t0 >= rec[0] || t0 > run->f[0].time[1] || w[1] < run->f[0].time[0],
                "%s: the window [%g, %g] s of %s reaches before %g s, the first %s the files "
                "hold (track.record = windows writes the sampling windows only); ask for a "
                "window inside [%g, %g] s, or rerun with track.record = all",
                sb_track_run_file(run, 0), w[0], w[1], sb_track_quantity_name(q), rec[0],
                q == SB_TRACK_T_EVAP ? "dry-out" : "impact", rec[0], rec[1]);
  PetscFunctionReturn(0);
}
