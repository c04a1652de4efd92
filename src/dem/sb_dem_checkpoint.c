/* DEM state in a checkpoint (io/sb_checkpoint.h), everything under "dem/": the owned
 * entries of the store in their current order, the wall contact history, the forces of
 * the last evaluation, the half Verlet list with its pair history, the positions and
 * wall candidates of the last build, and the counters (time, steps, list builds, the
 * re-sort schedule follows from them).  Restoring all of it, rather than rebuilding the
 * list, continues the integration bit for bit. */
#include "core/sb_error.h"
#include "dem/sb_dem.h"
#include "io/sb_checkpoint.h"
#include <stdlib.h>
#include <string.h>

_Static_assert(sizeof(SbPair) == 6 * sizeof(double), "SbPair is six doubles");

#define NSC 9 /* scalars */

/* The store's double arrays, by dataset name and components per particle: one list for
 * writing and reading. */
typedef struct {
  const char *name;
  double *v;
  size_t m;
} SbDemArray;
enum { SB_DEM_NARRAYS = 14 };

static void sb_dem_arrays(SbParticles *p, SbDemArray arr[SB_DEM_NARRAYS]) {
  const SbDemArray a[SB_DEM_NARRAYS] = {{"dem/x", p->x, 3},
                                        {"dem/v", p->v, 3},
                                        {"dem/omega", p->omega, 3},
                                        {"dem/f", p->f, 3},
                                        {"dem/torque", p->torque, 3},
                                        {"dem/radius", p->radius, 1},
                                        {"dem/mass", p->mass, 1},
                                        {"dem/inv_mass", p->inv_mass, 1},
                                        {"dem/inv_inertia", p->inv_inertia, 1},
                                        {"dem/temperature", p->temperature, 1},
                                        {"dem/m_surface", p->m_surface, 1},
                                        {"dem/m_solid", p->m_solid, 1},
                                        {"dem/time_wetted", p->time_wetted, 1},
                                        {"dem/water_received", p->water_received, 1}};
  memcpy(arr, a, sizeof a);
}

