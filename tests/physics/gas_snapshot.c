/* Gas snapshots (src/io/sb_snapshot_gas.c): the HDF5 datasets read back with the HDF5
 * library equal the fields (natural ordering, x fastest), the XDMF files describe them,
 * and time averages over a window of a steady flow equal its fields. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include <hdf5.h>
#include <stdlib.h>
#include "gas_common.h"
#include "io/sb_snapshot_gas.h"
#include <string.h>

static void read_dataset(const char *file, const char *name, int rank, hsize_t *dims,
                         double **data) {
  hid_t f = H5Fopen(file, H5F_ACC_RDONLY, H5P_DEFAULT);
  assert_true(f >= 0);
  hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
  assert_true(d >= 0);
  hid_t sp = H5Dget_space(d);
  assert_int_equal(H5Sget_simple_extent_ndims(sp), rank);
  H5Sget_simple_extent_dims(sp, dims, NULL);
  hsize_t n = 1;
  for (int r = 0; r < rank; r++)
    n *= dims[r];
  *data = malloc(n * sizeof(double));
  assert_true(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, *data) >= 0);
  H5Sclose(sp);
  H5Dclose(d);
  H5Fclose(f);
}

/* Snapshot 2 (cell types given): io/'s reader finds the grid and time; cell_type holds
 * the grid's types with the walls (solid next to fluid) and the inlet row told apart;
 * every field is the solver's in the gas cells and NaN elsewhere; units attributes. */
static void check_cells(const char *dir, SbGrid grid, Vec T, Vec U) {
  char file[512];
  snprintf(file, sizeof file, "%s/gas_000002.h5", dir);
  hid_t h = H5Fopen(file, H5F_ACC_RDONLY, H5P_DEFAULT);
  assert_true(h >= 0);
  SbGasSnapInfo g;
  assert_int_equal(sb_snapshot_gas_info(h, &g), 0);
  for (int d = 0; d < 3; d++) {
    assert_int_equal(g.n[d], grid->n[d]);
    assert_true(g.origin[d] == grid->origin[d]);
  }
  assert_true(g.h == grid->h && g.t == 0.06);
  PetscInt n0 = grid->n[0], n1 = grid->n[1], nc = n0 * n1;
  double *ct = malloc(sizeof *ct * nc), *t = malloc(sizeof *t * nc),
         *u = malloc(sizeof *u * 3 * nc);
  const PetscScalar *Ta, *Ua;
  VecGetArrayRead(T, &Ta);
  VecGetArrayRead(U, &Ua);
  int count[5] = {0}, nan = 0;
  for (PetscInt k = 0; k < grid->n[2]; k++) {
    assert_int_equal(sb_snapshot_gas_read_layer(h, "cell_type", &g, (int)k, 1, ct), 0);
    assert_int_equal(sb_snapshot_gas_read_layer(h, "T", &g, (int)k, 1, t), 0);
    assert_int_equal(sb_snapshot_gas_read_layer(h, "U", &g, (int)k, 3, u), 0);
    for (PetscInt j = 0; j < n1; j++)
      for (PetscInt i = 0; i < n0; i++) {
        PetscInt c = j * n0 + i, q = k * nc + c;
        SbCellType gt = sb_grid_cell_type(grid, i, j, k);
        int want = gt;
        if (gt == SB_CELL_FLUID && j == 0) want = SB_SNAP_CELL_INLET;
        if (gt == SB_CELL_SOLID)
          for (int d = 0; d < 6; d++) {
            PetscInt a[3] = {i, j, k};
            a[d / 2] += d % 2 ? 1 : -1;
            if (a[d / 2] >= 0 && a[d / 2] < grid->n[d / 2] &&
                sb_grid_cell_type(grid, a[0], a[1], a[2]) == SB_CELL_FLUID)
              want = SB_SNAP_CELL_WALL;
          }
        assert_int_equal((int)ct[c], want);
        count[want]++;
        if (sb_snapshot_cell_is_gas(ct[c])) {
          assert_true(t[c] == Ta[q] && u[3 * c] == Ua[3 * q] && u[3 * c + 2] == Ua[3 * q + 2]);
        } else {
          assert_true(isnan(t[c]) && isnan(u[3 * c]) && isnan(u[3 * c + 1]));
          nan++;
        }
      }
  }
  printf("  cell types: %d solid, %d fluid, %d outlet, %d wall, %d inlet; %d cells NaN\n", count[0],
         count[1], count[2], count[3], count[4], nan);
  assert_true(count[1] > 0 && count[2] > 0 && count[3] > 0 && count[4] > 0);
  assert_int_equal(nan, count[0] + count[2] + count[3]);
  VecRestoreArrayRead(T, &Ta);
  VecRestoreArrayRead(U, &Ua);
  hid_t ds = H5Dopen2(h, "T", H5P_DEFAULT), a = H5Aopen(ds, "units", H5P_DEFAULT);
  hid_t ty = H5Aget_type(a);
  char units[16] = "";
  assert_true(H5Tget_size(ty) < sizeof units);
  assert_true(H5Aread(a, ty, units) >= 0);
  assert_string_equal(units, "K");
  H5Tclose(ty);
  H5Aclose(a);
  H5Dclose(ds);
  H5Fclose(h);
  free(ct);
  free(t);
  free(u);
}

