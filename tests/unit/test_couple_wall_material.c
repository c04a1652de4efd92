/* The front and back walls of a box (normal to z) have their own contact material,
 * dem.front_back_wall (issue 25):
 *  - the case keys default to the resolved dem.particle_wall values, exactly; set ones
 *    are read;
 *  - couple/sb_walls_build gives the walls normal to z material 1, every other wall 0
 *    (straight and tapered box);
 *  - friction per material: a parcel pressed onto a wall of material 1 with friction 0
 *    slides on at its speed, one on a wall of material 0 with friction 0.3 decelerates at
 *    mu g; with the materials' frictions swapped the roles swap;
 *  - the elastic energy of a wall contact (both diagnostics) uses the wall's material;
 *  - with the default front_back_wall values, and with distinct ones that no contact
 *    uses, every force of a bed in a box is bit for bit the single-material result. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "core/sb_case.h"
#include "core/sb_error.h"
#include "couple/sb_walls_build.h"
#include "dem/sb_dem.h"

static SbDemOptions options(double mu_pw, double mu_fb) {
  SbDemOptions o;
  memset(&o, 0, sizeof o);
  o.timestep = 2e-5;
  o.skin = 1e-3;
  o.gravity = 9.81;
  o.pp = (SbMaterial){1e6, 0.22, 0.3, 0.3, 0.083};
  o.pw = (SbMaterial){2e6, 0.22, 0.3, mu_pw, 0};
  o.fb = (SbMaterial){2e6, 0.22, 0.3, mu_fb, 0};
  return o;
}

static void test_case_keys(void **state) {
  const char *text = "dem = { particle_wall = { youngs_modulus = \"1.23456789e8 Pa\";"
                     " poisson_ratio = 0.3; restitution = 0.9; friction = 0.17;"
                     " rolling_friction = 0.0123; }; };";
  SbCase c;
  SbDemOptions o;
  assert_int_equal(sb_case_load_string(text, "t.cfg", &c), 0);
  assert_int_equal(sb_dem_read_options(c, &o), 0);
  assert_memory_equal(&o.fb, &o.pw, sizeof o.pw); /* exactly the resolved values */
  assert_true(o.pw.youngs_modulus == 1.23456789e8 && o.pw.friction == 0.17);
  assert_int_equal(sb_case_destroy(&c), 0);
  assert_int_equal(sb_case_load_string("dem = { front_back_wall = { friction = 0.05; "
                                       "youngs_modulus = \"70 GPa\"; }; };",
                                       "t.cfg", &c),
                   0);
  assert_int_equal(sb_dem_read_options(c, &o), 0);
  assert_true(o.fb.friction == 0.05 && o.fb.youngs_modulus == 7e10);
  assert_true(o.fb.restitution == o.pw.restitution && o.fb.rolling_friction == 0.028);
  assert_int_equal(sb_case_destroy(&c), 0);
}

static void check_box_materials(const SbApparatus *a, int expect_sides) {
  SbWallsGeometry g = {.apparatus = a, .spray = NULL};
  SbDemOptions o = options(0.3, 0.3);
  SbDemParams par = sb_dem_params_from_options(&o);
  SbDem dem;
  assert_int_equal(sb_dem_create(&par, &dem), 0);
  assert_int_equal(sb_walls_build(&g, dem), 0);
  assert_int_equal(sb_dem_n_walls(dem), 2 + expect_sides);
  int nfb = 0;
  for (int k = 0; k < sb_dem_n_walls(dem); k++) {
    const SbWall *w = sb_dem_wall(dem, k);
    int z = !strncmp(w->name, "side-z", 6);
    assert_int_equal(w->material, z ? SB_WALL_MAT_FRONT_BACK : SB_WALL_MAT_WALL);
    nfb += z;
  }
  assert_int_equal(nfb, expect_sides / 2);
  assert_int_equal(sb_dem_destroy(&dem), 0);
}

static void test_build_materials(void **state) {
  SbApparatus a;
  memset(&a, 0, sizeof a);
  a.shape = SB_SHAPE_BOX;
  a.base_length = a.top_length = 0.044;
  a.base_width = a.top_width = 0.01;
  a.height = 0.12;
  check_box_materials(&a, 4);
  a.top_length = 0.08;
  a.top_width = 0.02;
  a.taper_height = 0.05;
  check_box_materials(&a, 8); /* tapered below, straight above */
  a.shape = SB_SHAPE_CYLINDER;
  a.base_diameter = a.top_diameter = 0.1;
  check_box_materials(&a, 1); /* plate, lid, side: all material 0 */
}

/* A parcel pressed by gravity g (along -axis) onto the wall at x[axis] = 0, sliding along
 * `along` at v0 for 0.02 s: its speed along `along` afterwards. */
