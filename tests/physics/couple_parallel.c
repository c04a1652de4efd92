/* ctest: ranks 2 4 */
/* The coupled CFD-DEM step on several ranks (couple/sb_exchange.h, dem/sb_dem_mpi.h)
 * changes the trajectories by round-off only.  A bubbling bed of 2000 parcels (650 um
 * particles, delta_CG = 4, Beetstra drag) at 60 degC in a 5.46 cm square duct under N2 at
 * 85 degC and 2.5 u_mf (Wen-Yu), 7.8 mm cells, random initial velocities of 0.3 m/s; the particles
 * decomposed with the gas grid (sb_grid's boxes: the cross-section cut, 2 ranks: x in halves, 4
 * ranks: x and z), run for STEPS CFD steps of 5e-4 s (5 DEM sub-steps each) on all ranks of
 * PETSC_COMM_WORLD and on rank 0 alone; every EVERY steps positions and temperatures are compared
 * by id.
 *  - The decomposition machinery on one rank (PETSC_COMM_SELF: migration by id, the
 *    per-parcel coupling state carried in the store's registered fields) gives bitwise the serial
 *    trajectories and temperatures.
 *  - On N ranks, the void fraction, drag and heat sources near a rank boundary are summed
 *    in another order (ghost contributions added to their owners) and the DEM forces too,
 *    so the trajectories differ by round-off that the bed's chaos amplifies.  Yardstick: the
 *    serial run with every initial position scaled by 1 + 1e-15 (a few ulps).  Asserted:
 *    while that perturbation's effect is below 1e-3 d, N ranks never drift further from
 *    the serial run (max |dx| / d by id); up to step 40 the positions agree within 1e-7 d
 *    and the temperatures within 1e-9 K.  Measured (2 and 4 ranks): 2.0e-12 and 4.5e-12 d
 *    at step 20, 1.1e-9 and 1.7e-9 d at step 40, where the perturbed serial run is at
 *    3.8e-10 and 4.1e-8 d; by step 60-80 the bed's chaos has grown both to the scale of the
 *    parcels (1e-2 d), so "the same trajectories for 100 CFD steps" holds in this sense
 *    only.
 *    The pressure is solved to 1e-14 here: at the default gas.ksp_rtol = 1e-9 the
 *    decompositions differ by the solver's tolerance (1.8e-11 d after 20 steps against
 *    1.7e-14 for the perturbation, without agitation).
 *    A parcel whose drag or heat is lost or counted twice near a boundary, or a source left
 *    in a ghost cell, is an O(1) effect on that parcel within one step.
 *  - The exchange's energy balance (gas lost = particles gained) holds on N ranks as on
 *    one, to 1e-10 relative.
 *  - Parcels did migrate between ranks and every rank held parcels, so the comparison means
 *    something.
 * Run under `mpirun -np 2` and `-np 4` (ctest physics/couple_parallel_np2, _np4). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "couple/sb_monitor.h"
#include "couple_common.h"
#include "dem/sb_dem_mpi.h"
#include <stdlib.h>

#define NPART 2000
#define STEPS 100
#define EVERY 20
#define NCHK  (STEPS / EVERY + 1)

static const double AX = 0.0546, HT = 0.2, CELL = 0.0078, DPAR = 4 * CPL_DP;

typedef struct {
  SbGrid grid;
  SbGas gas;
  SbDem dem;
  SbDemMpi mp;
  SbCouple cpl;
} Bed;

static void bed_create(MPI_Comm comm, int decompose, double perturb, Bed *b) {
  double rho = sb_thermo_density(CPL_T85, 101325, 0), mu = sb_thermo_viscosity(CPL_T85, 0);
  double umf = sb_closure_umf_wenyu(CPL_DP, CPL_RHO, rho, mu);
  SbApparatus app = cpl_box(AX, AX, HT);
  SbGasConfig gc = cpl_gas_config(CPL_T85, rho * 2.5 * umf * AX * AX);
  SbDemParams dp = cpl_dem_params();
  SbCoupleConfig cc = cpl_config("beetstra", 4);
  gc.ksp_rtol = 1e-14; /* the pressure to round-off: the default 1e-9 differs by its tolerance */
  memset(b, 0, sizeof *b);
  assert_int_equal(sb_grid_create(comm, &app, CELL, &b->grid), 0);
  assert_int_equal(sb_grid_finalize(b->grid), 0);
  assert_int_equal(sb_gas_create(b->grid, &gc, &b->gas), 0);
  assert_int_equal(sb_dem_create(&dp, &b->dem), 0);
  assert_int_equal(cpl_box_bed(b->dem, AX, AX, HT, NPART, DPAR, 5), 0);
  sb_dem_randomize_velocities(b->dem, 0.3, 11); /* the same on every rank: parcels migrate */
  SbParticles *p = sb_dem_particles(b->dem);
  for (int i = 0; i < p->n_owned; i++) {
    p->temperature[i] = 333.15;
    for (int d = 0; d < 3; d++)
      p->x[3 * i + d] *= 1 + perturb;
  }
  if (decompose) {
    assert_int_equal(
        sb_dem_mpi_create_da(b->dem, b->grid->da, b->grid->origin, b->grid->h, 1, &b->mp), 0);
    assert_int_equal(sb_dem_mpi_distribute(b->mp), 0);
  }
  assert_int_equal(sb_couple_create(b->gas, b->dem, &cc, &b->cpl), 0);
}

static void bed_destroy(Bed *b) {
  assert_int_equal(sb_couple_destroy(&b->cpl), 0);
  assert_int_equal(sb_dem_mpi_destroy(&b->mp), 0);
  assert_int_equal(sb_dem_destroy(&b->dem), 0);
  assert_int_equal(sb_gas_destroy(&b->gas), 0);
  assert_int_equal(sb_grid_destroy(&b->grid), 0);
}

