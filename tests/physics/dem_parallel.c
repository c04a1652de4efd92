/* ctest: ranks 2 4 */
/* The DEM decomposition (dem/sb_dem_mpi.h) changes the trajectories by round-off only: an
 * agitated bed of 2000 parcels (2.6 mm, Table 4 materials, random velocities of 0.5 m/s,
 * gravity) falling in a closed 5 cm box, 600 steps of 1e-4 s (120 coupling intervals of
 * Table 4's 5e-4 s), run on all ranks of PETSC_COMM_WORLD (boxes of a 10^3-cell grid: 2
 * ranks cut x in halves, 4 ranks cut x unevenly and y through the bed) and on rank 0
 * alone; every 50 steps the positions are compared by id.
 *  - The machinery on one rank (migration and pair history by id at every rebuild, lists
 *    re-sorted) gives bitwise the serial trajectories: the history follows the ids.
 *  - On N ranks the forces on a particle are summed in another order.  The difference
 *    grows with the bed's chaos, a factor ~30-300 per 50 steps (measured max |dx|/d: 2e-13
 *    at step 50, 5e-12 at 100, 1e-9 at 150, 7e-7 at 200, O(1e-2) from 250 on, where it
 *    saturates at the scale of the particles).  The yardstick is the same serial run with
 *    its initial velocities scaled by 1 + 1e-15 (five ulps): asserted, N ranks never drift
 *    further from the serial run than that perturbation does while it is below 1e-3 d
 *    (measured: 3 to 200 times less), and < 1e-11 d, kinetic energy to 1e-12 and contacts
 *    exactly up to step 100.  A missed halo contact, a lost or sign-flipped history or a
 *    force applied twice is an O(overlap / d) = 1e-3 effect within one step.
 *  - At step 600, long after saturation, the same state statistically: kinetic energy
 *    within 20 %, contacts within 5 % (measured 1-2 % and < 0.5 %).
 *  - The bed is distributed by the boxes (checked by hand); particles did migrate and
 *    halos did exist, so that the comparison means something.
 *  - Owned entries and halo copies keep the registered fields of their id (dem/'s
 *    temperature and three fields a client registers: doubles of width 2, int, int64).
 * Run under `mpirun -np 2` and `-np 4` (ctest physics/dem_parallel_np2, _np4); on one rank
 * the comparison is of the serial run with itself.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "dem/sb_dem_mpi.h"

#define NPART  2000
#define RADIUS 0.0013
#define L      0.05
#define STEPS  600
#define EVERY  50
#define NCHK   (STEPS / EVERY + 1)

static SbDem make_bed(double perturb) {
  SbDemOptions o;
  SbDem dem;
  memset(&o, 0, sizeof o);
  o.timestep = 1e-4;
  o.skin = 5e-4;
  o.gravity = 9.81;
  o.sort_interval = 10;
  o.pp = (SbMaterial){1e6, 0.22, 0.051, 0.3, 0.083};
  o.pw = (SbMaterial){2e6, 0.22, 0.051, 0.3, 0.028};
  SbDemParams par = sb_dem_params_from_options(&o);
  assert_int_equal(sb_dem_create(&par, &dem), 0);
  const double h = 0.5 * L;
  double pts[6][3] = {{-h, 0, 0}, {h, 0, 0}, {0, 0, 0}, {0, L, 0}, {0, 0, -h}, {0, 0, h}};
  double nrm[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int k = 0; k < 6; k++) {
    SbWall w = sb_dem_wall_plane(pts[k], nrm[k], "box");
    assert_int_equal(sb_dem_add_wall(dem, &w), 0);
  }
  SbDemInsert ins = {.n = NPART,
                     .radius = RADIUS,
                     .density = 1400,
                     .lo = {-h, 0, -h},
                     .hi = {h, L, h},
                     .gap = 0.05,
                     .speed = 0.5,
                     .seed = 7};
  assert_int_equal(sb_dem_insert(dem, &ins), 0);
  SbParticles *p = sb_dem_particles(dem);
  for (int i = 0; i < 3 * p->n_owned; i++)
    p->v[i] *= 1 + perturb;
  return dem;
}

/* positions by id, 3 * NPART */
static void positions_by_id(const SbDemGathered *g, double *out) {
  assert_int_equal(g->n, NPART);
  for (int i = 0; i < g->n; i++) {
    assert_true(g->id[i] >= 0 && g->id[i] < NPART);
    memcpy(&out[3 * g->id[i]], &g->x[3 * i], 3 * sizeof(double));
  }
}

static void serial_positions(SbDem dem, double *out) {
  SbParticles *p = sb_dem_particles(dem);
  assert_int_equal(p->n_owned, NPART);
  for (int i = 0; i < p->n_owned; i++)
    memcpy(&out[3 * p->id[i]], &p->x[3 * i], 3 * sizeof(double));
}

static double max_diff(const double *a, const double *b) {
  double m = 0;
  for (int k = 0; k < 3 * NPART; k++)
    m = fmax(m, fabs(a[k] - b[k]));
  return m / (2 * RADIUS);
}

