#include "core/sb_events.h"
#include "dem/sb_dem_grow.h"
#include "dem/sb_dem_mpi.h"
#include "core/sb_error.h"
#include "core/sb_log.h"
#include "io/sb_checkpoint.h"
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double cpu_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

enum { TAG_ENTRY = 7101, TAG_PAIR, TAG_HALO, TAG_REFRESH };

struct SbDemMpi_ {
  MPI_Comm comm;
  int rank, size;
  SbDem dem;
  double origin[3], h;
  PetscInt n[3], m[3];
  PetscInt *start[3]; /* first cell of each box along d, m[d] + 1 entries */
  int first, replicated;
  /* halo pattern of the last rebuild: to each send rank the ids (then local indices) of
   * the owned entries copied there; from each receive rank the ids (indices) of the copies */
  int nsend, nrecv;
  int *send_rank, *send_off, *send_idx;
  int64_t *send_id;
  int *recv_rank, *recv_off, *recv_idx;
  int64_t *recv_id;
  double *sbuf, *rbuf;
  MPI_Request *req;
  /* the rebuild's pair records (exported, kept here), reused: a fresh allocation of tens
   * of MB at every rebuild was paid again in page faults */
  SbPairRecord *rec, *keep;
  long rec_cap, keep_cap;
  SbDemMpiCounters cnt;
};

#define GROW(ptr, n) SB_DEM_GROW(ptr, n)

/* Box index along d of coordinate x: the cell, clamped to the grid, then its box. */
static int box_of(const SbDemMpi m, int d, double x) {
  double c = floor((x - m->origin[d]) / m->h);
  if (!(c > 0)) c = 0; /* also NaN: caught by the finite check of the rebuild */
  if (c > m->n[d] - 1) c = (double)(m->n[d] - 1);
  PetscInt ci = (PetscInt)c;
  int lo = 0, hi = (int)m->m[d] - 1; /* largest k with start[k] <= ci */
  while (lo < hi) {
    int mid = (lo + hi + 1) / 2;
    if (m->start[d][mid] <= ci)
      lo = mid;
    else
      hi = mid - 1;
  }
  return lo;
}

static int rank_of(const SbDemMpi m, const int b[3]) {
  return b[0] + (int)m->m[0] * (b[1] + (int)m->m[1] * b[2]);
}

int sb_dem_mpi_halo_rank(SbDemMpi m, int q) {
  for (int k = 0; k < m->nrecv; k++)
    if (q < m->recv_off[k + 1]) return m->recv_rank[k];
  return -1;
}

int sb_dem_mpi_owner(SbDemMpi m, const double x[3]) {
  int b[3];
  for (int d = 0; d < 3; d++)
    b[d] = box_of(m, d, x[d]);
  return rank_of(m, b);
}

/* Squared distance from x to box b (its faces; edge boxes reach to infinity). */
static double box_dist2(const SbDemMpi m, const int b[3], const double x[3]) {
  double s = 0;
  for (int d = 0; d < 3; d++) {
    double lo = b[d] == 0 ? -INFINITY : m->origin[d] + m->h * (double)m->start[d][b[d]];
    double hi =
        b[d] == m->m[d] - 1 ? INFINITY : m->origin[d] + m->h * (double)m->start[d][b[d] + 1];
    double e = x[d] < lo ? lo - x[d] : x[d] > hi ? x[d] - hi : 0;
    s += e * e;
  }
  return s;
}

/* Sparse all-to-all: cnt[r] items of es bytes at buf + off[r] * es go to rank r (arrays of
 * size P).  Receives into *out (malloc'd), ordered by source rank, *nout items; optionally
 * the source ranks and their counts (*nfrom of them, malloc'd). */
