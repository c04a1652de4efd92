/* The particle store's table of registered fields (dem/sb_particles.h): registration and
 * handles, a client's field and dem/'s own through growth of the store, sorting, the byte
 * entries of migration and halos, the values of new particles, a name registered twice,
 * registration after particles exist, and the checkpoint of every checkpointed field by
 * name (one that a checkpoint lacks is named in the error). */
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
#include "io/sb_checkpoint.h"

static char base[64];

static SbDem make_dem(void) {
  SbDemOptions o;
  memset(&o, 0, sizeof o);
  o.timestep = 1e-5;
  o.skin = 1e-3;
  o.gravity = 9.81;
  o.pp = (SbMaterial){1e6, 0.22, 0.3, 0.3, 0.083};
  o.pw = (SbMaterial){2e6, 0.22, 0.3, 0.3, 0.028};
  SbDemParams par = sb_dem_params_from_options(&o);
  SbDem dem;
  assert_int_equal(sb_dem_create(&par, &dem), 0);
  return dem;
}

static void add_n(SbDem dem, int n) {
  for (int i = 0; i < n; i++) {
    double x[3] = {0.01 * i, 0.02, -0.003 * i};
    assert_int_equal(sb_dem_add(dem, x, 1e-3, 1000, NULL), 0);
  }
}

/* A client's fields: doubles of width 3 with an initial value, an int64 that does not
 * move with the entry, and a struct. */
typedef struct {
  int a;
  double b;
} Pair;
static const double init_d = -1.5;
static const int64_t init_l = 42;
static const Pair init_s = {7, 0.25};
static const SbFieldSpec spec_d = {.name = "client_d",
                                   .type = SB_FIELD_DOUBLE,
                                   .width = 3,
                                   .init = &init_d,
                                   .unit = "m",
                                   .description = "a client's vector",
                                   .flags = SB_FIELD_MOVE | SB_FIELD_CHECKPOINT};
static const SbFieldSpec spec_l = {.name = "client_l",
                                   .type = SB_FIELD_INT64,
                                   .width = 1,
                                   .init = &init_l,
                                   .unit = "1",
                                   .description = "stays on its rank",
                                   .flags = 0};
static const SbFieldSpec spec_s = {.name = "client_s",
                                   .type = SB_FIELD_STRUCT,
                                   .size = sizeof(Pair),
                                   .width = 2,
                                   .init = &init_s,
                                   .unit = "1",
                                   .description = "a struct",
                                   .flags = SB_FIELD_MOVE};