static void test_snapshot(void **state) {
  const double h = 5e-3;
  SbApparatus app = gas_test_box(0.02, 0.03, 0.04);
  SbGrid grid;
  SbGas gas;
  SbGasConfig cfg = gas_test_config(0);
  cfg.inlet_T = 340;
  cfg.mass_flow = 1.1 * 0.2 * 0.02 * 0.03;
  assert_int_equal(sb_grid_create(PETSC_COMM_SELF, &app, h, &grid), 0);
  assert_int_equal(sb_grid_finalize(grid), 0);
  assert_int_equal(sb_gas_create(grid, &cfg, &gas), 0);
  for (int s = 0; s < 10; s++)
    assert_int_equal(sb_gas_step(gas, 2e-3), 0);
  DM dm3;
  Vec T, p, U;
  assert_int_equal(sb_grid_create_dm(grid, 3, DMDA_STENCIL_STAR, &dm3), 0);
  DMCreateGlobalVector(grid->da, &T);
  VecDuplicate(T, &p);
  DMCreateGlobalVector(dm3, &U);
  sb_gas_get_field(gas, SB_GAS_FIELD_T, T);
  sb_gas_get_field(gas, SB_GAS_FIELD_P, p);
  sb_gas_get_velocity(gas, U);
  char dir[] = "/tmp/sb_gas_snapXXXXXX";
  assert_non_null(mkdtemp(dir));
  SbGasSnapshot snap;
  assert_int_equal(
      sb_snapshot_gas_create(PETSC_COMM_SELF, dir, "gas", grid->n, grid->origin, h, &snap), 0);
  SbSnapshotField f[3] = {
      {"T", T, 1, "K", "gas temperature"}, {"p", p, 1, "Pa", NULL}, {"U", U, 3, "m/s", NULL}};
  PetscInt idx;
  assert_int_equal(sb_snapshot_gas_write(snap, 0.02, 3, f, &idx), 0);
  assert_int_equal(sb_snapshot_gas_write(snap, 0.04, 3, f, &idx), 0);
  assert_int_equal(idx, 1);
  /* with the grid's cell types: "/cell_type" and the fields blanked outside the gas */
  Vec ty;
  VecDuplicate(T, &ty);
  sb_gas_get_field(gas, SB_GAS_FIELD_FLAG, ty);
  assert_int_equal(sb_snapshot_gas_set_cells(snap, ty), 0);
  assert_int_equal(sb_snapshot_gas_write(snap, 0.06, 3, f, &idx), 0);
  sb_snapshot_gas_destroy(&snap);
  check_cells(dir, grid, T, U);
  VecDestroy(&ty);
  char file[512];
  snprintf(file, sizeof file, "%s/gas_000001.h5", dir);
  hsize_t dims[4];
  double *data;
  const PetscScalar *t, *u;
  read_dataset(file, "/T", 3, dims, &data);
  printf("  /T dims %d x %d x %d (grid %d x %d x %d)\n", (int)dims[0], (int)dims[1], (int)dims[2],
         (int)grid->n[2], (int)grid->n[1], (int)grid->n[0]);
  assert_int_equal(dims[0], grid->n[2]);
  assert_int_equal(dims[1], grid->n[1]);
  assert_int_equal(dims[2], grid->n[0]);
  VecGetArrayRead(T, &t);
  double err = 0;
  for (PetscInt q = 0; q < grid->n[0] * grid->n[1] * grid->n[2]; q++)
    err = fmax(err, fabs(data[q] - t[q]));
  /* one known cell: (i,j,k) = (2,3,1) is at natural index (k n1 + j) n0 + i */
  PetscInt q0 = (1 * grid->n[1] + 3) * grid->n[0] + 2;
  printf("  max |file - field| of T: %.1e; T(2,3,1) = %.6f K\n", err, data[q0]);
  assert_true(err == 0);
  assert_true(data[q0] > 293 && data[q0] <= 340);
  VecRestoreArrayRead(T, &t);
  free(data);
  read_dataset(file, "/U", 4, dims, &data);
  assert_int_equal(dims[3], 3);
  VecGetArrayRead(U, &u);
  err = 0;
  for (PetscInt q = 0; q < 3 * grid->n[0] * grid->n[1] * grid->n[2]; q++)
    err = fmax(err, fabs(data[q] - u[q]));
  assert_true(err == 0);
  VecRestoreArrayRead(U, &u);
  free(data);
  /* XDMF: the series lists both snapshots with their cell-data dimensions */
  snprintf(file, sizeof file, "%s/gas.xmf", dir);
  FILE *x = fopen(file, "r");
  assert_non_null(x);
  char buf[20000];
  size_t n = fread(buf, 1, sizeof buf - 1, x);
  buf[n] = 0;
  fclose(x);
  char want[128];
  snprintf(want, sizeof want, "Dimensions=\"%d %d %d\"", (int)grid->n[2] + 1, (int)grid->n[1] + 1,
           (int)grid->n[0] + 1);
  assert_non_null(strstr(buf, want));
  assert_non_null(strstr(buf, "gas_000000.h5:/T"));
  assert_non_null(strstr(buf, "gas_000001.h5:/U"));
  assert_non_null(strstr(buf, "<Time Value=\"0.04\"/>"));
  /* Time average over a window of a steady flow (keep stepping until it is steady). */
  for (int s = 0; s < 300; s++)
    assert_int_equal(sb_gas_step(gas, 2e-3), 0);
  assert_int_equal(sb_gas_average_start(gas), 0);
  for (int s = 0; s < 20; s++)
    assert_int_equal(sb_gas_step(gas, 2e-3), 0);
  Vec avg;
  VecDuplicate(T, &avg);
  assert_int_equal(sb_gas_get_average(gas, SB_GAS_FIELD_T, avg), 0);
  sb_gas_get_field(gas, SB_GAS_FIELD_T, T);
  VecAXPY(avg, -1, T);
  double dmax;
  VecNorm(avg, NORM_INFINITY, &dmax);
  printf("  window %.3f s: max |mean T - T| = %.2e K (steady flow)\n", sb_gas_average_time(gas),
         dmax);
  assert_true(fabs(sb_gas_average_time(gas) - 0.04) < 1e-12);
  assert_true(dmax < 1e-3);
  const char *made[] = {"gas_000000.h5",  "gas_000001.h5",  "gas_000002.h5", "gas_000000.xmf",
                        "gas_000001.xmf", "gas_000002.xmf", "gas.xmf"};
  for (size_t q = 0; q < sizeof made / sizeof made[0]; q++) {
    snprintf(file, sizeof file, "%s/%s", dir, made[q]);
    remove(file);
  }
  remove(dir);
  VecDestroy(&avg);
  VecDestroy(&T);
  VecDestroy(&p);
  VecDestroy(&U);
  DMDestroy(&dm3);
  sb_gas_destroy(&gas);
  sb_grid_destroy(&grid);
}

int main(int argc, char **argv) {
  PetscInitialize(&argc, &argv, NULL, NULL);
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_snapshot)};
  int r = cmocka_run_group_tests(tests, NULL, NULL);
  PetscFinalize();
  return r;
}
