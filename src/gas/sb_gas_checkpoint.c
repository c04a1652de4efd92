/* Gas state in a checkpoint (io/sb_checkpoint.h), everything under "gas/": the cell
 * state C (T, y, m, alpha, properties), face velocities U and fluxes F, the predictor and
 * correction coefficients, the sources, the pressure (the next solve's initial guess),
 * alpha_g, the time averages, the running monitor totals, the inlet, the point sources,
 * the step counters and the preconditioner's age, and the matrix the preconditioner was
 * last set up from: the restored KSP sets it up from that matrix, so the lagged
 * preconditioner, and with it every later pressure solve, is the original's bit for bit.
 * Wall-clock totals (wall_step, wall_pressure) are the process' own and not stored.
 * On several ranks each rank writes its own (ghosted local or owned global) arrays and
 * its rows of the matrix, in its own file: a restart on as many ranks reads them back
 * into the same decomposition. */
#include "core/sb_error.h"
#include "core/sb_log.h"
#include "gas/sb_gas_private.h"
#include "io/sb_checkpoint.h"
#include <math.h>
#include <string.h>

_Static_assert(sizeof(PetscScalar) == sizeof(double), "checkpoints need real double scalars");
_Static_assert(sizeof(SbGasPointSource) == 10 * sizeof(double), "point source is 10 doubles");

void sb_gas_monitor_pack(const SbGasMonitor *m, double v[SB_GAS_MONITOR_N]) {
  double w[SB_GAS_MONITOR_N] = {
      m->time,         m->mass_in,       m->mass_out,         m->mass_source,     m->mass,
      m->vapour_in,    m->vapour_out,    m->vapour_source,    m->vapour,          m->energy_in,
      m->energy_out,   m->energy_source, m->energy,           m->T_out,           m->y_out,
      m->dp,           m->cfl,           m->diffusion_number, (double)m->ksp_its, m->wall_step,
      m->wall_pressure};
  memcpy(v, w, sizeof w);
}

void sb_gas_monitor_unpack(const double v[SB_GAS_MONITOR_N], SbGasMonitor *m) {
  int q = 0;
  m->time = v[q++];
  m->mass_in = v[q++];
  m->mass_out = v[q++];
  m->mass_source = v[q++];
  m->mass = v[q++];
  m->vapour_in = v[q++];
  m->vapour_out = v[q++];
  m->vapour_source = v[q++];
  m->vapour = v[q++];
  m->energy_in = v[q++];
  m->energy_out = v[q++];
  m->energy_source = v[q++];
  m->energy = v[q++];
  m->T_out = v[q++];
  m->y_out = v[q++];
  m->dp = v[q++];
  m->cfl = v[q++];
  m->diffusion_number = v[q++];
  m->ksp_its = (PetscInt)v[q++];
  m->wall_step = v[q++];
  m->wall_pressure = v[q++];
}