/* A decomposition of the 10^3 cells of 5 mm over the box for `size` ranks. */
static SbDemDecomp decomposition(int size, const PetscInt **ranges) {
  static const PetscInt lx4[2] = {4, 6}, ly4[2] = {2, 8};
  SbDemDecomp dc = {.origin = {-0.5 * L, 0, -0.5 * L}, .h = L / 10, .n = {10, 10, 10}};
  dc.m[0] = size;
  dc.m[1] = dc.m[2] = 1;
  if (size == 4) {
    dc.m[0] = dc.m[1] = 2;
    ranges[0] = lx4;
    ranges[1] = ly4;
  }
  for (int d = 0; d < 3; d++)
    dc.l[d] = ranges[d];
  return dc;
}

/* Runs the bed decomposed over comm; rank 0 gets the positions at each check point. */
/* Fields registered by a client (dem/sb_particles.h) after the bed exists, as the spray
 * and the coupling register theirs, and dem/'s temperature, set from each parcel's id: a
 * DEM-only run does not change them, and migration and halos must carry them (every moved
 * field of the store's table: doubles of width 2, ints, 64-bit ints). */
static SbField tag_d, tag_i, tag_l;

static void set_tags(SbDem dem) {
  SbParticles *p = sb_dem_particles(dem);
  const SbFieldSpec fd = {.name = "test_d", .type = SB_FIELD_DOUBLE, .width = 2, .unit = "kg",
                          .flags = SB_FIELD_MOVE},
                    fi = {.name = "test_i", .type = SB_FIELD_INT, .width = 1, .unit = "1",
                          .flags = SB_FIELD_MOVE},
                    fl = {.name = "test_l", .type = SB_FIELD_INT64, .width = 1, .unit = "1",
                          .flags = SB_FIELD_MOVE};
  assert_int_equal(sb_particles_register(p, &fd, &tag_d), 0);
  assert_int_equal(sb_particles_register(p, &fi, &tag_i), 0);
  assert_int_equal(sb_particles_register(p, &fl, &tag_l), 0);
  double *d = sb_particles_field(p, tag_d);
  int *w = sb_particles_field(p, tag_i);
  int64_t *l = sb_particles_field(p, tag_l);
  for (int i = 0; i < p->n_owned; i++) {
    int64_t id = p->id[i];
    p->temperature[i] = 300 + 0.5 * (double)id;
    d[2 * i] = 1e-9 * (double)(id + 1);
    d[2 * i + 1] = 2e-9 * (double)(id + 1);
    w[i] = (int)(id & 1);
    l[i] = 7 * id + 1;
  }
}

static void check_tags(SbDem dem) {
  SbParticles *p = sb_dem_particles(dem);
  const double *d = sb_particles_field(p, tag_d);
  const int *w = sb_particles_field(p, tag_i);
  const int64_t *l = sb_particles_field(p, tag_l);
  for (int i = 0; i < p->n_owned + p->n_halo; i++) {
    int64_t id = p->id[i];
    assert_true(p->temperature[i] == 300 + 0.5 * (double)id);
    assert_true(d[2 * i] == 1e-9 * (double)(id + 1));
    assert_true(d[2 * i + 1] == 2e-9 * (double)(id + 1));
    assert_int_equal(w[i], (int)(id & 1));
    assert_true(l[i] == 7 * id + 1);
  }
}

static void run_decomposed(MPI_Comm comm, double *pos, SbDemStats *st, long long *migrated,
                           long long *halos) {
  int size, rank;
  const PetscInt *ranges[3] = {NULL, NULL, NULL};
  MPI_Comm_size(comm, &size);
  MPI_Comm_rank(comm, &rank);
  SbDem dem = make_bed(0);
  set_tags(dem);
  SbDemDecomp dc = decomposition(size, ranges);
  SbDemMpi mp;
  assert_int_equal(sb_dem_mpi_create(comm, dem, &dc, 1, &mp), 0);
  long long mig = 0, hal = 0;
  for (int c = 0; c < NCHK; c++) {
    assert_int_equal(sb_dem_run(dem, c ? EVERY : 0), 0);
    check_tags(dem);
    if (c == 0) { /* just distributed: each parcel on the rank of its box, by hand */
      SbParticles *p = sb_dem_particles(dem);
      for (int i = 0; i < p->n_owned; i++) {
        int b[3];
        for (int d = 0; d < 3; d++) {
          double lo = dc.origin[d];
          b[d] = 0;
          for (int k = 0; k < dc.m[d] - 1; k++) {
            lo += dc.h * (dc.l[d] ? dc.l[d][k] : dc.n[d] / dc.m[d] + (k < dc.n[d] % dc.m[d]));
            if (p->x[3 * i + d] >= lo) b[d] = k + 1;
          }
        }
        assert_int_equal(b[0] + dc.m[0] * (b[1] + dc.m[1] * b[2]), rank);
        assert_int_equal(sb_dem_mpi_owner(mp, &p->x[3 * i]), rank);
      }
    }
    SbDemGathered g;
    assert_int_equal(sb_dem_mpi_gather(mp, &g), 0);
    if (rank == 0) positions_by_id(&g, &pos[3 * NPART * c]);
    sb_dem_gathered_free(&g);
    assert_int_equal(sb_dem_mpi_stats(mp, &st[c]), 0);
    SbDemMpiCounters k;
    sb_dem_mpi_counters(mp, &k);
    hal += k.halo_sent;
  }
  SbDemMpiCounters k;
  sb_dem_mpi_counters(mp, &k);
  MPI_Allreduce(&k.migrated, &mig, 1, MPI_LONG_LONG, MPI_SUM, comm);
  MPI_Allreduce(MPI_IN_PLACE, &hal, 1, MPI_LONG_LONG, MPI_SUM, comm);
  *migrated = mig;
  *halos = hal;
  assert_int_equal(sb_dem_mpi_destroy(&mp), 0);
  assert_int_equal(sb_dem_destroy(&dem), 0);
}

