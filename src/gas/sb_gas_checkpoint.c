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
  PetscCall(sb_checkpoint_read_doubles(ck, "gas/monitor", SB_GAS_MONITOR_N, mon));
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