static double slide(int axis, int along, int material, double mu_pw, double mu_fb) {
  SbDemOptions o = options(mu_pw, mu_fb);
  SbDemParams par = sb_dem_params_from_options(&o);
  par.gravity[0] = par.gravity[1] = par.gravity[2] = 0;
  par.gravity[axis] = -9.81;
  SbDem dem;
  assert_int_equal(sb_dem_create(&par, &dem), 0);
  double p0[3] = {-0.05, -0.05, -0.05}, e1[3] = {0}, e2[3] = {0};
  p0[axis] = 0;
  e1[(axis + 1) % 3] = 0.1;
  e2[(axis + 2) % 3] = 0.1;
  SbWall w = sb_dem_wall_rect(p0, e1, e2, "wall");
  w.material = material;
  assert_int_equal(sb_dem_add_wall(dem, &w), 0);
  const double r = 0.0013, v0 = 0.5;
  double x[3] = {0, 0, 0};
  x[axis] = r;
  assert_int_equal(sb_dem_add(dem, x, r, 1400, NULL), 0);
  SbParticles *p = sb_dem_particles(dem);
  p->v[along] = v0;
  assert_int_equal(sb_dem_run(dem, 1000), 0);
  double v = p->v[along];
  assert_true(fabs(p->x[axis] - r) < 0.01 * r); /* it stayed on the wall */
  assert_int_equal(sb_dem_destroy(&dem), 0);
  return v;
}

static void test_friction_per_material(void **state) {
  const double v0 = 0.5, t = 0.02, dv = 0.3 * 9.81 * t; /* sliding: mu g t */
  /* the front/back wall frictionless, the others mu = 0.3 */
  double vz = slide(2, 0, SB_WALL_MAT_FRONT_BACK, 0.3, 0.0);
  double vx = slide(0, 2, SB_WALL_MAT_WALL, 0.3, 0.0);
  printf("mu_fb = 0 on a z-wall: %.15g m/s; mu_pw = 0.3 on an x-wall: %.6f m/s (mu g t: %.6f)\n",
         vz, vx, v0 - dv);
  assert_true(vz == v0); /* no tangential force at all */
  assert_true(fabs((v0 - vx) / dv - 1) < 0.05);
  /* swapped: material 1 now has the friction, material 0 none */
  double vz2 = slide(2, 0, SB_WALL_MAT_FRONT_BACK, 0.0, 0.3);
  double vx2 = slide(0, 2, SB_WALL_MAT_WALL, 0.0, 0.3);
  printf("swapped: z-wall %.6f m/s, x-wall %.15g m/s\n", vz2, vx2);
  assert_true(fabs((v0 - vz2) / dv - 1) < 0.05);
  assert_true(vx2 == v0);
}

/* A parcel at rest on a wall of material `material` whose Young's modulus is Y_fb (the
 * others' 2e6 Pa): both elastic energies against 8/15 Y* sqrt(r) delta^(5/2). */
static void test_elastic_energy(void **state) {
  for (int material = 0; material < SB_WALL_MATERIALS; material++) {
    SbDemOptions o = options(0.3, 0.3);
    o.fb.youngs_modulus = 2e7;
    SbDemParams par = sb_dem_params_from_options(&o);
    SbDem dem;
    assert_int_equal(sb_dem_create(&par, &dem), 0);
    SbWall w = sb_dem_wall_rect((double[3]){-0.05, 0, -0.05}, (double[3]){0, 0, 0.1},
                                (double[3]){0.1, 0, 0}, "floor");
    w.material = material;
    assert_int_equal(sb_dem_add_wall(dem, &w), 0);
    const double r = 0.0013;
    assert_int_equal(sb_dem_add(dem, (double[3]){0, 0.999 * r, 0}, r, 1400, NULL), 0);
    assert_int_equal(sb_dem_run(dem, 1), 0);
    SbParticles *p = sb_dem_particles(dem);
    const double delta = r - p->x[1];
    const double ye = material ? par.fb.y_eff : par.pw.y_eff;
    const double expect = 8.0 / 15.0 * ye * sqrt(r) * pow(delta, 2.5);
    SbDemStats s, sh;
    double sum_rel;
    int npc;
    sb_dem_stats(dem, &s);
    sb_dem_stats_share(dem, &sh, &sum_rel, &npc);
    printf("material %d: elastic %.6e J, share %.6e J, expected %.6e J\n", material, s.elastic,
           sh.elastic, expect);
    assert_int_equal(s.wall_contacts, 1);
    assert_true(fabs(s.elastic / expect - 1) < 1e-12);
    assert_true(fabs(sh.elastic / expect - 1) < 1e-12);
    assert_int_equal(sb_dem_destroy(&dem), 0);
  }
}

/* Agitated parcels (0.3 m/s) in a 44 x 10 mm box (walls by sb_walls_build); single = 1:
 * every wall forced to material 0; clear_z: 60 parcels in one row along x at z = 0, 3.8 mm
 * clear of the z-walls, 400 steps (else 300 filling the box, 3000 steps: long enough that
 * two batches for equal materials, which reorder a corner parcel's wall forces, show in
 * the last bits).  Forces, positions and wall impulses. */
