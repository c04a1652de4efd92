/* Cost of event logging (bench/track/README.md).
 *
 * A synthetic spray loop: NP particles, each step every particle is hit with
 * probability P_HIT, its film water evaporates exponentially and dries below the
 * threshold (the same film state machine the simulation uses).  The loop runs twice
 * in one process, with the same random numbers: without logging (the records are built
 * and folded into a checksum) and with logging (the tracker buffers, writes the HDF5
 * tables and keeps the streaming moments).  Then the writer alone (pre-built impact
 * records pushed through sb_tracker_impact) and reading the result back, the summaries
 * and a scan of every event.  Timings are wall clock, best of REPEAT.
 *
 * bench_track --filters RUNDIR TMPDIR: the impacts of a real run (RUNDIR's track files,
 * any version) packed as version-2 records and appended in chunks of track.buffer rows,
 * as the tracker appends them, to a file in TMPDIR with HDF5's deflate at several levels,
 * with and without the shuffle filter: bytes per impact, write and read CPU time (best of
 * 3; CPU rather than wall time, which a loaded machine makes meaningless). */
#include "core/sb_error.h"
#include "core/sb_log.h"
#include "track/sb_track_h5.h"
#include "track/sb_track_read.h"
#include "track/sb_tracker.h"
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#define NP     10000
#define P_HIT  0.01
#define DT     1e-4
#define REPEAT 5

static uint64_t rng;
static double uniform(void) {
  rng ^= rng << 13;
  rng ^= rng >> 7;
  rng ^= rng << 17;
  return (double)(rng >> 11) / 9007199254740992.0;
}

typedef struct {
  long long impacts, dryouts;
  double checksum;
} Result;