static PetscErrorCode sb_ck_vec_write(SbCheckpoint ck, const char *name, Vec v) {
  PetscInt n;
  const PetscScalar *a;
  PetscFunctionBegin;
  PetscCall(VecGetLocalSize(v, &n));
  PetscCall(VecGetArrayRead(v, &a));
  PetscErrorCode ierr = sb_checkpoint_write_doubles(ck, name, (size_t)n, a);
  PetscCall(VecRestoreArrayRead(v, &a));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_ck_vec_read(SbCheckpoint ck, const char *name, Vec v) {
  PetscInt n;
  PetscScalar *a;
  PetscFunctionBegin;
  PetscCall(VecGetLocalSize(v, &n));
  PetscCall(VecGetArray(v, &a));
  PetscErrorCode ierr = sb_checkpoint_read_doubles(ck, name, (size_t)n, a);
  PetscCall(VecRestoreArray(v, &a));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

typedef struct {
  const char *name;
  Vec v;
} SbGasCkVec;

static int sb_gas_ck_vecs(SbGas g, SbGasCkVec out[10]) {
  SbGasCkVec v[10] = {{"gas/C", g->C},         {"gas/U", g->U},         {"gas/F", g->F},
                      {"gas/Ustar", g->Ustar}, {"gas/Dcorr", g->Dcorr}, {"gas/Q", g->Q},
                      {"gas/P", g->P},         {"gas/Pl", g->Pl},       {"gas/alpha", g->alpha},
                      {"gas/avg", g->avg}};
  memcpy(out, v, sizeof v);
  return 10;
}

#define SB_GAS_CK_NSC 14

PetscErrorCode sb_gas_checkpoint_write(SbGas g, SbCheckpoint ck) {
  SbGasCkVec v[10];
  PetscFunctionBegin;
  int nv = sb_gas_ck_vecs(g, v);
  for (int q = 0; q < nv; q++)
    PetscCall(sb_ck_vec_write(ck, v[q].name, v[q].v));
  double sc[SB_GAS_CK_NSC] = {g->time,
                              g->phi_in,
                              g->h_in,
                              g->cfg.mass_flow,
                              g->cfg.inlet_T,
                              g->cfg.inlet_y,
                              g->cfl_out,
                              g->avg_time,
                              (double)g->averaging,
                              (double)g->warned,
                              (double)g->nsteps,
                              (double)g->pc_age,
                              (double)g->pc_its0,
                              (double)g->nps};
  PetscCall(sb_checkpoint_write_doubles(ck, "gas/scalars", SB_GAS_CK_NSC, sc));
  double mon[SB_GAS_MONITOR_N];
  SbGasMonitor m = g->mon;
  m.wall_step = m.wall_pressure = 0; /* wall clock: of the process, not of the state */
  sb_gas_monitor_pack(&m, mon);
  PetscCall(sb_checkpoint_write_doubles(ck, "gas/monitor", SB_GAS_MONITOR_N, mon));
  PetscCall(sb_checkpoint_write_doubles(ck, "gas/point_sources", 10 * (size_t)g->nps,
                                        (const double *)g->ps));
  /* the preconditioner's matrix, row by row (this rank's rows, global columns) */
  PetscInt nrows = 0, nnz = 0, r0 = 0, r1 = 0, M = 0;
  if (g->Apc) {
    PetscCall(MatGetSize(g->Apc, &M, NULL));
    PetscCall(MatGetOwnershipRange(g->Apc, &r0, &r1));
    nrows = r1 - r0;
    for (PetscInt r = r0; r < r1; r++) {
      PetscInt nc;
      PetscCall(MatGetRow(g->Apc, r, &nc, NULL, NULL));
      nnz += nc;
      PetscCall(MatRestoreRow(g->Apc, r, &nc, NULL, NULL));
    }
  }
  int64_t range[3] = {(int64_t)r0, (int64_t)r1, (int64_t)M};
  PetscCall(sb_checkpoint_write_int64(ck, "gas/pc_matrix_range", 3, range));
  int *cnt, *col;
  double *val;
  PetscCall(PetscMalloc3(nrows + 1, &cnt, nnz + 1, &col, nnz + 1, &val));
  PetscInt o = 0;
  for (PetscInt r = 0; r < nrows; r++) {
    PetscInt nc;
    const PetscInt *c;
    const PetscScalar *a;
    PetscCall(MatGetRow(g->Apc, r0 + r, &nc, &c, &a));
    cnt[r] = (int)nc;
    for (PetscInt q = 0; q < nc; q++, o++) {
      col[o] = (int)c[q];
      val[o] = a[q];
    }
    PetscCall(MatRestoreRow(g->Apc, r0 + r, &nc, &c, &a));
  }
  PetscErrorCode ierr = sb_checkpoint_write_ints(ck, "gas/pc_matrix_rows", (size_t)nrows, cnt);
  if (!ierr) ierr = sb_checkpoint_write_ints(ck, "gas/pc_matrix_cols", (size_t)nnz, col);
  if (!ierr) ierr = sb_checkpoint_write_doubles(ck, "gas/pc_matrix_vals", (size_t)nnz, val);
  PetscCall(PetscFree3(cnt, col, val));
  PetscCall(ierr);
  /* this rank's box (owned and ghosted cells): a restart on another rank count reads the
   * cells of its own box from the writers' arrays (sb_gas_checkpoint_read_parts) */
  SbGrid gr = g->grid;
  int64_t box[12];
  for (int d = 0; d < 3; d++)
    box[d] = gr->xs[d], box[3 + d] = gr->xm[d], box[6 + d] = gr->gxs[d], box[9 + d] = gr->gxm[d];
  PetscCall(sb_checkpoint_write_int64(ck, "gas/box", 12, box));
  PetscFunctionReturn(0);
}

/* The scalars of "gas/scalars" (written by sb_gas_checkpoint_write) into g. */
static PetscErrorCode gas_scalars_unpack(SbGas g, SbCheckpoint ck, const double *sc) {
  PetscFunctionBegin;
  SB_USER_CHECK((PetscInt)sc[13] == g->nps,
                "checkpoint %s holds %g gas point sources, the case makes %" PetscInt_FMT
                "; restart with the run's own case",
                sb_checkpoint_path(ck), sc[13], g->nps);
  g->time = sc[0];
  g->phi_in = sc[1];
  g->h_in = sc[2];
  g->cfg.mass_flow = sc[3];
  g->cfg.inlet_T = sc[4];
  g->cfg.inlet_y = sc[5];
  g->cfl_out = sc[6];
  g->avg_time = sc[7];
  g->averaging = sc[8] != 0 ? PETSC_TRUE : PETSC_FALSE;
  g->warned = sc[9] != 0 ? PETSC_TRUE : PETSC_FALSE;
  g->nsteps = (PetscInt)sc[10];
  g->pc_age = (PetscInt)sc[11];
  g->pc_its0 = (PetscInt)sc[12];
  PetscFunctionReturn(0);
}

/* The running totals (the wall-clock ones stay the process' own) and the point sources
 * of the checkpoint into g. */
static PetscErrorCode gas_monitor_sources_set(SbGas g, SbCheckpoint ck, const double *mon) {
  PetscFunctionBegin;
  double ws = g->mon.wall_step, wp = g->mon.wall_pressure;
  sb_gas_monitor_unpack(mon, &g->mon);
  g->mon.wall_step = ws, g->mon.wall_pressure = wp;
  if (g->nps > 0) {
    SbGasPointSource *ps;
    PetscCall(PetscMalloc1(g->nps, &ps));
    PetscErrorCode e =
        sb_checkpoint_read_doubles(ck, "gas/point_sources", 10 * (size_t)g->nps, (double *)ps);
    for (PetscInt q = 0; !e && q < g->nps; q++)
      e = sb_gas_point_source_set(g, q, &ps[q]);
    PetscCall(PetscFree(ps));
    PetscCall(e);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode sb_gas_checkpoint_read(SbGas g, SbCheckpoint ck) {
  SbGasCkVec v[10];
  double sc[SB_GAS_CK_NSC], mon[SB_GAS_MONITOR_N];
  PetscFunctionBegin;
  int nv = sb_gas_ck_vecs(g, v);
  for (int q = 0; q < nv; q++)
    PetscCall(sb_ck_vec_read(ck, v[q].name, v[q].v));
  PetscCall(sb_checkpoint_read_doubles(ck, "gas/scalars", SB_GAS_CK_NSC, sc));
  PetscCall(gas_scalars_unpack(g, ck, sc));
  PetscCall(sb_checkpoint_read_doubles(ck, "gas/monitor", SB_GAS_MONITOR_N, mon));
  PetscCall(gas_monitor_sources_set(g, ck, mon));
  /* the preconditioner, set up from the stored matrix */
  size_t nrows, nnz;
  PetscCall(sb_checkpoint_size(ck, "gas/pc_matrix_rows", &nrows));
  PetscCall(sb_checkpoint_size(ck, "gas/pc_matrix_cols", &nnz));
  int64_t range[3];
  PetscCall(sb_checkpoint_read_int64(ck, "gas/pc_matrix_range", 3, range));
  PetscCall(MatDestroy(&g->Apc));
  /* every rank has its rows, or none has (no preconditioner set up yet) */
  int any = nrows > 0 || range[2] > 0, all;
  PetscCallMPI(MPI_Allreduce(&any, &all, 1, MPI_INT, MPI_MAX, g->grid->comm));
  if (!all) PetscFunctionReturn(0);
  /* a run set up for PFMG or SMG (HYPRE's struct matrix, set up at every solve) has no use
   * for the stored matrix of a lagged preconditioner, and the struct matrix takes no rows */
  PetscBool hs;
  PetscCall(PetscObjectTypeCompare((PetscObject)g->A, MATHYPRESTRUCT, &hs));
  if (hs) {
    sb_warn("checkpoint %s: its pressure preconditioner (a lagged one) is not used by this "
            "run's structured multigrid; the continuation is not bit for bit the original run's",
            sb_checkpoint_path(ck));
    PetscFunctionReturn(0);
  }
  PetscInt M, r0, r1;
  PetscCall(MatGetSize(g->A, &M, NULL));
  PetscCall(MatGetOwnershipRange(g->A, &r0, &r1));
  SB_USER_CHECK(
      range[2] == M && range[0] == r0 && range[1] == r1 && (size_t)(r1 - r0) == nrows,
      "checkpoint %s: pressure matrix rows %lld to %lld of %lld, this run has %" PetscInt_FMT
      " to %" PetscInt_FMT " of %" PetscInt_FMT "; restart with the run's own case",
      sb_checkpoint_path(ck), (long long)range[0], (long long)range[1], (long long)range[2], r0, r1,
      M);
  int *cnt, *col;
  double *val;
  PetscCall(PetscMalloc3(nrows, &cnt, nnz + 1, &col, nnz + 1, &val));
  PetscErrorCode ierr = sb_checkpoint_read_ints(ck, "gas/pc_matrix_rows", nrows, cnt);
  if (!ierr) ierr = sb_checkpoint_read_ints(ck, "gas/pc_matrix_cols", nnz, col);
  if (!ierr) ierr = sb_checkpoint_read_doubles(ck, "gas/pc_matrix_vals", nnz, val);
  size_t o = 0;
  for (size_t r = 0; !ierr && r < nrows; r++) {
    PetscInt row = r0 + (PetscInt)r, cols[64];
    SB_USER_CHECK(cnt[r] >= 0 && cnt[r] <= 64 && o + (size_t)cnt[r] <= nnz,
                  "checkpoint %s: damaged pressure matrix", sb_checkpoint_path(ck));
    for (int q = 0; q < cnt[r]; q++)
      cols[q] = col[o + q];
    PetscCall(MatSetValues(g->A, 1, &row, cnt[r], cols, &val[o], INSERT_VALUES));
    o += (size_t)cnt[r];
  }
  if (!ierr) {
    PetscCall(MatAssemblyBegin(g->A, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(g->A, MAT_FINAL_ASSEMBLY));
    PetscCall(MatDuplicate(g->A, MAT_COPY_VALUES, &g->Apc));
    PetscCall(KSPSetReusePreconditioner(g->ksp, PETSC_FALSE));
    PetscCall(KSPSetOperators(g->ksp, g->Apc, g->Apc));
    PetscCall(KSPSetUp(g->ksp));
  }
  PetscCall(PetscFree3(cnt, col, val));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

/* ---- restart on another rank count ------------------------------------------------ */

typedef struct {
  PetscInt s[3], m[3];
} SbGasBox;

static size_t sb_gas_box_cells(const SbGasBox *b) {
  return (size_t)b->m[0] * (size_t)b->m[1] * (size_t)b->m[2];
}

/* The cells of `dst` that `own` holds, copied from `src` (laid out over box sb, dof values
 * per cell, i fastest) into `out` (laid out over dst). */
static void sb_gas_box_copy(const double *src, const SbGasBox *sb, const SbGasBox *own, double *out,
                            const SbGasBox *dst, PetscInt dof) {
  PetscInt lo[3], hi[3];
  for (int d = 0; d < 3; d++) {
    lo[d] = PetscMax(own->s[d], dst->s[d]);
    hi[d] = PetscMin(own->s[d] + own->m[d], dst->s[d] + dst->m[d]);
    if (hi[d] <= lo[d]) return;
  }
  for (PetscInt k = lo[2]; k < hi[2]; k++)
    for (PetscInt j = lo[1]; j < hi[1]; j++) {
      size_t a = ((size_t)(k - sb->s[2]) * sb->m[1] + (size_t)(j - sb->s[1])) * sb->m[0] +
                 (size_t)(lo[0] - sb->s[0]);
      size_t b = ((size_t)(k - dst->s[2]) * dst->m[1] + (size_t)(j - dst->s[1])) * dst->m[0] +
                 (size_t)(lo[0] - dst->s[0]);
      memcpy(&out[b * dof], &src[a * dof], (size_t)(hi[0] - lo[0]) * dof * sizeof(double));
    }
}

static int sb_gas_box_meets(const SbGasBox *a, const SbGasBox *b) {
  for (int d = 0; d < 3; d++)
    if (a->s[d] + a->m[d] <= b->s[d] || b->s[d] + b->m[d] <= a->s[d]) return 0;
  return 1;
}

/* The additive running totals of the packed monitor (sb_gas_monitor_pack): each rank's
 * own share, summed by sb_gas_monitor. */
static const int sb_gas_mon_local[9] = {1, 2, 3, 5, 6, 7, 9, 10, 11};

PetscErrorCode sb_gas_checkpoint_read_parts(SbGas g, SbCheckpoint ck0) {
  SbGasCkVec v[10];
  SbGrid gr = g->grid;
  const int nparts = sb_checkpoint_ranks(ck0);
  int rank;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(gr->comm, &rank));
  SbGasBox own = {{gr->xs[0], gr->xs[1], gr->xs[2]}, {gr->xm[0], gr->xm[1], gr->xm[2]}};
  SbGasBox ghost = {{gr->gxs[0], gr->gxs[1], gr->gxs[2]}, {gr->gxm[0], gr->gxm[1], gr->gxm[2]}};
  int nv = sb_gas_ck_vecs(g, v);
  /* in the order of sb_gas_ck_vecs: C, U, F, Ustar, Dcorr, Q, P, Pl, alpha, avg */
  const PetscInt dof[10] = {SB_NCELL, 3, 3, 3, 3, SB_NSRC, 1, 1, 1, SB_NAVG};
  const PetscBool ghosted[10] = {PETSC_TRUE,  PETSC_TRUE,  PETSC_TRUE, PETSC_TRUE,  PETSC_TRUE,
                                 PETSC_FALSE, PETSC_FALSE, PETSC_TRUE, PETSC_FALSE, PETSC_FALSE};
  PetscCheck(nv == 10, PETSC_COMM_SELF, PETSC_ERR_PLIB, "gas checkpoint vectors changed");
  double msum[9] = {0}, mon[SB_GAS_MONITOR_N];
  PetscErrorCode ierr = 0;
  for (int w = 0; !ierr && w < nparts; w++) {
    SbCheckpoint part = ck0;
    if (w > 0) PetscCall(sb_checkpoint_open_part(ck0, w, &part));
    int64_t b[12];
    SB_USER_CHECK(sb_checkpoint_has(part, "gas/box"),
                  "checkpoint %s holds no gas/box (written by an earlier spraybed): continue it "
                  "on the %d ranks that wrote it",
                  sb_checkpoint_path(part), nparts);
    ierr = sb_checkpoint_read_int64(part, "gas/box", 12, b);
    SbGasBox wo, wg;
    for (int d = 0; d < 3; d++)
      wo.s[d] = b[d], wo.m[d] = b[3 + d], wg.s[d] = b[6 + d], wg.m[d] = b[9 + d];
    /* the running totals are sums over the ranks' parts: rank 0 takes them all */
    if (!ierr) ierr = sb_checkpoint_read_doubles(part, "gas/monitor", SB_GAS_MONITOR_N, mon);
    for (int k = 0; !ierr && k < 9; k++)
      msum[k] += mon[sb_gas_mon_local[k]];
    if (!ierr && sb_gas_box_meets(&wo, &ghost))
      for (int q = 0; !ierr && q < nv; q++) {
        const SbGasBox *sb = ghosted[q] ? &wg : &wo, *dst = ghosted[q] ? &ghost : &own;
        size_t n = sb_gas_box_cells(sb) * (size_t)dof[q], have;
        ierr = sb_checkpoint_size(part, v[q].name, &have);
        if (!ierr && have != n)
          ierr = PetscError(PETSC_COMM_SELF, __LINE__, PETSC_FUNCTION_NAME, __FILE__, SB_ERR_USER,
                            PETSC_ERROR_INITIAL,
                            "checkpoint %s: %s holds %zu values for a box of %zu; restart with the "
                            "run's own case",
                            sb_checkpoint_path(part), v[q].name, have, n);
        double *buf = NULL;
        if (!ierr) ierr = PetscMalloc1(n ? n : 1, &buf);
        if (!ierr) ierr = sb_checkpoint_read_doubles(part, v[q].name, n, buf);
        if (!ierr) {
          PetscScalar *a;
          PetscCall(VecGetArray(v[q].v, &a));
          sb_gas_box_copy(buf, sb, &wo, a, dst, dof[q]);
          PetscCall(VecRestoreArray(v[q].v, &a));
        }
        PetscCall(PetscFree(buf));
      }
    if (w > 0) PetscCall(sb_checkpoint_close(&part));
  }
  PetscCall(ierr);
  /* the scalars, monitor and point sources are the same on every writer: rank 0's */
  double sc[SB_GAS_CK_NSC];
  PetscCall(sb_checkpoint_read_doubles(ck0, "gas/scalars", SB_GAS_CK_NSC, sc));
  PetscCall(gas_scalars_unpack(g, ck0, sc));
  g->pc_age = 0; /* the preconditioner is set up afresh at the first solve */
  PetscCall(sb_checkpoint_read_doubles(ck0, "gas/monitor", SB_GAS_MONITOR_N, mon));
  for (int k = 0; k < 9; k++)
    mon[sb_gas_mon_local[k]] = rank == 0 ? msum[k] : 0;
  PetscCall(gas_monitor_sources_set(g, ck0, mon));
  PetscCall(MatDestroy(&g->Apc));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_gas_check_finite(SbGas g, SbGasBadCell *bad) {
  SbGrid gr = g->grid;
  SbGasCell ***C;
  const PetscScalar ***P;
  int found = 0;
  PetscFunctionBegin;
  memset(bad, 0, sizeof *bad);
  PetscCall(DMDAVecGetArrayRead(g->dmC, g->C, &C));
  PetscCall(DMDAVecGetArrayRead(g->dmP, g->Pl, &P));
  for (PetscInt k = gr->xs[2]; !found && k < gr->xs[2] + gr->xm[2]; k++)
    for (PetscInt j = gr->xs[1]; !found && j < gr->xs[1] + gr->xm[1]; j++)
      for (PetscInt i = gr->xs[0]; !found && i < gr->xs[0] + gr->xm[0]; i++) {
        if (sb_grid_cell_type(gr, i, j, k) != SB_CELL_FLUID) continue;
        const SbGasCell *c = &C[k][j][i];
        const char *what = !isfinite(c->T)         ? "temperature"
                           : !isfinite(c->y)       ? "vapour mass fraction"
                           : !isfinite(c->m)       ? "gas mass"
                           : !isfinite(P[k][j][i]) ? "pressure"
                                                   : NULL;
        if (what) {
          found = 1;
          bad->cell[0] = i, bad->cell[1] = j, bad->cell[2] = k;
          bad->field = what;
        }
      }
  PetscCall(DMDAVecRestoreArrayRead(g->dmP, g->Pl, &P));
  PetscCall(DMDAVecRestoreArrayRead(g->dmC, g->C, &C));
  bad->bad = found;
  PetscFunctionReturn(0);
}

double sb_gas_last_cfl(SbGas g) {
  return g->mon.cfl;
}