typedef struct {
  double f[3 * 300], x[3 * 300], J[16][3];
  int n, nwalls;
} BoxRun;

static void run_box(const SbDemOptions *o, int single, int clear_z, BoxRun *out) {
  SbApparatus a;
  memset(&a, 0, sizeof a);
  a.shape = SB_SHAPE_BOX;
  a.base_length = a.top_length = 0.044;
  a.base_width = a.top_width = 0.01;
  a.height = 0.12;
  SbWallsGeometry g = {.apparatus = &a, .spray = NULL};
  SbDemParams par = sb_dem_params_from_options(o);
  SbDem tmp, dem;
  assert_int_equal(sb_dem_create(&par, &tmp), 0);
  assert_int_equal(sb_walls_build(&g, tmp), 0);
  assert_int_equal(sb_dem_create(&par, &dem), 0);
  for (int k = 0; k < sb_dem_n_walls(tmp); k++) {
    SbWall w = *sb_dem_wall(tmp, k);
    if (single) w.material = SB_WALL_MAT_WALL;
    assert_int_equal(sb_dem_add_wall(dem, &w), 0);
  }
  assert_int_equal(sb_dem_destroy(&tmp), 0);
  const double r = 0.001;
  SbDemInsert ins = {.n = 300,
                     .radius = r,
                     .density = 2500,
                     .lo = {-0.022, 0, -0.005},
                     .hi = {0.022, 0.12, 0.005},
                     .gap = 0.05,
                     .speed = 0.3,
                     .seed = 7,
                     .inside = sb_walls_inside,
                     .ctx = &g};
  if (clear_z) {
    ins.lo[2] = -1.2 * r;
    ins.hi[2] = 1.2 * r;
    ins.n = 60;
  }
  assert_int_equal(sb_dem_insert(dem, &ins), 0);
  assert_int_equal(sb_dem_run(dem, clear_z ? 400 : 3000), 0);
  SbParticles *p = sb_dem_particles(dem);
  out->n = p->n_owned;
  assert_true(out->n <= 300);
  memcpy(out->f, p->f, 3 * sizeof(double) * (size_t)out->n);
  memcpy(out->x, p->x, 3 * sizeof(double) * (size_t)out->n);
  out->nwalls = sb_dem_n_walls(dem);
  for (int k = 0; k < out->nwalls; k++)
    sb_dem_wall_impulse(dem, k, out->J[k]);
  assert_int_equal(sb_dem_destroy(&dem), 0);
}

/* box_sides' order after plate and lid: x-, z-, x+, z+ */
static double z_wall_impulse(const BoxRun *a) {
  return fabs(a->J[3][2]) + fabs(a->J[5][2]);
}

static void test_default_is_single_material(void **state) {
  static BoxRun a, b;
  SbDemOptions o = options(0.3, 0.3);
  o.pw.rolling_friction = o.fb.rolling_friction = 0.028;
  run_box(&o, 0, 0, &a);
  run_box(&o, 1, 0, &b);
  printf("default: %d parcels, %d walls, z-wall impulse %.3e N s\n", a.n, a.nwalls,
         z_wall_impulse(&a));
  assert_int_equal(a.n, 300);
  assert_int_equal(a.nwalls, 6);
  assert_true(z_wall_impulse(&a) > 0); /* the comparison covers contacts of material 1 */
  assert_memory_equal(a.f, b.f, 3 * sizeof(double) * (size_t)a.n);
  assert_memory_equal(a.x, b.x, 3 * sizeof(double) * (size_t)a.n);
  assert_memory_equal(a.J, b.J, sizeof a.J[0] * (size_t)a.nwalls);
  /* distinct front/back values that no contact uses: still the single-material forces */
  SbDemOptions o2 = o;
  o2.fb.friction = 0.9;
  o2.fb.youngs_modulus = 5e7;
  run_box(&o2, 0, 1, &a);
  run_box(&o2, 1, 1, &b);
  assert_int_equal(a.n, 60);
  assert_true(z_wall_impulse(&a) == 0);
  assert_true(fabs(a.J[2][0]) + fabs(a.J[4][0]) > 0); /* x-walls touched */
  assert_memory_equal(a.f, b.f, 3 * sizeof(double) * (size_t)a.n);
  assert_memory_equal(a.x, b.x, 3 * sizeof(double) * (size_t)a.n);
  assert_memory_equal(a.J, b.J, sizeof a.J[0] * (size_t)a.nwalls);
  /* those values on the z-walls of the full box: a different result */
  run_box(&o2, 0, 0, &a);
  run_box(&o2, 1, 0, &b);
  assert_true(memcmp(a.x, b.x, 3 * sizeof(double) * (size_t)a.n) != 0);
}

int main(void) {
  PetscInitializeNoArguments();
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_case_keys), cmocka_unit_test(test_build_materials),
      cmocka_unit_test(test_friction_per_material), cmocka_unit_test(test_elastic_energy),
      cmocka_unit_test(test_default_is_single_material)};
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  PetscFinalize();
  return rc;
}
