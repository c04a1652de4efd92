/* The tracker across a checkpoint: events, checkpoint, more events (some flushed to the
 * file, some still buffered at the checkpoint) in one run; the same up to the checkpoint
 * in a second run that then records other events and ends (as a run that went on past
 * its last checkpoint before it died), is resumed from the checkpoint and given the
 * first run's later events (every 2nd impact written, compressed).  Both files hold the
 * same tables and summaries bit for bit;
 * a restart with another time.end (other windows) is refused. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <hdf5.h>
#include "core/sb_error.h"
#include "io/sb_checkpoint.h"
#include "track/sb_track_h5.h"
#include "track/sb_tracker.h"

static SbTrackOptions opt;
static char base[64];

static SbImpact impact(int k, double shift) {
  SbImpact e = {.t = 0.01 * k,
                .particle = 100 + k % 7,
                .x_s = 0.3 + 0.001 * k + shift,
                .v = 1 + 0.37 * (k % 11),
                .mass = 1e-12 * (1 + 0.01 * k),
                .x = {0.1 * k, 0.2, 0.3},
                .wetting = k % 3 == 0};
  return e;
}

static SbDryout dryout(int k, double shift) {
  SbDryout d = {.particle = 200 + k,
                .t_wet = 0.01 * k,
                .t_dry = 0.01 * k + 0.05 + shift,
                .t_evap = 0.05 + 0.001 * k + shift,
                .water = 1e-9 * k,
                .impacts = k % 4 + 1};
  return d;
}

static SbTrackerSetup setup_for(const char *dir, double t_end) {
  SbTrackerSetup s = {.rundir = dir,
                      .rank = 0,
                      .nranks = 1,
                      .options = &opt,
                      .t_start = 0,
                      .t_end = t_end,
                      .n_droplet = 100,
                      .threshold = 1e-12};
  return s;
}

static void events(SbTracker tr, int from, int to, double shift) {
  for (int k = from; k < to; k++) {
    SbImpact e = impact(k, shift);
    assert_int_equal(sb_tracker_impact(tr, &e), 0);
    if (k % 2 == 0) {
      SbDryout d = dryout(k, shift);
      assert_int_equal(sb_tracker_dryout(tr, &d), 0);
    }
  }
}

/* Raw bytes of a table of a track file; *n bytes (caller frees). */
static char *table_bytes(const char *path, const char *name, hid_t mtype, size_t size, size_t *n) {
  hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  assert_true(f >= 0);
  hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
  hid_t sp = H5Dget_space(d);
  hsize_t rows = 0;
  H5Sget_simple_extent_dims(sp, &rows, NULL);
  char *b = calloc(rows ? rows : 1, size);
  if (rows) assert_true(H5Dread(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, b) >= 0);
  H5Sclose(sp);
  H5Dclose(d);
  H5Fclose(f);
  *n = rows * size;
  return b;
}

static void summary(const char *path, const char *q, double v[14]) {
  char g[64];
  hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  snprintf(g, sizeof g, "summary/%s", q);
  hid_t gq = H5Gopen2(f, g, H5P_DEFAULT);
  assert_true(gq >= 0);
  assert_true(sb_track_h5_get_doubles(gq, "moments", 6, v) >= 0);
  assert_true(sb_track_h5_get_doubles(gq, "moments_all", 6, v + 6) >= 0);
  assert_true(sb_track_h5_get_doubles(gq, "window", 2, v + 12) >= 0);
  H5Gclose(gq);
  H5Fclose(f);
}

