#include "track/sb_tracker.h"
#include "track/sb_moments.h"
#include "track/sb_track_h5.h"
#include "io/sb_checkpoint.h"
#include "io/sb_h5files.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct {
  const char *name;
  hid_t dset, mtype;
  size_t size, nbuf, cap;
  char *buf;
  hsize_t nfile;
  uint64_t sum; /* of the rows in the file (attribute "sum", sb_track_h5_rows_sum) */
  int nosum;    /* resumed from a checkpoint that did not keep the sum: none written */
} SbTable;

/* What is written, and the totals of every event (kept into the checkpoint). */
typedef struct {
  double imp0, dry0; /* s: impacts with t >= imp0, dry-outs with t_dry >= dry0 are written */
  double stride;     /* every stride-th impact from imp0 on */
  double t_end;      /* s */
  double water[2], solids[2];         /* every impact's, kg (Neumaier: value, compensation) */
  double water_rec[2], solids_rec[2]; /* the written impacts', from their stored values */
  long long impacts, dryouts;         /* every event */
  long long in_range;                 /* impacts with t >= imp0 (the stride's phase) */
  long long wettings_rec;             /* written impacts flagged wetting */
} SbTrackRecord;

struct SbTracker_ {
  char path[PETSC_MAX_PATH_LEN];
  hid_t file;
  SbTable imp, dry;
  double window[SB_TRACK_NQ][2];
  SbMomentsStream win[SB_TRACK_NQ], all[SB_TRACK_NQ];
  SbHistogram hist[SB_TRACK_NQ];
  long long wettings, open_films; /* open_films: the rows of open[] */
  unsigned char *open;            /* packed open-film records (sb_tracker_open_film) */
  size_t capopen;
  int deflate;
  double n_droplet;
  SbTrackRecord rec;
};

static const char *const quantity_name[SB_TRACK_NQ] = {"t_evap", "x_s_imp", "v_imp"};
static const char *const quantity_unit[SB_TRACK_NQ] = {"s", "1", "m/s"};

const char *sb_track_quantity_name(SbTrackQuantity q) {
  return q >= 0 && q < SB_TRACK_NQ ? quantity_name[q] : "?";
}

const char *sb_track_quantity_unit(SbTrackQuantity q) {
  return q >= 0 && q < SB_TRACK_NQ ? quantity_unit[q] : "?";
}

#define SB_H5W(tr, call)                                                                           \
  do {                                                                                             \
    if ((call) < 0) {                                                                              \
      sb_h5_lost((tr)->file);                                                                      \
      SETERRQ(PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE,                                               \
              "cannot write the track file %s (disk full?); free space and restart from the "      \
              "last checkpoint",                                                                   \
              (tr)->path);                                                                         \
    }                                                                                              \
  } while (0)