static void test_parallel(void **state) {
  int rank, size;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  double *par = malloc(sizeof(double) * 3 * NPART * NCHK);
  double *one = malloc(sizeof(double) * 3 * NPART * NCHK);
  double *ser = malloc(sizeof(double) * 3 * NPART * NCHK);
  double *prt = malloc(sizeof(double) * 3 * NPART * NCHK);
  SbDemStats spar[NCHK], sone[NCHK], sser[NCHK];
  long long mig, hal;
  assert_non_null(par);
  assert_non_null(one);
  assert_non_null(ser);
  run_decomposed(PETSC_COMM_WORLD, par, spar, &mig, &hal);
  if (rank == 0) {
    long long mig1, hal1;
    run_decomposed(PETSC_COMM_SELF, one, sone, &mig1, &hal1);
    SbDem dem = make_bed(0), alt = make_bed(1e-15);
    for (int c = 0; c < NCHK; c++) {
      assert_int_equal(sb_dem_run(dem, c ? EVERY : 0), 0);
      assert_int_equal(sb_dem_run(alt, c ? EVERY : 0), 0);
      serial_positions(alt, &prt[3 * NPART * c]);
      serial_positions(dem, &ser[3 * NPART * c]);
      sb_dem_stats(dem, &sser[c]);
      /* the share of one rank is the whole */
      SbDemStats sh;
      double sum_rel;
      int npc;
      sb_dem_stats_share(dem, &sh, &sum_rel, &npc);
      assert_int_equal(sh.contacts, sser[c].contacts);
      assert_int_equal(sh.wall_contacts, sser[c].wall_contacts);
      assert_true(fabs(sh.elastic - sser[c].elastic) <= 1e-9 * sser[c].elastic + 1e-300);
      assert_true(sh.max_overlap == sser[c].max_overlap);
    }
    printf(
        "  %d rank(s): %lld entries migrated, %lld halo copies sent (sum over the check points)\n",
        size, mig, hal);
    printf(
        "  max |x - x_serial| / d by id: 1 rank with the machinery, %d ranks, serial with initial\n"
        "  velocities perturbed by 1e-15; kinetic energy difference; contacts serial, %d ranks\n"
        "  step  1 rank      %d ranks        perturbed        E_kin rel.     contacts\n",
        size, size, size);
    for (int c = 0; c < NCHK; c++) {
      double d1 = max_diff(&one[3 * NPART * c], &ser[3 * NPART * c]);
      double dn = max_diff(&par[3 * NPART * c], &ser[3 * NPART * c]);
      double dp = max_diff(&prt[3 * NPART * c], &ser[3 * NPART * c]);
      double ek = fabs(spar[c].kinetic - sser[c].kinetic) / sser[c].kinetic;
      printf("  %4d  %.1e     %.3e      %.3e        %.2e       %d, %d\n", c * EVERY, d1, dn, dp, ek,
             sser[c].contacts, spar[c].contacts);
      assert_true(d1 == 0);
      assert_int_equal(sone[c].contacts, sser[c].contacts);
      if (dp < 1e-3) assert_true(dn <= dp);
      if (c * EVERY <= 100) {
        assert_true(dn < 1e-11);
        assert_true(ek < 1e-12);
        assert_int_equal(spar[c].contacts, sser[c].contacts);
      }
    }
    /* long after saturation: the same state in the statistical sense */
    const SbDemStats *a = &spar[NCHK - 1], *b = &sser[NCHK - 1];
    printf("  step %d: kinetic energy %.4e J (%d ranks) %.4e J (serial); contacts %d, %d\n", STEPS,
           a->kinetic, size, b->kinetic, a->contacts, b->contacts);
    assert_true(fabs(a->kinetic - b->kinetic) < 0.2 * b->kinetic);
    assert_true(abs(a->contacts - b->contacts) < 0.05 * b->contacts);
    if (size > 1) {
      assert_true(mig > 20);
      assert_true(hal > 100);
    }
    assert_int_equal(sb_dem_destroy(&dem), 0);
    assert_int_equal(sb_dem_destroy(&alt), 0);
  }
  free(par);
  free(prt);
  free(one);
  free(ser);
}

int main(int argc, char **argv) {
  PetscInitialize(&argc, &argv, NULL, NULL);
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_parallel)};
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  PetscFinalize();
  return rc;
}
