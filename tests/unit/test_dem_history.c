/* Contact history across neighbour-list rebuilds and re-sorts: a cluster of parcels in
 * sustained frictional contact on a floor, run once with the list rebuilt and re-sorted
 * every step and once with the usual skin criterion, must give the same trajectories (to
 * round-off): the shear displacement and rolling torque follow each pair.  Without the
 * transfer, the rebuilt run would reset the springs at every step and drift apart. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "core/sb_error.h"
#include "dem/sb_dem.h"

typedef struct {
  double pair_shear;   /* m, largest |shear| of a touching pair */
  double wall_shear;   /* m, largest |shear| of a wall contact */
  double pair_sum[15]; /* per particle id: sum of the |shear| of its touching pairs */
  long n_pairs;
} History;

static double norm3(const double *a) {
  return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

static void run(int rebuild_every_step, double *xout, long long *builds, History *h) {
  SbDemOptions o;
  memset(&o, 0, sizeof o);
  o.timestep = 2e-5;
  o.skin = 1e-3;
  o.gravity = 9.81;
  o.pp = (SbMaterial){1e6, 0.22, 0.3, 0.3, 0.083};
  o.pw = (SbMaterial){2e6, 0.22, 0.3, 0.3, 0.028};
  SbDemParams par = sb_dem_params_from_options(&o);
  par.sort_every = 1;
  SbDem dem;
  assert_int_equal(sb_dem_create(&par, &dem), 0);
  SbWall w = sb_dem_wall_plane((double[3]){0, 0, 0}, (double[3]){0, 1, 0}, "floor");
  assert_int_equal(sb_dem_add_wall(dem, &w), 0);
  double r = 0.0013;
  /* a pyramid: 4 at the bottom (inserted in reverse x order so that sorting permutes), 1 on top */
  double pos[5][3] = {
      {0.0039, r, 0}, {0.0013, r, 0}, {-0.0013, r, 0}, {-0.0039, r, 0}, {0.0, 3.2 * r, 0.0002}};
  for (int k = 0; k < 5; k++)
    assert_int_equal(sb_dem_add(dem, pos[k], r, 1400, NULL), 0);
  SbParticles *p = sb_dem_particles(dem);
  for (int k = 0; k < 5; k++)
    p->v[3 * k] = 0.05 * (k - 2);
  for (int s = 0; s < 3000; s++) {
    if (rebuild_every_step) sb_dem_invalidate(dem);
    assert_int_equal(sb_dem_run(dem, 1), 0);
  }
  /* back to id order */
  for (int i = 0; i < p->n_owned; i++)
    for (int k = 0; k < 3; k++)
      xout[3 * p->id[i] + k] = p->x[3 * i + k];
  *builds = sb_dem_list_builds(dem);
  /* the springs the test is about: the pairs' and the floor's shear displacements */
  memset(h, 0, sizeof *h);
  SbPairRecord *rec = NULL;
  long cap = 0;
  assert_int_equal(sb_dem_history_export(dem, &rec, &cap, &h->n_pairs), 0);
  for (long k = 0; k < h->n_pairs; k++) {
    double s = norm3(rec[k].h.shear);
    h->pair_shear = fmax(h->pair_shear, s);
    h->pair_sum[rec[k].id[0]] += s;
    h->pair_sum[rec[k].id[1]] += s;
  }
  free(rec);
  for (int i = 0; i < p->n_owned * SB_WALL_SLOTS; i++)
    if (p->wall_hist[i].wall >= 0)
      h->wall_shear = fmax(h->wall_shear, norm3(p->wall_hist[i].shear));
  assert_int_equal(sb_dem_destroy(&dem), 0);
}

static void test_history(void **state) {
  double a[15], b[15];
  long long na, nb;
  History ha, hb;
  run(0, a, &na, &ha);
  run(1, b, &nb, &hb);
  double err = 0;
  for (int k = 0; k < 15; k++)
    err = fmax(err, fabs(a[k] - b[k]));
  printf("list builds %lld vs %lld; largest position difference %.3e m\n", na, nb, err);
  assert_true(nb > 1000 && na < nb);
  assert_true(err < 1e-12);
  /* The springs are loaded (without them the test would pass trivially): at the end a
   * pair still touches and parcels slide on the floor, with shear displacements of
   * 1e-7 m (mu F_n / k_t), far above round-off; and they are the same springs in both
   * runs, pair by pair. */
  double dsum = 0;
  for (int k = 0; k < 5; k++)
    dsum = fmax(dsum, fabs(ha.pair_sum[k] - hb.pair_sum[k]));
  printf("touching pairs %ld vs %ld; largest pair shear %.3e m, wall shear %.3e m; "
         "largest per-particle difference %.3e m\n",
         ha.n_pairs, hb.n_pairs, ha.pair_shear, ha.wall_shear, dsum);
  assert_int_equal(ha.n_pairs, hb.n_pairs);
  assert_true(ha.n_pairs >= 1);
  assert_true(ha.pair_shear > 1e-9 && ha.wall_shear > 1e-9);
  assert_true(dsum < 1e-12);
}

int main(void) {
  PetscInitializeNoArguments();
  sb_error_install();
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_history)};
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  PetscFinalize();
  return rc;
}