/* Positions (3) and temperature (1) by id into out (4 * NPART), on rank 0 of the bed. */
static void state_by_id(Bed *b, double *out) {
  if (!b->mp) {
    SbParticles *p = sb_dem_particles(b->dem);
    assert_int_equal(p->n_owned, NPART);
    for (int i = 0; i < p->n_owned; i++) {
      memcpy(&out[4 * p->id[i]], &p->x[3 * i], 3 * sizeof(double));
      out[4 * p->id[i] + 3] = p->temperature[i];
    }
    return;
  }
  SbDemGathered g;
  int rank;
  MPI_Comm_rank(b->grid->comm, &rank);
  assert_int_equal(sb_dem_mpi_gather(b->mp, &g), 0);
  if (rank == 0) {
    const double *T = sb_dem_gathered_scalar(&g, "temperature");
    assert_non_null(T);
    assert_int_equal(g.n, NPART);
    for (int i = 0; i < g.n; i++) {
      assert_true(g.id[i] >= 0 && g.id[i] < NPART);
      memcpy(&out[4 * g.id[i]], &g.x[3 * i], 3 * sizeof(double));
      out[4 * g.id[i] + 3] = T[i];
    }
  }
  sb_dem_gathered_free(&g);
}

/* max |dx| / d and max |dT| (K) over the parcels. */
static void diff(const double *a, const double *b, double *dx, double *dT) {
  *dx = *dT = 0;
  for (int i = 0; i < NPART; i++) {
    for (int d = 0; d < 3; d++)
      *dx = fmax(*dx, fabs(a[4 * i + d] - b[4 * i + d]) / DPAR);
    *dT = fmax(*dT, fabs(a[4 * i + 3] - b[4 * i + 3]));
  }
}

/* Runs a bed; rank 0 of comm gets the states at the check points and the last energy error. */
static void run(MPI_Comm comm, int decompose, double perturb, double *st, double *eerr,
                long long *migrated, int *min_owned) {
  Bed b;
  bed_create(comm, decompose, perturb, &b);
  int no = sb_dem_particles(b.dem)->n_owned;
  MPI_Allreduce(&no, min_owned, 1, MPI_INT, MPI_MIN, comm);
  for (int c = 0; c < NCHK; c++) {
    for (int s = 0; c && s < EVERY; s++)
      assert_int_equal(sb_couple_step(b.cpl), 0);
    state_by_id(&b, &st[4 * NPART * c]);
  }
  SbCoupleMonitor m;
  assert_int_equal(sb_couple_monitor(b.cpl, &m), 0);
  *eerr = m.energy_error;
  *migrated = 0;
  if (b.mp) {
    SbDemMpiCounters k;
    sb_dem_mpi_counters(b.mp, &k);
    MPI_Allreduce(&k.migrated, migrated, 1, MPI_LONG_LONG, MPI_SUM, comm);
  }
  bed_destroy(&b);
}

static void test_parallel(void **state) {
  int rank, size;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  size_t n = (size_t)4 * NPART * NCHK;
  double *par = malloc(sizeof(double) * n), *one = malloc(sizeof(double) * n),
         *ser = malloc(sizeof(double) * n), *prt = malloc(sizeof(double) * n);
  assert_true(par && one && ser && prt);
  double e_par, e_one, e_ser, e_prt;
  long long mig, mig1, mig0;
  int minown, minown1;
  run(PETSC_COMM_WORLD, 1, 0, par, &e_par, &mig, &minown);
  if (rank == 0) {
    run(PETSC_COMM_SELF, 1, 0, one, &e_one, &mig1, &minown1);
    run(PETSC_COMM_SELF, 0, 0, ser, &e_ser, &mig0, &minown1);
    run(PETSC_COMM_SELF, 0, 1e-15, prt, &e_prt, &mig0, &minown1);
    printf("  %d rank(s): %lld entries migrated, the fewest parcels on a rank at the start %d\n",
           size, mig, minown);
    printf("  energy error (gas lost vs particles gained): %d ranks %.2e, serial %.2e\n", size,
           e_par, e_ser);
    printf("  max |x - x_serial| / d and |T - T_serial| by id: 1 rank with the decomposition,\n"
           "  %d ranks, serial with positions perturbed by 1e-15\n"
           "  step   1 rank (x, T)      %d ranks (x, T)            perturbed (x, T)\n",
           size, size);
    for (int c = 0; c < NCHK; c++) {
      double d1, t1, dn, tn, dp, tp;
      const size_t o = (size_t)4 * NPART * c;
      diff(&one[o], &ser[o], &d1, &t1);
      diff(&par[o], &ser[o], &dn, &tn);
      diff(&prt[o], &ser[o], &dp, &tp);
      printf("  %4d   %.1e %.1e      %.3e %.3e      %.3e %.3e\n", c * EVERY, d1, t1, dn, tn, dp,
             tp);
      assert_true(d1 == 0 && t1 == 0);
      if (dp < 1e-3) assert_true(dn <= dp);
      if (c * EVERY <= 40) {
        assert_true(dn < 1e-7);
        assert_true(tn < 1e-9);
      }
    }
    assert_true(fabs(e_par) < 1e-10 && fabs(e_ser) < 1e-10);
    if (size > 1) {
      assert_true(mig > 0);
      assert_true(minown > 0);
    }
  }
  free(par);
  free(one);
  free(ser);
  free(prt);
}

int main(int argc, char **argv) {
  if (PetscInitialize(&argc, &argv, NULL, NULL)) return 1;
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_parallel)};
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  PetscFinalize();
  return rc;
}