static void test_resume(void **state) {
  (void)state;
  char a[96], b[96], pa[128], pb[128], cmd[256];
  snprintf(a, sizeof a, "%s/a", base);
  snprintf(b, sizeof b, "%s/b", base);
  snprintf(cmd, sizeof cmd, "mkdir -p '%s' '%s'", a, b);
  assert_int_equal(system(cmd), 0);
  snprintf(pa, sizeof pa, "%s/track_0000.h5", a);
  snprintf(pb, sizeof pb, "%s/track_0000.h5", b);
  SbTrackerSetup sa = setup_for(a, 2.0), sbs = setup_for(b, 2.0);
  SbTracker tr;
  SbCheckpoint ck;
  /* run A: events 0..37, a checkpoint, events 37..120, end */
  assert_int_equal(sb_tracker_create(&sa, &tr), 0);
  events(tr, 0, 37, 0);
  assert_int_equal(sb_checkpoint_open_write(a, 37, &ck), 0);
  assert_int_equal(sb_tracker_checkpoint_write(tr, ck), 0);
  assert_int_equal(sb_checkpoint_close(&ck), 0);
  events(tr, 37, 120, 0);
  assert_int_equal(sb_tracker_destroy(&tr), 0);
  /* run B: the same up to the checkpoint, then other events (flushed), end */
  assert_int_equal(sb_tracker_create(&sbs, &tr), 0);
  events(tr, 0, 37, 0);
  assert_int_equal(sb_checkpoint_open_write(b, 37, &ck), 0);
  assert_int_equal(sb_tracker_checkpoint_write(tr, ck), 0);
  assert_int_equal(sb_checkpoint_close(&ck), 0);
  events(tr, 37, 90, 0.01);
  assert_int_equal(sb_tracker_destroy(&tr), 0);
  /* a restart with another time.end is refused (other windows) */
  SbTrackerSetup longer = setup_for(b, 3.0);
  assert_int_equal(sb_checkpoint_open_latest(b, &ck), 0);
  assert_int_equal(sb_tracker_resume(&longer, ck, &tr), SB_ERR_USER);
  assert_non_null(strstr(sb_error_message(), "sampling window"));
  sb_error_clear();
  assert_null(tr);
  /* resume B from its checkpoint, A's later events */
  assert_int_equal(sb_tracker_resume(&sbs, ck, &tr), 0);
  assert_int_equal(sb_checkpoint_close(&ck), 0);
  events(tr, 37, 120, 0);
  assert_int_equal(sb_tracker_destroy(&tr), 0);
  hid_t it = sb_track_h5_impact_record_type(), dt = sb_track_h5_dryout_record_type();
  size_t na, nb, si = SB_TRACK_IMPACT_BYTES, sd = SB_TRACK_DRYOUT_BYTES;
  char *ia = table_bytes(pa, SB_TRACK_IMPACTS, it, si, &na);
  char *ib = table_bytes(pb, SB_TRACK_IMPACTS, it, si, &nb);
  printf("impacts: %zu and %zu rows\n", na / si, nb / si);
  assert_int_equal(na, 60 * si); /* every 2nd of 120 */
  assert_int_equal(na, nb);
  assert_memory_equal(ia, ib, na);
  free(ia);
  free(ib);
  ia = table_bytes(pa, SB_TRACK_DRYOUTS, dt, sd, &na);
  ib = table_bytes(pb, SB_TRACK_DRYOUTS, dt, sd, &nb);
  assert_int_equal(na, 60 * sd);
  assert_int_equal(na, nb);
  assert_memory_equal(ia, ib, na);
  free(ia);
  free(ib);
  H5Tclose(it);
  H5Tclose(dt);
  const char *q[] = {"t_evap", "x_s_imp", "v_imp"};
  for (int k = 0; k < 3; k++) {
    double va[14], vb[14];
    summary(pa, q[k], va);
    summary(pb, q[k], vb);
    printf("%s: n %g mean %.17g in both\n", q[k], va[0], vb[1]);
    assert_memory_equal(va, vb, sizeof va);
  }
}

int main(void) {
  PetscInitializeNoArguments();
  sb_error_install();
  snprintf(base, sizeof base, "/tmp/sb-track-ck-XXXXXX");
  if (!mkdtemp(base)) return 1;
  memset(&opt, 0, sizeof opt);
  opt.buffer = 16; /* 37 impacts, every 2nd written: 16 in the file, 3 buffered at the checkpoint */
  opt.impact_stride = 2; /* the stride's phase goes through the checkpoint */
  opt.deflate = 4;       /* compressed chunks cut back and appended to on resume */
  opt.t_evap_window = 1.0;
  opt.impact_window = 0.5;
  opt.hist_bins = 10;
  opt.hist_v_imp_max = 5;
  opt.hist_t_evap_max = 0.5;
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_resume)};
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  char cmd[128];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", base);
  if (system(cmd)) rc = 1;
  PetscFinalize();
  return rc;
}
