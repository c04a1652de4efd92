/* The contact kernel only ever takes square roots of positive numbers: no errno. */
#include "dem/sb_dem_grow.h"
#pragma GCC optimize("no-math-errno")
#include "dem/sb_dem.h"
#include "core/sb_geom.h"
#include "core/sb_error.h"
#include "core/sb_log.h"
#include "core/sb_events.h"
#include "dem/sb_dem_contact.h"
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SB_MAX_WALLS 32

struct SbDem_ {
  SbDemParams par;
  SbContactMat mpp, mpw[SB_WALL_MATERIALS]; /* particle-particle; particle-wall by material */
  int nmat;                                 /* wall materials with distinct coefficients */
  SbParticles p;
  SbWall walls[SB_MAX_WALLS];
  int wall_mat[SB_MAX_WALLS]; /* each wall's index into mpw: its material, or 0 where that
                                 material's coefficients equal particle_wall's (one batch,
                                 the operations of a single material) */
  int nwalls;
  double wall_impulse[SB_MAX_WALLS][3]; /* N s, each wall on this rank's own particles */
  /* half Verlet list, CSR by particle */
  int *nb_start;
  int *nb_j;               /* partner of each entry (j > i) */
  unsigned char *nb_touch; /* 1 while the pair is in contact */
  SbPair *pairs;           /* history of each entry */
  long npairs, cappairs;
  int *old_start;
  int *old_j;
  unsigned char *old_touch;
  SbPair *old_pairs;
  long old_cap;
  uint32_t *wall_mask;
  double *x0;
  /* cells */
  int *cell_start, *cell_items, *cell_of, *inv;
  long cell_cap;
  int list_n; /* particles in the list */
  int need_build, forces_valid;
  long long steps, builds;
  double t;
  double elastic, max_overlap, max_overlap_rel, mean_overlap_rel;
  int contacts, wall_contacts, slot_overflow;
  SbDemForceHook hook;
  void *hook_ctx;
  SbDemSyncHook sync; /* the decomposition (dem/sb_dem_mpi.h), NULL: serial */
  void *sync_ctx;
  double time_pairs, time_walls, time_lists, time_integrate, time_hook; /* s, wall clock */
};

static int contact_mat_equal(const SbContactMat *a, const SbContactMat *b) {
  return a->kn_c == b->kn_c && a->kt_c == b->kt_c && a->gn_c == b->gn_c && a->gt_c == b->gt_c &&
         a->mu == b->mu && a->mur == b->mur;
}

static SbContactMat contact_mat(const SbHertzCoeffs *c) {
  SbContactMat m;
  double f = -2.0 * sqrt(5.0 / 6.0) * c->beta;
  m.kn_c = 4.0 / 3.0 * c->y_eff;
  m.kt_c = 8.0 * c->g_eff;
  m.gn_c = f * sqrt(2.0 * c->y_eff);
  m.gt_c = f * sqrt(8.0 * c->g_eff);
  m.mu = c->friction;
  m.mur = c->rolling;
  return m;
}

SbDemParams sb_dem_params_from_options(const SbDemOptions *o) {
  SbDemParams p;
  memset(&p, 0, sizeof p);
  p.dt = o->timestep;
  p.skin = o->skin;
  p.gravity[1] = -o->gravity;
  const SbMaterial *a = &o->pp, *w = &o->pw;
  const SbMaterial *fb = o->fb.youngs_modulus > 0 ? &o->fb : &o->pw;
  p.pp =
      sb_closure_hertz_coeffs(a->youngs_modulus, a->poisson_ratio, a->youngs_modulus,
                              a->poisson_ratio, a->restitution, a->friction, a->rolling_friction);
  p.pw =
      sb_closure_hertz_coeffs(a->youngs_modulus, a->poisson_ratio, w->youngs_modulus,
                              w->poisson_ratio, w->restitution, w->friction, w->rolling_friction);
  p.fb = sb_closure_hertz_coeffs(a->youngs_modulus, a->poisson_ratio, fb->youngs_modulus,
                                 fb->poisson_ratio, fb->restitution, fb->friction,
                                 fb->rolling_friction);
  p.sort_every = o->sort_interval > 0 ? (int)o->sort_interval : 0;
  p.youngs_modulus = a->youngs_modulus < w->youngs_modulus ? a->youngs_modulus : w->youngs_modulus;
  if (fb->youngs_modulus < p.youngs_modulus) p.youngs_modulus = fb->youngs_modulus;
  p.poisson_ratio = a->poisson_ratio;
  return p;
}

/* The wall history in a checkpoint as before the field table: the slots' wall indices
 * ("<name>_wall", ints) and their shear and rolling springs ("<name>", 6 doubles each). */
