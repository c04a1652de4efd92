/* DEM state in a checkpoint (io/sb_checkpoint.h), everything under "dem/": the owned
 * entries of the store in their current order, the wall contact history, the forces of
 * the last evaluation (every field of the store's table with SB_FIELD_CHECKPOINT, by
 * its name), the half Verlet list with its pair history, the positions and
 * wall candidates of the last build, and the counters (time, steps, list builds, the
 * re-sort schedule follows from them).  Restoring all of it, rather than rebuilding the
 * list, continues the integration bit for bit. */
#include "core/sb_error.h"
#include "dem/sb_dem.h"
#include "io/sb_checkpoint.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

_Static_assert(sizeof(SbPair) == 6 * sizeof(double), "SbPair is six doubles");

#define NSC 9 /* scalars */

/* Every checkpointed field of the store's table (dem/sb_particles.h) as dataset
 * "dem/<name>" of n times its width elements: the names and layouts of the store before
 * the table, so that older checkpoints read. */
static PetscErrorCode fields_write(SbCheckpoint ck, const SbParticles *p, size_t n) {
  char name[64];
  PetscFunctionBegin;
  for (int k = 0; k < p->nfield; k++) {
    const SbFieldEntry *e = &p->field[k];
    if (!(e->flags & SB_FIELD_CHECKPOINT)) continue;
    const size_t m = n * (size_t)e->width;
    snprintf(name, sizeof name, "dem/%s", e->name);
    switch (e->type) {
    case SB_FIELD_DOUBLE:
      PetscCall(sb_checkpoint_write_doubles(ck, name, m, e->data));
      break;
    case SB_FIELD_INT:
      PetscCall(sb_checkpoint_write_ints(ck, name, m, e->data));
      break;
    case SB_FIELD_INT64:
      PetscCall(sb_checkpoint_write_int64(ck, name, m, e->data));
      break;
    case SB_FIELD_STRUCT:
      PetscCall(e->write(ck, name, m, e->data));
      break;
    }
  }
  PetscFunctionReturn(0);
}

PetscErrorCode sb_dem_checkpoint_read_field(SbCheckpoint ck, const SbFieldEntry *e, size_t n,
                                            void *dst) {
  char name[64];
  PetscFunctionBegin;
  const size_t m = n * (size_t)e->width;
  snprintf(name, sizeof name, "dem/%s", e->name);
  SB_USER_CHECK(sb_checkpoint_has(ck, name),
                "checkpoint %s has no particle field %s (%s, dataset %s) that this run "
                "needs: it was written by a run without it; restart with the run's own case "
                "and version",
                sb_checkpoint_path(ck), e->name, e->description, name);
  switch (e->type) {
  case SB_FIELD_DOUBLE:
    PetscCall(sb_checkpoint_read_doubles(ck, name, m, dst));
    break;
  case SB_FIELD_INT:
    PetscCall(sb_checkpoint_read_ints(ck, name, m, dst));
    break;
  case SB_FIELD_INT64:
    PetscCall(sb_checkpoint_read_int64(ck, name, m, dst));
    break;
  case SB_FIELD_STRUCT:
    PetscCall(e->read(ck, name, m, dst));
    break;
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode fields_read(SbCheckpoint ck, SbParticles *p, size_t n) {
  PetscFunctionBegin;
  for (int k = 0; k < p->nfield; k++) {
    const SbFieldEntry *e = &p->field[k];
    if (!(e->flags & SB_FIELD_CHECKPOINT)) { /* its owner sets it again: the initial value */
      sb_particles_field_default(p, k, 0, (int)n);
      continue;
    }
    PetscCall(sb_dem_checkpoint_read_field(ck, e, n, e->data));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode sb_dem_checkpoint_write(SbDem dem, SbCheckpoint ck) {
  SbParticles *p = sb_dem_particles(dem);
  SbDemState st;
  PetscFunctionBegin;
  sb_dem_state_view(dem, &st);
  /* on several ranks the halo copies too (the list refers to them), after the owned */
  const size_t n = (size_t)(p->n_owned + p->n_halo);
  PetscCall(sb_checkpoint_write_long(ck, "dem/n", (long long)p->n_owned));
  PetscCall(sb_checkpoint_write_long(ck, "dem/n_halo", (long long)p->n_halo));
  PetscCall(sb_checkpoint_write_long(ck, "dem/next_id", (long long)p->next_id));
  PetscCall(fields_write(ck, p, n));
  /* the list */
  const size_t ln = (size_t)st.list_n, np = (size_t)st.npairs;
  PetscCall(sb_checkpoint_write_long(ck, "dem/list_n", (long long)ln));
  PetscCall(sb_checkpoint_write_ints(ck, "dem/nb_start", st.nb_start ? ln + 1 : 0, st.nb_start));
  PetscCall(sb_checkpoint_write_ints(ck, "dem/nb_j", np, st.nb_j));
  PetscCall(sb_checkpoint_write_bytes(ck, "dem/nb_touch", np, st.nb_touch));
  PetscErrorCode ierr;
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
  p->next_id = next_id;
  PetscCall(fields_read(ck, p, (size_t)n));
  PetscErrorCode ierr = 0;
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