/* A table's description and its empty buffer of cap records. */
static PetscErrorCode table_init(SbTable *tb, const char *name, hid_t mtype, size_t size,
                                 size_t cap) {
  PetscFunctionBegin;
  tb->name = name;
  tb->mtype = mtype;
  tb->size = size;
  tb->cap = cap;
  tb->buf = malloc(size * cap);
  PetscCheck(tb->buf, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory for the track buffers");
  PetscFunctionReturn(0);
}

static PetscErrorCode table_create(SbTracker tr, SbTable *tb, const char *name, hid_t mtype,
                                   size_t size, size_t cap, int deflate) {
  PetscFunctionBegin;
  PetscCall(table_init(tb, name, mtype, size, cap));
  hsize_t zero = 0, unlimited = H5S_UNLIMITED, chunk = cap;
  hid_t space = H5Screate_simple(1, &zero, &unlimited);
  hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  hid_t ftype = H5Tcopy(mtype); /* the file keeps the packed layout: no conversion on write */
  herr_t e = (space < 0 || dcpl < 0 || ftype < 0) ? -1 : H5Pset_chunk(dcpl, 1, &chunk);
  if (e >= 0 && deflate > 0) {
    e = H5Pset_shuffle(dcpl);
    if (e >= 0) e = H5Pset_deflate(dcpl, (unsigned)deflate);
  }
  if (e >= 0) {
    tb->dset = H5Dcreate2(tr->file, name, ftype, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    e = tb->dset < 0 ? -1 : 0;
  }
  if (ftype >= 0) H5Tclose(ftype);
  if (dcpl >= 0) H5Pclose(dcpl);
  if (space >= 0) H5Sclose(space);
  SB_H5W(tr, e);
  PetscFunctionReturn(0);
}

/* The attributes a table carries from its creation on: its columns' units and what it
 * holds (the range of times written, the stride). */
static herr_t table_describe(SbTracker tr, SbTable *tb) {
  const char *const *names, *const *units;
  int imp = tb == &tr->imp;
  int n =
      imp ? sb_track_h5_impact_columns(&names, &units) : sb_track_h5_dryout_columns(&names, &units);
  herr_t e = sb_track_h5_put_strings(tb->dset, "units", n, units);
  double rec[2] = {imp ? tr->rec.imp0 : tr->rec.dry0, tr->rec.t_end};
  if (e >= 0) e = sb_track_h5_put_doubles(tb->dset, "recorded", 2, rec);
  if (e >= 0 && imp) e = sb_track_h5_put_int64(tb->dset, "stride", (long long)tr->rec.stride);
  if (e >= 0 && !tb->nosum) e = sb_track_h5_put_int64(tb->dset, "sum", (long long)tb->sum);
  if (e >= 0 && tb->nosum && H5Aexists(tb->dset, "sum") > 0) e = H5Adelete(tb->dset, "sum");
  return e;
}

static PetscErrorCode table_flush(SbTracker tr, SbTable *tb) {
  PetscFunctionBegin;
  if (!tb->nbuf) PetscFunctionReturn(0);
  hsize_t start = tb->nfile, count = tb->nbuf, n = tb->nfile + tb->nbuf;
  SB_H5W(tr, H5Dset_extent(tb->dset, &n));
  hid_t fspace = H5Dget_space(tb->dset);
  hid_t mspace = H5Screate_simple(1, &count, NULL);
  herr_t e = (fspace < 0 || mspace < 0)
                 ? -1
                 : H5Sselect_hyperslab(fspace, H5S_SELECT_SET, &start, NULL, &count, NULL);
  if (e >= 0) e = H5Dwrite(tb->dset, tb->mtype, mspace, fspace, H5P_DEFAULT, tb->buf);
  if (mspace >= 0) H5Sclose(mspace);
  if (fspace >= 0) H5Sclose(fspace);
  SB_H5W(tr, e);
  tb->sum += sb_track_h5_rows_sum((const unsigned char *)tb->buf, tb->size, tb->nfile, tb->nbuf);
  if (!tb->nosum) SB_H5W(tr, sb_track_h5_put_int64(tb->dset, "sum", (long long)tb->sum));
  tb->nfile = n;
  tb->nbuf = 0;
  /* the file on disk stays readable up to this append if the run dies */
  SB_H5W(tr, H5Fflush(tr->file, H5F_SCOPE_LOCAL));
  PetscFunctionReturn(0);
}

static void table_close(SbTable *tb) {
  if (tb->dset >= 0) H5Dclose(tb->dset);
  if (tb->mtype >= 0) H5Tclose(tb->mtype);
  free(tb->buf);
  tb->buf = NULL;
  tb->dset = tb->mtype = -1;
}

static void tracker_free(SbTracker tr) {
  table_close(&tr->imp);
  table_close(&tr->dry);
  for (int q = 0; q < SB_TRACK_NQ; q++)
    sb_histogram_free(&tr->hist[q]);
  free(tr->open);
  if (tr->file >= 0) H5Fclose(tr->file);
  free(tr);
}

/* The sampling windows of the setup, and what is written. */
static void tracker_windows(SbTracker tr, const SbTrackerSetup *s) {
  const SbTrackOptions *o = s->options;
  double w[SB_TRACK_NQ] = {o->t_evap_window, o->impact_window, o->impact_window};
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    tr->window[q][0] = w[q] > 0 ? PetscMax(s->t_start, s->t_end - w[q]) : s->t_start;
    tr->window[q][1] = s->t_end;
  }
  tr->n_droplet = s->n_droplet;
  tr->rec.imp0 = o->record_windows ? tr->window[SB_TRACK_X_S_IMP][0] : s->t_start;
  tr->rec.dry0 = o->record_windows ? tr->window[SB_TRACK_T_EVAP][0] : s->t_start;
  tr->rec.stride = o->impact_stride > 1 ? (double)o->impact_stride : 1;
  tr->rec.t_end = s->t_end;
}

static PetscErrorCode tracker_open(SbTracker tr, const SbTrackerSetup *s) {
  PetscFunctionBegin;
  const SbTrackOptions *o = s->options;
  SB_USER_CHECK(s->t_end >= s->t_start, "track: the run ends before it starts; fix time.end");
  double top[SB_TRACK_NQ] = {o->hist_t_evap_max, 1, o->hist_v_imp_max};
  tracker_windows(tr, s);
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    sb_moments_stream_init(&tr->win[q]);
    sb_moments_stream_init(&tr->all[q]);
    PetscCheck(!sb_histogram_init(&tr->hist[q], (int)o->hist_bins, 0, top[q]), PETSC_COMM_SELF,
               PETSC_ERR_MEM, "cannot allocate the track histograms");
  }
  sb_track_h5_quiet();
  tr->file = H5Fcreate(tr->path, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  SB_USER_CHECK(tr->file >= 0,
                "%s: cannot create the track file; check that the run directory exists "
                "and is writable",
                tr->path);
  SB_H5W(tr, sb_track_h5_put_string(tr->file, "format", SB_TRACK_FORMAT));
  SB_H5W(tr, sb_track_h5_put_int64(tr->file, "version", SB_TRACK_VERSION));
  SB_H5W(tr, sb_track_h5_put_int64(tr->file, "rank", s->rank));
  SB_H5W(tr, sb_track_h5_put_int64(tr->file, "nranks", s->nranks > 0 ? s->nranks : 1));
  SB_H5W(tr, sb_track_h5_put_int64(tr->file, "complete", 0));
  SB_H5W(tr, sb_track_h5_put_doubles(tr->file, "time", 2, (double[]){s->t_start, s->t_end}));
  SB_H5W(tr, sb_track_h5_put_doubles(tr->file, "n_droplet", 1, &s->n_droplet));
  SB_H5W(tr, sb_track_h5_put_doubles(tr->file, "dry_threshold", 1, &s->threshold));
  SB_H5W(tr, sb_track_h5_put_doubles(tr->file, "dry_threshold_fraction", 1, &o->dry_threshold));
  hid_t it = sb_track_h5_impact_record_type(), dt = sb_track_h5_dryout_record_type();
  SB_H5W(tr, it);
  if (dt < 0) H5Tclose(it);
  SB_H5W(tr, dt);
  tr->imp.mtype = it;
  tr->dry.mtype = dt;
  int deflate = (int)PetscMax(0, PetscMin(9, o->deflate));
  tr->deflate = deflate;
  PetscCall(table_create(tr, &tr->imp, SB_TRACK_IMPACTS, it, SB_TRACK_IMPACT_BYTES,
                         (size_t)o->buffer, deflate));
  PetscCall(table_create(tr, &tr->dry, SB_TRACK_DRYOUTS, dt, SB_TRACK_DRYOUT_BYTES,
                         (size_t)o->buffer, deflate));
  SB_H5W(tr, table_describe(tr, &tr->imp));
  SB_H5W(tr, table_describe(tr, &tr->dry));
  SB_H5W(tr, H5Fflush(tr->file, H5F_SCOPE_LOCAL));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_tracker_create(const SbTrackerSetup *s, SbTracker *out) {
  PetscFunctionBegin;
  *out = NULL;
  SbTracker tr = calloc(1, sizeof *tr);
  PetscCheck(tr, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory for the tracker");
  tr->file = tr->imp.dset = tr->imp.mtype = tr->dry.dset = tr->dry.mtype = -1;
  snprintf(tr->path, sizeof tr->path, "%s/track_%04d.h5", s->rundir, s->rank);
  PetscErrorCode ierr = tracker_open(tr, s);
  if (ierr) {
    tracker_free(tr);
    PetscCall(ierr);
  }
  *out = tr;
  PetscFunctionReturn(0);
}

static inline void sample(SbTracker tr, SbTrackQuantity q, double t, double x) {
  sb_moments_stream_add(&tr->all[q], x);
  if (t >= tr->window[q][0] && t <= tr->window[q][1]) {
    sb_moments_stream_add(&tr->win[q], x);
    sb_histogram_add(&tr->hist[q], x);
  }
}

PetscErrorCode sb_tracker_impact(SbTracker tr, const SbImpact *e) {
  PetscFunctionBegin;
  PetscCheck(isfinite(e->t) && isfinite(e->x_s) && isfinite(e->v) && isfinite(e->mass),
             PETSC_COMM_SELF, PETSC_ERR_FP,
             "impact on particle %lld: a non-finite time, x_s, v or mass", (long long)e->particle);
  PetscCheck(e->particle >= 0 && e->particle <= (int64_t)UINT32_MAX, PETSC_COMM_SELF, PETSC_ERR_SUP,
             "impact on particle %lld: ids beyond 2^32 do not fit the track files",
             (long long)e->particle);
  SbTrackRecord *r = &tr->rec;
  double m = tr->n_droplet * e->mass;
  sb_moments_neumaier(r->water, m * (1 - e->x_s));
  sb_moments_neumaier(r->solids, m * e->x_s);
  r->impacts++;
  if (e->wetting) tr->wettings++;
  sample(tr, SB_TRACK_X_S_IMP, e->t, e->x_s);
  sample(tr, SB_TRACK_V_IMP, e->t, e->v);
  if (!(e->t >= r->imp0)) PetscFunctionReturn(0);
  long long phase = r->in_range++ % (long long)r->stride;
  if (phase) PetscFunctionReturn(0);
  double ms = tr->n_droplet * sb_track_h5_f32(e->mass);
  sb_moments_neumaier(r->water_rec, ms * (1 - e->x_s)); /* as a reader sums the record */
  sb_moments_neumaier(r->solids_rec, ms * e->x_s);
  if (e->wetting) r->wettings_rec++;
  sb_track_h5_pack_impact(e, (unsigned char *)tr->imp.buf + tr->imp.nbuf * tr->imp.size);
  tr->imp.nbuf++;
  if (tr->imp.nbuf == tr->imp.cap) PetscCall(table_flush(tr, &tr->imp));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_tracker_dryout(SbTracker tr, const SbDryout *e) {
  PetscFunctionBegin;
  PetscCheck(isfinite(e->t_dry) && isfinite(e->t_evap), PETSC_COMM_SELF, PETSC_ERR_FP,
             "dry-out of particle %lld: a non-finite t_dry or t_evap", (long long)e->particle);
  PetscCheck(e->particle >= 0 && e->particle <= (int64_t)UINT32_MAX && e->impacts >= 0 &&
                 e->impacts <= (int64_t)UINT32_MAX,
             PETSC_COMM_SELF, PETSC_ERR_SUP,
             "dry-out of particle %lld: an id or impact count beyond 2^32", (long long)e->particle);
  tr->rec.dryouts++;
  sample(tr, SB_TRACK_T_EVAP, e->t_dry, e->t_evap);
  if (!(e->t_dry >= tr->rec.dry0)) PetscFunctionReturn(0);
  sb_track_h5_pack_dryout(e, (unsigned char *)tr->dry.buf + tr->dry.nbuf * tr->dry.size);
  tr->dry.nbuf++;
  if (tr->dry.nbuf == tr->dry.cap) PetscCall(table_flush(tr, &tr->dry));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_tracker_open_film(SbTracker tr, const SbOpenFilm *f) {
  PetscFunctionBegin;
  PetscCheck(isfinite(f->t_wet) && isfinite(f->water), PETSC_COMM_SELF, PETSC_ERR_FP,
             "open film of particle %lld: a non-finite t_wet or water", (long long)f->particle);
  PetscCheck(f->particle >= 0 && f->particle <= (int64_t)UINT32_MAX && f->impacts >= 0 &&
                 f->impacts <= (int64_t)UINT32_MAX,
             PETSC_COMM_SELF, PETSC_ERR_SUP,
             "open film of particle %lld: an id or impact count beyond 2^32",
             (long long)f->particle);
  size_t n = (size_t)tr->open_films;
  if (n == tr->capopen) {
    size_t cap = n ? 2 * n : 1024;
    unsigned char *t = realloc(tr->open, cap * SB_TRACK_OPEN_BYTES);
    PetscCheck(t, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory for %zu open films", cap);
    tr->open = t;
    tr->capopen = cap;
  }
  sb_track_h5_pack_open(f, tr->open + n * SB_TRACK_OPEN_BYTES);
  tr->open_films++;
  PetscFunctionReturn(0);
}

/* The table of the films open at the end (one write; a checkpoint holds none). */
static PetscErrorCode write_open_films(SbTracker tr) {
  PetscFunctionBegin;
  hsize_t n = (hsize_t)tr->open_films, chunk = n < 1 ? 1 : n > 4096 ? 4096 : n;
  hid_t rt = sb_track_h5_open_record_type();
  hid_t space = H5Screate_simple(1, &n, NULL);
  hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  herr_t e = (rt < 0 || space < 0 || dcpl < 0) ? -1 : H5Pset_chunk(dcpl, 1, &chunk);
  if (e >= 0 && tr->deflate > 0) {
    e = H5Pset_shuffle(dcpl);
    if (e >= 0) e = H5Pset_deflate(dcpl, (unsigned)tr->deflate);
  }
  hid_t d =
      e >= 0 ? H5Dcreate2(tr->file, SB_TRACK_OPEN, rt, space, H5P_DEFAULT, dcpl, H5P_DEFAULT) : -1;
  e = d < 0 ? -1 : 0;
  if (e >= 0 && n) e = H5Dwrite(d, rt, H5S_ALL, H5S_ALL, H5P_DEFAULT, tr->open);
  const char *const *names, *const *units;
  int nc = sb_track_h5_open_columns(&names, &units);
  if (e >= 0) e = sb_track_h5_put_strings(d, "units", nc, units);
  if (d >= 0) H5Dclose(d);
  if (dcpl >= 0) H5Pclose(dcpl);
  if (space >= 0) H5Sclose(space);
  if (rt >= 0) H5Tclose(rt);
  SB_H5W(tr, e);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_tracker_flush(SbTracker tr) {
  PetscFunctionBegin;
  PetscCall(table_flush(tr, &tr->imp));
  PetscCall(table_flush(tr, &tr->dry));
  SB_H5W(tr, H5Fflush(tr->file, H5F_SCOPE_LOCAL));
  PetscFunctionReturn(0);
}

SbMoments sb_tracker_moments(SbTracker tr, SbTrackQuantity q) {
  return sb_moments_stream_get(&tr->win[q]);
}

static void moments_array(const SbMoments *m, double v[6]) {
  v[0] = m->n;
  v[1] = m->mean;
  v[2] = m->m2;
  v[3] = m->m3;
  v[4] = m->min;
  v[5] = m->max;
}

PetscErrorCode sb_tracker_moments_global(SbTracker tr, MPI_Comm comm, SbTrackQuantity q,
                                         SbMoments *out) {
  PetscFunctionBegin;
  PetscMPIInt size;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  SbMoments m = sb_moments_stream_get(&tr->win[q]);
  double v[6], *all = malloc(sizeof *all * 6 * (size_t)size);
  PetscCheck(all, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  moments_array(&m, v);
  PetscErrorCode ierr = MPI_Allgather(v, 6, MPI_DOUBLE, all, 6, MPI_DOUBLE, comm);
  if (ierr) free(all);
  PetscCallMPI(ierr);
  sb_moments_init(out);
  for (PetscMPIInt r = 0; r < size; r++) {
    SbMoments mr = {all[6 * r],     all[6 * r + 1], all[6 * r + 2],
                    all[6 * r + 3], all[6 * r + 4], all[6 * r + 5]};
    sb_moments_merge(out, &mr);
  }
  free(all);
  PetscFunctionReturn(0);
}

void sb_tracker_window(SbTracker tr, SbTrackQuantity q, double w[2]) {
  w[0] = tr->window[q][0];
  w[1] = tr->window[q][1];
}

static PetscErrorCode write_summary(SbTracker tr) {
  PetscFunctionBegin;
  hid_t g = H5Gcreate2(tr->file, SB_TRACK_SUMMARY, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  SB_H5W(tr, g);
  herr_t e = 0;
  for (int q = 0; q < SB_TRACK_NQ && e >= 0; q++) {
    hid_t gq = H5Gcreate2(g, quantity_name[q], H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (gq < 0) {
      e = -1;
      break;
    }
    double v[6];
    SbMoments m = sb_moments_stream_get(&tr->win[q]);
    moments_array(&m, v);
    e = sb_track_h5_put_doubles(gq, "window", 2, tr->window[q]);
    if (e >= 0) e = sb_track_h5_put_doubles(gq, "moments", 6, v);
    m = sb_moments_stream_get(&tr->all[q]);
    moments_array(&m, v);
    if (e >= 0) e = sb_track_h5_put_doubles(gq, "moments_all", 6, v);
    const SbHistogram *h = &tr->hist[q];
    hsize_t nb = (hsize_t)h->nbins;
    hid_t space = e >= 0 ? H5Screate_simple(1, &nb, NULL) : -1;
    hid_t d = space >= 0 ? H5Dcreate2(gq, "hist", H5T_STD_U64LE, space, H5P_DEFAULT, H5P_DEFAULT,
                                      H5P_DEFAULT)
                         : -1;
    e = d < 0 ? -1 : H5Dwrite(d, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, h->count);
    if (e >= 0) e = sb_track_h5_put_doubles(d, "range", 2, (double[]){h->lo, h->hi});
    if (e >= 0)
      e = sb_track_h5_put_doubles(d, "outside", 2,
                                  (double[]){(double)h->underflow, (double)h->overflow});
    if (d >= 0) H5Dclose(d);
    if (space >= 0) H5Sclose(space);
    H5Gclose(gq);
  }
  H5Gclose(g);
  SB_H5W(tr, e);
  PetscCall(write_open_films(tr));
  SB_H5W(tr, sb_track_h5_put_int64(tr->file, "wettings", tr->wettings));
  SB_H5W(tr, sb_track_h5_put_int64(tr->file, "open_films", tr->open_films)); /* its rows */
  const SbTrackRecord *r = &tr->rec;
  hid_t di = tr->imp.dset, dd = tr->dry.dset;
  SB_H5W(tr, sb_track_h5_put_int64(di, "events", r->impacts));
  SB_H5W(tr, sb_track_h5_put_doubles(di, "water", 1, (double[]){r->water[0] + r->water[1]}));
  SB_H5W(tr, sb_track_h5_put_doubles(di, "solids", 1, (double[]){r->solids[0] + r->solids[1]}));
  SB_H5W(tr, sb_track_h5_put_doubles(di, "water_recorded", 1,
                                     (double[]){r->water_rec[0] + r->water_rec[1]}));
  SB_H5W(tr, sb_track_h5_put_doubles(di, "solids_recorded", 1,
                                     (double[]){r->solids_rec[0] + r->solids_rec[1]}));
  SB_H5W(tr, sb_track_h5_put_int64(di, "wettings_recorded", r->wettings_rec));
  SB_H5W(tr, sb_track_h5_put_int64(dd, "events", r->dryouts));
  SB_H5W(tr, sb_track_h5_put_int64(tr->file, "complete", 1));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_tracker_destroy(SbTracker *ptr) {
  PetscFunctionBegin;
  SbTracker tr = *ptr;
  if (!tr) PetscFunctionReturn(0);
  *ptr = NULL;
  PetscErrorCode ierr = sb_tracker_flush(tr);
  if (!ierr) ierr = write_summary(tr);
  tracker_free(tr);
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

/* ---- checkpoints ----------------------------------------------------------------- */

#define SB_TRACK_CK_M 12 /* doubles of one SbMomentsStream */

static void stream_array(const SbMomentsStream *s, double v[SB_TRACK_CK_M]) {
  moments_array(&s->total, v);
  moments_array(&s->block, v + 6);
}

static void array_stream(const double v[SB_TRACK_CK_M], SbMomentsStream *s) {
  s->total = (SbMoments){v[0], v[1], v[2], v[3], v[4], v[5]};
  s->block = (SbMoments){v[6], v[7], v[8], v[9], v[10], v[11]};
}

PetscErrorCode sb_tracker_checkpoint_write(SbTracker tr, SbCheckpoint ck) {
  double mom[SB_TRACK_NQ * 2 * SB_TRACK_CK_M], win[2 * SB_TRACK_NQ];
  PetscFunctionBegin;
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    stream_array(&tr->win[q], &mom[(2 * q) * SB_TRACK_CK_M]);
    stream_array(&tr->all[q], &mom[(2 * q + 1) * SB_TRACK_CK_M]);
    win[2 * q] = tr->window[q][0];
    win[2 * q + 1] = tr->window[q][1];
  }
  PetscCall(sb_checkpoint_write_doubles(ck, "track/moments", sizeof mom / sizeof mom[0], mom));
  PetscCall(sb_checkpoint_write_doubles(ck, "track/windows", 2 * SB_TRACK_NQ, win));
  int nb = tr->hist[0].nbins;
  int64_t *h;
  PetscCall(PetscMalloc1((size_t)SB_TRACK_NQ * (nb + 2), &h));
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    int64_t *o = &h[q * (nb + 2)];
    for (int b = 0; b < nb; b++)
      o[b] = (int64_t)tr->hist[q].count[b];
    o[nb] = (int64_t)tr->hist[q].underflow;
    o[nb + 1] = (int64_t)tr->hist[q].overflow;
  }
  PetscErrorCode ierr =
      sb_checkpoint_write_int64(ck, "track/histograms", (size_t)SB_TRACK_NQ * (nb + 2), h);
  PetscCall(PetscFree(h));
  PetscCall(ierr);
  int64_t cnt[4] = {(int64_t)tr->imp.nfile, (int64_t)tr->dry.nfile, tr->wettings, tr->open_films};
  PetscCall(sb_checkpoint_write_int64(ck, "track/counters", 4, cnt));
  int64_t sums[2] = {(int64_t)tr->imp.sum, (int64_t)tr->dry.sum};
  PetscCall(sb_checkpoint_write_int64(ck, "track/sums", 2, sums));
  const SbTrackRecord *r = &tr->rec;
  double rec[11] = {r->imp0,         r->dry0,          r->stride,       r->water[0],
                    r->water[1],     r->solids[0],     r->solids[1],    r->water_rec[0],
                    r->water_rec[1], r->solids_rec[0], r->solids_rec[1]};
  int64_t rc[4] = {r->impacts, r->dryouts, r->in_range, r->wettings_rec};
  PetscCall(sb_checkpoint_write_long(ck, "track/format", SB_TRACK_VERSION));
  PetscCall(sb_checkpoint_write_doubles(ck, "track/record", 11, rec));
  PetscCall(sb_checkpoint_write_int64(ck, "track/record_counts", 4, rc));
  PetscCall(sb_checkpoint_write_bytes(ck, "track/impacts_buffer", tr->imp.nbuf * tr->imp.size,
                                      tr->imp.buf));
  PetscCall(sb_checkpoint_write_bytes(ck, "track/dryouts_buffer", tr->dry.nbuf * tr->dry.size,
                                      tr->dry.buf));
  PetscFunctionReturn(0);
}

static PetscErrorCode table_reopen(SbTracker tr, SbTable *tb, const char *name, hid_t mtype,
                                   size_t size, size_t cap, hsize_t rows) {
  PetscFunctionBegin;
  PetscCall(table_init(tb, name, mtype, size, cap));
  tb->dset = H5Dopen2(tr->file, name, H5P_DEFAULT);
  SB_USER_CHECK(tb->dset >= 0, "%s has no %s table; it cannot be resumed", tr->path, name);
  hid_t sp = H5Dget_space(tb->dset);
  hsize_t n = 0;
  H5Sget_simple_extent_dims(sp, &n, NULL);
  H5Sclose(sp);
  SB_USER_CHECK(n >= rows,
                "%s holds %llu %s, fewer than the %llu of the checkpoint; it belongs to another "
                "run",
                tr->path, (unsigned long long)n, name, (unsigned long long)rows);
  SB_H5W(tr, H5Dset_extent(tb->dset, &rows));
  tb->nfile = rows;
  tb->nbuf = 0;
  PetscFunctionReturn(0);
}

static PetscErrorCode tracker_resume(SbTracker tr, const SbTrackerSetup *s, SbCheckpoint ck) {
  double mom[SB_TRACK_NQ * 2 * SB_TRACK_CK_M], win[2 * SB_TRACK_NQ];
  int64_t cnt[4];
  PetscFunctionBegin;
  const SbTrackOptions *o = s->options;
  double top[SB_TRACK_NQ] = {o->hist_t_evap_max, 1, o->hist_v_imp_max};
  long long format = 1; /* checkpoints of format 1 did not say */
  if (sb_checkpoint_has(ck, "track/format"))
    PetscCall(sb_checkpoint_read_long(ck, "track/format", &format));
  SB_USER_CHECK(format == SB_TRACK_VERSION,
                "checkpoint %s holds a tracker of track format %lld, this spraybed writes format "
                "%d; finish the run with the spraybed that started it, or rerun the case",
                sb_checkpoint_path(ck), format, SB_TRACK_VERSION);
  PetscCall(sb_checkpoint_read_doubles(ck, "track/windows", 2 * SB_TRACK_NQ, win));
  tracker_windows(tr, s);
  tr->deflate = (int)PetscMax(0, PetscMin(9, o->deflate));
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    /* a window that keeps its start may end later (time.end extended): the events so far
       were counted exactly as the longer run counts them */
    SB_USER_CHECK(tr->window[q][0] == win[2 * q] && tr->window[q][1] >= win[2 * q + 1],
                  "checkpoint %s: the %s sampling window was [%g, %g] s, the restarted run's is "
                  "[%g, %g] s; restart with the same track windows, and extend time.end only "
                  "when the windows keep their start (e.g. a window of 0: the whole run)",
                  sb_checkpoint_path(ck), quantity_name[q], win[2 * q], win[2 * q + 1],
                  tr->window[q][0], tr->window[q][1]);
    PetscCheck(!sb_histogram_init(&tr->hist[q], (int)o->hist_bins, 0, top[q]), PETSC_COMM_SELF,
               PETSC_ERR_MEM, "cannot allocate the track histograms");
  }
  PetscCall(sb_checkpoint_read_doubles(ck, "track/moments", sizeof mom / sizeof mom[0], mom));
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    array_stream(&mom[(2 * q) * SB_TRACK_CK_M], &tr->win[q]);
    array_stream(&mom[(2 * q + 1) * SB_TRACK_CK_M], &tr->all[q]);
  }
  int nb = (int)o->hist_bins;
  int64_t *h;
  PetscCall(PetscMalloc1((size_t)SB_TRACK_NQ * (nb + 2), &h));
  PetscErrorCode ierr =
      sb_checkpoint_read_int64(ck, "track/histograms", (size_t)SB_TRACK_NQ * (nb + 2), h);
  for (int q = 0; !ierr && q < SB_TRACK_NQ; q++) {
    const int64_t *c = &h[q * (nb + 2)];
    for (int b = 0; b < nb; b++)
      tr->hist[q].count[b] = (uint64_t)c[b];
    tr->hist[q].underflow = (uint64_t)c[nb];
    tr->hist[q].overflow = (uint64_t)c[nb + 1];
  }
  PetscCall(PetscFree(h));
  PetscCall(ierr);
  PetscCall(sb_checkpoint_read_int64(ck, "track/counters", 4, cnt));
  tr->wettings = cnt[2];
  tr->open_films = 0; /* the films open at the resumed run's end are recorded at its end */
  double rec[11];
  int64_t rc[4];
  PetscCall(sb_checkpoint_read_doubles(ck, "track/record", 11, rec));
  PetscCall(sb_checkpoint_read_int64(ck, "track/record_counts", 4, rc));
  SbTrackRecord *r = &tr->rec;
  SB_USER_CHECK(rec[0] == r->imp0 && rec[1] == r->dry0 && rec[2] == r->stride,
                "checkpoint %s: the run wrote impacts from %g s and dry-outs from %g s, every "
                "%g-th impact; the restarted case writes from %g s and %g s, every %g-th; restart "
                "with the same track.record and track.impact_stride",
                sb_checkpoint_path(ck), rec[0], rec[1], rec[2], r->imp0, r->dry0, r->stride);
  r->water[0] = rec[3], r->water[1] = rec[4], r->solids[0] = rec[5], r->solids[1] = rec[6];
  r->water_rec[0] = rec[7], r->water_rec[1] = rec[8];
  r->solids_rec[0] = rec[9], r->solids_rec[1] = rec[10];
  r->impacts = rc[0], r->dryouts = rc[1], r->in_range = rc[2], r->wettings_rec = rc[3];
  sb_track_h5_quiet();
  tr->file = H5Fopen(tr->path, H5F_ACC_RDWR, H5P_DEFAULT);
  SB_USER_CHECK(tr->file >= 0, "%s: cannot open the interrupted run's track file to resume it",
                tr->path);
  if (H5Lexists(tr->file, SB_TRACK_SUMMARY, H5P_DEFAULT) > 0)
    SB_H5W(tr, H5Ldelete(tr->file, SB_TRACK_SUMMARY, H5P_DEFAULT));
  /* the interrupted run's films open at its end: stale for the resumed run */
  if (H5Lexists(tr->file, SB_TRACK_OPEN, H5P_DEFAULT) > 0)
    SB_H5W(tr, H5Ldelete(tr->file, SB_TRACK_OPEN, H5P_DEFAULT));
  SB_H5W(tr, sb_track_h5_put_int64(tr->file, "complete", 0));
  long long version = 0;
  SB_USER_CHECK(sb_track_h5_get_int64(tr->file, "version", &version) >= 0 &&
                    version == SB_TRACK_VERSION,
                "%s: track file version %lld, this spraybed resumes version %d; finish the run "
                "with the spraybed that started it",
                tr->path, version, SB_TRACK_VERSION);
  hid_t it = sb_track_h5_impact_record_type(), dt = sb_track_h5_dryout_record_type();
  SB_H5W(tr, it);
  if (dt < 0) H5Tclose(it);
  SB_H5W(tr, dt);
  tr->imp.mtype = it;
  tr->dry.mtype = dt;
  const size_t si = SB_TRACK_IMPACT_BYTES, sd = SB_TRACK_DRYOUT_BYTES;
  PetscCall(
      table_reopen(tr, &tr->imp, SB_TRACK_IMPACTS, it, si, (size_t)o->buffer, (hsize_t)cnt[0]));
  PetscCall(
      table_reopen(tr, &tr->dry, SB_TRACK_DRYOUTS, dt, sd, (size_t)o->buffer, (hsize_t)cnt[1]));
  /* the rows' checksums up to the checkpoint's rows */
  if (sb_checkpoint_has(ck, "track/sums")) {
    int64_t sums[2];
    PetscCall(sb_checkpoint_read_int64(ck, "track/sums", 2, sums));
    tr->imp.sum = (uint64_t)sums[0], tr->dry.sum = (uint64_t)sums[1];
  } else
    tr->imp.nosum = tr->dry.nosum = 1;
  SB_H5W(tr, table_describe(tr, &tr->imp)); /* time.end may have moved */
  SB_H5W(tr, table_describe(tr, &tr->dry));
  size_t bi, bd;
  PetscCall(sb_checkpoint_size(ck, "track/impacts_buffer", &bi));
  PetscCall(sb_checkpoint_size(ck, "track/dryouts_buffer", &bd));
  SB_USER_CHECK(bi % si == 0 && bi / si < tr->imp.cap && bd % sd == 0 && bd / sd < tr->dry.cap,
                "checkpoint %s: the track buffers do not fit track.buffer; restart with the run's "
                "own case",
                sb_checkpoint_path(ck));
  PetscCall(sb_checkpoint_read_bytes(ck, "track/impacts_buffer", bi, tr->imp.buf));
  PetscCall(sb_checkpoint_read_bytes(ck, "track/dryouts_buffer", bd, tr->dry.buf));
  tr->imp.nbuf = bi / si;
  tr->dry.nbuf = bd / sd;
  SB_H5W(tr, H5Fflush(tr->file, H5F_SCOPE_LOCAL));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_tracker_resume(const SbTrackerSetup *s, SbCheckpoint ck, SbTracker *out) {
  PetscFunctionBegin;
  *out = NULL;
  SbTracker tr = calloc(1, sizeof *tr);
  PetscCheck(tr, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory for the tracker");
  tr->file = tr->imp.dset = tr->imp.mtype = tr->dry.dset = tr->dry.mtype = -1;
  snprintf(tr->path, sizeof tr->path, "%s/track_%04d.h5", s->rundir, s->rank);
  PetscErrorCode ierr = tracker_resume(tr, s, ck);
  if (ierr) {
    tracker_free(tr);
    PetscCall(ierr);
  }
  *out = tr;
  PetscFunctionReturn(0);
}

/* ---- a checkpoint of another rank count ------------------------------------------- */

/* The number of files of the run, and its times (time.end may have moved): the same in
 * every file, as the readers check. */
static herr_t track_header(hid_t f, int nfiles, const SbTrackerSetup *s) {
  herr_t e = sb_track_h5_put_int64(f, "nranks", nfiles);
  if (e >= 0) e = sb_track_h5_put_doubles(f, "time", 2, (double[]){s->t_start, s->t_end});
  return e;
}

static PetscErrorCode track_set_nranks(const char *path, int nfiles, const SbTrackerSetup *s) {
  PetscFunctionBegin;
  sb_track_h5_quiet();
  hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
  SB_USER_CHECK(f >= 0, "%s: cannot open the track file to continue the run", path);
  herr_t e = track_header(f, nfiles, s);
  if (H5Fclose(f) < 0) e = -1;
  SB_USER_CHECK(e >= 0, "cannot write the track file %s (disk full?)", path);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_tracker_resume_parts(const SbTrackerSetup *s, SbCheckpoint ck0, int nfiles,
                                       SbTracker *out) {
  PetscFunctionBegin;
  *out = NULL;
  const int N = sb_checkpoint_ranks(ck0), M = s->nranks > 0 ? s->nranks : 1, r = s->rank;
  /* the files so far: the writers' and any an earlier restart added */
  const int F0 = PetscMax(N, nfiles);
  const int F = M > N ? F0 + (M - N) : F0;
  /* the writers beyond the new rank count: their files are completed now, by rank w % M */
  for (int w = M; w < N; w++) {
    if (w % M != r) continue;
    SbCheckpoint part;
    SbTracker tw;
    SbTrackerSetup sw = *s;
    sw.rank = w;
    sw.nranks = F;
    PetscCall(sb_checkpoint_open_part(ck0, w, &part));
    PetscErrorCode ierr = sb_tracker_resume(&sw, part, &tw);
    sb_checkpoint_abandon(&part);
    PetscCall(ierr);
    if (track_header(tw->file, F, s) < 0) tracker_free(tw), tw = NULL;
    SB_USER_CHECK(tw, "cannot write the track file of rank %d (disk full?)", w);
    PetscCall(sb_tracker_destroy(&tw));
  }
  /* files of earlier restarts that no writer of this checkpoint holds: rank 0 counts them */
  for (int i = N; i < F0 && r == 0; i++) {
    char path[PETSC_MAX_PATH_LEN + 32];
    snprintf(path, sizeof path, "%s/track_%04d.h5", s->rundir, i);
    PetscCall(track_set_nranks(path, F, s));
  }
  SbTrackerSetup sr = *s;
  sr.nranks = F;
  SbTracker tr;
  if (r < N) {
    SbCheckpoint part = ck0;
    if (r > 0) PetscCall(sb_checkpoint_open_part(ck0, r, &part));
    PetscErrorCode ierr = sb_tracker_resume(&sr, part, &tr);
    if (r > 0) sb_checkpoint_abandon(&part);
    PetscCall(ierr);
    if (track_header(tr->file, F, s) < 0) {
      tracker_free(tr);
      SB_USER_ERROR("cannot write the track file of rank %d (disk full?)", r);
    }
  } else {
    /* a rank beyond the writers: a new file after those there are */
    sr.rank = F0 + (r - N);
    PetscCall(sb_tracker_create(&sr, &tr));
  }
  *out = tr;
  PetscFunctionReturn(0);
}
