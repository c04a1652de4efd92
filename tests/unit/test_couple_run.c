/* The run driver (couple/sb_run.h): its schedule of periodic actions means the same in
 * every run (an interval below the step: every step; the end always closes the series),
 * and a run refused after parts of it were built leaves nothing allocated (the sanitizer
 * build runs this test with LeakSanitizer on: a leak fails it). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <petscsys.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "core/sb_error.h"
#include "couple/sb_run.h"

static SbTimeOptions times(double end, double monitor, double snapshot, double checkpoint) {
  SbTimeOptions t;
  memset(&t, 0, sizeof t);
  t.end = end;
  t.monitor_interval = monitor;
  t.snapshot_interval = snapshot;
  t.checkpoint_interval = checkpoint;
  return t;
}

static int count_due(const SbRunSchedule *s, SbRunAction a) {
  int c = 0;
  for (long long n = 1; n <= s->total; n++)
    c += sb_run_schedule_due(s, a, n) == PETSC_TRUE;
  return c;
}

/* The demo's steps: 5e-4 s gas steps, a row every 0.01 s, checkpoints every 0.025 s. */
static void test_schedule_intervals(void **state) {
  SbRunSchedule s;
  SbTimeOptions t = times(1, 0.01, 0, 0.025);
  sb_run_schedule_make(&t, 5e-4, &s);
  assert_int_equal(s.total, 2000);
  assert_int_equal(s.a[SB_RUN_MONITOR].every, 20);
  assert_true(sb_run_schedule_due(&s, SB_RUN_MONITOR, 0));
  assert_true(sb_run_schedule_due(&s, SB_RUN_MONITOR, 20));
  assert_false(sb_run_schedule_due(&s, SB_RUN_MONITOR, 21));
  assert_int_equal(count_due(&s, SB_RUN_MONITOR), 100);
  /* snapshot_interval = 0: the final state only, none at the start */
  assert_false(sb_run_schedule_due(&s, SB_RUN_SNAPSHOT, 0));
  assert_int_equal(count_due(&s, SB_RUN_SNAPSHOT), 1);
  assert_true(sb_run_schedule_due(&s, SB_RUN_SNAPSHOT, 2000));
  assert_int_equal(s.a[SB_RUN_CHECKPOINT].every, 50);
  assert_false(sb_run_schedule_due(&s, SB_RUN_CHECKPOINT, 0));
  assert_int_equal(count_due(&s, SB_RUN_CHECKPOINT), 40);
  /* the signals and the progress line: every step */
  assert_int_equal(count_due(&s, SB_RUN_CONTROL), 2000);
  assert_int_equal(count_due(&s, SB_RUN_PROGRESS), 2000);
}

/* An interval below the step means every step, for monitors, snapshots and checkpoints
 * alike (the DEM-only run once wrote only the end's row then). */
static void test_schedule_below_step(void **state) {
  SbRunSchedule s;
  SbTimeOptions t = times(0.003, 1e-5, 1e-5, 1e-5);
  sb_run_schedule_make(&t, 1e-4, &s);
  assert_int_equal(s.total, 30);
  for (int a = SB_RUN_MONITOR; a <= SB_RUN_CHECKPOINT; a++) {
    assert_int_equal(s.a[a].every, 1);
    assert_int_equal(count_due(&s, (SbRunAction)a), 30);
  }
  assert_true(sb_run_schedule_due(&s, SB_RUN_SNAPSHOT, 0)); /* an interval: the start too */
}

/* An end that is no multiple of the interval still closes the series. */
static void test_schedule_end(void **state) {
  SbRunSchedule s;
  SbTimeOptions t = times(0.0107, 0.005, 0.004, 0);
  sb_run_schedule_make(&t, 1e-3, &s);
  assert_int_equal(s.total, 11);
  assert_int_equal(count_due(&s, SB_RUN_MONITOR), 3);  /* 5, 10, 11 */
  assert_int_equal(count_due(&s, SB_RUN_SNAPSHOT), 3); /* 4, 8, 11 */
  assert_int_equal(count_due(&s, SB_RUN_CHECKPOINT), 1);
  assert_true(sb_run_schedule_due(&s, SB_RUN_CHECKPOINT, 11));
}

/* The demo case with overrides, run in a fresh directory: the run must fail with a user
 * error whose message contains `what`. */
static void refused(const char *const *sets, int nsets, PetscBool restart, const char *what) {
  SbCase c;
  SbSetup s;
  SbRunResult res;
  char dir[] = "/tmp/sb_test_run_XXXXXX", cmd[64];
  assert_non_null(mkdtemp(dir));
  assert_int_equal(sb_case_load("../cases/demo/demo.cfg", &c), 0);
  for (int k = 0; k < nsets; k++)
    assert_int_equal(sb_case_set(c, sets[k]), 0);
  assert_int_equal(sb_setup_read(c, &s), 0);
  sb_error_clear();
  PetscErrorCode ierr = sb_run(&s, dir, restart, &res);
  assert_int_equal(ierr, SB_ERR_USER);
  if (!strstr(sb_error_message(), what)) fail_msg("message \"%s\"", sb_error_message());
  sb_error_clear();
  assert_int_equal(sb_case_destroy(&c), 0);
  snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
  assert_int_equal(system(cmd), 0);
}

/* Coupled: a restart of a directory without a checkpoint, refused with grid, gas, DEM,
 * coupling and the snapshot writers built; the first step's Courant guard, with the
 * spray, its tracker and monitors.csv too. */
static void test_refused_coupled(void **state) {
  const char *restart[] = {"time.end=0.001 s", "bed.mass=0.01 kg"};
  refused(restart, 2, PETSC_TRUE, "holds no usable checkpoint");
  const char *cfl[] = {"time.end=0.001 s", "time.max_cfl=1e-6", "bed.mass=0.01 kg"};
  refused(cfl, 3, PETSC_FALSE, "Courant number");
}

/* DEM-only: a restart of a directory without a checkpoint, the bed and the snapshot
 * series built. */
static void test_refused_dem(void **state) {
  const char *dem[] = {"gas.enabled=false", "spray.rate=0 g/min", "bed.mass=0.01 kg",
                       "time.end=0.001 s"};
  refused(dem, 4, PETSC_TRUE, "holds no usable checkpoint");
}

int main(int argc, char **argv) {
  if (PetscInitialize(&argc, &argv, NULL, NULL)) return 1;
  if (sb_error_install()) return 1;
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_schedule_intervals), cmocka_unit_test(test_schedule_below_step),
      cmocka_unit_test(test_schedule_end),       cmocka_unit_test(test_refused_coupled),
      cmocka_unit_test(test_refused_dem),
  };
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  PetscFinalize();
  return rc;
}