static PetscErrorCode wall_hist_write(SbCheckpoint ck, const char *name, size_t n,
                                      const void *data) {
  const SbWallHist *h = data;
  char nw[64];
  int *wall;
  double *hist;
  PetscFunctionBegin;
  snprintf(nw, sizeof nw, "%s_wall", name);
  PetscCall(PetscMalloc2(n ? n : 1, &wall, 6 * (n ? n : 1), &hist));
  for (size_t s = 0; s < n; s++) {
    wall[s] = h[s].wall;
    memcpy(&hist[6 * s], h[s].shear, 3 * sizeof(double));
    memcpy(&hist[6 * s + 3], h[s].roll, 3 * sizeof(double));
  }
  PetscErrorCode ierr = sb_checkpoint_write_ints(ck, nw, n, wall);
  if (!ierr) ierr = sb_checkpoint_write_doubles(ck, name, 6 * n, hist);
  PetscCall(PetscFree2(wall, hist));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

static PetscErrorCode wall_hist_read(SbCheckpoint ck, const char *name, size_t n, void *data) {
  SbWallHist *h = data;
  char nw[64];
  int *wall;
  double *hist;
  PetscFunctionBegin;
  snprintf(nw, sizeof nw, "%s_wall", name);
  PetscCall(PetscMalloc2(n ? n : 1, &wall, 6 * (n ? n : 1), &hist));
  PetscErrorCode ierr = sb_checkpoint_read_ints(ck, nw, n, wall);
  if (!ierr) ierr = sb_checkpoint_read_doubles(ck, name, 6 * n, hist);
  for (size_t s = 0; !ierr && s < n; s++) {
    h[s].wall = wall[s];
    memcpy(h[s].shear, &hist[6 * s], 3 * sizeof(double));
    memcpy(h[s].roll, &hist[6 * s + 3], 3 * sizeof(double));
  }
  PetscCall(PetscFree2(wall, hist));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

/* dem/'s own fields, each bound to its typed pointer of SbParticles; all move with the
 * entry and are checkpointed (datasets "dem/<name>", as before the table). */
/* clang-format off */
static PetscErrorCode dem_fields_register(SbParticles *p) {
  const unsigned mc = SB_FIELD_MOVE | SB_FIELD_CHECKPOINT;
  const double t0 = 293.15;
  const SbWallHist free_slot = {.wall = -1};
  const struct {
    SbFieldSpec s;
    size_t off;
  } f[] = {
      {{.name = "id", .type = SB_FIELD_INT64, .width = 1, .unit = "1",
        .description = "stable particle id", .flags = mc}, offsetof(SbParticles, id)},
      {{.name = "x", .type = SB_FIELD_DOUBLE, .width = 3, .unit = "m",
        .description = "position", .flags = mc}, offsetof(SbParticles, x)},
      {{.name = "v", .type = SB_FIELD_DOUBLE, .width = 3, .unit = "m/s",
        .description = "velocity", .flags = mc}, offsetof(SbParticles, v)},
      {{.name = "omega", .type = SB_FIELD_DOUBLE, .width = 3, .unit = "rad/s",
        .description = "angular velocity", .flags = mc}, offsetof(SbParticles, omega)},
      {{.name = "f", .type = SB_FIELD_DOUBLE, .width = 3, .unit = "N",
        .description = "force of the last evaluation", .flags = mc}, offsetof(SbParticles, f)},
      {{.name = "torque", .type = SB_FIELD_DOUBLE, .width = 3, .unit = "N m",
        .description = "torque of the last evaluation", .flags = mc},
       offsetof(SbParticles, torque)},
      {{.name = "radius", .type = SB_FIELD_DOUBLE, .width = 1, .unit = "m",
        .description = "radius", .flags = mc}, offsetof(SbParticles, radius)},
      {{.name = "mass", .type = SB_FIELD_DOUBLE, .width = 1, .unit = "kg",
        .description = "mass", .flags = mc}, offsetof(SbParticles, mass)},
      {{.name = "inv_mass", .type = SB_FIELD_DOUBLE, .width = 1, .unit = "1/kg",
        .description = "1 / mass", .flags = mc}, offsetof(SbParticles, inv_mass)},
      {{.name = "inv_inertia", .type = SB_FIELD_DOUBLE, .width = 1, .unit = "1/(kg m2)",
        .description = "1 / moment of inertia", .flags = mc}, offsetof(SbParticles, inv_inertia)},
      {{.name = "temperature", .type = SB_FIELD_DOUBLE, .width = 1, .init = &t0, .unit = "K",
        .description = "particle temperature", .flags = mc | SB_FIELD_SNAPSHOT},
       offsetof(SbParticles, temperature)},
      {{.name = "wall_hist", .type = SB_FIELD_STRUCT, .size = sizeof(SbWallHist),
        .width = SB_WALL_SLOTS, .init = &free_slot, .unit = "1",
        .description = "wall contact history (slots)", .flags = mc, .write = wall_hist_write,
        .read = wall_hist_read}, offsetof(SbParticles, wall_hist)},
  };
  SbField h;
  PetscFunctionBegin;
  for (size_t k = 0; k < sizeof f / sizeof f[0]; k++)
    PetscCall(sb_particles_register_bound(p, &f[k].s, f[k].off, &h));
  PetscFunctionReturn(0);
}
/* clang-format on */

PetscErrorCode sb_dem_create(const SbDemParams *par, SbDem *dem) {
  SbDem d;
  PetscFunctionBegin;
  PetscCall(sb_events_register());
  PetscCall(PetscCalloc1(1, &d));
  d->par = *par;
  d->mpp = contact_mat(&par->pp);
  d->mpw[SB_WALL_MAT_WALL] = contact_mat(&par->pw);
  d->mpw[SB_WALL_MAT_FRONT_BACK] = contact_mat(&par->fb);
  d->nmat = contact_mat_equal(&d->mpw[0], &d->mpw[1]) ? 1 : 2;
  d->need_build = 1;
  PetscErrorCode ierr = dem_fields_register(&d->p);
  if (ierr) {
    sb_particles_free(&d->p);
    PetscCall(PetscFree(d));
  }
  PetscCall(ierr);
  *dem = d;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_dem_destroy(SbDem *dem) {
  PetscFunctionBegin;
  if (!*dem) PetscFunctionReturn(0);
  SbDem d = *dem;
  sb_particles_free(&d->p);
  free(d->nb_start);
  free(d->pairs);
  free(d->nb_j);
  free(d->nb_touch);
  free(d->old_j);
  free(d->old_touch);
  free(d->old_start);
  free(d->old_pairs);
  free(d->wall_mask);
  free(d->x0);
  free(d->cell_start);
  free(d->cell_items);
  free(d->cell_of);
  free(d->inv);
  PetscCall(PetscFree(*dem));
  PetscFunctionReturn(0);
}

SbParticles *sb_dem_particles(SbDem d) {
  return &d->p;
}
SbDemParams *sb_dem_params(SbDem d) {
  return &d->par;
}
double sb_dem_time(SbDem d) {
  return d->t;
}
long long sb_dem_steps(SbDem d) {
  return d->steps;
}
long long sb_dem_list_builds(SbDem d) {
  return d->builds;
}
void sb_dem_set_hook(SbDem d, SbDemForceHook hook, void *ctx) {
  d->hook = hook;
  d->hook_ctx = ctx;
}
void sb_dem_set_sync(SbDem d, SbDemSyncHook sync, void *ctx) {
  d->sync = sync;
  d->sync_ctx = ctx;
}
void sb_dem_invalidate(SbDem d) {
  d->need_build = 1;
}
void sb_dem_refresh(SbDem d) {
  d->need_build = 1;
  d->forces_valid = 0;
}
int sb_dem_n_walls(SbDem d) {
  return d->nwalls;
}
const SbWall *sb_dem_wall(SbDem d, int k) {
  return &d->walls[k];
}
void sb_dem_wall_impulse(SbDem d, int k, double J[3]) {
  for (int c = 0; c < 3; c++)
    J[c] = d->wall_impulse[k][c];
}

PetscErrorCode sb_dem_add_wall(SbDem d, const SbWall *w) {
  PetscFunctionBegin;
  PetscCheck(d->nwalls < SB_MAX_WALLS, PETSC_COMM_SELF, PETSC_ERR_SUP, "more than %d walls",
             SB_MAX_WALLS);
  PetscCheck(w->material >= 0 && w->material < SB_WALL_MATERIALS, PETSC_COMM_SELF,
             PETSC_ERR_ARG_OUTOFRANGE, "wall %s: material %d is not 0 or 1", w->name, w->material);
  d->wall_mat[d->nwalls] = d->nmat > 1 ? w->material : 0;
  d->walls[d->nwalls++] = *w;
  sb_dem_refresh(d);
  PetscFunctionReturn(0);
}

#define GROW(ptr, n) SB_DEM_GROW(ptr, n)

PetscErrorCode sb_dem_reserve(SbDem d, int cap) {
  PetscFunctionBegin;
  PetscCall(sb_particles_reserve(&d->p, cap));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_dem_add(SbDem d, const double x[3], double radius, double density, int *idx) {
  SbParticles *p = &d->p;
  PetscFunctionBegin;
  PetscCheck(p->n_halo == 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONGSTATE,
             "add particles before halos exist");
  if (p->n_owned == p->cap) PetscCall(sb_particles_reserve(p, p->cap ? 2 * p->cap : 1024));
  int i = p->n_owned++;
  double m = density * sb_sphere_volume(radius);
  sb_particles_set_default(p, i); /* every registered field: its initial value */
  p->id[i] = p->next_id++;
  for (int k = 0; k < 3; k++)
    p->x[3 * i + k] = x[k];
  p->radius[i] = radius;
  p->mass[i] = m;
  p->inv_mass[i] = 1.0 / m;
  p->inv_inertia[i] = 1.0 / (0.4 * m * radius * radius);
  if (idx) *idx = i;
  d->need_build = 1;
  d->forces_valid = 0;
  PetscFunctionReturn(0);
}

/* Offsets (z, y, x) of the own cell and the 13 cells after it in lexicographic order: each
 * pair of neighbouring cells is visited once. */
static const int SB_STENCIL[14][3] = {{0, 0, 0},   {0, 0, 1},  {0, 1, -1}, {0, 1, 0},  {0, 1, 1},
                                      {1, -1, -1}, {1, -1, 0}, {1, -1, 1}, {1, 0, -1}, {1, 0, 0},
                                      {1, 0, 1},   {1, 1, -1}, {1, 1, 0},  {1, 1, 1}};

static int find_entry(SbDem d, int a, int b) {
  for (int r = d->nb_start[a]; r < d->nb_start[a + 1]; r++)
    if (d->nb_j[r] == b) return r;
  return -1;
}

/* The entries of each cell in cell_items, from cell_of and the cells' starts: a stable
 * counting sort (position = cell_start[c] + running count). */
static PetscErrorCode cell_items_fill(SbDem d, int n, long ncell) {
  PetscFunctionBegin;
  int *pos = malloc((size_t)ncell * sizeof(int));
  PetscCheck(pos, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  for (long c = 0; c < ncell; c++)
    pos[c] = d->cell_start[c];
  for (int i = 0; i < n; i++)
    d->cell_items[pos[d->cell_of[i]]++] = i;
  free(pos);
  PetscFunctionReturn(0);
}

/* Cell lists, optional re-sort by cell, the half Verlet list, history transfer, wall
 * candidates. */
static PetscErrorCode build_lists_now(SbDem d) {
  SbParticles *p = &d->p;
  int n = p->n_owned + p->n_halo;
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  double rmax = 0, skin = d->par.skin;
  PetscFunctionBegin;
  if (n == 0) {
    d->need_build = 0;
    PetscFunctionReturn(0);
  }
  for (int i = 0; i < n; i++) {
    for (int k = 0; k < 3; k++) {
      double x = p->x[3 * i + k];
      /* A blow-up comes from the inputs (time steps, stiffness): the user can fix it. */
      SB_USER_CHECK(isfinite(x),
                    "particle %lld has a non-finite position at t = %g s: the integration is "
                    "unstable; reduce dem.timestep (now %g s) or gas.timestep",
                    (long long)p->id[i], d->t, d->par.dt);
      if (x < lo[k]) lo[k] = x;
      if (x > hi[k]) hi[k] = x;
    }
    if (p->radius[i] > rmax) rmax = p->radius[i];
  }
  double h = 2 * rmax + skin;
  for (int k = 0; k < 3; k++)
    SB_USER_CHECK(hi[k] - lo[k] < 1e5 * h,
                  "parcels are %g m apart at t = %g s: the contacts became unstable; lower "
                  "dem.timestep (the Rayleigh step of these parcels is %.3g s)",
                  hi[k] - lo[k], d->t, sb_dem_rayleigh_dt(d));
  long nc[3], ncell;
  for (;;) {
    for (int k = 0; k < 3; k++)
      nc[k] = (long)((hi[k] - lo[k]) / h) + 1;
    ncell = nc[0] * nc[1] * nc[2];
    if (ncell <= 4L * n + 64) break;
    h *= 1.26;
  }
  if (ncell + 1 > d->cell_cap) {
    GROW(d->cell_start, ncell + 1);
    d->cell_cap = ncell + 1;
  }
  GROW(d->cell_items, n);
  GROW(d->cell_of, n);
  GROW(d->inv, n);
  GROW(d->x0, 3 * n);
  GROW(d->wall_mask, n);
  double ih = 1.0 / h;
  memset(d->cell_start, 0, (size_t)(ncell + 1) * sizeof(int));
  for (int i = 0; i < n; i++) {
    long c[3];
    for (int k = 0; k < 3; k++) {
      c[k] = (long)((p->x[3 * i + k] - lo[k]) * ih);
      if (c[k] >= nc[k]) c[k] = nc[k] - 1;
    }
    d->cell_of[i] = (int)((c[2] * nc[1] + c[1]) * nc[0] + c[0]);
    d->cell_start[d->cell_of[i] + 1]++;
  }
  for (long c = 0; c < ncell; c++)
    d->cell_start[c + 1] += d->cell_start[c];
  PetscCall(cell_items_fill(d, n, ncell));
  /* old index of each new entry: identity unless we re-sort now.  With halos (a
   * decomposed run) only the owned entries are sorted: the halo copies stay after them,
   * where the decomposition expects them (it maps its send and receive lists by id after
   * the build, dem/sb_dem_mpi.c). */
  int sort = d->par.sort_every > 0 && d->builds % d->par.sort_every == 0;
  int old_n = d->list_n;
  int *perm = NULL;
  if (sort) {
    perm = malloc((size_t)n * sizeof(int));
    PetscCheck(perm, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
    if (p->n_halo == 0)
      memcpy(perm, d->cell_items, (size_t)n * sizeof(int));
    else {
      int q = 0;
      for (int r = 0; r < n; r++)
        if (d->cell_items[r] < p->n_owned) perm[q++] = d->cell_items[r];
      for (int i = p->n_owned; i < n; i++)
        perm[i] = i;
    }
    PetscCall(sb_particles_permute(p, perm, n));
    int *co = malloc((size_t)n * sizeof(int));
    PetscCheck(co, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
    for (int i = 0; i < n; i++)
      co[i] = d->cell_of[perm[i]];
    memcpy(d->cell_of, co, (size_t)n * sizeof(int));
    free(co);
    if (p->n_halo == 0)
      for (int i = 0; i < n; i++)
        d->cell_items[i] = i;
    else /* the cells' items again, in the new order */
      PetscCall(cell_items_fill(d, n, ncell));
  }
  /* inv: new index of each old index */
  for (int i = 0; i < n; i++)
    d->inv[perm ? perm[i] : i] = i;
  /* keep the old list for the history */
  {
    int *ts = d->old_start;
    SbPair *tp = d->old_pairs;
    int *tj = d->old_j;
    unsigned char *tt = d->old_touch;
    long tc = d->old_cap;
    d->old_start = d->nb_start;
    d->old_pairs = d->pairs;
    d->old_j = d->nb_j;
    d->old_touch = d->nb_touch;
    d->old_cap = d->cappairs;
    d->nb_start = ts;
    d->pairs = tp;
    d->nb_j = tj;
    d->nb_touch = tt;
    d->cappairs = tc;
  }
  GROW(d->nb_start, n + 1);
  /* Branch free: every candidate is written, an accepted one advances the count.  The
   * history of a new entry is not zeroed here: a pair that starts touching zeroes its own
   * (pair_batch), and the touching ones get theirs from the old list below. */
  long np = 0;
  d->nb_start[0] = 0;
  const double *restrict X = p->x, *restrict RAD = p->radius;
  for (int i = 0; i < n; i++) {
    int c = d->cell_of[i];
    long cz = c / (nc[0] * nc[1]), cy = (c / nc[0]) % nc[1], cx = c % nc[0];
    const double xi0 = X[3 * i], xi1 = X[3 * i + 1], xi2 = X[3 * i + 2];
    const double ri = RAD[i];
    /* half stencil: the own cell (j > i) and the 13 cells after it */
    int lo_q[14], hi_q[14];
    long cand = 0;
    for (int o = 0; o < 14; o++) {
      long z = cz + SB_STENCIL[o][0], y = cy + SB_STENCIL[o][1], x = cx + SB_STENCIL[o][2];
      lo_q[o] = hi_q[o] = 0;
      if (z < 0 || z >= nc[2] || y < 0 || y >= nc[1] || x < 0 || x >= nc[0]) continue;
      long cc = (z * nc[1] + y) * nc[0] + x;
      lo_q[o] = d->cell_start[cc];
      hi_q[o] = d->cell_start[cc + 1];
      cand += hi_q[o] - lo_q[o];
    }
    if (np + cand > d->cappairs) {
      long cap = d->cappairs ? 2 * d->cappairs : 8L * n;
      d->cappairs = cap > np + cand ? cap : np + cand;
      GROW(d->pairs, d->cappairs);
      GROW(d->nb_j, d->cappairs);
      GROW(d->nb_touch, d->cappairs);
    }
    int *restrict NJ = d->nb_j;
    const int *restrict ITEMS = d->cell_items;
    for (int o = 0; o < 14; o++) {
      for (int q = lo_q[o]; q < hi_q[o]; q++) {
        const int j = ITEMS[q];
        const double dx = X[3 * j] - xi0, dy = X[3 * j + 1] - xi1, dz = X[3 * j + 2] - xi2;
        const double cut = ri + RAD[j] + skin;
        const int near = dx * dx + dy * dy + dz * dz < cut * cut;
        NJ[np] = j;
        np += near & (o > 0 || j > i);
      }
    }
    d->nb_start[i + 1] = (int)np;
  }
  memset(d->nb_touch, 0, (size_t)np);
  d->npairs = np;
  /* carry the history of touching pairs over */
  if (d->old_start && old_n > 0) {
    for (int oi = 0; oi < old_n && oi < n; oi++) {
      for (int q = d->old_start[oi]; q < d->old_start[oi + 1]; q++) {
        const SbPair *e = &d->old_pairs[q];
        int oj = d->old_j[q];
        if (!d->old_touch[q] || oj >= n) continue;
        int a = d->inv[oi], b = d->inv[oj];
        /* the pair is stored under a (same orientation) or under b (reversed) */
        int r = find_entry(d, a, b);
        double sign = 1;
        if (r < 0) {
          r = find_entry(d, b, a);
          sign = -1;
        }
        if (r < 0) continue;
        d->nb_touch[r] = 1;
        for (int k = 0; k < 3; k++) {
          d->pairs[r].shear[k] = sign * e->shear[k];
          d->pairs[r].roll[k] = sign * e->roll[k];
        }
      }
    }
  }
  free(perm);
  /* wall candidates */
  for (int i = 0; i < n; i++) {
    uint32_t mask = 0;
    double dir[3];
    for (int w = 0; w < d->nwalls; w++)
      if (sb_dem_wall_distance(&d->walls[w], &p->x[3 * i], dir) < p->radius[i] + skin)
        mask |= 1u << w;
    d->wall_mask[i] = mask;
  }
  memcpy(d->x0, p->x, (size_t)n * 3 * sizeof(double));
  d->list_n = n;
  d->builds++;
  d->need_build = 0;
  PetscFunctionReturn(0);
}

static PetscErrorCode build_lists(SbDem d) {
  PetscFunctionBegin;
  PetscCall(SB_EV_BEGIN(SB_EV_DEM_LISTS));
  PetscCall(build_lists_now(d));
  PetscCall(SB_EV_END(SB_EV_DEM_LISTS));
  PetscFunctionReturn(0);
}

static inline void cross_add(double s, const double a[3], const double b[3], double *out) {
  out[0] += s * (a[1] * b[2] - a[2] * b[1]);
  out[1] += s * (a[2] * b[0] - a[0] * b[2]);
  out[2] += s * (a[0] * b[1] - a[1] * b[0]);
}

/* Contacts are processed in batches of structure-of-arrays: the list loop appends every
 * candidate pair branch free (a touching one advances the count), then for a batch: the
 * geometry and square roots (a loop without dependences, vectorised), the gather of the
 * velocities and of the history (scalar), the force law (vectorised: branch-free Coulomb
 * and rolling limits), and the scatter of forces, torques and history (scalar).  The
 * scalar one-contact-at-a-time loop was latency bound and its contact test mispredicted. */
#define SB_BATCH 64
typedef struct {
  int n;
  int q[SB_BATCH], i[SB_BATCH], j[SB_BATCH];
  unsigned char fresh[SB_BATCH]; /* the pair was not touching at the previous step */
  double dx[3][SB_BATCH], r2[SB_BATCH];
  /* per contact, filled by pair_batch */
  double ri[SB_BATCH], rj[SB_BATCH], reff[SB_BATCH], meff[SB_BATCH];
  double delta[SB_BATCH], s[SB_BATCH], ai[SB_BATCH], aj[SB_BATCH];
  double vr[3][SB_BATCH], wi[3][SB_BATCH], wj[3][SB_BATCH];
  double xs[3][SB_BATCH], mr[3][SB_BATCH]; /* history in, updated */
  double fc[3][SB_BATCH], tc[3][SB_BATCH];
} SbBatch;

typedef struct {
  double elastic, maxov, maxrel, sumrel;
  int contacts;
} SbPairAcc;

/* Compiled twice on x86-64 (GCC, clang): for the baseline (SSE2) and for x86-64-v3 (AVX2,
 * FMA), chosen when the program starts by what the processor has. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(SB_NO_TARGET_CLONES)
#define SB_DEM_CLONES __attribute__((target_clones("default", "arch=x86-64-v3")))
#else
#define SB_DEM_CLONES
#endif

SB_DEM_CLONES
static void pair_batch(SbDem d, SbBatch *restrict b, double dt, int stats, SbPairAcc *acc) {
  SbParticles *p = &d->p;
  const int m = b->n;
  const double *restrict V = p->v, *restrict W = p->omega;
  const double *restrict RAD = p->radius, *restrict MASS = p->mass;
  double *restrict F = p->f, *restrict T = p->torque;
  SbPair *restrict H = d->pairs;
  for (int k = 0; k < m; k++) {
    const int i = b->i[k], j = b->j[k];
    const double ri = RAD[i], rj = RAD[j], mi = MASS[i], mj = MASS[j];
    b->ri[k] = ri;
    b->rj[k] = rj;
    b->reff[k] = ri == rj ? 0.5 * ri : ri * rj / (ri + rj);
    b->meff[k] = mi == mj ? 0.5 * mi : mi * mj / (mi + mj);
    SbPair *e = &H[b->q[k]];
    if (b->fresh[k]) memset(e, 0, sizeof *e);
    for (int c = 0; c < 3; c++) {
      b->vr[c][k] = V[3 * i + c] - V[3 * j + c];
      b->wi[c][k] = W[3 * i + c];
      b->wj[c][k] = W[3 * j + c];
      b->xs[c][k] = e->shear[c];
      b->mr[c][k] = e->roll[c];
    }
  }
  const SbContactMat *mat = &d->mpp;
  const double kn_c = mat->kn_c, kt_c = mat->kt_c, gn_c = mat->gn_c, gt_c = mat->gt_c;
  const double mu = mat->mu, mur = mat->mur;
#pragma GCC ivdep
  for (int k = 0; k < m; k++) {
    const double r = sqrt(b->r2[k]), ir = 1.0 / r;
    const double delta = b->ri[k] + b->rj[k] - r, s = sqrt(b->reff[k] * delta);
    const double sm = sqrt(s * b->meff[k]);
    const double ai = b->ri[k] - 0.5 * delta, aj = b->rj[k] - 0.5 * delta; /* lever arms */
    SbContactVals v;
    v.n0 = b->dx[0][k] * ir, v.n1 = b->dx[1][k] * ir, v.n2 = b->dx[2][k] * ir;
    const double w0 = ai * b->wi[0][k] + aj * b->wj[0][k], w1 = ai * b->wi[1][k] + aj * b->wj[1][k],
                 w2 = ai * b->wi[2][k] + aj * b->wj[2][k];
    v.v0 = b->vr[0][k] + (w1 * v.n2 - w2 * v.n1);
    v.v1 = b->vr[1][k] + (w2 * v.n0 - w0 * v.n2);
    v.v2 = b->vr[2][k] + (w0 * v.n1 - w1 * v.n0);
    v.w0 = b->wi[0][k] - b->wj[0][k], v.w1 = b->wi[1][k] - b->wj[1][k],
    v.w2 = b->wi[2][k] - b->wj[2][k];
    v.x0 = b->xs[0][k], v.x1 = b->xs[1][k], v.x2 = b->xs[2][k];
    v.m0 = b->mr[0][k], v.m1 = b->mr[1][k], v.m2 = b->mr[2][k];
    sb_dem_contact_vals(&v, delta, b->reff[k], s, sm, dt, kn_c, kt_c, gn_c, gt_c, mu, mur);
    b->delta[k] = delta;
    b->s[k] = s;
    b->ai[k] = ai;
    b->aj[k] = aj;
    b->fc[0][k] = -v.fn * v.n0 + v.f0;
    b->fc[1][k] = -v.fn * v.n1 + v.f1;
    b->fc[2][k] = -v.fn * v.n2 + v.f2;
    b->tc[0][k] = v.n1 * v.f2 - v.n2 * v.f1;
    b->tc[1][k] = v.n2 * v.f0 - v.n0 * v.f2;
    b->tc[2][k] = v.n0 * v.f1 - v.n1 * v.f0;
    b->xs[0][k] = v.x0, b->xs[1][k] = v.x1, b->xs[2][k] = v.x2;
    b->mr[0][k] = v.m0, b->mr[1][k] = v.m1, b->mr[2][k] = v.m2;
  }
  for (int k = 0; k < m; k++) {
    const int i = b->i[k], j = b->j[k];
    SbPair *e = &H[b->q[k]];
    const double ai = b->ai[k], aj = b->aj[k];
    for (int c = 0; c < 3; c++) {
      const double fc = b->fc[c][k], tc = b->tc[c][k], mr = b->mr[c][k];
      F[3 * i + c] += fc;
      F[3 * j + c] -= fc;
      T[3 * i + c] += ai * tc + mr;
      T[3 * j + c] += aj * tc - mr;
      e->shear[c] = b->xs[c][k];
      e->roll[c] = mr;
    }
  }
  /* diagnostics (sb_dem_stats) only where they are reported: the last step of a run */
  for (int k = 0; stats && k < m; k++) {
    const double delta = b->delta[k], rs = b->ri[k] + b->rj[k];
    acc->elastic += 0.4 * (kn_c * b->s[k]) * delta * delta;
    if (delta > acc->maxov) acc->maxov = delta;
    const double dmin = 2 * (b->ri[k] < b->rj[k] ? b->ri[k] : b->rj[k]);
    if (delta > acc->maxrel * dmin) acc->maxrel = delta / dmin;
    acc->sumrel += delta / rs;
  }
  acc->contacts += m;
  b->n = 0;
}

/* Particle-wall contacts in batches too: the distance and the history slot of each
 * candidate (scalar), the law (vectorised), the forces, torques and history (scalar). */
typedef struct {
  int n;
  int i[SB_BATCH], w[SB_BATCH];
  SbWallHist *h[SB_BATCH];
  SbWallHist scratch[SB_BATCH]; /* history of contacts that found no free slot */
  double nrm[3][SB_BATCH], delta[SB_BATCH], r[SB_BATCH], m[SB_BATCH], arm[SB_BATCH];
  double s[SB_BATCH], sm[SB_BATCH];
  double vr[3][SB_BATCH], wr[3][SB_BATCH], xs[3][SB_BATCH], mr[3][SB_BATCH];
  double fn[SB_BATCH], ft[3][SB_BATCH];
} SbWallBatch;

SB_DEM_CLONES
static void wall_batch(SbDem d, SbWallBatch *restrict b, const SbContactMat *mat, double dt,
                       int stats, SbPairAcc *acc) {
  SbParticles *p = &d->p;
  const int m = b->n;
  for (int k = 0; k < m; k++) {
    const double s = sqrt(b->r[k] * b->delta[k]);
    b->s[k] = s;
    b->sm[k] = sqrt(s * b->m[k]);
  }
  const double kn_c = mat->kn_c, kt_c = mat->kt_c, gn_c = mat->gn_c, gt_c = mat->gt_c;
  const double mu = mat->mu, mur = mat->mur;
#pragma GCC ivdep
  for (int k = 0; k < m; k++) {
    SbContactVals v;
    v.n0 = b->nrm[0][k], v.n1 = b->nrm[1][k], v.n2 = b->nrm[2][k];
    v.v0 = b->vr[0][k], v.v1 = b->vr[1][k], v.v2 = b->vr[2][k];
    v.w0 = b->wr[0][k], v.w1 = b->wr[1][k], v.w2 = b->wr[2][k];
    v.x0 = b->xs[0][k], v.x1 = b->xs[1][k], v.x2 = b->xs[2][k];
    v.m0 = b->mr[0][k], v.m1 = b->mr[1][k], v.m2 = b->mr[2][k];
    sb_dem_contact_vals(&v, b->delta[k], b->r[k], b->s[k], b->sm[k], dt, kn_c, kt_c, gn_c, gt_c, mu,
                        mur);
    b->fn[k] = v.fn;
    b->ft[0][k] = v.f0, b->ft[1][k] = v.f1, b->ft[2][k] = v.f2;
    b->xs[0][k] = v.x0, b->xs[1][k] = v.x1, b->xs[2][k] = v.x2;
    b->mr[0][k] = v.m0, b->mr[1][k] = v.m1, b->mr[2][k] = v.m2;
  }
  double *restrict F = p->f, *restrict T = p->torque;
  for (int k = 0; k < m; k++) {
    const int i = b->i[k];
    SbWallHist *h = b->h[k];
    const double n[3] = {b->nrm[0][k], b->nrm[1][k], b->nrm[2][k]};
    const double ft[3] = {b->ft[0][k], b->ft[1][k], b->ft[2][k]};
    double *f = &F[3 * i], *t = &T[3 * i];
    double *J = i < p->n_owned ? d->wall_impulse[b->w[k]] : NULL; /* halos: their owners */
    for (int c = 0; c < 3; c++) {
      const double fw = -b->fn[k] * n[c] + ft[c];
      h->shear[c] = b->xs[c][k];
      h->roll[c] = b->mr[c][k];
      f[c] += fw;
      t[c] += h->roll[c];
      if (J) J[c] += dt * fw;
    }
    cross_add(b->arm[k], n, ft, t);
  }
  for (int k = 0; stats && k < m; k++) {
    const double delta = b->delta[k], d2 = 2 * b->r[k];
    acc->elastic += 0.4 * (kn_c * b->s[k]) * delta * delta;
    if (delta > acc->maxov) acc->maxov = delta;
    if (delta / d2 > acc->maxrel) acc->maxrel = delta / d2;
  }
  acc->contacts += m;
  b->n = 0;
}

/* Candidate walls of particle i: contacts into the batch of the wall's material (wb[0]
 * only, when every wall has the coefficients of material 0), history slots kept. */
static void wall_candidates(SbDem d, int i, SbWallBatch *wb, double dt, int stats, SbPairAcc *acc) {
  SbParticles *p = &d->p;
  uint32_t mask = d->wall_mask[i];
  SbWallHist *slots = &p->wall_hist[SB_WALL_SLOTS * i];
  const double ri = p->radius[i];
  const double *xi = &p->x[3 * i], *vi = &p->v[3 * i], *wi = &p->omega[3 * i];
  int seen[SB_WALL_SLOTS] = {0};
  while (mask) {
    int w = __builtin_ctz(mask);
    mask &= mask - 1;
    double n[3];
    double dist = sb_dem_wall_distance_inline(&d->walls[w], xi, n);
    if (dist >= ri) continue;
    const int mat = d->wall_mat[w];
    SbWallBatch *b = &wb[mat];
    int s = -1, free_s = -1;
    for (int k = 0; k < SB_WALL_SLOTS; k++) {
      if (slots[k].wall == w) s = k;
      if (slots[k].wall < 0 && free_s < 0) free_s = k;
    }
    const int k = b->n;
    SbWallHist *h;
    if (s >= 0) {
      h = &slots[s];
      seen[s] = 1;
    } else if (free_s >= 0) {
      h = &slots[free_s];
      memset(h, 0, sizeof *h);
      h->wall = w;
      seen[free_s] = 1;
    } else {
      h = &b->scratch[k];
      memset(h, 0, sizeof *h);
      d->slot_overflow++;
    }
    const double delta = ri - dist;
    const double arm = ri - 0.5 * delta; /* lever arm to the contact point, as LIGGGHTS */
    double vrel[3] = {vi[0], vi[1], vi[2]};
    cross_add(arm, wi, n, vrel);
    b->i[k] = i;
    b->w[k] = w;
    b->h[k] = h;
    b->delta[k] = delta;
    b->r[k] = ri;
    b->m[k] = p->mass[i];
    b->arm[k] = arm;
    for (int c = 0; c < 3; c++) {
      b->nrm[c][k] = n[c];
      b->vr[c][k] = vrel[c];
      b->wr[c][k] = wi[c];
      b->xs[c][k] = h->shear[c];
      b->mr[c][k] = h->roll[c];
    }
    if (++b->n == SB_BATCH) wall_batch(d, b, &d->mpw[mat], dt, stats, acc);
  }
  for (int k = 0; k < SB_WALL_SLOTS; k++)
    if (!seen[k] && slots[k].wall >= 0) {
      memset(&slots[k], 0, sizeof slots[k]);
      slots[k].wall = -1;
    }
}

/* Contact, wall and hook forces; stats: also the diagnostics of sb_dem_stats. */
static PetscErrorCode compute_forces(SbDem d, int stats) {
  SbParticles *p = &d->p;
  int n = p->n_owned + p->n_halo;
  const double *g = d->par.gravity;
  double elastic = 0, maxov = 0, maxrel = 0, sumrel = 0;
  int contacts = 0, wcontacts = 0;
  PetscFunctionBegin;
  for (int i = 0; i < n; i++) {
    double m = p->mass[i];
    for (int k = 0; k < 3; k++) {
      p->f[3 * i + k] = m * g[k];
      p->torque[3 * i + k] = 0;
    }
  }
  const double dt = d->par.dt;
  const double *restrict X = p->x, *restrict RAD = p->radius;
  const int *restrict NJ = d->nb_j;
  unsigned char *restrict TOUCH = d->nb_touch;
  SbBatch batch;
  SbBatch *b = &batch;
  b->n = 0;
  SbPairAcc acc = {0, 0, 0, 0, 0};
  PetscCall(SB_EV_BEGIN(SB_EV_DEM_PAIRS));
  double t0 = sb_wtime();
  for (int i = 0; i < n; i++) {
    const double xi0 = X[3 * i], xi1 = X[3 * i + 1], xi2 = X[3 * i + 2];
    const double ri = RAD[i];
    const int qend = d->nb_start[i + 1];
    for (int q = d->nb_start[i]; q < qend; q++) {
      const int j = NJ[q];
      const double dx0 = X[3 * j] - xi0, dx1 = X[3 * j + 1] - xi1, dx2 = X[3 * j + 2] - xi2;
      const double r2 = dx0 * dx0 + dx1 * dx1 + dx2 * dx2;
      const double rs = ri + RAD[j];
      const int touch = r2 < rs * rs, k = b->n;
      b->q[k] = q;
      b->i[k] = i;
      b->j[k] = j;
      b->fresh[k] = !TOUCH[q];
      b->dx[0][k] = dx0;
      b->dx[1][k] = dx1;
      b->dx[2][k] = dx2;
      b->r2[k] = r2;
      TOUCH[q] = (unsigned char)touch;
      b->n += touch;
      if (b->n == SB_BATCH) pair_batch(d, b, dt, stats, &acc);
    }
  }
  if (b->n) pair_batch(d, b, dt, stats, &acc);
  elastic += acc.elastic;
  maxov = acc.maxov;
  maxrel = acc.maxrel;
  sumrel = acc.sumrel;
  contacts = acc.contacts;
  double t1 = sb_wtime();
  PetscCall(SB_EV_END(SB_EV_DEM_PAIRS));
  PetscCall(SB_EV_BEGIN(SB_EV_DEM_WALLS));
  {
    SbWallBatch wb[SB_WALL_MATERIALS];
    for (int m = 0; m < d->nmat; m++)
      wb[m].n = 0;
    SbPairAcc wacc = {0, 0, 0, 0, 0};
    for (int i = 0; i < n; i++)
      if (d->wall_mask[i]) wall_candidates(d, i, wb, dt, stats, &wacc);
    for (int m = 0; m < d->nmat; m++)
      if (wb[m].n) wall_batch(d, &wb[m], &d->mpw[m], dt, stats, &wacc);
    elastic += wacc.elastic;
    maxov = fmax(maxov, wacc.maxov);
    maxrel = fmax(maxrel, wacc.maxrel);
    wcontacts = wacc.contacts;
  }
  double t2 = sb_wtime();
  PetscCall(SB_EV_END(SB_EV_DEM_WALLS));
  d->time_pairs += t1 - t0;
  d->time_walls += t2 - t1;
  d->elastic = elastic;
  d->max_overlap = maxov;
  d->max_overlap_rel = maxrel;
  d->contacts = contacts + wcontacts;
  d->mean_overlap_rel = contacts ? sumrel / contacts : 0;
  d->wall_contacts = wcontacts;
  if (d->hook) {
    PetscCall(d->hook(d->hook_ctx, p, d->t));
    d->time_hook += sb_wtime() - t2;
  }
  d->forces_valid = 1;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_dem_run(SbDem d, long long nsteps) {
  SbParticles *p = &d->p;
  const double dt = d->par.dt, hdt = 0.5 * dt;
  const double lim = 0.25 * d->par.skin * d->par.skin;
  PetscFunctionBegin;
  PetscCall(SB_EV_BEGIN(SB_EV_DEM_RUN));
  if (d->sync)
    PetscCall(d->sync(d->sync_ctx, d, d->need_build));
  else if (d->need_build)
    PetscCall(build_lists(d));
  if (!d->forces_valid) PetscCall(compute_forces(d, 1));
  double t0 = sb_wtime();
  for (long long s = 0; s < nsteps; s++) {
    PetscCall(SB_EV_BEGIN(SB_EV_DEM_INTEGRATE));
    int n = p->n_owned + p->n_halo;
    double maxd2 = 0;
    for (int i = 0; i < n; i++) {
      double im = hdt * p->inv_mass[i], ii = hdt * p->inv_inertia[i];
      double *x = &p->x[3 * i], *v = &p->v[3 * i], *w = &p->omega[3 * i];
      const double *f = &p->f[3 * i], *t = &p->torque[3 * i], *x0 = &d->x0[3 * i];
      double d2 = 0;
      for (int k = 0; k < 3; k++) {
        v[k] += im * f[k];
        w[k] += ii * t[k];
        x[k] += dt * v[k];
        double dd = x[k] - x0[k];
        d2 += dd * dd;
      }
      if (d2 > maxd2 && i < p->n_owned) maxd2 = d2; /* halos: their owners decide */
    }
    d->t += dt;
    d->steps++;
    double t1 = sb_wtime();
    PetscCall(SB_EV_END(SB_EV_DEM_INTEGRATE));
    if (d->sync) {
      PetscCall(d->sync(d->sync_ctx, d, maxd2 > lim || d->need_build));
      n = p->n_owned + p->n_halo;
      d->time_lists += sb_wtime() - t1;
    } else if (maxd2 > lim || d->need_build) {
      PetscCall(build_lists(d));
      d->time_lists += sb_wtime() - t1;
    }
    d->time_integrate += t1 - t0;
    PetscCall(compute_forces(d, s == nsteps - 1));
    PetscCall(SB_EV_BEGIN(SB_EV_DEM_INTEGRATE));
    t0 = sb_wtime();
    for (int i = 0; i < n; i++) {
      double im = hdt * p->inv_mass[i], ii = hdt * p->inv_inertia[i];
      double *v = &p->v[3 * i], *w = &p->omega[3 * i];
      const double *f = &p->f[3 * i], *t = &p->torque[3 * i];
      for (int k = 0; k < 3; k++) {
        v[k] += im * f[k];
        w[k] += ii * t[k];
      }
    }
    PetscCall(SB_EV_END(SB_EV_DEM_INTEGRATE));
  }
  d->time_integrate += sb_wtime() - t0;
  if (d->slot_overflow) {
    sb_warn("%d particle-wall contacts found no free history slot (more than %d walls at "
            "once)",
            d->slot_overflow, SB_WALL_SLOTS);
    d->slot_overflow = 0;
  }
  PetscCall(SB_EV_END(SB_EV_DEM_RUN));
  PetscFunctionReturn(0);
}

void sb_dem_stats(SbDem d, SbDemStats *s) {
  SbParticles *p = &d->p;
  memset(s, 0, sizeof *s);
  for (int i = 0; i < p->n_owned; i++) {
    const double *v = &p->v[3 * i], *w = &p->omega[3 * i], *x = &p->x[3 * i];
    double m = p->mass[i], inertia = 1.0 / p->inv_inertia[i];
    s->kinetic += 0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) +
                  0.5 * inertia * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    s->potential -=
        m * (d->par.gravity[0] * x[0] + d->par.gravity[1] * x[1] + d->par.gravity[2] * x[2]);
  }
  s->elastic = d->elastic;
  s->contacts = d->contacts;
  s->wall_contacts = d->wall_contacts;
  s->max_overlap = d->max_overlap;
  s->max_overlap_rel = d->max_overlap_rel;
  s->mean_overlap_rel = d->mean_overlap_rel;
}

void sb_dem_timing(SbDem d, SbDemTiming *t) {
  t->pairs = d->time_pairs;
  t->walls = d->time_walls;
  t->lists = d->time_lists;
  t->integrate = d->time_integrate;
  t->hook = d->time_hook;
  t->pairs_in_list = d->npairs;
}

double sb_dem_rayleigh_dt(SbDem d) {
  SbParticles *p = &d->p;
  double rmin = INFINITY, rho = 0;
  for (int i = 0; i < p->n_owned; i++)
    if (p->radius[i] < rmin) {
      rmin = p->radius[i];
      rho = p->mass[i] / sb_sphere_volume(rmin);
    }
  if (p->n_owned == 0) return INFINITY;
  return sb_closure_rayleigh_dt(rmin, rho, d->par.youngs_modulus, d->par.poisson_ratio);
}

int sb_dem_wall_overlaps(SbDem d, const double x[3], double r, double tol) {
  double dir[3];
  for (int w = 0; w < d->nwalls; w++)
    if (sb_dem_wall_distance(&d->walls[w], x, dir) < r - tol) return 1;
  return 0;
}

void sb_dem_state_view(SbDem d, SbDemState *st) {
  st->list_n = d->list_n;
  st->npairs = d->npairs;
  st->nb_start = d->nb_start;
  st->nb_j = d->nb_j;
  st->nb_touch = d->nb_touch;
  st->pairs = d->pairs;
  st->x0 = d->x0;
  st->wall_mask = d->wall_mask;
  st->steps = d->steps;
  st->builds = d->builds;
  st->t = d->t;
  st->elastic = d->elastic;
  st->max_overlap = d->max_overlap;
  st->max_overlap_rel = d->max_overlap_rel;
  st->mean_overlap_rel = d->mean_overlap_rel;
  st->contacts = d->contacts;
  st->wall_contacts = d->wall_contacts;
  st->need_build = d->need_build;
  st->forces_valid = d->forces_valid;
}

PetscErrorCode sb_dem_state_restore(SbDem d, const SbDemState *st) {
  PetscFunctionBegin;
  int n = st->list_n;
  PetscCheck(n <= d->p.n_owned + d->p.n_halo, PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ,
             "list of %d particles for a store of %d", n, d->p.n_owned + d->p.n_halo);
  GROW(d->nb_start, n + 1);
  if (st->npairs > d->cappairs) {
    d->cappairs = st->npairs;
    GROW(d->pairs, d->cappairs);
    GROW(d->nb_j, d->cappairs);
    GROW(d->nb_touch, d->cappairs);
  }
  GROW(d->x0, 3 * (n > 0 ? n : 1));
  GROW(d->wall_mask, n > 0 ? n : 1);
  if (st->nb_start) memcpy(d->nb_start, st->nb_start, (size_t)(n + 1) * sizeof(int));
  if (st->npairs > 0) {
    memcpy(d->nb_j, st->nb_j, (size_t)st->npairs * sizeof(int));
    memcpy(d->nb_touch, st->nb_touch, (size_t)st->npairs);
    memcpy(d->pairs, st->pairs, (size_t)st->npairs * sizeof(SbPair));
  }
  if (n > 0) {
    memcpy(d->x0, st->x0, (size_t)n * 3 * sizeof(double));
    memcpy(d->wall_mask, st->wall_mask, (size_t)n * sizeof(uint32_t));
  }
  d->list_n = n;
  d->npairs = st->npairs;
  d->steps = st->steps;
  d->builds = st->builds;
  d->t = st->t;
  d->elastic = st->elastic;
  d->max_overlap = st->max_overlap;
  d->max_overlap_rel = st->max_overlap_rel;
  d->mean_overlap_rel = st->mean_overlap_rel;
  d->contacts = st->contacts;
  d->wall_contacts = st->wall_contacts;
  d->need_build = st->need_build;
  d->forces_valid = st->forces_valid;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_dem_particles_resize(SbDem d, int n) {
  PetscFunctionBegin;
  PetscCheck(d->p.n_halo == 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONGSTATE,
             "resize the store before halos exist");
  PetscCall(sb_particles_reserve(&d->p, n > 0 ? n : 1));
  d->p.n_owned = n;
  d->need_build = 1;
  d->forces_valid = 0;
  PetscFunctionReturn(0);
}

/* Hooks of the decomposition (dem/sb_dem_mpi.c). */

PetscErrorCode sb_dem_rebuild_lists(SbDem d, int carry) {
  PetscFunctionBegin;
  if (!carry) d->list_n = 0; /* the entries were reordered: no carry-over by index */
  PetscCall(build_lists(d));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_dem_history_export(SbDem d, SbPairRecord **rec, long *cap, long *nrec) {
  SbParticles *p = &d->p;
  long n = 0;
  PetscFunctionBegin;
  for (int i = 0; d->nb_start && i < d->list_n; i++) /* count, then fill */
    for (int q = d->nb_start[i]; q < d->nb_start[i + 1]; q++)
      n += d->nb_touch[q] && (i < p->n_owned || d->nb_j[q] < p->n_owned);
  if (!*rec || n > *cap) {
    *cap = n > 2 * *cap ? n : 2 * *cap;
    GROW(*rec, *cap);
  }
  SbPairRecord *r = *rec;
  n = 0;
  for (int i = 0; d->nb_start && i < d->list_n; i++)
    for (int q = d->nb_start[i]; q < d->nb_start[i + 1]; q++) {
      int j = d->nb_j[q];
      if (!d->nb_touch[q] || (i >= p->n_owned && j >= p->n_owned)) continue;
      r[n].id[0] = p->id[i];
      r[n].id[1] = p->id[j];
      r[n].idx[0] = i;
      r[n].idx[1] = j;
      r[n].h = d->pairs[q];
      n++;
    }
  *nrec = n;
  PetscFunctionReturn(0);
}

void sb_dem_history_import(SbDem d, const SbPairRecord *rec, long nrec) {
  for (long k = 0; k < nrec; k++) {
    int a = rec[k].idx[0], b = rec[k].idx[1];
    if (a < 0 || b < 0) continue;
    double sign = 1;
    int r = a < d->list_n ? find_entry(d, a, b) : -1;
    if (r < 0) {
      r = b < d->list_n ? find_entry(d, b, a) : -1;
      sign = -1;
    }
    if (r < 0) continue;
    d->nb_touch[r] = 1;
    for (int c = 0; c < 3; c++) {
      d->pairs[r].shear[c] = sign * rec[k].h.shear[c];
      d->pairs[r].roll[c] = sign * rec[k].h.roll[c];
    }
  }
}

void sb_dem_stats_share(SbDem d, SbDemStats *s, double *sum_rel, int *pair_contacts) {
  SbParticles *p = &d->p;
  const int no = p->n_owned;
  sb_dem_stats(d, s);
  s->elastic = s->max_overlap = s->max_overlap_rel = s->mean_overlap_rel = 0;
  s->contacts = s->wall_contacts = 0;
  *sum_rel = 0;
  *pair_contacts = 0;
  for (int i = 0; d->nb_start && i < d->list_n; i++)
    for (int q = d->nb_start[i]; q < d->nb_start[i + 1]; q++) {
      int j = d->nb_j[q];
      if (!d->nb_touch[q] || (i >= no && j >= no)) continue;
      double r2 = 0;
      for (int c = 0; c < 3; c++) {
        double dx = p->x[3 * j + c] - p->x[3 * i + c];
        r2 += dx * dx;
      }
      double ri = p->radius[i], rj = p->radius[j], rs = ri + rj, delta = rs - sqrt(r2);
      if (delta <= 0) continue;
      double dmin = 2 * (ri < rj ? ri : rj);
      if (delta > s->max_overlap) s->max_overlap = delta;
      if (delta / dmin > s->max_overlap_rel) s->max_overlap_rel = delta / dmin;
      /* a pair with a halo partner is counted by the owner of the smaller id */
      if ((i >= no && p->id[j] > p->id[i]) || (j >= no && p->id[i] > p->id[j])) continue;
      double reff = ri * rj / rs;
      s->elastic += 0.4 * d->mpp.kn_c * sqrt(reff * delta) * delta * delta;
      *sum_rel += delta / rs;
      (*pair_contacts)++;
    }
  for (int i = 0; d->wall_mask && i < no && i < d->list_n; i++) {
    uint32_t mask = d->wall_mask[i];
    while (mask) {
      int w = __builtin_ctz(mask);
      double dir[3];
      mask &= mask - 1;
      double delta = p->radius[i] - sb_dem_wall_distance(&d->walls[w], &p->x[3 * i], dir);
      if (delta <= 0) continue;
      if (delta > s->max_overlap) s->max_overlap = delta;
      if (delta / (2 * p->radius[i]) > s->max_overlap_rel)
        s->max_overlap_rel = delta / (2 * p->radius[i]);
      s->elastic += 0.4 * d->mpw[d->wall_mat[w]].kn_c * sqrt(p->radius[i] * delta) * delta * delta;
      s->wall_contacts++;
    }
  }
  s->contacts = *pair_contacts + s->wall_contacts;
  s->mean_overlap_rel = *pair_contacts ? *sum_rel / *pair_contacts : 0;
}
