/* The DEM decomposition's pieces on one rank (dem/sb_dem_mpi.h; several ranks:
 * tests/physics/dem_parallel.c):
 *  - ownership on one rank: every point, outside the grid and NaN included, is rank 0's
 *    (the boxes of several ranks: tests/physics/dem_parallel.c);
 *  - inconsistent decompositions (box counts against ranks, ranges against cells) are
 *    refused;
 *  - the history by id: a bed of frictional parcels in sustained contact run with the
 *    machinery attached (every rebuild exports the pair history by id, rebuilds the lists
 *    without carry-over, re-sorts them and restores it) is bitwise the serial run, and
 *    the monitors reduced by the machinery equal the serial ones. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "core/sb_error.h"
#include "dem/sb_dem_mpi.h"

static void test_owner(void **state) {
  SbDemOptions o;
  memset(&o, 0, sizeof o);
  o.timestep = 1e-5;
  o.skin = 1e-3;
  o.pp = o.pw = (SbMaterial){1e6, 0.22, 0.3, 0.3, 0.0};
  SbDemParams par = sb_dem_params_from_options(&o);
  SbDem dem;
  SbDemMpi m;
  assert_int_equal(sb_dem_create(&par, &dem), 0);
  /* one rank: every point is rank 0 */
  SbDemDecomp dc = {.origin = {-1, 0, -1}, .h = 0.5, .n = {4, 6, 4}, .m = {1, 1, 1}};
  assert_int_equal(sb_dem_mpi_create(PETSC_COMM_SELF, dem, &dc, 1, &m), 0);
  assert_int_equal(sb_dem_mpi_owner(m, (double[3]){0.3, 2.0, -0.9}), 0);
  assert_int_equal(sb_dem_mpi_owner(m, (double[3]){1e9, -1e9, NAN}), 0);
  assert_int_equal(sb_dem_mpi_destroy(&m), 0);
  /* a decomposition for 6 ranks is refused on 1 */
  PetscInt ly[3] = {1, 2, 3};
  SbDemDecomp bad = {.origin = {0, 0, 0}, .h = 1, .n = {4, 6, 4}, .m = {2, 3, 1}};
  bad.l[1] = ly;
  PetscPushErrorHandler(PetscReturnErrorHandler, NULL);
  assert_int_not_equal(sb_dem_mpi_create(PETSC_COMM_SELF, dem, &bad, 1, &m), 0);
  /* ranges that do not cover the cells are refused */
  PetscInt ly2[1] = {5};
  SbDemDecomp bad2 = {.origin = {0, 0, 0}, .h = 1, .n = {4, 6, 4}, .m = {1, 1, 1}};
  bad2.l[1] = ly2;
  assert_int_not_equal(sb_dem_mpi_create(PETSC_COMM_SELF, dem, &bad2, 1, &m), 0);
  PetscPopErrorHandler();
  assert_int_equal(sb_dem_destroy(&dem), 0);
}

static SbDem pile(void) {
  SbDemOptions o;
  memset(&o, 0, sizeof o);
  o.timestep = 2e-5;
  o.skin = 2e-4; /* small: many rebuilds */
  o.gravity = 9.81;
  o.sort_interval = 2;
  o.pp = (SbMaterial){1e6, 0.22, 0.3, 0.3, 0.083};
  o.pw = (SbMaterial){2e6, 0.22, 0.3, 0.3, 0.028};
  SbDemParams par = sb_dem_params_from_options(&o);
  SbDem dem;
  assert_int_equal(sb_dem_create(&par, &dem), 0);
  SbWall w = sb_dem_wall_plane((double[3]){0, 0, 0}, (double[3]){0, 1, 0}, "floor");
  assert_int_equal(sb_dem_add_wall(dem, &w), 0);
  SbDemInsert ins = {.n = 200,
                     .radius = 0.0013,
                     .density = 1400,
                     .lo = {-0.01, 0, -0.01},
                     .hi = {0.01, 0.05, 0.01},
                     .gap = 0.02,
                     .speed = 0.1,
                     .seed = 3};
  assert_int_equal(sb_dem_insert(dem, &ins), 0);
  return dem;
}

static void test_history_by_id(void **state) {
  SbDem a = pile(), b = pile();
  SbDemDecomp dc = {.origin = {-0.01, 0, -0.01}, .h = 0.005, .n = {4, 10, 4}, .m = {1, 1, 1}};
  SbDemMpi m;
  assert_int_equal(sb_dem_mpi_create(PETSC_COMM_SELF, b, &dc, 1, &m), 0);
  for (int c = 0; c < 20; c++) {
    assert_int_equal(sb_dem_run(a, 100), 0);
    assert_int_equal(sb_dem_run(b, 100), 0);
  }
  SbParticles *pa = sb_dem_particles(a), *pb = sb_dem_particles(b);
  assert_int_equal(pa->n_owned, pb->n_owned);
  double xa[600], xb[600], err = 0;
  for (int i = 0; i < pa->n_owned; i++) {
    memcpy(&xa[3 * pa->id[i]], &pa->x[3 * i], 3 * sizeof(double));
    memcpy(&xb[3 * pb->id[i]], &pb->x[3 * i], 3 * sizeof(double));
  }
  for (int k = 0; k < 600; k++)
    err = fmax(err, fabs(xa[k] - xb[k]));
  SbDemStats sa, sb;
  SbDemMpiCounters k;
  sb_dem_stats(a, &sa);
  assert_int_equal(sb_dem_mpi_stats(m, &sb), 0);
  sb_dem_mpi_counters(m, &k);
  printf("list builds %lld (%lld rebuilds by the machinery), %d contacts; largest position "
         "difference %.3e m\n",
         sb_dem_list_builds(b), k.rebuilds, sa.contacts, err);
  assert_true(k.rebuilds > 20);
  assert_true(sa.contacts > 100);
  assert_true(err == 0);
  assert_int_equal(sa.contacts, sb.contacts);
  assert_int_equal(sa.wall_contacts, sb.wall_contacts);
  assert_true(sa.kinetic == sb.kinetic);
  assert_true(sa.max_overlap == sb.max_overlap);
  assert_true(fabs(sa.elastic - sb.elastic) <= 1e-12 * sa.elastic);
  SbDemGathered g;
  assert_int_equal(sb_dem_mpi_gather(m, &g), 0);
  assert_int_equal(g.n, 200);
  for (int i = 0; i < g.n; i++) {
    assert_int_equal(g.id[i], i);
    assert_true(g.x[3 * i + 1] == xa[3 * i + 1]);
  }
  sb_dem_gathered_free(&g);
  assert_int_equal(sb_dem_mpi_destroy(&m), 0);
  assert_int_equal(sb_dem_destroy(&a), 0);
  assert_int_equal(sb_dem_destroy(&b), 0);
}

int main(void) {
  PetscInitializeNoArguments();
  sb_error_install();
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_owner),
                                     cmocka_unit_test(test_history_by_id)};
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  PetscFinalize();
  return rc;
}