/* steps of the synthetic spray; tr NULL: no logging */
static PetscErrorCode spray(SbTracker tr, int steps, Result *res) {
  PetscFunctionBegin;
  static SbFilmState film[NP];
  static double ms[NP];
  for (int p = 0; p < NP; p++) {
    sb_track_film_init(&film[p]);
    ms[p] = 0;
  }
  rng = 88172645463325252ull;
  memset(res, 0, sizeof *res);
  const double decay = exp(-DT / 0.05), thr = 2e-10;
  for (int k = 1; k <= steps; k++) {
    double t = k * DT;
    for (int p = 0; p < NP; p++) {
      if (uniform() < P_HIT) {
        SbImpact e = {.t = t,
                      .particle = p,
                      .x_s = 0.3 + 0.5 * uniform(),
                      .v = 10 * uniform(),
                      .mass = 1e-12,
                      .x = {0, 0, t}};
        double w = 1000 * e.mass * (1 - e.x_s);
        ms[p] += w;
        e.wetting = sb_track_film_deposit(&film[p], t, w);
        if (tr)
          PetscCall(sb_tracker_impact(tr, &e));
        else
          res->checksum += e.x_s + e.v + e.wetting;
        res->impacts++;
      }
      ms[p] *= decay;
      SbDryout d;
      if (sb_track_film_update(&film[p], p, t, ms[p], thr, &d)) {
        if (tr)
          PetscCall(sb_tracker_dryout(tr, &d));
        else
          res->checksum += d.t_evap;
        res->dryouts++;
        ms[p] = 0;
      }
    }
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode run(const char *dir, const SbTrackOptions *o, int steps, int logging,
                          double *wall, Result *res) {
  PetscFunctionBegin;
  SbTrackerSetup su = {
      .rundir = dir, .options = o, .t_end = steps * DT, .n_droplet = 1000, .threshold = 2e-10};
  SbTracker tr = NULL;
  double t0 = sb_wtime();
  if (logging) PetscCall(sb_tracker_create(&su, &tr));
  PetscCall(spray(tr, steps, res));
  if (logging) PetscCall(sb_tracker_destroy(&tr));
  *wall = sb_wtime() - t0;
  PetscFunctionReturn(0);
}

static PetscErrorCode scan(void *ctx, const SbImpact *e, size_t n) {
  for (size_t i = 0; i < n; i++)
    sb_moments_stream_add(ctx, e[i].x_s);
  return 0;
}

static PetscErrorCode bench(int argc, char **argv) {
  PetscFunctionBegin;
  const char *dir = argc > 1 ? argv[1] : "/tmp";
  int steps = argc > 2 ? atoi(argv[2]) : 2000; /* x NP x P_HIT impacts */
  SbCase c;
  SbTrackOptions o;
  PetscCall(sb_case_create_explain(&c));
  PetscCall(sb_track_read_options(c, &o));
  PetscCall(sb_case_destroy(&c));
  double best[2] = {INFINITY, INFINITY};
  Result res[2];
  for (int r = 0; r < REPEAT; r++)
    for (int logging = 0; logging < 2; logging++) {
      double w = INFINITY;
      PetscCall(run(dir, &o, steps, logging, &w, &res[logging]));
      if (w < best[logging]) best[logging] = w;
    }
  PetscCheck(res[0].impacts == res[1].impacts && res[0].dryouts == res[1].dryouts, PETSC_COMM_SELF,
             PETSC_ERR_PLIB, "the two loops differ");
  long long ev = res[1].impacts + res[1].dryouts;
  char path[4096];
  snprintf(path, sizeof path, "%s/track_0000.h5", dir);
  struct stat st;
  PetscCheck(!stat(path, &st), PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "no %s", path);
  printf("synthetic spray: %d particles, %d steps, %lld impacts + %lld dry-outs (checksum %.6g)\n",
         NP, steps, res[1].impacts, res[1].dryouts, res[0].checksum);
  printf("  without logging   %9.4f s\n", best[0]);
  printf("  with logging      %9.4f s   (+%.4f s, %.1f ns per event, buffer %d)\n", best[1],
         best[1] - best[0], 1e9 * (best[1] - best[0]) / (double)ev, (int)o.buffer);
  printf("  file              %9.2f MB  (%.1f bytes per event)\n", st.st_size / 1e6,
         (double)st.st_size / (double)ev);

  /* the writer alone: N pre-built impacts */
  long long n = res[1].impacts;
  SbImpact *e = malloc(sizeof *e * (size_t)n);
  PetscCheck(e, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  for (long long i = 0; i < n; i++)
    e[i] = (SbImpact){.t = i * 1e-6,
                      .particle = i % NP,
                      .x_s = 0.3 + 1e-7 * (double)(i % 1000),
                      .v = 1.0 + (double)(i % 77),
                      .mass = 1e-12};
  double wbest = INFINITY;
  for (int r = 0; r < REPEAT; r++) {
    SbTrackerSetup su = {
        .rundir = dir, .options = &o, .t_end = (double)n * 1e-6, .n_droplet = 1000};
    SbTracker tr;
    double t0 = sb_wtime();
    PetscCall(sb_tracker_create(&su, &tr));
    for (long long i = 0; i < n; i++)
      PetscCall(sb_tracker_impact(tr, &e[i]));
    PetscCall(sb_tracker_destroy(&tr));
    double w = sb_wtime() - t0;
    if (w < wbest) wbest = w;
  }
  free(e);
  printf("  writer alone      %9.4f s   for %lld impacts: %.1f ns per record\n", wbest, n,
         1e9 * wbest / (double)n);

  /* reading the statistics back: the summaries (what `stats` reads by default) vs a
   * scan of every event (what --percentiles, --hist N, --window need) */
  SbTrackRun run;
  double t0 = sb_wtime();
  PetscCall(sb_track_run_open(dir, &run));
  for (int q = 0; q < SB_TRACK_NQ; q++) {
    SbMoments m;
    PetscBool found;
    PetscCall(sb_track_run_summary(run, q, &m, NULL, NULL, &found));
    PetscCheck(found, PETSC_COMM_SELF, PETSC_ERR_PLIB, "no summary");
  }
  PetscCall(sb_track_run_close(&run));
  double ws = sb_wtime() - t0;
  SbMomentsStream acc;
  sb_moments_stream_init(&acc);
  t0 = sb_wtime();
  PetscCall(sb_track_run_open(dir, &run));
  PetscCall(sb_track_run_impacts(run, scan, &acc));
  PetscCall(sb_track_run_close(&run));
  double we = sb_wtime() - t0;
  SbMoments m = sb_moments_stream_get(&acc);
  printf("  read summaries    %9.4f s;  scan events %9.4f s  (%.0f records)\n", ws, we, m.n);
  PetscFunctionReturn(0);
}

typedef struct {
  unsigned char *rec;
  size_t n, cap;
} Packed;

static PetscErrorCode gather(void *ctx, const SbImpact *e, size_t n) {
  Packed *p = ctx;
  PetscFunctionBegin;
  if (p->n + n > p->cap) {
    size_t cap = 2 * (p->n + n);
    unsigned char *t = realloc(p->rec, cap * SB_TRACK_IMPACT_BYTES);
    PetscCheck(t, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
    p->rec = t;
    p->cap = cap;
  }
  for (size_t i = 0; i < n; i++)
    sb_track_h5_pack_impact(&e[i], p->rec + (p->n + i) * SB_TRACK_IMPACT_BYTES);
  p->n += n;
  PetscFunctionReturn(0);
}

/* Writes the packed impacts as the tracker does (appends of `chunk` rows, a flush after
 * each) with the given filters; returns write and read seconds and the file's bytes. */
static double cpu_time(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int filtered_write(const char *path, const Packed *p, hsize_t chunk, int shuffle, int level,
                          double *tw, double *tr, double *bytes) {
  hid_t type = sb_track_h5_impact_record_type();
  double t0 = cpu_time();
  hid_t f = H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  hsize_t zero = 0, unl = H5S_UNLIMITED;
  hid_t sp = H5Screate_simple(1, &zero, &unl), dcpl = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_chunk(dcpl, 1, &chunk);
  if (shuffle) H5Pset_shuffle(dcpl);
  if (level > 0) H5Pset_deflate(dcpl, (unsigned)level);
  hid_t d = H5Dcreate2(f, "impacts", type, sp, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  int bad = d < 0;
  for (hsize_t s = 0; s < p->n && !bad; s += chunk) {
    hsize_t c = p->n - s < chunk ? p->n - s : chunk, n = s + c;
    bad = H5Dset_extent(d, &n) < 0;
    hid_t fs = H5Dget_space(d), ms = H5Screate_simple(1, &c, NULL);
    bad = bad || H5Sselect_hyperslab(fs, H5S_SELECT_SET, &s, NULL, &c, NULL) < 0 ||
          H5Dwrite(d, type, ms, fs, H5P_DEFAULT, p->rec + s * SB_TRACK_IMPACT_BYTES) < 0 ||
          H5Fflush(f, H5F_SCOPE_LOCAL) < 0;
    H5Sclose(ms);
    H5Sclose(fs);
  }
  H5Dclose(d);
  H5Pclose(dcpl);
  H5Sclose(sp);
  H5Fclose(f);
  *tw = cpu_time() - t0;
  struct stat st;
  *bytes = stat(path, &st) ? NAN : (double)st.st_size;
  unsigned char *back = malloc(p->n * SB_TRACK_IMPACT_BYTES + 1);
  t0 = cpu_time();
  f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  d = H5Dopen2(f, "impacts", H5P_DEFAULT);
  bad = bad || !back || H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, back) < 0;
  H5Dclose(d);
  H5Fclose(f);
  *tr = cpu_time() - t0;
  bad = bad || memcmp(back, p->rec, p->n * SB_TRACK_IMPACT_BYTES);
  free(back);
  H5Tclose(type);
  return bad ? -1 : 0;
}

static PetscErrorCode filters(const char *rundir, const char *tmp) {
  PetscFunctionBegin;
  Packed p = {0};
  SbTrackRun run;
  PetscCall(sb_track_run_open(rundir, &run));
  PetscCall(sb_track_run_impacts(run, gather, &p));
  PetscCall(sb_track_run_close(&run));
  PetscCheck(p.n > 0, PETSC_COMM_SELF, PETSC_ERR_USER, "%s holds no impacts", rundir);
  char path[4096];
  snprintf(path, sizeof path, "%s/filters.h5", tmp);
  printf("%zu impacts of %s, packed %d bytes each (%.2f MB), chunks of 4096 rows\n", p.n, rundir,
         SB_TRACK_IMPACT_BYTES, p.n * (double)SB_TRACK_IMPACT_BYTES / 1e6);
  printf("CPU time of the process (not wall clock: robust to a loaded machine), best of 3\n");
  printf("%-8s %-6s %12s %10s %12s %12s\n", "shuffle", "level", "bytes/impact", "ratio",
         "write ns/imp", "read ns/imp");
  const int levels[] = {0, 1, 4, 9};
  for (int sh = 1; sh >= 0; sh--)
    for (size_t k = 0; k < sizeof levels / sizeof *levels; k++) {
      if (levels[k] == 0 && !sh) continue;
      double bw = INFINITY, br = INFINITY, bytes = 0;
      for (int r = 0; r < 3; r++) {
        double tw, tr;
        PetscCheck(
            !filtered_write(path, &p, 4096, sh && levels[k] > 0, levels[k], &tw, &tr, &bytes),
            PETSC_COMM_SELF, PETSC_ERR_LIB, "writing %s failed", path);
        bw = PetscMin(bw, tw);
        br = PetscMin(br, tr);
      }
      printf("%-8s %-6d %12.2f %10.3f %12.1f %12.1f\n", sh && levels[k] ? "yes" : "no", levels[k],
             bytes / (double)p.n, bytes / (p.n * (double)SB_TRACK_IMPACT_BYTES),
             1e9 * bw / (double)p.n, 1e9 * br / (double)p.n);
    }
  remove(path);
  free(p.rec);
  PetscFunctionReturn(0);
}

int main(int argc, char **argv) {
  if (PetscInitializeNoArguments()) return 1;
  sb_error_install();
  if (argc == 4 && !strcmp(argv[1], "--filters")) {
    int rc = sb_error_report(filters(argv[2], argv[3]));
    PetscFinalize();
    return rc;
  }
  int rc = sb_error_report(bench(argc, argv));
  PetscFinalize();
  return rc;
}