static void test_register_and_defaults(void **state) {
  (void)state;
  SbDem dem = make_dem();
  SbParticles *p = sb_dem_particles(dem);
  /* dem/'s own fields are in the table, bound to the typed pointers */
  const char *own[] = {"id",     "x",    "v",        "omega",       "f",           "torque",
                       "radius", "mass", "inv_mass", "inv_inertia", "temperature", "wall_hist"};
  for (size_t k = 0; k < sizeof own / sizeof own[0]; k++)
    assert_true(sb_particles_lookup(p, own[k]) >= 0);
  assert_int_equal(sb_particles_lookup(p, "nonesuch"), -1);
  assert_null(sb_particles_doubles(p, "nonesuch"));
  assert_null(sb_particles_doubles(p, "id")); /* not doubles */
  SbField hd, hl, hs, again;
  assert_int_equal(sb_particles_register(p, &spec_d, &hd), 0);
  assert_int_equal(sb_particles_register(p, &spec_l, &hl), 0);
  assert_int_equal(sb_particles_register(p, &spec_s, &hs), 0);
  assert_int_equal(sb_particles_lookup(p, "client_d"), hd);
  assert_true(hd != hl && hl != hs);
  /* the same registration again: the same handle */
  assert_int_equal(sb_particles_register(p, &spec_d, &again), 0);
  assert_int_equal(again, hd);
  /* the same name with another width or type: an error */
  SbFieldSpec bad = spec_d;
  bad.width = 2;
  assert_int_not_equal(sb_particles_register(p, &bad, &again), 0);
  assert_non_null(strstr(sb_error_message(), "client_d registered twice"));
  sb_error_clear();
  bad = spec_d;
  bad.type = SB_FIELD_INT64;
  assert_int_not_equal(sb_particles_register(p, &bad, &again), 0);
  sb_error_clear();
  /* a snapshot field must be a scalar of doubles */
  bad = spec_l;
  bad.name = "client_bad";
  bad.flags = SB_FIELD_SNAPSHOT;
  assert_int_not_equal(sb_particles_register(p, &bad, &again), 0);
  sb_error_clear();
  /* new particles: every field's initial value, through growth past the first 1024 */
  add_n(dem, 3000);
  assert_true(p->cap >= 3000);
  assert_ptr_equal(p->x, sb_particles_field(p, sb_particles_lookup(p, "x")));
  assert_ptr_equal(p->wall_hist, sb_particles_field(p, sb_particles_lookup(p, "wall_hist")));
  assert_ptr_equal(p->temperature, sb_particles_doubles(p, "temperature"));
  const double *d = sb_particles_field(p, hd);
  const int64_t *l = sb_particles_field(p, hl);
  const Pair *s = sb_particles_field(p, hs);
  for (int i = 0; i < p->n_owned; i++) {
    assert_true(p->id[i] == i);
    assert_true(p->x[3 * i] == 0.01 * i && p->v[3 * i + 1] == 0 && p->f[3 * i + 2] == 0);
    assert_true(p->temperature[i] == 293.15);
    assert_true(fabs(p->mass[i] - 1000 * 4.0 / 3.0 * M_PI * 1e-9) < 1e-15);
    for (int k = 0; k < SB_WALL_SLOTS; k++)
      assert_int_equal(p->wall_hist[SB_WALL_SLOTS * i + k].wall, -1);
    for (int k = 0; k < 3; k++)
      assert_true(d[3 * i + k] == -1.5);
    assert_true(l[i] == 42);
    assert_int_equal(s[2 * i].a, 7);
    assert_true(s[2 * i + 1].b == 0.25);
  }
  assert_int_equal(sb_dem_destroy(&dem), 0);
}

static void test_register_late(void **state) {
  (void)state;
  SbDem dem = make_dem();
  SbParticles *p = sb_dem_particles(dem);
  add_n(dem, 1500);
  SbField hd;
  /* registered when 1500 particles exist: room for all, every one the initial value */
  assert_int_equal(sb_particles_register(p, &spec_d, &hd), 0);
  double *d = sb_particles_field(p, hd);
  for (int i = 0; i < 3 * p->n_owned; i++)
    assert_true(d[i] == -1.5);
  d[3 * 1499 + 2] = 5; /* the store grows: the values stay, the new particle gets -1.5 */
  add_n(dem, 1500);
  d = sb_particles_field(p, hd);
  assert_true(d[3 * 1499 + 2] == 5);
  for (int k = 0; k < 3; k++)
    assert_true(d[3 * 2999 + k] == -1.5);
  assert_int_equal(sb_dem_destroy(&dem), 0);
}

/* Every field of entry i set from a tag t. */
static void tag(SbParticles *p, SbField hd, SbField hl, SbField hs, int i, int t) {
  double *d = sb_particles_field(p, hd);
  int64_t *l = sb_particles_field(p, hl);
  Pair *s = sb_particles_field(p, hs);
  p->id[i] = 1000 + t;
  for (int k = 0; k < 3; k++) {
    p->x[3 * i + k] = t + 0.1 * k;
    d[3 * i + k] = -t - 0.5 * k;
  }
  p->temperature[i] = 300 + t;
  p->wall_hist[SB_WALL_SLOTS * i + 1] = (SbWallHist){t % 5, {t, 2.0 * t, 3.0 * t}, {0, 0, t}};
  l[i] = 10 * t;
  s[2 * i + 1] = (Pair){t, 0.5 * t};
}