static PetscErrorCode exchange(SbDemMpi m, const int *cnt, const int *off, const void *buf,
                               size_t es, int tag, void **out, int *nout, int *nfrom_out,
                               int **from_out, int **fcnt_out) {
  PetscMPIInt nto = 0, nfrom = 0, *to = NULL, *from = NULL, *tocnt = NULL, *fromcnt = NULL;
  PetscFunctionBegin;
  for (int r = 0; r < m->size; r++)
    if (cnt[r] > 0) nto++;
  PetscCall(PetscMalloc2(nto, &to, nto, &tocnt));
  nto = 0;
  for (int r = 0; r < m->size; r++)
    if (cnt[r] > 0) {
      to[nto] = r;
      tocnt[nto++] = cnt[r];
    }
  PetscCall(PetscCommBuildTwoSided(m->comm, 1, MPI_INT, nto, to, tocnt, &nfrom, &from, &fromcnt));
  /* deterministic order of arrival: by source rank */
  PetscCall(PetscSortMPIIntWithArray(nfrom, from, fromcnt));
  int total = 0;
  for (int k = 0; k < nfrom; k++)
    total += fromcnt[k];
  char *r = malloc((size_t)(total > 0 ? total : 1) * es);
  PetscCheck(r, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  MPI_Request *req;
  PetscCall(PetscMalloc1(nfrom + nto, &req));
  for (int k = 0, o = 0; k < nfrom; k++) {
    PetscCallMPI(MPI_Irecv(r + (size_t)o * es, (int)(fromcnt[k] * es), MPI_BYTE, from[k], tag,
                           m->comm, &req[k]));
    o += fromcnt[k];
  }
  for (int k = 0; k < nto; k++)
    PetscCallMPI(MPI_Isend((const char *)buf + (size_t)off[to[k]] * es, (int)(tocnt[k] * es),
                           MPI_BYTE, to[k], tag, m->comm, &req[nfrom + k]));
  PetscCallMPI(MPI_Waitall(nfrom + nto, req, MPI_STATUSES_IGNORE));
  PetscCall(PetscFree(req));
  *out = r;
  *nout = total;
  if (nfrom_out) {
    *nfrom_out = nfrom;
    int *f = malloc((size_t)(nfrom > 0 ? nfrom : 1) * sizeof(int));
    int *c = malloc((size_t)(nfrom > 0 ? nfrom : 1) * sizeof(int));
    PetscCheck(f && c, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
    for (int k = 0; k < nfrom; k++) {
      f[k] = from[k];
      c[k] = fromcnt[k];
    }
    *from_out = f;
    *fcnt_out = c;
  }
  PetscCall(PetscFree2(to, tocnt));
  PetscCall(PetscFree(from));
  PetscCall(PetscFree(fromcnt));
  PetscFunctionReturn(0);
}

/* Open-addressing map id -> local index of the entries [0, n). */
typedef struct {
  int64_t *key;
  int *val;
  size_t mask;
} SbIdMap;

static size_t id_hash(int64_t id) {
  uint64_t z = (uint64_t)id * 0x9e3779b97f4a7c15ULL;
  return (size_t)(z ^ (z >> 29));
}

static PetscErrorCode idmap_build(const SbParticles *p, SbIdMap *mp) {
  int n = p->n_owned + p->n_halo;
  size_t cap = 16;
  PetscFunctionBegin;
  while (cap < 2 * (size_t)n)
    cap *= 2;
  mp->key = malloc(cap * sizeof *mp->key);
  mp->val = malloc(cap * sizeof *mp->val);
  PetscCheck(mp->key && mp->val, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  mp->mask = cap - 1;
  for (size_t k = 0; k < cap; k++)
    mp->val[k] = -1;
  for (int i = 0; i < n; i++) {
    size_t s = id_hash(p->id[i]) & mp->mask;
    while (mp->val[s] >= 0 && mp->key[s] != p->id[i])
      s = (s + 1) & mp->mask;
    /* an id held twice (owned and a halo of itself cannot happen): the owned entry wins */
    if (mp->val[s] >= 0 && mp->val[s] < p->n_owned) continue;
    mp->key[s] = p->id[i];
    mp->val[s] = i;
  }
  PetscFunctionReturn(0);
}

static int idmap_get(const SbIdMap *mp, int64_t id) {
  size_t s = id_hash(id) & mp->mask;
  while (mp->val[s] >= 0) {
    if (mp->key[s] == id) return mp->val[s];
    s = (s + 1) & mp->mask;
  }
  return -1;
}

static void idmap_free(SbIdMap *mp) {
  free(mp->key);
  free(mp->val);
}

/* Halo refresh: position, velocity and spin of every halo copy from its owner: what a DEM
 * step changes.  The other fields (mass, radius, every field registered with
 * SB_FIELD_MOVE: the spray's films, the coupling's state) are copied whole with the entry
 * at every rebuild and keep those values until the next one. */
static PetscErrorCode refresh(SbDemMpi m) {
  SbParticles *p = sb_dem_particles(m->dem);
  double t0 = sb_wtime(), c0 = cpu_now();
  PetscFunctionBegin;
  int nr = m->recv_off[m->nrecv], ns = m->send_off[m->nsend];
  for (int k = 0; k < m->nrecv; k++)
    PetscCallMPI(MPI_Irecv(m->rbuf + 9 * (size_t)m->recv_off[k],
                           9 * (m->recv_off[k + 1] - m->recv_off[k]), MPI_DOUBLE, m->recv_rank[k],
                           TAG_REFRESH, m->comm, &m->req[k]));
  for (int q = 0; q < ns; q++) {
    int i = m->send_idx[q];
    double *b = m->sbuf + 9 * (size_t)q;
    for (int c = 0; c < 3; c++) {
      b[c] = p->x[3 * i + c];
      b[3 + c] = p->v[3 * i + c];
      b[6 + c] = p->omega[3 * i + c];
    }
  }
  for (int k = 0; k < m->nsend; k++)
    PetscCallMPI(MPI_Isend(m->sbuf + 9 * (size_t)m->send_off[k],
                           9 * (m->send_off[k + 1] - m->send_off[k]), MPI_DOUBLE, m->send_rank[k],
                           TAG_REFRESH, m->comm, &m->req[m->nrecv + k]));
  PetscCallMPI(MPI_Waitall(m->nrecv + m->nsend, m->req, MPI_STATUSES_IGNORE));
  for (int q = 0; q < nr; q++) {
    int i = m->recv_idx[q];
    const double *b = m->rbuf + 9 * (size_t)q;
    for (int c = 0; c < 3; c++) {
      p->x[3 * i + c] = b[c];
      p->v[3 * i + c] = b[3 + c];
      p->omega[3 * i + c] = b[6 + c];
    }
  }
  m->cnt.refreshes++;
  m->cnt.comm_time += sb_wtime() - t0;
  m->cnt.comm_cpu += cpu_now() - c0;
  PetscFunctionReturn(0);
}

/* Migration, halos, list rebuild and the pair history by id. */
static PetscErrorCode rebuild(SbDemMpi m) {
  SbDem dem = m->dem;
  SbParticles *p = sb_dem_particles(dem);
  SbDemParams *par = sb_dem_params(dem);
  double t0 = sb_wtime(), c0 = cpu_now();
  int *cnt, *off, *dest = NULL;
  PetscFunctionBegin;
  /* A blow-up must stop every rank, not hang the others: the checks of the serial list
   * build (non-finite positions, parcels flung too far apart for the cell grid) on the
   * whole set, so that the build on each rank's share cannot fail alone. */
  double loc[10] = {0, -INFINITY, -INFINITY, -INFINITY, -INFINITY, -INFINITY, -INFINITY, 0},
         all[10];
  /* and that every rank registered the same fields (the entries in transit agree) */
  loc[8] = (double)sb_particles_entry_bytes(p);
  loc[9] = -loc[8];
  for (int i = 0; i < p->n_owned; i++) {
    for (int k = 0; k < 3; k++) {
      const double x = p->x[3 * i + k];
      if (!isfinite(x)) loc[0] = 1;
      if (-x > loc[1 + k]) loc[1 + k] = -x;
      if (x > loc[4 + k]) loc[4 + k] = x;
    }
    if (p->radius[i] > loc[7]) loc[7] = p->radius[i];
  }
  PetscCallMPI(MPI_Allreduce(loc, all, 10, MPI_DOUBLE, MPI_MAX, m->comm));
  PetscCheck(all[8] == -all[9], PETSC_COMM_SELF, PETSC_ERR_PLIB,
             "the ranks registered different particle fields (entries of %g to %g bytes)", -all[9],
             all[8]);
  SB_USER_CHECK(all[0] == 0,
                "a parcel has a non-finite position at t = %g s: the integration is unstable; "
                "reduce dem.timestep (now %g s) or gas.timestep",
                sb_dem_time(dem), par->dt);
  for (int k = 0; k < 3; k++)
    SB_USER_CHECK(all[4 + k] + all[1 + k] < 1e5 * (2 * all[7] + par->skin),
                  "parcels are %g m apart at t = %g s: the contacts became unstable; lower "
                  "dem.timestep (the Rayleigh step of these parcels is %.3g s)",
                  all[4 + k] + all[1 + k], sb_dem_time(dem), sb_dem_rayleigh_dt(dem));
  long nrec;
  PetscCall(sb_dem_history_export(dem, &m->rec, &m->rec_cap, &nrec));
  const SbPairRecord *rec = m->rec;
  p->n_halo = 0;
  const int no = p->n_owned;
  PetscCall(PetscCalloc2(m->size, &cnt, m->size + 1, &off));
  GROW(dest, no);
  for (int i = 0; i < no; i++)
    dest[i] = sb_dem_mpi_owner(m, &p->x[3 * i]);
  /* pair records: to the new owner of each owned partner */
  SbPairRecord *sendrec = NULL, *recvrec = NULL;
  long nkeep = 0;
  int nrecvrec = 0;
  if (!m->keep || 2 * nrec > m->keep_cap) {
    m->keep_cap = 2 * nrec > 2 * m->keep_cap ? 2 * nrec : 2 * m->keep_cap;
    GROW(m->keep, m->keep_cap);
  }
  SbPairRecord *keep = m->keep;
  for (long k = 0; k < nrec; k++)
    for (int s = 0; s < 2; s++) {
      int i = rec[k].idx[s];
      if (i >= no) continue;
      if (dest[i] == m->rank)
        keep[nkeep++] = rec[k];
      else if (!m->replicated)
        cnt[dest[i]]++;
    }
  for (int r = 0; r < m->size; r++)
    off[r + 1] = off[r] + cnt[r];
  GROW(sendrec, off[m->size]);
  for (int r = 0; r < m->size; r++)
    cnt[r] = 0;
  if (!m->replicated)
    for (long k = 0; k < nrec; k++)
      for (int s = 0; s < 2; s++) {
        int i = rec[k].idx[s];
        if (i < no && dest[i] != m->rank) sendrec[off[dest[i]] + cnt[dest[i]]++] = rec[k];
      }
  PetscCall(exchange(m, cnt, off, sendrec, sizeof(SbPairRecord), TAG_PAIR, (void **)&recvrec,
                     &nrecvrec, NULL, NULL, NULL));
  free(sendrec);
  /* entries (the table's moved fields, sb_particles_pack): leaving ones packed by
   * destination, the rest compacted */
  const size_t es = sb_particles_entry_bytes(p);
  char *out = NULL, *in = NULL;
  int nin = 0, kept = 0;
  for (int r = 0; r < m->size; r++)
    cnt[r] = 0;
  for (int i = 0; i < no; i++)
    if (dest[i] != m->rank && !m->replicated) cnt[dest[i]]++;
  for (int r = 0; r < m->size; r++)
    off[r + 1] = off[r] + cnt[r];
  GROW(out, (size_t)off[m->size] * es);
  for (int r = 0; r < m->size; r++)
    cnt[r] = 0;
  if (!m->replicated)
    for (int i = 0; i < no; i++)
      if (dest[i] != m->rank)
        sb_particles_pack(p, i, out + (size_t)(off[dest[i]] + cnt[dest[i]]++) * es);
  /* each leaving entry's slot takes the last staying one: as many moves as entries leave
   * (shifting the rest down moved nearly every entry; the order is the cell sort's
   * concern, sb_dem.c) */
  for (int lo = 0, hi = no - 1;;) {
    while (lo <= hi && dest[lo] == m->rank)
      lo++;
    while (hi >= lo && dest[hi] != m->rank)
      hi--;
    if (lo > hi) {
      kept = lo;
      break;
    }
    sb_particles_move(p, lo, hi);
    dest[lo++] = m->rank;
    dest[hi--] = -1;
  }
  m->cnt.migrated += off[m->size];
  PetscCall(exchange(m, cnt, off, out, es, TAG_ENTRY, (void **)&in, &nin, NULL, NULL, NULL));
  free(out);
  out = NULL;
  PetscCall(sb_dem_reserve(dem, kept + nin));
  for (int q = 0; q < nin; q++)
    sb_particles_unpack(p, kept + q, in + (size_t)q * es);
  free(in);
  in = NULL;
  p->n_owned = kept + nin;
  m->replicated = 0;
  /* halos: every owned particle within r + r_max + skin of another box */
  double rmax = 0, grmax;
  for (int i = 0; i < p->n_owned; i++)
    if (p->radius[i] > rmax) rmax = p->radius[i];
  PetscCallMPI(MPI_Allreduce(&rmax, &grmax, 1, MPI_DOUBLE, MPI_MAX, m->comm));
  int nh = 0, caph = 0, *hr = NULL, *hi = NULL; /* (rank, index) of each copy to send */
  for (int i = 0; i < p->n_owned; i++) {
    const double *x = &p->x[3 * i];
    double reach = p->radius[i] + grmax + par->skin;
    int lo[3], hi3[3], b[3];
    for (int d = 0; d < 3; d++) {
      lo[d] = box_of(m, d, x[d] - reach);
      hi3[d] = box_of(m, d, x[d] + reach);
    }
    if (lo[0] == hi3[0] && lo[1] == hi3[1] && lo[2] == hi3[2]) continue;
    for (b[2] = lo[2]; b[2] <= hi3[2]; b[2]++)
      for (b[1] = lo[1]; b[1] <= hi3[1]; b[1]++)
        for (b[0] = lo[0]; b[0] <= hi3[0]; b[0]++) {
          int r = rank_of(m, b);
          if (r == m->rank || box_dist2(m, b, x) >= reach * reach) continue;
          if (nh == caph) {
            caph = caph ? 2 * caph : 1024;
            GROW(hr, caph);
            GROW(hi, caph);
          }
          hr[nh] = r;
          hi[nh++] = i;
        }
  }
  for (int r = 0; r < m->size; r++)
    cnt[r] = 0;
  for (int q = 0; q < nh; q++)
    cnt[hr[q]]++;
  for (int r = 0; r < m->size; r++)
    off[r + 1] = off[r] + cnt[r];
  GROW(out, (size_t)nh * es);
  GROW(m->send_id, nh);
  GROW(m->send_idx, nh);
  for (int r = 0; r < m->size; r++)
    cnt[r] = 0;
  for (int q = 0; q < nh; q++) { /* stable: by rank, then by index */
    int s = off[hr[q]] + cnt[hr[q]]++;
    sb_particles_pack(p, hi[q], out + (size_t)s * es);
    m->send_id[s] = p->id[hi[q]];
  }
  free(hr);
  free(hi);
  m->nsend = 0;
  for (int r = 0; r < m->size; r++)
    if (cnt[r] > 0) m->nsend++;
  GROW(m->send_rank, m->nsend);
  GROW(m->send_off, m->nsend + 1);
  m->nsend = 0;
  m->send_off[0] = 0;
  for (int r = 0; r < m->size; r++)
    if (cnt[r] > 0) {
      m->send_rank[m->nsend] = r;
      m->send_off[m->nsend + 1] = off[r + 1];
      m->nsend++;
    }
  int *fcnt = NULL;
  free(m->recv_rank);
  m->recv_rank = NULL;
  PetscCall(exchange(m, cnt, off, out, es, TAG_HALO, (void **)&in, &nin, &m->nrecv, &m->recv_rank,
                     &fcnt));
  free(out);
  m->cnt.halo_sent = nh;
  GROW(m->recv_off, m->nrecv + 1);
  m->recv_off[0] = 0;
  for (int k = 0; k < m->nrecv; k++)
    m->recv_off[k + 1] = m->recv_off[k] + fcnt[k];
  free(fcnt);
  GROW(m->recv_id, nin);
  GROW(m->recv_idx, nin);
  PetscCall(sb_dem_reserve(dem, p->n_owned + nin));
  for (int q = 0; q < nin; q++) {
    sb_particles_unpack(p, p->n_owned + q, in + (size_t)q * es);
    m->recv_id[q] = p->id[p->n_owned + q];
  }
  free(in);
  p->n_halo = nin;
  GROW(m->sbuf, 9 * (size_t)nh);
  GROW(m->rbuf, 9 * (size_t)nin);
  GROW(m->req, m->nsend + m->nrecv);
  m->cnt.comm_time += sb_wtime() - t0;
  m->cnt.comm_cpu += cpu_now() - c0;
  /* lists, then the pair history and the halo pattern by id (the rebuild may re-sort) */
  PetscCall(sb_dem_rebuild_lists(dem, 0));
  t0 = sb_wtime();
  c0 = cpu_now();
  SbIdMap map;
  PetscCall(idmap_build(p, &map));
  for (long k = 0; k < nkeep; k++)
    for (int s = 0; s < 2; s++)
      keep[k].idx[s] = idmap_get(&map, keep[k].id[s]);
  for (int k = 0; k < nrecvrec; k++)
    for (int s = 0; s < 2; s++)
      recvrec[k].idx[s] = idmap_get(&map, recvrec[k].id[s]);
  sb_dem_history_import(dem, keep, nkeep);
  sb_dem_history_import(dem, recvrec, nrecvrec);
  free(recvrec);
  for (int q = 0; q < nh; q++)
    m->send_idx[q] = idmap_get(&map, m->send_id[q]);
  for (int q = 0; q < p->n_halo; q++)
    m->recv_idx[q] = idmap_get(&map, m->recv_id[q]);
  idmap_free(&map);
  PetscCall(PetscFree2(cnt, off));
  free(dest);
  m->first = 0;
  m->cnt.rebuilds++;
  m->cnt.comm_time += sb_wtime() - t0;
  m->cnt.comm_cpu += cpu_now() - c0;
  PetscFunctionReturn(0);
}

/* One synchronisation per step: the vote on a rebuild travels with the halo refresh (a
 * refresh followed by a rebuild is wasted, and cheap). */
static PetscErrorCode sync_hook(void *ctx, SbDem dem, int wish) {
  SbDemMpi m = ctx;
  int any = wish;
  MPI_Request vote;
  PetscFunctionBegin;
  if (m->first) {
    PetscCall(SB_EV_BEGIN(SB_EV_DEM_LISTS));
    PetscCall(rebuild(m));
    PetscCall(SB_EV_END(SB_EV_DEM_LISTS));
    PetscFunctionReturn(0);
  }
  PetscCall(SB_EV_BEGIN(SB_EV_DEM_HALO));
  if (m->size > 1) PetscCallMPI(MPI_Iallreduce(&wish, &any, 1, MPI_INT, MPI_MAX, m->comm, &vote));
  PetscCall(refresh(m));
  if (m->size > 1) {
    double t0 = sb_wtime(), c0 = cpu_now();
    PetscCallMPI(MPI_Wait(&vote, MPI_STATUS_IGNORE));
    m->cnt.comm_time += sb_wtime() - t0;
    m->cnt.comm_cpu += cpu_now() - c0;
  }
  PetscCall(SB_EV_END(SB_EV_DEM_HALO));
  if (any) {
    PetscCall(SB_EV_BEGIN(SB_EV_DEM_LISTS));
    PetscCall(rebuild(m));
    PetscCall(SB_EV_END(SB_EV_DEM_LISTS));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode sb_dem_mpi_distribute(SbDemMpi m) {
  PetscFunctionBegin;
  if (m->first) PetscCall(rebuild(m));
  PetscFunctionReturn(0);
}

/* Checks a decomposition before anything is allocated. */
static PetscErrorCode decomp_check(MPI_Comm comm, const SbDemDecomp *dc) {
  int size;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCheck(dc->h > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "cell edge must be positive");
  PetscCheck(dc->m[0] * dc->m[1] * dc->m[2] == size, comm, PETSC_ERR_ARG_SIZ,
             "decomposition into %d x %d x %d boxes on %d ranks", (int)dc->m[0], (int)dc->m[1],
             (int)dc->m[2], size);
  for (int d = 0; d < 3; d++) {
    PetscCheck(dc->m[d] >= 1 && dc->m[d] <= dc->n[d], comm, PETSC_ERR_ARG_OUTOFRANGE,
               "%d boxes along direction %d of %d cells", (int)dc->m[d], d, (int)dc->n[d]);
    PetscInt sum = 0;
    for (PetscInt k = 0; dc->l[d] && k < dc->m[d]; k++) {
      PetscCheck(dc->l[d][k] >= 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "empty box along direction %d",
                 d);
      sum += dc->l[d][k];
    }
    PetscCheck(!dc->l[d] || sum == dc->n[d], comm, PETSC_ERR_ARG_SIZ,
               "ownership ranges along direction %d cover %d of %d cells", d, (int)sum,
               (int)dc->n[d]);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode sb_dem_mpi_create(MPI_Comm comm, SbDem dem, const SbDemDecomp *dc, int replicated,
                                 SbDemMpi *out) {
  SbDemMpi m;
  PetscFunctionBegin;
  PetscCall(decomp_check(comm, dc));
  PetscCall(PetscCalloc1(1, &m));
  /* a communicator of our own: it outlives the DMDA it came from, and its tags are ours */
  PetscCall(PetscCommDuplicate(comm, &m->comm, NULL));
  PetscCallMPI(MPI_Comm_rank(comm, &m->rank));
  PetscCallMPI(MPI_Comm_size(comm, &m->size));
  m->dem = dem;
  m->h = dc->h;
  for (int d = 0; d < 3; d++) {
    m->origin[d] = dc->origin[d];
    m->n[d] = dc->n[d];
    m->m[d] = dc->m[d];
    PetscCall(PetscMalloc1(dc->m[d] + 1, &m->start[d]));
    m->start[d][0] = 0;
    for (PetscInt k = 0; k < dc->m[d]; k++) /* given, or PETSc's even split */
      m->start[d][k + 1] =
          m->start[d][k] +
          (dc->l[d] ? dc->l[d][k] : dc->n[d] / dc->m[d] + (k < dc->n[d] % dc->m[d]));
  }
  m->first = 1;
  m->replicated = replicated;
  GROW(m->send_off, 1);
  GROW(m->recv_off, 1);
  m->send_off[0] = m->recv_off[0] = 0;
  sb_dem_set_sync(dem, sync_hook, m);
  sb_dem_invalidate(dem);
  *out = m;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_dem_mpi_create_da(SbDem dem, DM da, const double origin[3], double h,
                                    int replicated, SbDemMpi *m) {
  SbDemDecomp dc;
  const PetscInt *l[3];
  PetscInt procs[3], np = 3;
  PetscBool set;
  MPI_Comm comm;
  PetscFunctionBegin;
  PetscCall(PetscObjectGetComm((PetscObject)da, &comm));
  PetscCall(DMDAGetInfo(da, NULL, &dc.n[0], &dc.n[1], &dc.n[2], &dc.m[0], &dc.m[1], &dc.m[2], NULL,
                        NULL, NULL, NULL, NULL, NULL));
  PetscCall(DMDAGetOwnershipRanges(da, &l[0], &l[1], &l[2]));
  for (int d = 0; d < 3; d++) {
    dc.origin[d] = origin[d];
    dc.l[d] = l[d];
  }
  dc.h = h;
  PetscCall(PetscOptionsGetIntArray(NULL, NULL, "-dem_processors", procs, &np, &set));
  if (set) {
    int size;
    PetscCallMPI(MPI_Comm_size(comm, &size));
    SB_USER_CHECK(np == 3 && procs[0] * procs[1] * procs[2] == size,
                  "-dem_processors: give MX,MY,MZ with MX*MY*MZ = %d (the number of ranks)", size);
    for (int d = 0; d < 3; d++) {
      SB_USER_CHECK(procs[d] >= 1 && procs[d] <= dc.n[d],
                    "-dem_processors: %d boxes along direction %d of %d cells", (int)procs[d], d,
                    (int)dc.n[d]);
      dc.m[d] = procs[d];
      dc.l[d] = NULL;
    }
  }
  PetscCall(sb_dem_mpi_create(comm, dem, &dc, replicated, m));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_dem_mpi_destroy(SbDemMpi *mp) {
  PetscFunctionBegin;
  if (!*mp) PetscFunctionReturn(0);
  SbDemMpi m = *mp;
  sb_dem_set_sync(m->dem, NULL, NULL);
  PetscCall(PetscCommDestroy(&m->comm));
  for (int d = 0; d < 3; d++)
    PetscCall(PetscFree(m->start[d]));
  free(m->send_rank);
  free(m->send_off);
  free(m->send_idx);
  free(m->send_id);
  free(m->recv_rank);
  free(m->recv_off);
  free(m->recv_idx);
  free(m->recv_id);
  free(m->sbuf);
  free(m->rbuf);
  free(m->rec);
  free(m->keep);
  free(m->req);
  PetscCall(PetscFree(*mp));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_dem_mpi_stats(SbDemMpi m, SbDemStats *s) {
  SbDemStats l;
  double sum_rel;
  int npc;
  PetscFunctionBegin;
  sb_dem_stats_share(m->dem, &l, &sum_rel, &npc);
  double sv[4] = {l.kinetic, l.elastic, l.potential, sum_rel}, sg[4];
  double mv[2] = {l.max_overlap, l.max_overlap_rel}, mg[2];
  int iv[3] = {l.contacts, l.wall_contacts, npc}, ig[3];
  PetscCallMPI(MPI_Allreduce(sv, sg, 4, MPI_DOUBLE, MPI_SUM, m->comm));
  PetscCallMPI(MPI_Allreduce(mv, mg, 2, MPI_DOUBLE, MPI_MAX, m->comm));
  PetscCallMPI(MPI_Allreduce(iv, ig, 3, MPI_INT, MPI_SUM, m->comm));
  memset(s, 0, sizeof *s);
  s->kinetic = sg[0];
  s->elastic = sg[1];
  s->potential = sg[2];
  s->max_overlap = mg[0];
  s->max_overlap_rel = mg[1];
  s->contacts = ig[0];
  s->wall_contacts = ig[1];
  s->mean_overlap_rel = ig[2] ? sg[3] / ig[2] : 0;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_dem_mpi_count(SbDemMpi m, long long *n) {
  long long l = sb_dem_particles(m->dem)->n_owned;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Allreduce(&l, n, 1, MPI_LONG_LONG, MPI_SUM, m->comm));
  PetscFunctionReturn(0);
}

void sb_dem_mpi_counters(SbDemMpi m, SbDemMpiCounters *c) {
  *c = m->cnt;
}

/* The fields a snapshot holds: id, x, v, omega, radius and every SB_FIELD_SNAPSHOT field
 * (doubles of width 1), in table order. */
static int gather_fields(const SbParticles *p, SbField *f) {
  static const char *fixed[5] = {"id", "x", "v", "omega", "radius"};
  int n = 0;
  for (int k = 0; k < 5; k++)
    f[n++] = sb_particles_lookup(p, fixed[k]);
  for (int k = 0; k < p->nfield; k++)
    if (p->field[k].flags & SB_FIELD_SNAPSHOT) f[n++] = k;
  return n;
}

static void gathered_bind(const SbParticles *p, const SbField *f, int nf, void *const *arr,
                          SbDemGathered *g) {
  g->id = arr[0];
  g->x = arr[1];
  g->v = arr[2];
  g->omega = arr[3];
  g->radius = arr[4];
  g->nscalar = nf - 5;
  for (int k = 5; k < nf; k++) {
    const SbFieldEntry *e = &p->field[f[k]];
    g->scalar[k - 5] = (SbDemGatheredScalar){e->name, e->unit, e->description, arr[k]};
  }
}

void sb_dem_gathered_view(const SbParticles *p, SbDemGathered *g) {
  SbField f[SB_FIELD_MAX + 5];
  void *arr[SB_FIELD_MAX + 5];
  memset(g, 0, sizeof *g);
  int nf = gather_fields(p, f);
  for (int k = 0; k < nf; k++)
    arr[k] = p->field[f[k]].data;
  g->n = p->n_owned;
  gathered_bind(p, f, nf, arr, g);
}

const double *sb_dem_gathered_scalar(const SbDemGathered *g, const char *name) {
  for (int k = 0; k < g->nscalar; k++)
    if (!strcmp(g->scalar[k].name, name)) return g->scalar[k].v;
  return NULL;
}

static int cmp_rec(const void *a, const void *b) {
  int64_t x, y; /* the id leads each record */
  memcpy(&x, a, sizeof x);
  memcpy(&y, b, sizeof y);
  return (x > y) - (x < y);
}

PetscErrorCode sb_dem_mpi_gather(SbDemMpi m, SbDemGathered *g) {
  SbParticles *p = sb_dem_particles(m->dem);
  SbField f[SB_FIELD_MAX + 5];
  const int nf = gather_fields(p, f);
  size_t rb = 0; /* bytes of one record: the fields' values of a particle, one after another */
  for (int k = 0; k < nf; k++)
    rb += p->field[f[k]].bytes;
  const int es = (int)rb;
  int n = p->n_owned, *counts = NULL, *displs = NULL, total = 0;
  char *mine = NULL, *all = NULL;
  PetscFunctionBegin;
  memset(g, 0, sizeof *g);
  GROW(mine, (size_t)n * rb);
  for (int i = 0; i < n; i++) {
    char *r = mine + (size_t)i * rb;
    for (int k = 0; k < nf; k++) {
      const SbFieldEntry *e = &p->field[f[k]];
      memcpy(r, (const char *)e->data + (size_t)i * e->bytes, e->bytes);
      r += e->bytes;
    }
  }
  if (m->rank == 0) {
    GROW(counts, m->size);
    GROW(displs, m->size);
  }
  int nb = n * es;
  PetscCallMPI(MPI_Gather(&nb, 1, MPI_INT, counts, 1, MPI_INT, 0, m->comm));
  if (m->rank == 0) {
    long long sum = 0;
    for (int r = 0; r < m->size; r++) {
      displs[r] = (int)sum;
      sum += counts[r];
    }
    PetscCheck(sum < 2147483647LL, PETSC_COMM_SELF, PETSC_ERR_SUP,
               "gathering %lld bytes of particles on one rank: more than MPI_Gatherv takes", sum);
    total = (int)(sum / es);
    GROW(all, (size_t)total * rb);
  }
  PetscCallMPI(MPI_Gatherv(mine, nb, MPI_BYTE, all, counts, displs, MPI_BYTE, 0, m->comm));
  free(mine);
  free(counts);
  free(displs);
  if (m->rank == 0) {
    qsort(all, (size_t)total, rb, cmp_rec);
    void *arr[SB_FIELD_MAX + 5];
    for (int k = 0; k < nf; k++) {
      const SbFieldEntry *e = &p->field[f[k]];
      char *a = malloc((size_t)(total > 0 ? total : 1) * e->bytes);
      PetscCheck(a, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
      arr[k] = a;
    }
    for (int i = 0; i < total; i++) {
      const char *r = all + (size_t)i * rb;
      for (int k = 0; k < nf; k++) {
        const size_t b = p->field[f[k]].bytes;
        memcpy((char *)arr[k] + (size_t)i * b, r, b);
        r += b;
      }
    }
    free(all);
    g->n = total;
    gathered_bind(p, f, nf, arr, g);
    g->own = 1;
  }
  PetscFunctionReturn(0);
}

void sb_dem_gathered_free(SbDemGathered *g) {
  if (g->own) {
    free(g->id);
    free(g->x);
    free(g->v);
    free(g->omega);
    free(g->radius);
    for (int k = 0; k < g->nscalar; k++)
      free(g->scalar[k].v);
  }
  memset(g, 0, sizeof *g);
}

/* ---- checkpoints (docs/checkpoint.md): the halo pattern of the last rebuild ---- */

PetscErrorCode sb_dem_mpi_checkpoint_write(SbDemMpi m, SbCheckpoint ck) {
  PetscFunctionBegin;
  const int ns = m->send_off ? m->send_off[m->nsend] : 0;
  const int nr = m->recv_off ? m->recv_off[m->nrecv] : 0;
  int head[6] = {m->size, m->first, m->replicated, m->nsend, m->nrecv, 0};
  PetscCall(sb_checkpoint_write_ints(ck, "dem_mpi/head", 6, head));
  PetscCall(sb_checkpoint_write_ints(ck, "dem_mpi/send_rank", (size_t)m->nsend, m->send_rank));
  PetscCall(sb_checkpoint_write_ints(ck, "dem_mpi/send_off", m->send_off ? (size_t)m->nsend + 1 : 0,
                                     m->send_off));
  PetscCall(sb_checkpoint_write_ints(ck, "dem_mpi/send_idx", (size_t)ns, m->send_idx));
  PetscCall(sb_checkpoint_write_int64(ck, "dem_mpi/send_id", (size_t)ns, m->send_id));
  PetscCall(sb_checkpoint_write_ints(ck, "dem_mpi/recv_rank", (size_t)m->nrecv, m->recv_rank));
  PetscCall(sb_checkpoint_write_ints(ck, "dem_mpi/recv_off", m->recv_off ? (size_t)m->nrecv + 1 : 0,
                                     m->recv_off));
  PetscCall(sb_checkpoint_write_ints(ck, "dem_mpi/recv_idx", (size_t)nr, m->recv_idx));
  PetscCall(sb_checkpoint_write_int64(ck, "dem_mpi/recv_id", (size_t)nr, m->recv_id));
  int64_t c[4] = {m->cnt.rebuilds, m->cnt.migrated, m->cnt.halo_sent, m->cnt.refreshes};
  PetscCall(sb_checkpoint_write_int64(ck, "dem_mpi/counters", 4, c));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_dem_mpi_checkpoint_read(SbDemMpi m, SbCheckpoint ck) {
  int head[6];
  size_t n;
  PetscFunctionBegin;
  PetscCall(sb_checkpoint_read_ints(ck, "dem_mpi/head", 6, head));
  SB_USER_CHECK(head[0] == m->size, "checkpoint %s was written on %d ranks, this run has %d",
                sb_checkpoint_path(ck), head[0], m->size);
  m->first = head[1];
  m->replicated = head[2];
  m->nsend = head[3];
  m->nrecv = head[4];
  PetscCall(sb_checkpoint_size(ck, "dem_mpi/send_off", &n));
  GROW(m->send_rank, m->nsend);
  GROW(m->send_off, m->nsend + 1);
  GROW(m->recv_rank, m->nrecv);
  GROW(m->recv_off, m->nrecv + 1);
  m->send_off[0] = m->recv_off[0] = 0;
  PetscCall(sb_checkpoint_read_ints(ck, "dem_mpi/send_rank", (size_t)m->nsend, m->send_rank));
  if (n) PetscCall(sb_checkpoint_read_ints(ck, "dem_mpi/send_off", n, m->send_off));
  PetscCall(sb_checkpoint_size(ck, "dem_mpi/recv_off", &n));
  PetscCall(sb_checkpoint_read_ints(ck, "dem_mpi/recv_rank", (size_t)m->nrecv, m->recv_rank));
  if (n) PetscCall(sb_checkpoint_read_ints(ck, "dem_mpi/recv_off", n, m->recv_off));
  const int ns = m->send_off[m->nsend], nr = m->recv_off[m->nrecv];
  SbParticles *p = sb_dem_particles(m->dem);
  SB_USER_CHECK(ns >= 0 && nr == p->n_halo, "checkpoint %s: damaged halo pattern",
                sb_checkpoint_path(ck));
  GROW(m->send_idx, ns);
  GROW(m->send_id, ns);
  GROW(m->recv_idx, nr);
  GROW(m->recv_id, nr);
  PetscCall(sb_checkpoint_read_ints(ck, "dem_mpi/send_idx", (size_t)ns, m->send_idx));
  PetscCall(sb_checkpoint_read_int64(ck, "dem_mpi/send_id", (size_t)ns, m->send_id));
  PetscCall(sb_checkpoint_read_ints(ck, "dem_mpi/recv_idx", (size_t)nr, m->recv_idx));
  PetscCall(sb_checkpoint_read_int64(ck, "dem_mpi/recv_id", (size_t)nr, m->recv_id));
  for (int q = 0; q < ns; q++)
    SB_USER_CHECK(m->send_idx[q] >= 0 && m->send_idx[q] < p->n_owned,
                  "checkpoint %s: damaged halo pattern", sb_checkpoint_path(ck));
  for (int q = 0; q < nr; q++)
    SB_USER_CHECK(m->recv_idx[q] >= p->n_owned && m->recv_idx[q] < p->n_owned + p->n_halo,
                  "checkpoint %s: damaged halo pattern", sb_checkpoint_path(ck));
  GROW(m->sbuf, 9 * (size_t)ns);
  GROW(m->rbuf, 9 * (size_t)nr);
  GROW(m->req, m->nsend + m->nrecv);
  int64_t c[4];
  PetscCall(sb_checkpoint_read_int64(ck, "dem_mpi/counters", 4, c));
  m->cnt.rebuilds = c[0], m->cnt.migrated = c[1], m->cnt.halo_sent = c[2], m->cnt.refreshes = c[3];
  PetscFunctionReturn(0);
}
