/* The DEM of a checkpoint written on another rank count (docs/checkpoint.md, "Another
 * rank count"): the entries of some of the writers' parts into this rank's store, the
 * owned entries of every part first, then their halo copies, and a contact list that
 * holds each part's touching pairs by the combined indices.  The list is not one to
 * integrate with: it carries the pair history (shear and rolling springs) into
 * sb_dem_history_export, whose records follow the particles by id through the
 * decomposition's migration (dem/sb_dem_mpi.c) or sb_dem_remap_serial on one rank.
 * Only the public store API is used (sb_dem_particles_resize, sb_dem_state_restore). */
#include "core/sb_error.h"
#include "dem/sb_dem.h"
#include "dem/sb_dem_remap.h"
#include "io/sb_checkpoint.h"
#include <stdlib.h>
#include <string.h>

#define SB_REMAP_NSC 9

/* Copies a part's array of (n + nh) entries of es bytes into the store: the owned ones
 * at entry oo, the halo copies at entry oh. */
static void remap_place(void *dst, const void *src, size_t es, long long n, long long nh,
                        long long oo, long long oh) {
  memcpy((char *)dst + (size_t)oo * es, src, (size_t)n * es);
  memcpy((char *)dst + (size_t)oh * es, (const char *)src + (size_t)n * es, (size_t)nh * es);
}

typedef struct {
  int i, j;
  SbPair h;
} SbRemapPair;