static void check(const SbParticles *p, SbField hd, SbField hl, SbField hs, int i, int t,
                  int moved_only) {
  const double *d = sb_particles_field(p, hd);
  const int64_t *l = sb_particles_field(p, hl);
  const Pair *s = sb_particles_field(p, hs);
  assert_true(p->id[i] == 1000 + t);
  for (int k = 0; k < 3; k++) {
    assert_true(p->x[3 * i + k] == t + 0.1 * k);
    assert_true(d[3 * i + k] == -t - 0.5 * k);
  }
  assert_true(p->temperature[i] == 300 + t);
  const SbWallHist *w = &p->wall_hist[SB_WALL_SLOTS * i + 1];
  assert_int_equal(w->wall, t % 5);
  assert_true(w->shear[1] == 2.0 * t && w->roll[2] == t);
  assert_true(l[i] == (moved_only ? 42 : 10 * t)); /* client_l does not move */
  assert_int_equal(s[2 * i + 1].a, t);
  assert_true(s[2 * i + 1].b == 0.5 * t);
}

static void test_permute_pack(void **state) {
  (void)state;
  SbDem a = make_dem(), b = make_dem();
  SbParticles *p = sb_dem_particles(a), *q = sb_dem_particles(b);
  SbField hd, hl, hs, qd, ql, qs;
  assert_int_equal(sb_particles_register(p, &spec_d, &hd), 0);
  assert_int_equal(sb_particles_register(p, &spec_l, &hl), 0);
  assert_int_equal(sb_particles_register(p, &spec_s, &hs), 0);
  assert_int_equal(sb_particles_register(q, &spec_d, &qd), 0);
  assert_int_equal(sb_particles_register(q, &spec_l, &ql), 0);
  assert_int_equal(sb_particles_register(q, &spec_s, &qs), 0);
  const int n = 50;
  add_n(a, n);
  add_n(b, n);
  for (int i = 0; i < n; i++)
    tag(p, hd, hl, hs, i, i);
  /* permute: entry i takes what entry perm[i] held, in every field */
  int perm[50];
  for (int i = 0; i < n; i++)
    perm[i] = (7 * i + 3) % n;
  assert_int_equal(sb_particles_permute(p, perm, n), 0);
  for (int i = 0; i < n; i++)
    check(p, hd, hl, hs, i, perm[i], 0);
  /* an entry in transit: the moved fields' bytes (id 8, x 24, v 24, omega 24, f 24, torque
   * 24, radius, mass, inv_mass, inv_inertia, temperature 8 each, wall_hist, client_d 24,
   * client_s), client_l not */
  size_t es = sb_particles_entry_bytes(p);
  assert_int_equal(es,
                   8 + 5 * 24 + 5 * 8 + SB_WALL_SLOTS * sizeof(SbWallHist) + 24 + 2 * sizeof(Pair));
  assert_int_equal(sb_particles_entry_bytes(q), es);
  char *buf = malloc(es);
  assert_non_null(buf);
  for (int i = 0; i < n; i++) {
    sb_particles_pack(p, i, buf);
    sb_particles_unpack(q, n - 1 - i, buf);
  }
  free(buf);
  for (int i = 0; i < n; i++)
    check(q, qd, ql, qs, n - 1 - i, perm[i], 1);
  /* a move within the store copies every field, the unmoved one too */
  sb_particles_move(p, 0, 5);
  check(p, hd, hl, hs, 0, perm[5], 0);
  assert_int_equal(sb_dem_destroy(&a), 0);
  assert_int_equal(sb_dem_destroy(&b), 0);
}