PetscErrorCode sb_dem_checkpoint_write(SbDem dem, SbCheckpoint ck) {
  SbParticles *p = sb_dem_particles(dem);
  SbDemState st;
  PetscFunctionBegin;
  sb_dem_state_view(dem, &st);
  /* on several ranks the halo copies too (the list refers to them), after the owned */
  const size_t n = (size_t)(p->n_owned + p->n_halo), ns = n * SB_WALL_SLOTS;
  PetscCall(sb_checkpoint_write_long(ck, "dem/n", (long long)p->n_owned));
  PetscCall(sb_checkpoint_write_long(ck, "dem/n_halo", (long long)p->n_halo));
  PetscCall(sb_checkpoint_write_long(ck, "dem/next_id", (long long)p->next_id));
  PetscCall(sb_checkpoint_write_int64(ck, "dem/id", n, p->id));
  SbDemArray arr[SB_DEM_NARRAYS];
  sb_dem_arrays(p, arr);
  for (size_t q = 0; q < SB_DEM_NARRAYS; q++)
    PetscCall(sb_checkpoint_write_doubles(ck, arr[q].name, arr[q].m * n, arr[q].v));
  PetscCall(sb_checkpoint_write_ints(ck, "dem/wet", n, p->wet));
  PetscCall(sb_checkpoint_write_int64(ck, "dem/impacts", n, p->impacts));
  int *wall;
  double *hist;
  PetscCall(PetscMalloc2(ns ? ns : 1, &wall, 6 * (ns ? ns : 1), &hist));
  for (size_t s = 0; s < ns; s++) {
    wall[s] = p->wall_hist[s].wall;
    memcpy(&hist[6 * s], p->wall_hist[s].shear, 3 * sizeof(double));
    memcpy(&hist[6 * s + 3], p->wall_hist[s].roll, 3 * sizeof(double));
  }
  PetscErrorCode ierr = sb_checkpoint_write_ints(ck, "dem/wall_hist_wall", ns, wall);
  if (!ierr) ierr = sb_checkpoint_write_doubles(ck, "dem/wall_hist", 6 * ns, hist);
  PetscCall(PetscFree2(wall, hist));
  PetscCall(ierr);
  /* the list */
  const size_t ln = (size_t)st.list_n, np = (size_t)st.npairs;
  PetscCall(sb_checkpoint_write_long(ck, "dem/list_n", (long long)ln));
  PetscCall(sb_checkpoint_write_ints(ck, "dem/nb_start", st.nb_start ? ln + 1 : 0, st.nb_start));
  PetscCall(sb_checkpoint_write_ints(ck, "dem/nb_j", np, st.nb_j));
  PetscCall(sb_checkpoint_write_bytes(ck, "dem/nb_touch", np, st.nb_touch));
  /* The history of an entry that is not touching is not kept (the list build leaves it
   * as it finds it; a pair that starts touching zeroes its own): written as zeros, so
   * that the file depends only on the state and a restarted run writes the same bytes. */
  SbPair *pairs;
  PetscCall(PetscMalloc1(np ? np : 1, &pairs));
  for (size_t q = 0; q < np; q++)
    if (st.nb_touch[q])
      pairs[q] = st.pairs[q];
    else
      memset(&pairs[q], 0, sizeof pairs[q]);
  ierr = sb_checkpoint_write_doubles(ck, "dem/pairs", 6 * np, (const double *)pairs);
  PetscCall(PetscFree(pairs));
  PetscCall(ierr);
  PetscCall(sb_checkpoint_write_doubles(ck, "dem/x0", 3 * ln, st.x0));
  PetscCall(sb_checkpoint_write_ints(ck, "dem/wall_mask", ln, (const int *)st.wall_mask));
  long long cnt[6] = {st.steps,         st.builds,     st.contacts,
                      st.wall_contacts, st.need_build, st.forces_valid};
  int64_t c64[6];
  for (int k = 0; k < 6; k++)
    c64[k] = cnt[k];
  PetscCall(sb_checkpoint_write_int64(ck, "dem/counters", 6, c64));
  double sc[NSC] = {st.t,
                    st.elastic,
                    st.max_overlap,
                    st.max_overlap_rel,
                    st.mean_overlap_rel,
                    sb_dem_params(dem)->dt,
                    sb_dem_params(dem)->skin,
                    (double)sb_dem_n_walls(dem),
                    (double)sb_dem_params(dem)->sort_every};
  PetscCall(sb_checkpoint_write_doubles(ck, "dem/scalars", NSC, sc));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_dem_checkpoint_read(SbDem dem, SbCheckpoint ck) {
  SbDemState st;
  long long n, nh, ln, next_id;
  size_t np;
  double sc[NSC];
  PetscFunctionBegin;
  memset(&st, 0, sizeof st);
  PetscCall(sb_checkpoint_read_doubles(ck, "dem/scalars", NSC, sc));
  const SbDemParams *par = sb_dem_params(dem);
  SB_USER_CHECK(sc[5] == par->dt && sc[6] == par->skin && sc[8] == (double)par->sort_every,
                "checkpoint %s: dem.timestep, dem.skin or dem.sort_interval differ from the run "
                "that wrote it (%g s, %g m, %g); restart with the run's own case",
                sb_checkpoint_path(ck), sc[5], sc[6], sc[8]);
  SB_USER_CHECK(sc[7] == (double)sb_dem_n_walls(dem),
                "checkpoint %s: %g walls, the case builds %d; restart with the run's own case",
                sb_checkpoint_path(ck), sc[7], sb_dem_n_walls(dem));
  PetscCall(sb_checkpoint_read_long(ck, "dem/n", &n));
  PetscCall(sb_checkpoint_read_long(ck, "dem/n_halo", &nh));
  PetscCall(sb_checkpoint_read_long(ck, "dem/next_id", &next_id));
  SB_USER_CHECK(n >= 0 && nh >= 0 && n + nh < 2000000000LL,
                "checkpoint %s: bad particle count %lld + %lld", sb_checkpoint_path(ck), n, nh);
  SbParticles *p = sb_dem_particles(dem);
  p->n_halo = 0; /* the checkpoint's entries replace the store's, halo copies included */
  PetscCall(sb_dem_particles_resize(dem, (int)(n + nh)));
  n += nh;
  const size_t un = (size_t)n, ns = un * SB_WALL_SLOTS;
  p->next_id = next_id;
  PetscCall(sb_checkpoint_read_int64(ck, "dem/id", un, p->id));
  SbDemArray arr[SB_DEM_NARRAYS];
  sb_dem_arrays(p, arr);
  for (size_t q = 0; q < SB_DEM_NARRAYS; q++)
    PetscCall(sb_checkpoint_read_doubles(ck, arr[q].name, arr[q].m * un, arr[q].v));
  PetscCall(sb_checkpoint_read_ints(ck, "dem/wet", un, p->wet));
  PetscCall(sb_checkpoint_read_int64(ck, "dem/impacts", un, p->impacts));
  int *wall;
  double *hist;
  PetscCall(PetscMalloc2(ns ? ns : 1, &wall, 6 * (ns ? ns : 1), &hist));
  PetscErrorCode ierr = sb_checkpoint_read_ints(ck, "dem/wall_hist_wall", ns, wall);
  if (!ierr) ierr = sb_checkpoint_read_doubles(ck, "dem/wall_hist", 6 * ns, hist);
  for (size_t s = 0; !ierr && s < ns; s++) {
    p->wall_hist[s].wall = wall[s];
    memcpy(p->wall_hist[s].shear, &hist[6 * s], 3 * sizeof(double));
    memcpy(p->wall_hist[s].roll, &hist[6 * s + 3], 3 * sizeof(double));
  }
  PetscCall(PetscFree2(wall, hist));
  PetscCall(ierr);
  /* the list */
  PetscCall(sb_checkpoint_read_long(ck, "dem/list_n", &ln));
  SB_USER_CHECK(ln >= 0 && ln <= n, "checkpoint %s: list of %lld particles for %lld",
                sb_checkpoint_path(ck), ln, n);
  PetscCall(sb_checkpoint_size(ck, "dem/nb_j", &np));
  size_t nstart;
  PetscCall(sb_checkpoint_size(ck, "dem/nb_start", &nstart));
  st.list_n = (int)ln;
  st.npairs = (long)np;
  PetscCall(PetscMalloc1(ln + 1, &st.nb_start));
  PetscCall(PetscMalloc3(np ? np : 1, &st.nb_j, np ? np : 1, &st.nb_touch, np ? np : 1, &st.pairs));
  PetscCall(PetscMalloc2(3 * (ln ? ln : 1), &st.x0, ln ? ln : 1, &st.wall_mask));
  st.nb_start[0] = 0;
  if (nstart) ierr = sb_checkpoint_read_ints(ck, "dem/nb_start", (size_t)ln + 1, st.nb_start);
  if (!ierr) ierr = sb_checkpoint_read_ints(ck, "dem/nb_j", np, st.nb_j);
  if (!ierr) ierr = sb_checkpoint_read_bytes(ck, "dem/nb_touch", np, st.nb_touch);
  if (!ierr) ierr = sb_checkpoint_read_doubles(ck, "dem/pairs", 6 * np, (double *)st.pairs);
  if (!ierr) ierr = sb_checkpoint_read_doubles(ck, "dem/x0", 3 * (size_t)ln, st.x0);
  if (!ierr) ierr = sb_checkpoint_read_ints(ck, "dem/wall_mask", (size_t)ln, (int *)st.wall_mask);
  int64_t c64[6];
  if (!ierr) ierr = sb_checkpoint_read_int64(ck, "dem/counters", 6, c64);
  if (!ierr) {
    st.steps = c64[0];
    st.builds = c64[1];
    st.contacts = (int)c64[2];
    st.wall_contacts = (int)c64[3];
    st.need_build = (int)c64[4];
    st.forces_valid = (int)c64[5];
    st.t = sc[0];
    st.elastic = sc[1];
    st.max_overlap = sc[2];
    st.max_overlap_rel = sc[3];
    st.mean_overlap_rel = sc[4];
    if (!nstart) st.list_n = 0, st.need_build = 1;
    ierr = sb_dem_state_restore(dem, &st);
  }
  PetscCall(PetscFree(st.nb_start));
  PetscCall(PetscFree3(st.nb_j, st.nb_touch, st.pairs));
  PetscCall(PetscFree2(st.x0, st.wall_mask));
  PetscCall(ierr);
  p->n_owned = (int)(n - nh);
  p->n_halo = (int)nh;
  PetscFunctionReturn(0);
}