static PetscErrorCode remap_read_part(SbCheckpoint ck, SbParticles *p, long long n, long long nh,
                                      long long oo, long long oh, SbRemapPair **pairs, long *np,
                                      long *cap) {
  PetscFunctionBegin;
  const size_t un = (size_t)(n + nh);
  PetscErrorCode ierr = 0;
  /* every checkpointed field of the table (the others keep the initial value that
   * sb_dem_particles_resize gave them) */
  for (int k = 0; !ierr && k < p->nfield; k++) {
    const SbFieldEntry *e = &p->field[k];
    if (!(e->flags & SB_FIELD_CHECKPOINT)) continue;
    char *buf = malloc(un * e->bytes + 1);
    if (!buf)
      ierr = PetscError(PETSC_COMM_SELF, __LINE__, PETSC_FUNCTION_NAME, __FILE__, PETSC_ERR_MEM,
                        PETSC_ERROR_INITIAL, "out of memory for %zu particles of field %s", un,
                        e->name);
    else
      ierr = sb_dem_checkpoint_read_field(ck, e, un, buf);
    if (!ierr) remap_place(e->data, buf, e->bytes, n, nh, oo, oh);
    free(buf);
  }
  PetscCall(ierr);
  /* the touching pairs of the part's list, by the combined indices */
  long long ln;
  size_t nj, nstart;
  PetscCall(sb_checkpoint_read_long(ck, "dem/list_n", &ln));
  PetscCall(sb_checkpoint_size(ck, "dem/nb_j", &nj));
  PetscCall(sb_checkpoint_size(ck, "dem/nb_start", &nstart));
  SB_USER_CHECK(ln >= 0 && ln <= n + nh && (nstart == 0 || nstart == (size_t)ln + 1),
                "checkpoint %s: a list of %lld particles for %lld", sb_checkpoint_path(ck), ln,
                n + nh);
  if (!nstart || !nj) PetscFunctionReturn(0);
  int *start, *jj;
  unsigned char *touch;
  SbPair *pr;
  PetscCall(PetscMalloc4(nstart, &start, nj, &jj, nj, &touch, nj, &pr));
  ierr = sb_checkpoint_read_ints(ck, "dem/nb_start", nstart, start);
  if (!ierr) ierr = sb_checkpoint_read_ints(ck, "dem/nb_j", nj, jj);
  if (!ierr) ierr = sb_checkpoint_read_bytes(ck, "dem/nb_touch", nj, touch);
  if (!ierr) ierr = sb_checkpoint_read_doubles(ck, "dem/pairs", 6 * nj, (double *)pr);
  for (long long i = 0; !ierr && i < ln; i++)
    for (int q = start[i]; q < start[i + 1]; q++) {
      if (q < 0 || (size_t)q >= nj || jj[q] < 0 || jj[q] >= n + nh) {
        ierr = PetscError(PETSC_COMM_SELF, __LINE__, PETSC_FUNCTION_NAME, __FILE__, SB_ERR_USER,
                          PETSC_ERROR_INITIAL, "checkpoint %s: a damaged contact list",
                          sb_checkpoint_path(ck));
        break;
      }
      if (!touch[q] || (i >= n && jj[q] >= n)) continue;
      if (*np == *cap) {
        *cap = *cap ? 2 * *cap : 4096;
        SbRemapPair *t = realloc(*pairs, (size_t)*cap * sizeof **pairs);
        if (!t) {
          ierr = PetscError(PETSC_COMM_SELF, __LINE__, PETSC_FUNCTION_NAME, __FILE__, PETSC_ERR_MEM,
                            PETSC_ERROR_INITIAL, "out of memory for %ld pairs", *cap);
          break;
        }
        *pairs = t;
      }
      long long a = i < n ? oo + i : oh + (i - n), b = jj[q] < n ? oo + jj[q] : oh + (jj[q] - n);
      (*pairs)[*np].i = (int)a;
      (*pairs)[*np].j = (int)b;
      (*pairs)[*np].h = pr[q];
      (*np)++;
    }
  PetscCall(PetscFree4(start, jj, touch, pr));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_dem_checkpoint_read_parts(SbDem dem, SbCheckpoint ck0, const int *parts,
                                            int nparts) {
  double sc[SB_REMAP_NSC];
  int64_t c64[6];
  long long next_id;
  PetscFunctionBegin;
  PetscCall(sb_checkpoint_read_doubles(ck0, "dem/scalars", SB_REMAP_NSC, sc));
  const SbDemParams *par = sb_dem_params(dem);
  SB_USER_CHECK(sc[5] == par->dt && sc[6] == par->skin && sc[8] == (double)par->sort_every,
                "checkpoint %s: dem.timestep, dem.skin or dem.sort_interval differ from the run "
                "that wrote it (%g s, %g m, %g); restart with the run's own case",
                sb_checkpoint_path(ck0), sc[5], sc[6], sc[8]);
  SB_USER_CHECK(sc[7] == (double)sb_dem_n_walls(dem),
                "checkpoint %s: %g walls, the case builds %d; restart with the run's own case",
                sb_checkpoint_path(ck0), sc[7], sb_dem_n_walls(dem));
  PetscCall(sb_checkpoint_read_int64(ck0, "dem/counters", 6, c64));
  PetscCall(sb_checkpoint_read_long(ck0, "dem/next_id", &next_id));
  /* the parts' sizes, then the store in one piece */
  SbCheckpoint *ck;
  long long *n, *nh, no = 0, nhalo = 0;
  PetscCall(PetscCalloc3(nparts + 1, &ck, nparts + 1, &n, nparts + 1, &nh));
  PetscErrorCode ierr = 0;
  for (int k = 0; !ierr && k < nparts; k++) {
    if (parts[k] == 0)
      ck[k] = ck0;
    else
      ierr = sb_checkpoint_open_part(ck0, parts[k], &ck[k]);
    long long nid = 0;
    if (!ierr) ierr = sb_checkpoint_read_long(ck[k], "dem/n", &n[k]);
    if (!ierr) ierr = sb_checkpoint_read_long(ck[k], "dem/n_halo", &nh[k]);
    if (!ierr) ierr = sb_checkpoint_read_long(ck[k], "dem/next_id", &nid);
    if (!ierr && (n[k] < 0 || nh[k] < 0 || no + nhalo + n[k] + nh[k] >= 2000000000LL))
      ierr = PetscError(PETSC_COMM_SELF, __LINE__, PETSC_FUNCTION_NAME, __FILE__, SB_ERR_USER,
                        PETSC_ERROR_INITIAL, "checkpoint %s: bad particle count %lld + %lld",
                        sb_checkpoint_path(ck[k]), n[k], nh[k]);
    if (nid > next_id) next_id = nid;
    no += n[k], nhalo += nh[k];
  }
  SbParticles *p = sb_dem_particles(dem);
  SbRemapPair *pairs = NULL;
  long np = 0, cap = 0;
  if (!ierr) {
    p->n_halo = 0;
    ierr = sb_dem_particles_resize(dem, (int)(no + nhalo));
    for (int k = 0; !ierr && k < p->nfield; k++) /* their owners set them again */
      if (!(p->field[k].flags & SB_FIELD_CHECKPOINT))
        sb_particles_field_default(p, k, 0, (int)(no + nhalo));
  }
  long long oo = 0, oh = no;
  for (int k = 0; !ierr && k < nparts; k++) {
    ierr = remap_read_part(ck[k], p, n[k], nh[k], oo, oh, &pairs, &np, &cap);
    oo += n[k], oh += nh[k];
  }
  for (int k = 0; k < nparts; k++)
    if (ck[k] && ck[k] != ck0) sb_checkpoint_abandon(&ck[k]); /* reading: closes */
  PetscCall(PetscFree3(ck, n, nh));
  if (ierr) free(pairs);
  PetscCall(ierr);
  /* the list of the pairs, row by row (counting sort by the first index) */
  const int nall = (int)(no + nhalo);
  SbDemState st;
  memset(&st, 0, sizeof st);
  st.list_n = nall;
  st.npairs = np;
  PetscCall(PetscCalloc1(nall + 1, &st.nb_start));
  PetscCall(PetscMalloc3(np ? np : 1, &st.nb_j, np ? np : 1, &st.nb_touch, np ? np : 1, &st.pairs));
  PetscCall(PetscCalloc2(3 * (nall ? nall : 1), &st.x0, nall ? nall : 1, &st.wall_mask));
  for (long q = 0; q < np; q++)
    st.nb_start[pairs[q].i + 1]++;
  for (int i = 0; i < nall; i++)
    st.nb_start[i + 1] += st.nb_start[i];
  int *fill;
  PetscCall(PetscCalloc1(nall ? nall : 1, &fill));
  for (long q = 0; q < np; q++) {
    int r = st.nb_start[pairs[q].i] + fill[pairs[q].i]++;
    st.nb_j[r] = pairs[q].j;
    st.nb_touch[r] = 1;
    st.pairs[r] = pairs[q].h;
  }
  PetscCall(PetscFree(fill));
  free(pairs);
  memcpy(st.x0, p->x, 3 * (size_t)nall * sizeof(double));
  st.steps = c64[0];
  st.builds = c64[1];
  st.contacts = (int)c64[2];
  st.wall_contacts = (int)c64[3];
  st.need_build = 1;
  st.forces_valid = (int)c64[5]; /* the forces of the last evaluation move with the entries */
  st.t = sc[0];
  st.elastic = sc[1];
  st.max_overlap = sc[2];
  st.max_overlap_rel = sc[3];
  st.mean_overlap_rel = sc[4];
  p->n_owned = (int)no;
  p->n_halo = (int)nhalo;
  p->next_id = next_id;
  ierr = sb_dem_state_restore(dem, &st);
  PetscCall(PetscFree(st.nb_start));
  PetscCall(PetscFree3(st.nb_j, st.nb_touch, st.pairs));
  PetscCall(PetscFree2(st.x0, st.wall_mask));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

static int remap_cmp_id(const void *a, const void *b) {
  const int64_t *x = a, *y = b;
  return (x[0] > y[0]) - (x[0] < y[0]);
}

PetscErrorCode sb_dem_remap_serial(SbDem dem) {
  SbPairRecord *rec = NULL;
  long nrec, cap = 0;
  PetscFunctionBegin;
  SbParticles *p = sb_dem_particles(dem);
  PetscCall(sb_dem_history_export(dem, &rec, &cap, &nrec));
  /* the halo copies go: every particle is owned here (the rebuild keeps the stored
   * forces of the last evaluation valid) */
  p->n_halo = 0;
  PetscCall(sb_dem_rebuild_lists(dem, 0));
  /* ids to indices, then the history into the new list */
  const int no = p->n_owned;
  int64_t *map;
  PetscCall(PetscMalloc1(2 * (size_t)(no ? no : 1), &map));
  for (int i = 0; i < no; i++)
    map[2 * i] = p->id[i], map[2 * i + 1] = i;
  qsort(map, (size_t)no, 2 * sizeof(int64_t), remap_cmp_id);
  for (long k = 0; k < nrec; k++)
    for (int s = 0; s < 2; s++) {
      int64_t key[2] = {rec[k].id[s], 0};
      const int64_t *f = bsearch(key, map, (size_t)no, 2 * sizeof(int64_t), remap_cmp_id);
      rec[k].idx[s] = f ? (int)f[1] : -1;
    }
  sb_dem_history_import(dem, rec, nrec);
  free(rec);
  PetscCall(PetscFree(map));
  PetscFunctionReturn(0);
}