static void test_checkpoint(void **state) {
  (void)state;
  char dir[128];
  snprintf(dir, sizeof dir, "%s/ck", base);
  char cmd[256];
  snprintf(cmd, sizeof cmd, "mkdir -p '%s'", dir);
  assert_int_equal(system(cmd), 0);
  SbDem a = make_dem();
  SbParticles *p = sb_dem_particles(a);
  SbField hd, hl, hs;
  assert_int_equal(sb_particles_register(p, &spec_d, &hd), 0);
  assert_int_equal(sb_particles_register(p, &spec_l, &hl), 0);
  assert_int_equal(sb_particles_register(p, &spec_s, &hs), 0);
  add_n(a, 20);
  for (int i = 0; i < 20; i++)
    tag(p, hd, hl, hs, i, 3 * i);
  SbCheckpoint ck;
  assert_int_equal(sb_checkpoint_open_write(dir, 1, &ck), 0);
  assert_int_equal(sb_dem_checkpoint_write(a, ck), 0);
  assert_int_equal(sb_checkpoint_close(&ck), 0);
  /* the datasets of the store before the table, by field name */
  assert_int_equal(sb_checkpoint_open_latest(dir, &ck), 0);
  const char *names[] = {
      "dem/id",          "dem/x",       "dem/temperature", "dem/wall_hist", "dem/wall_hist_wall",
      "dem/inv_inertia", "dem/client_d"};
  for (size_t k = 0; k < sizeof names / sizeof names[0]; k++)
    assert_true(sb_checkpoint_has(ck, names[k]));
  assert_false(sb_checkpoint_has(ck, "dem/client_l")); /* not checkpointed */
  size_t nd;
  assert_int_equal(sb_checkpoint_size(ck, "dem/client_d", &nd), 0);
  assert_int_equal(nd, 60);
  /* read back into a store of the same fields (client_l: not in the file, keeps its own) */
  SbDem b = make_dem();
  SbParticles *q = sb_dem_particles(b);
  SbField qd, ql, qs;
  assert_int_equal(sb_particles_register(q, &spec_d, &qd), 0);
  assert_int_equal(sb_particles_register(q, &spec_l, &ql), 0);
  assert_int_equal(sb_particles_register(q, &spec_s, &qs), 0);
  assert_int_equal(sb_dem_checkpoint_read(b, ck), 0);
  assert_int_equal(q->n_owned, 20);
  const double *d = sb_particles_field(q, qd);
  for (int i = 0; i < 20; i++) {
    assert_true(q->id[i] == 1000 + 3 * i);
    assert_true(q->x[3 * i + 2] == 3 * i + 0.2);
    assert_true(d[3 * i + 1] == -3 * i - 0.5);
    assert_true(q->temperature[i] == 300 + 3 * i);
    assert_int_equal(q->wall_hist[SB_WALL_SLOTS * i + 1].wall, (3 * i) % 5);
    assert_true(q->wall_hist[SB_WALL_SLOTS * i + 1].shear[2] == 9.0 * i);
    assert_int_equal(q->wall_hist[SB_WALL_SLOTS * i].wall, -1);
  }
  assert_int_equal(sb_dem_destroy(&b), 0);
  /* a store with a checkpointed field the file lacks: a user error naming it */
  SbDem c = make_dem();
  SbFieldSpec extra = spec_d;
  extra.name = "client_new";
  extra.description = "added later";
  SbField hx;
  assert_int_equal(sb_particles_register(sb_dem_particles(c), &extra, &hx), 0);
  assert_int_equal(sb_dem_checkpoint_read(c, ck), SB_ERR_USER);
  assert_non_null(strstr(sb_error_message(), "no particle field client_new"));
  sb_error_clear();
  assert_int_equal(sb_dem_destroy(&c), 0);
  assert_int_equal(sb_checkpoint_close(&ck), 0);
  assert_int_equal(sb_dem_destroy(&a), 0);
}

int main(void) {
  PetscInitializeNoArguments();
  sb_error_install();
  snprintf(base, sizeof base, "/tmp/sb-dem-fields-XXXXXX");
  if (!mkdtemp(base)) return 1;
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_register_and_defaults), cmocka_unit_test(test_register_late),
      cmocka_unit_test(test_permute_pack), cmocka_unit_test(test_checkpoint)};
  int rc = cmocka_run_group_tests(tests, NULL, NULL);
  char cmd[128];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", base);
  if (system(cmd)) rc = 1;
  PetscFinalize();
  return rc;
}
