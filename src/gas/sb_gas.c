#include "gas/sb_gas.h"
#include "gas/sb_gas_private.h"
#include "core/sb_error.h"
#include "core/sb_events.h"
#include "core/sb_log.h"
#include "thermo/sb_thermo.h"
#include <math.h>
#include <petscksp.h>
#include <string.h>

typedef struct {
  PetscScalar c[3];
} SbV3;

typedef enum { FACE_WALL, FACE_INTERIOR, FACE_INLET, FACE_OUTLET } SbFaceType;

/* The initialiser of the index triple (i,j,k) moved by delta along d.  The hot loops
 * build their neighbours' indices with it rather than by a store into a[d] (with d a
 * variable, the triple stays in memory and its next load waits for the store). */
#define SB_AT(i, j, k, d, delta)                                                                   \
  { (i) + ((d) == 0) * (delta), (j) + ((d) == 1) * (delta), (k) + ((d) == 2) * (delta) }

/* The type of the low face of cell (i,j,k) in direction d (0, 1 or 2), from the cell
 * types beside it. */
static SbFaceType sb_face_compute(SbGrid gr, int d, PetscInt i, PetscInt j, PetscInt k) {
  PetscInt lo[3] = SB_AT(i, j, k, d, -1);
  SbCellType th = sb_grid_cell_type(gr, i, j, k);
  if (d == 1 && j == 0) return th == SB_CELL_FLUID ? FACE_INLET : FACE_WALL;
  SbCellType tl = sb_grid_cell_type(gr, lo[0], lo[1], lo[2]);
  if (tl == SB_CELL_FLUID && th == SB_CELL_FLUID) return FACE_INTERIOR;
  if (d == 1 && tl == SB_CELL_FLUID && th == SB_CELL_OUTLET) return FACE_OUTLET;
  return FACE_WALL;
}

/* Number of fluid cells beside the low face of (i,j,k) in d (0, 1 or 2). */
static int sb_face_fluid_sides_compute(SbGrid gr, int d, PetscInt i, PetscInt j, PetscInt k) {
  PetscInt lo[3] = SB_AT(i, j, k, d, -1);
  return (sb_grid_cell_type(gr, i, j, k) == SB_CELL_FLUID) +
         (sb_grid_cell_type(gr, lo[0], lo[1], lo[2]) == SB_CELL_FLUID);
}

/* Both of the above for every ghosted cell and direction, tabulated once (the grid does
 * not change after sb_grid_finalize): g->ftab[3 gidx + d] holds the type in bits 0-1 and
 * the fluid sides in bits 2-3.  The momentum, correction and scalar loops ask for them
 * tens of times per cell and step. */
static PetscErrorCode sb_face_table_create(SbGas g) {
  SbGrid gr = g->grid;
  PetscFunctionBegin;
  PetscCall(PetscMalloc1(3 * gr->gxm[0] * gr->gxm[1] * gr->gxm[2], &g->ftab));
  for (PetscInt k = gr->gxs[2]; k < gr->gxs[2] + gr->gxm[2]; k++)
    for (PetscInt j = gr->gxs[1]; j < gr->gxs[1] + gr->gxm[1]; j++)
      for (PetscInt i = gr->gxs[0]; i < gr->gxs[0] + gr->gxm[0]; i++)
        for (int d = 0; d < 3; d++)
          g->ftab[3 * sb_grid_gidx(gr, i, j, k) + d] =
              (unsigned char)(sb_face_compute(gr, d, i, j, k) |
                              sb_face_fluid_sides_compute(gr, d, i, j, k) << 2);
  PetscFunctionReturn(0);
}

static inline int sb_face_tabulated(SbGrid gr, PetscInt i, PetscInt j, PetscInt k) {
  return i >= gr->gxs[0] && j >= gr->gxs[1] && k >= gr->gxs[2] && i < gr->gxs[0] + gr->gxm[0] &&
         j < gr->gxs[1] + gr->gxm[1] && k < gr->gxs[2] + gr->gxm[2];
}

static inline SbFaceType sb_face(SbGas g, int d, PetscInt i, PetscInt j, PetscInt k) {
  SbGrid gr = g->grid;
  if (!sb_face_tabulated(gr, i, j, k)) return sb_face_compute(gr, d, i, j, k);
  return (SbFaceType)(g->ftab[3 * sb_grid_gidx(gr, i, j, k) + d] & 3);
}

static inline int sb_face_fluid_sides(SbGas g, int d, PetscInt i, PetscInt j, PetscInt k) {
  SbGrid gr = g->grid;
  if (!sb_face_tabulated(gr, i, j, k)) return sb_face_fluid_sides_compute(gr, d, i, j, k);
  return g->ftab[3 * sb_grid_gidx(gr, i, j, k) + d] >> 2;
}

void sb_gas_config_from_options(const SbGasOptions *o, double gravity, SbGasConfig *c) {
  memset(c, 0, sizeof *c);
  c->pressure = o->pressure;
  c->gravity[1] = -gravity;
  c->mass_flow = o->mass_flow;
  c->inlet_T = o->inlet_temperature;
  c->inlet_y = o->inlet_humidity;
  c->initial_T = o->initial_temperature;
  c->initial_y = o->initial_humidity;
  c->alpha_min = o->alpha_min;
  c->smagorinsky = !strcmp(o->turbulence, "smagorinsky");
  c->cs = o->smagorinsky_cs;
  c->sc_t = 0.7;
  c->pr_t = 0.7;
  c->ksp_rtol = o->ksp_rtol;
  c->distributor_dp = o->distributor_pressure_drop;
}

static void sb_gas_props(const SbGasConfig *cfg, SbGasCell *c) {
  c->rho_eos = sb_thermo_density(c->T, cfg->pressure, c->y);
  c->mu = sb_thermo_viscosity(c->T, c->y);
  c->k = sb_thermo_conductivity(c->T, c->y);
  c->D = sb_thermo_diffusivity(c->T, cfg->pressure);
  c->cp = sb_thermo_cp(c->T, c->y);
  c->h = sb_thermo_enthalpy(c->T, c->y);
}

static PetscErrorCode sb_gas_update_inlet(SbGas g) {
  PetscFunctionBegin;
  double A = sb_grid_inlet_area(g->grid);
  g->phi_in = A > 0 ? g->cfg.mass_flow / A : 0;
  g->h_in = sb_thermo_enthalpy(g->cfg.inlet_T, g->cfg.inlet_y);
  PetscFunctionReturn(0);
}

#define LOOP_OWNED(gr)                                                                             \
  for (PetscInt k = (gr)->xs[2]; k < (gr)->xs[2] + (gr)->xm[2]; k++)                               \
    for (PetscInt j = (gr)->xs[1]; j < (gr)->xs[1] + (gr)->xm[1]; j++)                             \
      for (PetscInt i = (gr)->xs[0]; i < (gr)->xs[0] + (gr)->xm[0]; i++)

static PetscErrorCode sb_gas_ghosts(DM dm, Vec l) {
  PetscFunctionBegin;
  PetscCall(DMLocalToLocalBegin(dm, l, INSERT_VALUES, l));
  PetscCall(DMLocalToLocalEnd(dm, l, INSERT_VALUES, l));
  PetscFunctionReturn(0);
}

/* The pressure operator with a porous-plate distributor: each inlet face passes
 * phi_in (1 + (pbar - p_c)/dp_d) (p_c the inlet cell's pressure, pbar their mean over the
 * grid), which moves c p_c (c = phi_in h^2/dp_d) to the inlet cell's diagonal (in A) and
 * -c pbar = -(c/N) w.p to the operator: y = A x - (c/N) w (w.x), symmetric positive
 * definite (c (|x|^2 - (w.x)^2/N) >= 0 on the inlet cells, Cauchy-Schwarz); w and N count
 * the faces open in this solve (sb_gas_dist_fluxes). */
static PetscErrorCode sb_gas_dist_mult(Mat M, Vec x, Vec y) {
  SbGas g;
  PetscScalar wx;
  PetscFunctionBegin;
  PetscCall(MatShellGetContext(M, &g));
  PetscCall(MatMult(g->A, x, y));
  PetscCall(VecDot(g->win, x, &wx));
  PetscCall(VecAXPY(y, -g->dist_c / (double)g->n_open * wx, g->win));
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_gas_dist_create(SbGas g) {
  SbGrid gr = g->grid;
  PetscScalar ***W;
  PetscReal n;
  PetscInt m, M;
  PetscFunctionBegin;
  PetscCall(DMCreateGlobalVector(g->dmP, &g->win));
  PetscCall(VecSet(g->win, 0));
  PetscCall(DMDAVecGetArray(g->dmP, g->win, &W));
  if (gr->xs[1] == 0)
    for (PetscInt k = gr->xs[2]; k < gr->xs[2] + gr->xm[2]; k++)
      for (PetscInt i = gr->xs[0]; i < gr->xs[0] + gr->xm[0]; i++)
        if (sb_face(g, 1, i, 0, k) == FACE_INLET) W[k][0][i] = 1;
  PetscCall(DMDAVecRestoreArray(g->dmP, g->win, &W));
  PetscCall(VecSum(g->win, &n));
  g->n_in = (PetscInt)(n + 0.5);
  PetscCall(VecGetLocalSize(g->win, &m));
  PetscCall(VecGetSize(g->win, &M));
  PetscCall(MatCreateShell(gr->comm, m, m, M, M, g, &g->Adist));
  PetscCall(MatShellSetOperation(g->Adist, MATOP_MULT, (void (*)(void))sb_gas_dist_mult));
  PetscCall(MatSetOption(g->Adist, MAT_SYMMETRIC, PETSC_TRUE));
  PetscCall(MatSetOption(g->Adist, MAT_SPD, PETSC_TRUE));
  PetscCall(PetscCalloc1(gr->xs[1] == 0 ? gr->xm[0] * gr->xm[2] : 1, &g->phi_face));
  PetscCall(PetscCalloc1(gr->xs[1] == 0 ? gr->xm[0] * gr->xm[2] : 1, &g->closed));
  g->n_open = g->n_in;
  if (gr->xs[1] == 0)
    for (PetscInt q = 0; q < gr->xm[0] * gr->xm[2]; q++)
      g->phi_face[q] = g->phi_in;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_gas_create(SbGrid grid, const SbGasConfig *cfg, SbGas *out) {
  SbGas g;
  PetscFunctionBegin;
  PetscCheck(grid->finalized, grid->comm, PETSC_ERR_ORDER,
             "sb_grid_finalize() the grid before sb_gas_create()");
  PetscCall(sb_events_register());
  PetscCall(PetscNew(&g));
  g->grid = grid;
  g->cfg = *cfg;
  PetscCall(sb_face_table_create(g));
  PetscCall(sb_grid_create_dm(grid, SB_NCELL, DMDA_STENCIL_BOX, &g->dmC));
  PetscCall(sb_grid_create_dm(grid, 3, DMDA_STENCIL_BOX, &g->dmV));
  PetscCall(sb_grid_create_dm(grid, SB_NSRC, DMDA_STENCIL_BOX, &g->dmQ));
  PetscCall(sb_grid_create_dm(grid, 1, DMDA_STENCIL_STAR, &g->dmP));
  PetscCall(sb_grid_create_dm(grid, SB_NAVG, DMDA_STENCIL_STAR, &g->dmAvg));
  PetscCall(DMCreateLocalVector(g->dmC, &g->C));
  PetscCall(DMCreateLocalVector(g->dmV, &g->U));
  PetscCall(VecDuplicate(g->U, &g->F));
  PetscCall(VecDuplicate(g->U, &g->Ustar));
  PetscCall(VecDuplicate(g->U, &g->Dcorr));
  PetscCall(DMCreateGlobalVector(g->dmQ, &g->Q));
  PetscCall(DMCreateLocalVector(g->dmQ, &g->Qwork));
  PetscCall(DMCreateLocalVector(g->dmQ, &g->Ql));
  PetscCall(DMCreateGlobalVector(g->dmP, &g->P));
  PetscCall(DMCreateLocalVector(g->dmP, &g->Pl));
  PetscCall(VecDuplicate(g->P, &g->b));
  PetscCall(DMCreateGlobalVector(grid->da, &g->alpha));
  PetscCall(DMCreateGlobalVector(g->dmAvg, &g->avg));
  PetscCall(VecSet(g->alpha, 1.0));
  PetscCall(VecSet(g->Q, 0));
  PetscCall(VecSet(g->P, 0));
  PetscCall(VecSet(g->Pl, 0));
  PetscCall(sb_gas_update_inlet(g));

  SbGasCell ***C;
  SbV3 ***U, ***F;
  PetscCall(DMDAVecGetArray(g->dmC, g->C, &C));
  PetscCall(DMDAVecGetArray(g->dmV, g->U, &U));
  PetscCall(DMDAVecGetArray(g->dmV, g->F, &F));
  for (PetscInt k = grid->gxs[2]; k < grid->gxs[2] + grid->gxm[2]; k++)
    for (PetscInt j = grid->gxs[1]; j < grid->gxs[1] + grid->gxm[1]; j++)
      for (PetscInt i = grid->gxs[0]; i < grid->gxs[0] + grid->gxm[0]; i++) {
        SbGasCell *c = &C[k][j][i];
        memset(c, 0, sizeof *c);
        c->T = cfg->initial_T;
        c->y = cfg->initial_y;
        c->alpha = c->alpha_new = 1;
        sb_gas_props(cfg, c);
        c->m = c->m_old = c->rho_eos;
        for (int d = 0; d < 3; d++)
          U[k][j][i].c[d] = F[k][j][i].c[d] = 0;
      }
  for (PetscInt k = grid->gxs[2]; k < grid->gxs[2] + grid->gxm[2]; k++)
    for (PetscInt i = grid->gxs[0]; i < grid->gxs[0] + grid->gxm[0]; i++)
      if (grid->gxs[1] == 0 && sb_face(g, 1, i, 0, k) == FACE_INLET) {
        F[k][0][i].c[1] = g->phi_in;
        U[k][0][i].c[1] = g->phi_in / C[k][0][i].m;
      }
  PetscCall(DMDAVecRestoreArray(g->dmV, g->F, &F));
  PetscCall(DMDAVecRestoreArray(g->dmV, g->U, &U));
  PetscCall(DMDAVecRestoreArray(g->dmC, g->C, &C));

  /* The pressure preconditioner: BoomerAMG by default (its set-up lagged, -gas_pc_lag);
   * HYPRE's structured multigrid PFMG (symmetric red-black Gauss-Seidel, set up every
   * step: cheap) on HYPRE's struct matrix with -gas_pc_type pfmg (1.7 x the solve rate;
   * not the default: make validate's figures agree but for one curve's last point, which
   * stalls under it, docs/gas.md), PCMG on the DMDA's hierarchy with -gas_pc_type mg (Q0:
   * cell-centred), or any PETSc PC (docs/gas.md compares them). */
  char pctype[64] = "";
  PetscBool pcset;
  PetscCall(PetscOptionsGetString(NULL, "gas_", "-pc_type", pctype, sizeof pctype, &pcset));
#if defined(PETSC_HAVE_HYPRE)
  if (!pcset) PetscCall(PetscStrncpy(pctype, PCHYPRE, sizeof pctype));
#else
  if (!pcset) PetscCall(PetscStrncpy(pctype, PCGAMG, sizeof pctype));
#endif
  PetscBool structured = !strcmp(pctype, PCPFMG) || !strcmp(pctype, PCSMG);
  if (structured) PetscCall(DMSetMatType(g->dmP, MATHYPRESTRUCT));
  if (!strcmp(pctype, PCMG)) PetscCall(DMDASetInterpolationType(g->dmP, DMDA_Q0));
  PetscCall(DMCreateMatrix(g->dmP, &g->A));
  PetscCall(KSPCreate(grid->comm, &g->ksp));
  if (!strcmp(pctype, PCMG)) {
    PetscCall(KSPSetDM(g->ksp, g->dmP));
    PetscCall(KSPSetDMActive(g->ksp, PETSC_FALSE));
  }
  PetscCall(KSPSetOptionsPrefix(g->ksp, "gas_"));
  PetscCall(KSPSetType(g->ksp, KSPCG));
  PC pc;
  PetscCall(KSPGetPC(g->ksp, &pc));
  PetscCall(PCSetType(pc, pctype));
  /* defaults that any option given by the user overrides */
  const char *defaults[][2] = {
      {"-gas_pc_pfmg_relax_type", "symmetric-red/black-Gauss-Seidel"},
      /* 3D settings of BoomerAMG (cheaper set-up and cycle than the 2D-tuned ones) */
      {"-gas_pc_hypre_boomeramg_coarsen_type", "HMIS"},
      {"-gas_pc_hypre_boomeramg_interp_type", "ext+i"},
      {"-gas_pc_hypre_boomeramg_P_max", "4"},
      {"-gas_pc_hypre_boomeramg_strong_threshold", "0.5"},
      {"-gas_pc_hypre_boomeramg_agg_nl", "1"}};
  for (size_t q = 0; q < sizeof defaults / sizeof defaults[0]; q++) {
    PetscBool set;
    if (strstr(defaults[q][0], "pfmg") ? !structured : strcmp(pctype, PCHYPRE)) continue;
    PetscCall(PetscOptionsHasName(NULL, NULL, defaults[q][0], &set));
    if (!set) PetscCall(PetscOptionsSetValue(NULL, defaults[q][0], defaults[q][1]));
  }
  if (!strcmp(pctype, PCHYPRE)) {
    char ht[64] = "";
    PetscCall(PetscOptionsGetString(NULL, "gas_", "-pc_hypre_type", ht, sizeof ht, NULL));
    if (!ht[0]) PetscCall(PCHYPRESetType(pc, "boomeramg"));
  }
  PetscCall(KSPSetTolerances(g->ksp, cfg->ksp_rtol > 0 ? cfg->ksp_rtol : 1e-9, 1e-50, PETSC_DEFAULT,
                             500));
  PetscCall(KSPSetInitialGuessNonzero(g->ksp, PETSC_TRUE));
  PetscCall(KSPSetFromOptions(g->ksp));
  /* the struct matrix cannot be copied for a checkpoint (g->Apc): PFMG and SMG set up
   * every step, which keeps a restart exact */
  g->pc_lag = structured ? 1 : 20;
  PetscCall(PetscOptionsGetInt(NULL, "gas_", "-pc_lag", &g->pc_lag, NULL));
  if (cfg->distributor_dp > 0) PetscCall(sb_gas_dist_create(g));
  *out = g;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_gas_destroy(SbGas *pg) {
  SbGas g = *pg;
  PetscFunctionBegin;
  if (!g) PetscFunctionReturn(0);
  PetscCall(KSPDestroy(&g->ksp));
  PetscCall(MatDestroy(&g->A));
  PetscCall(MatDestroy(&g->Apc));
  PetscCall(MatDestroy(&g->Adist));
  PetscCall(VecDestroy(&g->win));
  PetscCall(PetscFree(g->phi_face));
  PetscCall(PetscFree(g->closed));
  PetscCall(PetscFree(g->ftab));
  Vec *v[] = {&g->C,  &g->U, &g->F,  &g->Ustar, &g->Dcorr, &g->Q,  &g->Qwork,
              &g->Ql, &g->P, &g->Pl, &g->b,     &g->alpha, &g->avg};
  for (size_t q = 0; q < sizeof v / sizeof v[0]; q++)
    PetscCall(VecDestroy(v[q]));
  DM *dm[] = {&g->dmC, &g->dmV, &g->dmQ, &g->dmP, &g->dmAvg};
  for (size_t q = 0; q < sizeof dm / sizeof dm[0]; q++)
    PetscCall(DMDestroy(dm[q]));
  PetscCall(PetscFree(g->ps));
  PetscCall(PetscFree(g->ps_cells));
  PetscCall(PetscFree(g));
  *pg = NULL;
  PetscFunctionReturn(0);
}

SbGrid sb_gas_grid(SbGas g) {
  return g->grid;
}
Vec sb_gas_alpha(SbGas g) {
  return g->alpha;
}

PetscErrorCode sb_gas_set_inlet(SbGas g, double mass_flow, double T, double y) {
  PetscFunctionBegin;
  g->cfg.mass_flow = mass_flow;
  g->cfg.inlet_T = T;
  g->cfg.inlet_y = y;
  PetscCall(sb_gas_update_inlet(g));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_gas_sources_zero(SbGas g) {
  PetscFunctionBegin;
  PetscCall(VecSet(g->Q, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_gas_sources_get(SbGas g, SbGasSource ****s) {
  PetscFunctionBegin;
  PetscCall(VecSet(g->Ql, 0));
  PetscCall(DMDAVecGetArray(g->dmQ, g->Ql, s));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_gas_sources_restore(SbGas g, SbGasSource ****s) {
  PetscFunctionBegin;
  PetscCall(DMDAVecRestoreArray(g->dmQ, g->Ql, s));
  PetscCall(DMLocalToGlobal(g->dmQ, g->Ql, ADD_VALUES, g->Q));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_gas_point_source_add(SbGas g, const SbGasPointSource *s, PetscInt *id) {
  PetscFunctionBegin;
  if (g->nps == g->cps) {
    SbGasPointSource *n;
    PetscInt *c;
    g->cps = g->cps ? 2 * g->cps : 4;
    PetscCall(PetscMalloc1(g->cps, &n));
    PetscCall(PetscMalloc1(g->cps, &c));
    if (g->nps) PetscCall(PetscArraycpy(n, g->ps, g->nps));
    if (g->nps) PetscCall(PetscArraycpy(c, g->ps_cells, g->nps));
    PetscCall(PetscFree(g->ps));
    PetscCall(PetscFree(g->ps_cells));
    g->ps = n;
    g->ps_cells = c;
  }
  *id = g->nps;
  PetscCall(sb_gas_point_source_set(g, g->nps++, s));
  PetscFunctionReturn(0);
}

/* 1 when owned gas cell (i,j,k) receives a share of point source s. */
static int sb_ps_hits(SbGrid gr, const SbGasPointSource *s, PetscInt i, PetscInt j, PetscInt k) {
  if (sb_grid_cell_type(gr, i, j, k) != SB_CELL_FLUID) return 0;
  if (s->radius <= 0) {
    PetscInt c[3];
    return sb_grid_locate(gr, s->x, c) && c[0] == i && c[1] == j && c[2] == k;
  }
  double x[3], r2 = 0;
  sb_grid_cell_center(gr, i, j, k, x);
  for (int d = 0; d < 3; d++)
    r2 += (x[d] - s->x[d]) * (x[d] - s->x[d]);
  return r2 <= s->radius * s->radius;
}

/* Owned cell range that point source s can reach. */
static void sb_ps_range(SbGrid gr, const SbGasPointSource *s, PetscInt lo[3], PetscInt hi[3]) {
  for (int d = 0; d < 3; d++) {
    PetscInt a = (PetscInt)floor((s->x[d] - s->radius - gr->origin[d]) / gr->h);
    PetscInt b = (PetscInt)floor((s->x[d] + s->radius - gr->origin[d]) / gr->h);
    lo[d] = PetscMax(a, gr->xs[d]);
    hi[d] = PetscMin(b, gr->xs[d] + gr->xm[d] - 1);
  }
}

/* Gas cells that point source s reaches, over all ranks (collective). */
static PetscErrorCode sb_ps_count(SbGrid gr, const SbGasPointSource *s, PetscInt *all) {
  PetscInt lo[3], hi[3], n = 0;
  PetscFunctionBegin;
  sb_ps_range(gr, s, lo, hi);
  for (PetscInt k = lo[2]; k <= hi[2]; k++)
    for (PetscInt j = lo[1]; j <= hi[1]; j++)
      for (PetscInt i = lo[0]; i <= hi[0]; i++)
        n += sb_ps_hits(gr, s, i, j, k);
  PetscCall(MPIU_Allreduce(&n, all, 1, MPIU_INT, MPI_SUM, gr->comm));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_gas_point_source_set(SbGas g, PetscInt id, const SbGasPointSource *s) {
  SbGrid gr = g->grid;
  PetscInt all;
  PetscFunctionBegin;
  PetscCheck(id >= 0 && id < g->nps, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
             "no point source %" PetscInt_FMT, id);
  PetscCall(sb_ps_count(gr, s, &all));
  SbGasPointSource one = *s;
  if (all == 0 && s->radius > 0) { /* no cell centre within the radius: the cell holding x */
    one.radius = 0;
    s = &one;
    PetscCall(sb_ps_count(gr, s, &all));
  }
  SB_USER_CHECK(all > 0,
                "gas point source at (%g, %g, %g) m lies outside the gas (in a wall or outside the "
                "apparatus); move it "
                "into the gas",
                s->x[0], s->x[1], s->x[2]);
  g->ps[id] = *s;
  g->ps_cells[id] = all;
  PetscFunctionReturn(0);
}

/* Sources of this step: the coupling's fields plus the point sources, with ghosts. */
static PetscErrorCode sb_gas_collect_sources(SbGas g) {
  SbGasSource ***Q;
  SbGrid gr = g->grid;
  double V = gr->h * gr->h * gr->h;
  PetscFunctionBegin;
  PetscCall(DMGlobalToLocal(g->dmQ, g->Q, INSERT_VALUES, g->Qwork));
  PetscCall(DMDAVecGetArray(g->dmQ, g->Qwork, &Q));
  for (PetscInt q = 0; q < g->nps; q++) {
    const SbGasPointSource *s = &g->ps[q];
    double w = 1.0 / (g->ps_cells[q] * V), hs = sb_thermo_enthalpy(s->T, s->y);
    PetscInt lo[3], hi[3];
    sb_ps_range(gr, s, lo, hi);
    for (PetscInt k = lo[2]; k <= hi[2]; k++)
      for (PetscInt j = lo[1]; j <= hi[1]; j++)
        for (PetscInt i = lo[0]; i <= hi[0]; i++) {
          if (!sb_ps_hits(gr, s, i, j, k)) continue;
          SbGasSource *d = &Q[k][j][i];
          d->mass += s->mass_rate * w;
          d->y_ex += s->mass_rate * s->y * w;
          d->h_ex += s->mass_rate * hs * w;
          for (int e = 0; e < 3; e++)
            d->f[e] += s->mass_rate * s->velocity[e] * w;
        }
  }
  PetscCall(DMDAVecRestoreArray(g->dmQ, g->Qwork, &Q));
  PetscCall(sb_gas_ghosts(g->dmQ, g->Qwork));
  PetscFunctionReturn(0);
}

/* Smagorinsky eddy viscosity mu_t = rho (Cs h)^2 |S|, |S| = sqrt(2 S:S), from the face
 * velocities around owned cell (i,j,k) (cell-centred gradients). */
static double sb_gas_smagorinsky(SbGas g, const SbGasCell *c, SbV3 ***U, PetscInt i, PetscInt j,
                                 PetscInt k) {
  SbGrid gr = g->grid;
  double h = gr->h, G[3][3];
  for (int a = 0; a < 3; a++) /* velocity component */
    for (int b = 0; b < 3; b++) {
      PetscInt p[3] = {i, j, k};
      if (a == b) {
        PetscInt q[3] = {i, j, k};
        q[a]++;
        double hi = q[a] < gr->n[a] ? U[q[2]][q[1]][q[0]].c[a] : 0;
        G[a][a] = (hi - U[k][j][i].c[a]) / h;
        continue;
      }
      /* d u_a/d x_b: centred in b, averaged over the two a-faces of the cell */
      double sum = 0;
      for (int s = -1; s <= 1; s += 2) {
        PetscInt q[3] = {p[0], p[1], p[2]};
        q[b] += s;
        if (q[b] < 0 || q[b] >= gr->n[b]) continue;
        PetscInt q1[3] = {q[0], q[1], q[2]};
        q1[a]++;
        double v = U[q[2]][q[1]][q[0]].c[a] + (q1[a] < gr->n[a] ? U[q1[2]][q1[1]][q1[0]].c[a] : 0);
        sum += s * v;
      }
      G[a][b] = sum / (4 * h);
    }
  double S2 = 0;
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) {
      double s = 0.5 * (G[a][b] + G[b][a]);
      S2 += 2 * s * s;
    }
  double l = g->cfg.cs * h;
  return (c->alpha > 0 ? c->m / c->alpha : c->rho_eos) * l * l * sqrt(S2);
}

static PetscErrorCode sb_gas_turbulence(SbGas g) {
  SbGrid gr = g->grid;
  SbGasCell ***C;
  SbV3 ***U;
  PetscFunctionBegin;
  if (!g->cfg.smagorinsky) PetscFunctionReturn(0);
  PetscCall(DMDAVecGetArray(g->dmC, g->C, &C));
  PetscCall(DMDAVecGetArrayRead(g->dmV, g->U, &U));
  LOOP_OWNED(gr)
  C[k][j][i].mut = sb_grid_cell_type(gr, i, j, k) == SB_CELL_FLUID
                       ? sb_gas_smagorinsky(g, &C[k][j][i], U, i, j, k)
                       : 0;
  PetscCall(DMDAVecRestoreArrayRead(g->dmV, g->U, &U));
  PetscCall(DMDAVecRestoreArray(g->dmC, g->C, &C));
  PetscCall(sb_gas_ghosts(g->dmC, g->C));
  PetscFunctionReturn(0);
}

static inline double sb_gas_amu(const SbGasCell *c) {
  return c->alpha * (c->mu + c->mut);
}

/* Exchange terms at a face between cells l and h (face weights 1/2, 1/2; 1, 0 at the
 * outlet): af^2 times the mean of K/alpha^2, so that a layer of constant K and alpha next
 * to open gas has the pressure drop of its thickness (exact Ergun over a packed layer; the
 * arithmetic mean of K loses 0.3 cell).  sb_gas_get_exchange_view is its adjoint. */
static inline void sb_face_exchange(const SbGasCell *cl, const SbGasCell *ch, const SbGasSource *ql,
                                    const SbGasSource *qh, int out, int d, double *Kf, double *ff) {
  double w = out ? 1.0 : 0.5, wh = out ? 0.0 : 0.5;
  double af = w * cl->alpha_new + wh * ch->alpha_new;
  *Kf =
      af * af *
      (w * ql->K / (cl->alpha_new * cl->alpha_new) + wh * qh->K / (ch->alpha_new * ch->alpha_new));
  *ff = af * af *
        (w * ql->f[d] / (cl->alpha_new * cl->alpha_new) +
         wh * qh->f[d] / (ch->alpha_new * ch->alpha_new));
}

static PetscErrorCode sb_gas_momentum(SbGas g, double dt, double *cfl, double *dnum) {
  SbGrid gr = g->grid;
  SbGasCell ***C;
  SbV3 ***U, ***F, ***Ustar, ***Dcorr;
  SbGasSource ***Q;
  const double h = gr->h;
  double cmax = 0, nmax = 0;
  PetscFunctionBegin;
  PetscCall(DMDAVecGetArrayRead(g->dmC, g->C, &C));
  PetscCall(DMDAVecGetArrayRead(g->dmV, g->U, &U));
  PetscCall(DMDAVecGetArrayRead(g->dmV, g->F, &F));
  PetscCall(DMDAVecGetArrayRead(g->dmQ, g->Qwork, &Q));
  PetscCall(DMDAVecGetArray(g->dmV, g->Ustar, &Ustar));
  PetscCall(DMDAVecGetArray(g->dmV, g->Dcorr, &Dcorr));
  LOOP_OWNED(gr) {
    for (int d = 0; d < 3; d++) {
      SbFaceType ft = sb_face(g, d, i, j, k);
      Ustar[k][j][i].c[d] = U[k][j][i].c[d];
      Dcorr[k][j][i].c[d] = 0;
      if (ft == FACE_WALL) {
        Ustar[k][j][i].c[d] = 0;
        continue;
      }
      if (ft == FACE_INLET) continue;
      PetscInt L[3] = SB_AT(i, j, k, d, -1);
      const SbGasCell *cl = &C[L[2]][L[1]][L[0]], *ch = &C[k][j][i];
      const SbGasSource *ql = &Q[L[2]][L[1]][L[0]], *qh = &Q[k][j][i];
      int out = ft == FACE_OUTLET;
      double w = out ? 1.0 : 0.5, wh = out ? 0.0 : 0.5;
      double mf = w * cl->m + wh * ch->m;
      double af = w * cl->alpha_new + wh * ch->alpha_new;
      double Kf, ff;
      sb_face_exchange(cl, ch, ql, qh, out, d, &Kf, &ff);
      double Sf = w * ql->mass + wh * qh->mass;
      double amu_l = sb_gas_amu(cl);
      double amu_h = out ? amu_l : sb_gas_amu(ch);
      double amuf = 0.5 * (amu_l + amu_h);
      double uP = U[k][j][i].c[d];
      double conv = 0, visc = 0;
      for (int e = 0; e < 3; e++) {
        double Fp, Fm, up, um;
        PetscInt Np[3] = SB_AT(i, j, k, e, 1), Nm[3] = SB_AT(i, j, k, e, -1);
        const PetscInt Pe = e == 0 ? i : e == 1 ? j : k;
        int has_p = Pe + 1 < gr->n[e], has_m = Pe - 1 >= 0;
        if (e == d) {
          /* CV faces at the centres of the high and low cells. */
          Fm = 0.5 * (F[L[2]][L[1]][L[0]].c[d] + F[k][j][i].c[d]);
          um = has_m ? U[Nm[2]][Nm[1]][Nm[0]].c[d] : uP;
          if (out || !has_p) {
            Fp = F[k][j][i].c[d];
            up = uP;
          } else {
            Fp = 0.5 * (F[k][j][i].c[d] + F[Np[2]][Np[1]][Np[0]].c[d]);
            up = U[Np[2]][Np[1]][Np[0]].c[d];
          }
          /* Viscous: neighbours in line, through the low and the high cell. */
          if (has_m) visc += amu_l * (um - uP) / (h * h);
          if (!out && has_p) visc += amu_h * (up - uP) / (h * h);
        } else {
          PetscInt Lp[3] = SB_AT(L[0], L[1], L[2], e, 1);
          if (out) {
            Fp = has_p ? F[Lp[2]][Lp[1]][Lp[0]].c[e] : 0;
            Fm = F[L[2]][L[1]][L[0]].c[e];
          } else {
            Fp = 0.5 * (F[Lp[2]][Lp[1]][Lp[0]].c[e] + (has_p ? F[Np[2]][Np[1]][Np[0]].c[e] : 0));
            Fm = 0.5 * (F[L[2]][L[1]][L[0]].c[e] + F[k][j][i].c[e]);
          }
          up = has_p ? U[Np[2]][Np[1]][Np[0]].c[d] : 0;
          um = has_m ? U[Nm[2]][Nm[1]][Nm[0]].c[d] : 0;
          /* Viscous, across: a gas face or a wall-normal face at distance h, a wall
           * halfway when the neighbour face lies between two solid cells, zero
           * gradient into the outlet row. */
          for (int s = 0; s < 2; s++) {
            PetscInt *N = s ? Nm : Np;
            int has = s ? has_m : has_p;
            double uN = s ? um : up;
            if (e == 1 && !s && N[1] == gr->ny_fluid && d != 1) continue; /* outlet row */
            int sides = has ? sb_face_fluid_sides(g, d, N[0], N[1], N[2]) : 0;
            SbFaceType nt = has ? sb_face(g, d, N[0], N[1], N[2]) : FACE_WALL;
            if (nt != FACE_WALL || sides == 1)
              visc += amuf * (uN - uP) / (h * h);
            else
              visc += 2 * amuf * (0 - uP) / (h * h);
          }
        }
        conv += (PetscMin(Fp, 0) * (up - uP) - PetscMax(Fm, 0) * (um - uP)) / h;
      }
      double a = mf / dt + Kf + PetscMax(Sf, 0);
      double us = (mf * uP / dt - conv + visc + mf * g->cfg.gravity[d] + ff) / a;
      Ustar[k][j][i].c[d] = us;
      Dcorr[k][j][i].c[d] = af / a;
      cmax = PetscMax(cmax, fabs(uP) * dt / h);
      double rho = mf / af;
      nmax = PetscMax(nmax, amuf / af / rho * dt / (h * h));
    }
  }
  PetscCall(DMDAVecRestoreArray(g->dmV, g->Dcorr, &Dcorr));
  PetscCall(DMDAVecRestoreArray(g->dmV, g->Ustar, &Ustar));
  PetscCall(DMDAVecRestoreArrayRead(g->dmQ, g->Qwork, &Q));
  PetscCall(DMDAVecRestoreArrayRead(g->dmV, g->F, &F));
  PetscCall(DMDAVecRestoreArrayRead(g->dmV, g->U, &U));
  PetscCall(DMDAVecRestoreArrayRead(g->dmC, g->C, &C));
  PetscCall(sb_gas_ghosts(g->dmV, g->Ustar));
  PetscCall(sb_gas_ghosts(g->dmV, g->Dcorr));
  *cfl = cmax;
  *dnum = nmax;
  PetscFunctionReturn(0);
}

/* Face mass flux coefficient m_f (cells lo and hi of the low face of (i,j,k) in d). */
static inline double sb_face_m(SbGasCell ***C, SbFaceType ft, int d, PetscInt i, PetscInt j,
                               PetscInt k) {
  PetscInt L[3] = SB_AT(i, j, k, d, -1);
  if (ft == FACE_OUTLET) return C[L[2]][L[1]][L[0]].m;
  return 0.5 * (C[L[2]][L[1]][L[0]].m + C[k][j][i].m);
}

/* This rank's slot of the inlet face below cell (i, 0, k) in phi_face and closed. */
static inline PetscInt sb_inlet_slot(SbGrid gr, PetscInt i, PetscInt k) {
  return (k - gr->xs[2]) * gr->xm[0] + i - gr->xs[0];
}

/* The plate's flux through an open inlet face whose cell holds p_c, pbar the mean over
 * the open faces: phi_open + phi_in (pbar - p_c)/dp_d. */
static double sb_plate_flux(SbGas g, double pbar, double p_c) {
  return g->phi_open + g->phi_in * (pbar - p_c) / g->cfg.distributor_dp;
}

/* The porous plate's open faces for a step: all of them at the start (w = 1 on every
 * inlet cell, phi_open = phi_in). */
static PetscErrorCode sb_gas_dist_open_all(SbGas g) {
  SbGrid gr = g->grid;
  PetscScalar ***W;
  PetscFunctionBegin;
  PetscCall(DMDAVecGetArray(g->dmP, g->win, &W));
  if (gr->xs[1] == 0)
    for (PetscInt k = gr->xs[2]; k < gr->xs[2] + gr->xm[2]; k++)
      for (PetscInt i = gr->xs[0]; i < gr->xs[0] + gr->xm[0]; i++) {
        g->closed[sb_inlet_slot(gr, i, k)] = PETSC_FALSE;
        W[k][0][i] = sb_face(g, 1, i, 0, k) == FACE_INLET ? 1 : 0;
      }
  PetscCall(DMDAVecRestoreArray(g->dmP, g->win, &W));
  g->n_open = g->n_in;
  g->phi_open = g->phi_in;
  PetscFunctionReturn(0);
}

/* The inlet faces' mass fluxes through the porous plate from the new pressure: on the
 * open faces phi_f = phi_open + phi_in (pbar - p_c)/dp_d (pbar the mean of p_c over them),
 * whose sum is the mass flow to round-off.  A plate passes no backflow: a face with
 * phi_f < 0 is closed (no flux, as a wall), a closed one whose phi_f would be positive
 * opened again, and the pressure solved again (*again), until the set holds (an active
 * set; rarely more than a second solve); after 10 rounds the negative fluxes are clipped
 * to 0 and the others scaled to the mass flow.  Faces closed are counted, warned once. */
static PetscErrorCode sb_gas_dist_fluxes(SbGas g, int round, PetscBool *again) {
  SbGrid gr = g->grid;
  const PetscScalar ***P;
  PetscScalar ***W;
  PetscScalar wp;
  double loc[3] = {0, 0, 0}, all[3];
  PetscFunctionBegin;
  PetscCall(VecDot(g->win, g->P, &wp));
  double pbar = wp / (double)g->n_open;
  PetscCall(DMDAVecGetArrayRead(g->dmP, g->Pl, &P));
  if (gr->xs[1] == 0)
    for (PetscInt k = gr->xs[2]; k < gr->xs[2] + gr->xm[2]; k++)
      for (PetscInt i = gr->xs[0]; i < gr->xs[0] + gr->xm[0]; i++) {
        PetscInt q = sb_inlet_slot(gr, i, k);
        double *phi = &g->phi_face[q];
        *phi = 0;
        if (sb_face(g, 1, i, 0, k) != FACE_INLET) continue;
        double f = sb_plate_flux(g, pbar, P[k][0][i]);
        if (!g->closed[q]) *phi = f;
        if (g->closed[q] ? f > 0 : f < 0) loc[0] += 1; /* to open or to close */
        if (f < 0 && !g->closed[q]) loc[1] += 1;       /* open with backflow */
        loc[2] += PetscMax(*phi, 0);
      }
  PetscCall(DMDAVecRestoreArrayRead(g->dmP, g->Pl, &P));
  PetscCall(MPIU_Allreduce(loc, all, 3, MPI_DOUBLE, MPI_SUM, gr->comm));
  *again = PETSC_FALSE;
  if (all[0] > 0 && round < 10) { /* change the set and solve again */
    PetscCall(DMDAVecGetArray(g->dmP, g->win, &W));
    PetscCall(DMDAVecGetArrayRead(g->dmP, g->Pl, &P));
    PetscInt nopen = 0;
    if (gr->xs[1] == 0)
      for (PetscInt k = gr->xs[2]; k < gr->xs[2] + gr->xm[2]; k++)
        for (PetscInt i = gr->xs[0]; i < gr->xs[0] + gr->xm[0]; i++) {
          PetscInt q = sb_inlet_slot(gr, i, k);
          if (sb_face(g, 1, i, 0, k) != FACE_INLET) continue;
          double f = sb_plate_flux(g, pbar, P[k][0][i]);
          g->closed[q] = f < 0;
          W[k][0][i] = g->closed[q] ? 0 : 1;
          nopen += !g->closed[q];
        }
    PetscCall(DMDAVecRestoreArrayRead(g->dmP, g->Pl, &P));
    PetscCall(DMDAVecRestoreArray(g->dmP, g->win, &W));
    PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &nopen, 1, MPIU_INT, MPI_SUM, gr->comm));
    g->n_open = nopen; /* >= 1: the fluxes sum to the mass flow >= 0 */
    g->phi_open = g->phi_in * (double)g->n_in / (double)nopen;
    *again = PETSC_TRUE;
    PetscFunctionReturn(0);
  }
  g->n_clipped = g->n_in - g->n_open;
  if (all[0] > 0) { /* the set did not settle: clip and scale */
    g->n_clipped += (PetscInt)(all[1] + 0.5);
    double scale = all[2] > 0 ? g->phi_in * (double)g->n_in / all[2] : 0;
    if (gr->xs[1] == 0)
      for (PetscInt q = 0; q < gr->xm[0] * gr->xm[2]; q++)
        g->phi_face[q] = PetscMax(g->phi_face[q], 0) * scale;
  }
  if (g->n_clipped > 0 && !g->warned_clip) {
    sb_warn("gas: t = %g s: the distributor plate would pass backflow through %" PetscInt_FMT
            " of %" PetscInt_FMT " inlet faces (the bed's pressure above them exceeds the "
            "plenum's): closed, the others carry the mass flow; raise "
            "gas.distributor_pressure_drop",
            g->time, g->n_clipped, g->n_in);
    g->warned_clip = PETSC_TRUE;
  }
  PetscFunctionReturn(0);
}

/* The projection's pressure equation (16)-(17).  With u_f = u*_f - D_f (p_h - p_l)/h on
 * every gas face (D_f = alpha_f/a_f from the predictor) and phi_f = m_f u_f, the discrete
 * continuity of a cell, V (m^{n+1} - m^n)/dt + sum_f s_f phi_f h^2 = V S_m, with m^{n+1}
 * the state the equation of state wants, alpha^{n+1} rho_EOS, becomes for p
 *   sum_f m_f D_f h (p_c - p_nb)  =  V R - sum_f s_f m_f u*_f h^2,
 *   R = S_m - (alpha^{n+1} rho_EOS - m^n)/dt,
 * s_f = -1 on low and +1 on high faces: a symmetric positive definite 7-point matrix.
 * Walls carry no flux and the inlet a fixed one (phi_in, on the right-hand side; with a
 * porous-plate distributor also phi_in (pbar - p_c)/dp_d, on the left: sb_gas_dist_mult); at the
 * outlet p = 0 on the face half a cell away, so its coupling enters the diagonal twice
 * (gradient over h/2) and no neighbour column.  Non-gas cells get the identity row. */
static PetscErrorCode sb_gas_pressure(SbGas g, double dt) {
  SbGrid gr = g->grid;
  SbGasCell ***C;
  SbV3 ***Ustar, ***Dcorr;
  SbGasSource ***Q;
  PetscScalar ***B;
  const double h = gr->h, V = h * h * h;
  PetscFunctionBegin;
  if (g->Adist) PetscCall(sb_gas_dist_open_all(g));
  for (int round = 0;; round++) { /* more than one with a plate that closes faces */
    PetscCall(DMDAVecGetArrayRead(g->dmC, g->C, &C));
    PetscCall(DMDAVecGetArrayRead(g->dmV, g->Ustar, &Ustar));
    PetscCall(DMDAVecGetArrayRead(g->dmV, g->Dcorr, &Dcorr));
    PetscCall(DMDAVecGetArrayRead(g->dmQ, g->Qwork, &Q));
    PetscCall(SB_EV_BEGIN(SB_EV_GAS_PSETUP));
    PetscCall(DMDAVecGetArray(g->dmP, g->b, &B));
    PetscCall(MatZeroEntries(g->A));
    if (g->Adist) g->dist_c = g->phi_in * h * h / g->cfg.distributor_dp;
    LOOP_OWNED(gr) {
      MatStencil row = {.i = i, .j = j, .k = k}, col[7];
      PetscScalar val[7];
      int n = 1;
      if (sb_grid_cell_type(gr, i, j, k) != SB_CELL_FLUID) {
        col[0] = row;
        val[0] = 1;
        B[k][j][i] = 0;
        PetscCall(MatSetValuesStencil(g->A, 1, &row, 1, col, val, INSERT_VALUES));
        continue;
      }
      /* the row of a gas cell: each face's coupling m_f D_f h on the diagonal and, to the
       * neighbour, with a minus; the predicted fluxes (and the inlet's) on the right */
      double diag = 0, netout = 0;
      for (int d = 0; d < 3; d++)
        for (int s = 0; s < 2; s++) { /* s = 0: low face, 1: high face */
          PetscInt f[3] = SB_AT(i, j, k, d, s);
          SbFaceType ft = sb_face(g, d, f[0], f[1], f[2]);
          if (ft == FACE_WALL) continue;
          double sign = s ? 1 : -1;
          if (ft == FACE_INLET) {
            if (!g->Adist)
              netout -= g->phi_in * h * h;
            else if (!g->closed[sb_inlet_slot(gr, i, k)]) {
              netout -= g->phi_open * h * h;
              diag += g->dist_c; /* the plate: phi_in (pbar - p_c)/dp_d */
            }
            continue;
          }
          double mf = sb_face_m(C, ft, d, f[0], f[1], f[2]);
          netout += sign * mf * Ustar[f[2]][f[1]][f[0]].c[d] * h * h;
          double c = mf * Dcorr[f[2]][f[1]][f[0]].c[d] * h;
          if (ft == FACE_OUTLET) { /* p = 0 on the face, h/2 from the centre: twice c */
            diag += 2 * c;
            continue;
          }
          diag += c;
          PetscInt nb[3] = SB_AT(i, j, k, d, s ? 1 : -1);
          col[n] = (MatStencil){.i = nb[0], .j = nb[1], .k = nb[2]};
          val[n++] = -c;
        }
      col[0] = row;
      val[0] = diag;
      /* the mass the cell must gain to reach alpha^{n+1} rho_EOS, less the sources' */
      const SbGasCell *c = &C[k][j][i];
      double R = Q[k][j][i].mass - (c->alpha_new * c->rho_eos - c->m) / dt;
      B[k][j][i] = V * R - netout;
      PetscCall(MatSetValuesStencil(g->A, 1, &row, n, col, val, INSERT_VALUES));
    }
    PetscCall(DMDAVecRestoreArray(g->dmP, g->b, &B));
    PetscCall(DMDAVecRestoreArrayRead(g->dmQ, g->Qwork, &Q));
    PetscCall(DMDAVecRestoreArrayRead(g->dmV, g->Dcorr, &Dcorr));
    PetscCall(DMDAVecRestoreArrayRead(g->dmV, g->Ustar, &Ustar));
    PetscCall(DMDAVecRestoreArrayRead(g->dmC, g->C, &C));
    PetscCall(MatAssemblyBegin(g->A, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(g->A, MAT_FINAL_ASSEMBLY));
    PetscCall(SB_EV_END(SB_EV_GAS_PSETUP));
    /* The AMG setup costs more than the solve: keep the preconditioner of an earlier
     * matrix (CG stays correct with any SPD preconditioner) until it ages or slows. */
    PetscBool rebuild = round == 0 && (g->pc_age == 0 || g->pc_age >= g->pc_lag ||
                                       g->mon.ksp_its > 2 * g->pc_its0 + 2);
    PetscCall(KSPSetReusePreconditioner(g->ksp, rebuild ? PETSC_FALSE : PETSC_TRUE));
    PetscCall(KSPSetOperators(g->ksp, g->Adist ? g->Adist : g->A, g->A));
    PetscCall(SB_EV_BEGIN(SB_EV_GAS_PSOLVE));
    PetscCall(KSPSolve(g->ksp, g->b, g->P));
    PetscCall(SB_EV_END(SB_EV_GAS_PSOLVE));
    KSPConvergedReason reason;
    PetscCall(KSPGetConvergedReason(g->ksp, &reason));
    if (reason < 0) {
      PetscInt its;
      PetscCall(KSPGetIterationNumber(g->ksp, &its));
      /* the same on every rank (the solve is collective): a user error, said once */
      SB_USER_ERROR("t = %g s: the gas pressure solve did not converge (%s after %" PetscInt_FMT
                    " iterations): the gas state became unphysical (temperatures or densities far "
                    "from the case's: check the bed, inlet and spray temperatures) or gas.timestep "
                    "= %g s is too long for it; reduce gas.timestep",
                    g->time, KSPConvergedReasons[reason], its, dt);
    }
    PetscCall(KSPGetIterationNumber(g->ksp, &g->mon.ksp_its));
    if (rebuild) {
      g->pc_age = 0, g->pc_its0 = g->mon.ksp_its;
      /* a checkpoint stores the matrix of the preconditioner: a restart sets it up again
       * (HYPRE's struct matrix cannot be copied: no checkpoint with -gas_pc_type pfmg|smg) */
      PetscBool hs;
      PetscCall(PetscObjectTypeCompare((PetscObject)g->A, MATHYPRESTRUCT, &hs));
      if (hs)
        ;
      else if (g->Apc)
        PetscCall(MatCopy(g->A, g->Apc, SAME_NONZERO_PATTERN));
      else
        PetscCall(MatDuplicate(g->A, MAT_COPY_VALUES, &g->Apc));
    }
    PetscCall(DMGlobalToLocal(g->dmP, g->P, INSERT_VALUES, g->Pl));
    PetscBool again = PETSC_FALSE;
    if (g->Adist) PetscCall(sb_gas_dist_fluxes(g, round, &again));
    if (!again) break;
  }
  g->pc_age++;
  PetscFunctionReturn(0);
}

/* The projection's correction: the face velocities u = u* - Dcorr grad p with the new
 * pressure (the outlet face at p = 0, half a cell from the last centre; the inlet keeps
 * its fixed flux), the mass fluxes phi = m_f u, then the continuity (16) for m with the
 * fluxes actually used, so that mass is conserved to round-off whatever the solver's
 * tolerance (m then follows alpha rho_EOS one step behind).  Also the step's inflow,
 * outflow and source totals and the outflow Courant number of each cell. */
static PetscErrorCode sb_gas_correct(SbGas g, double dt) {
  SbGrid gr = g->grid;
  SbGasCell ***C;
  SbV3 ***U, ***F, ***Ustar, ***Dcorr;
  SbGasSource ***Q;
  const PetscScalar ***P;
  const double h = gr->h, V = h * h * h;
  PetscFunctionBegin;
  PetscCall(DMDAVecGetArray(g->dmC, g->C, &C));
  PetscCall(DMDAVecGetArray(g->dmV, g->U, &U));
  PetscCall(DMDAVecGetArray(g->dmV, g->F, &F));
  PetscCall(DMDAVecGetArrayRead(g->dmV, g->Ustar, &Ustar));
  PetscCall(DMDAVecGetArrayRead(g->dmV, g->Dcorr, &Dcorr));
  PetscCall(DMDAVecGetArrayRead(g->dmP, g->Pl, &P));
  PetscCall(DMDAVecGetArrayRead(g->dmQ, g->Qwork, &Q));
  LOOP_OWNED(gr) {
    for (int d = 0; d < 3; d++) {
      SbFaceType ft = sb_face(g, d, i, j, k);
      PetscInt L[3] = SB_AT(i, j, k, d, -1);
      double u = 0, phi = 0;
      if (ft == FACE_INLET) {
        phi = g->Adist ? g->phi_face[sb_inlet_slot(gr, i, k)] : g->phi_in;
        u = phi / C[k][j][i].m;
      } else if (ft == FACE_INTERIOR) {
        u = Ustar[k][j][i].c[d] - Dcorr[k][j][i].c[d] * (P[k][j][i] - P[L[2]][L[1]][L[0]]) / h;
        phi = sb_face_m(C, ft, d, i, j, k) * u;
      } else if (ft == FACE_OUTLET) {
        u = Ustar[k][j][i].c[d] - Dcorr[k][j][i].c[d] * (0 - P[L[2]][L[1]][L[0]]) / (0.5 * h);
        phi = sb_face_m(C, ft, d, i, j, k) * u;
      }
      U[k][j][i].c[d] = u;
      F[k][j][i].c[d] = phi;
    }
  }
  PetscCall(DMDAVecRestoreArray(g->dmV, g->F, &F));
  PetscCall(DMDAVecRestoreArray(g->dmV, g->U, &U));
  PetscCall(sb_gas_ghosts(g->dmV, g->U));
  PetscCall(sb_gas_ghosts(g->dmV, g->F));
  PetscCall(DMDAVecGetArray(g->dmV, g->F, &F));
  double min_in = 0, mout = 0, msrc = 0;
  /* continuity: m^{n+1} = m^n + dt (S_m - div phi) cell by cell */
  LOOP_OWNED(gr) {
    SbGasCell *c = &C[k][j][i];
    c->m_old = c->m;
    if (sb_grid_cell_type(gr, i, j, k) != SB_CELL_FLUID) continue;
    double net = 0, outflow = 0;
    for (int d = 0; d < 3; d++) {
      PetscInt f[3] = SB_AT(i, j, k, d, 1);
      net += F[f[2]][f[1]][f[0]].c[d] - F[k][j][i].c[d];
      outflow += PetscMax(F[f[2]][f[1]][f[0]].c[d], 0) + PetscMax(-F[k][j][i].c[d], 0);
      if (d == 1 && j == 0) min_in += F[k][j][i].c[d] * h * h * dt;
      if (d == 1 && sb_face(g, 1, i, j + 1, k) == FACE_OUTLET)
        mout += F[k][j + 1][i].c[1] * h * h * dt;
    }
    c->m = c->m_old + dt * (Q[k][j][i].mass - net / h);
    g->cfl_out = PetscMax(g->cfl_out, outflow * dt / (h * c->m_old));
    msrc += dt * V * Q[k][j][i].mass;
  }
  g->mon.mass_in += min_in;
  g->mon.mass_out += mout;
  g->mon.mass_source += msrc;
  PetscCall(DMDAVecRestoreArray(g->dmV, g->F, &F));
  PetscCall(DMDAVecRestoreArrayRead(g->dmQ, g->Qwork, &Q));
  PetscCall(DMDAVecRestoreArrayRead(g->dmP, g->Pl, &P));
  PetscCall(DMDAVecRestoreArrayRead(g->dmV, g->Dcorr, &Dcorr));
  PetscCall(DMDAVecRestoreArrayRead(g->dmV, g->Ustar, &Ustar));
  PetscCall(DMDAVecRestoreArray(g->dmC, g->C, &C));
  PetscFunctionReturn(0);
}

/* Explicit convective (upwind) plus diffusive outflow of the two scalars through the six
 * faces of fluid cell (i,j,k), in one pass over the faces: [0] vapour (kg/s: transported
 * y, diffusion driven by y with m D + alpha mu_t/Sc_t), [1] enthalpy (W: transported h,
 * driven by T with alpha (k + c_p mu_t/Pr_t)).  in[] and out[] collect what enters
 * through the inlet and leaves through the outlet. */
static inline double sb_gam_y(const SbGasCell *c, const SbGasConfig *cfg) {
  return c->m * c->D + c->alpha * c->mut / cfg->sc_t;
}
static inline double sb_gam_T(const SbGasCell *c, const SbGasConfig *cfg) {
  return c->alpha * (c->k + c->cp * c->mut / cfg->pr_t);
}

static inline void sb_scalar_outflows(SbGas g, SbGasCell ***C, SbV3 ***F, PetscInt i, PetscInt j,
                                      PetscInt k, double total[2], double in[2], double out[2]) {
  SbGrid gr = g->grid;
  const SbGasConfig *cfg = &g->cfg;
  const double h = gr->h, A = h * h, inlet[2] = {cfg->inlet_y, g->h_in};
  const SbGasCell *cP = &C[k][j][i];
  const double vP[2] = {cP->y, cP->h}, gP[2] = {sb_gam_y(cP, cfg), sb_gam_T(cP, cfg)};
  total[0] = total[1] = 0;
  for (int d = 0; d < 3; d++)
    for (int s = 0; s < 2; s++) {
      PetscInt f[3] = SB_AT(i, j, k, d, s), nb[3] = SB_AT(i, j, k, d, s ? 1 : -1);
      SbFaceType ft = sb_face(g, d, f[0], f[1], f[2]);
      if (ft == FACE_WALL) continue;
      double Fo = (s ? 1 : -1) * F[f[2]][f[1]][f[0]].c[d] * A;
      if (ft == FACE_INLET) {
        for (int q = 0; q < 2; q++) {
          total[q] += Fo * inlet[q];
          in[q] -= Fo * inlet[q];
        }
        continue;
      }
      if (ft == FACE_OUTLET) {
        for (int q = 0; q < 2; q++) {
          total[q] += Fo * vP[q];
          out[q] += Fo * vP[q];
        }
        continue;
      }
      const SbGasCell *cN = &C[nb[2]][nb[1]][nb[0]];
      const double vN[2] = {cN->y, cN->h}, gN[2] = {sb_gam_y(cN, cfg), sb_gam_T(cN, cfg)};
      const double dN[2] = {cN->y, cN->T}, dP[2] = {cP->y, cP->T};
      for (int q = 0; q < 2; q++) {
        double gf = 0.5 * (gP[q] + gN[q]);
        total[q] += Fo * (Fo > 0 ? vP[q] : vN[q]);
        total[q] -= gf * A * (dN[q] - dP[q]) / h;
      }
    }
}

static PetscErrorCode sb_gas_scalars(SbGas g, double dt) {
  SbGrid gr = g->grid;
  SbGasCell ***C;
  SbV3 ***F;
  SbGasSource ***Q;
  const double V = gr->h * gr->h * gr->h;
  Vec newv;
  PetscScalar ****N;
  PetscFunctionBegin;
  PetscCall(DMGetLocalVector(g->dmV, &newv)); /* 3 slots per cell: y_new, T_new */
  PetscCall(DMDAVecGetArray(g->dmC, g->C, &C));
  PetscCall(DMDAVecGetArrayRead(g->dmV, g->F, &F));
  PetscCall(DMDAVecGetArrayRead(g->dmQ, g->Qwork, &Q));
  PetscCall(DMDAVecGetArrayDOF(g->dmV, newv, &N));
  double yin = 0, yout = 0, ysrc = 0, ein = 0, eout = 0, esrc = 0;
  LOOP_OWNED(gr) {
    SbGasCell *c = &C[k][j][i];
    N[k][j][i][0] = c->y;
    N[k][j][i][1] = c->T;
    if (sb_grid_cell_type(gr, i, j, k) != SB_CELL_FLUID) continue;
    const SbGasSource *q = &Q[k][j][i];
    double tot[2], in[2] = {0, 0}, out[2] = {0, 0};
    sb_scalar_outflows(g, C, F, i, j, k, tot, in, out);
    const double ty = tot[0], th = tot[1];
    double yn = (c->m_old * c->y * V - dt * ty + dt * V * q->y_ex) /
                (V * (c->m + dt * PetscMax(q->y_im, 0)));
    yin += dt * in[0], yout += dt * out[0];
    ysrc += dt * V * (q->y_ex - PetscMax(q->y_im, 0) * yn);
    ein += dt * in[1], eout += dt * out[1];
    double rhs = c->m_old * c->h * V - dt * th + dt * V * q->h_ex;
    double him = PetscMax(q->h_im, 0), T = c->T;
    for (int it = 0; it < 50; it++) {
      double fT = c->m * V * sb_thermo_enthalpy(T, yn) + dt * V * him * T - rhs;
      double dT = -fT / (c->m * V * sb_thermo_cp(T, yn) + dt * V * him);
      T += dT;
      if (fabs(dT) < 1e-13 * T) break;
    }
    esrc += dt * V * (q->h_ex - him * T);
    N[k][j][i][0] = yn;
    N[k][j][i][1] = T;
  }
  g->mon.vapour_in += yin, g->mon.vapour_out += yout, g->mon.vapour_source += ysrc;
  g->mon.energy_in += ein, g->mon.energy_out += eout, g->mon.energy_source += esrc;
  LOOP_OWNED(gr) {
    SbGasCell *c = &C[k][j][i];
    c->y = N[k][j][i][0];
    c->T = N[k][j][i][1];
    sb_gas_props(&g->cfg, c);
  }
  PetscCall(DMDAVecRestoreArrayDOF(g->dmV, newv, &N));
  PetscCall(DMDAVecRestoreArrayRead(g->dmQ, g->Qwork, &Q));
  PetscCall(DMDAVecRestoreArrayRead(g->dmV, g->F, &F));
  PetscCall(DMDAVecRestoreArray(g->dmC, g->C, &C));
  PetscCall(DMRestoreLocalVector(g->dmV, &newv));
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_gas_accumulate_average(SbGas g, double dt);

PetscErrorCode sb_gas_step(SbGas g, double dt) {
  SbGrid gr = g->grid;
  SbGasCell ***C;
  const PetscScalar ***Al;
  Vec alpha_l;
  double cfl, dnum, t0 = MPI_Wtime();
  PetscFunctionBegin;
  PetscCall(SB_EV_BEGIN(SB_EV_GAS_STEP));
  PetscCall(SB_EV_BEGIN(SB_EV_GAS_MOMENTUM));
  PetscCall(DMGetLocalVector(gr->da, &alpha_l));
  PetscCall(DMGlobalToLocal(gr->da, g->alpha, INSERT_VALUES, alpha_l));
  PetscCall(DMDAVecGetArrayRead(gr->da, alpha_l, &Al));
  PetscCall(DMDAVecGetArray(g->dmC, g->C, &C));
  for (PetscInt k = gr->gxs[2]; k < gr->gxs[2] + gr->gxm[2]; k++)
    for (PetscInt j = gr->gxs[1]; j < gr->gxs[1] + gr->gxm[1]; j++)
      for (PetscInt i = gr->gxs[0]; i < gr->gxs[0] + gr->gxm[0]; i++) {
        SbGasCell *c = &C[k][j][i];
        c->alpha_new = PetscMin(PetscMax(Al[k][j][i], g->cfg.alpha_min), 1.0);
        if (g->nsteps == 0)
          c->alpha = c->alpha_new,
          c->m = c->m_old = c->alpha_new * c->rho_eos; /* the initial alpha */
      }
  PetscCall(DMDAVecRestoreArray(g->dmC, g->C, &C));
  PetscCall(DMDAVecRestoreArrayRead(gr->da, alpha_l, &Al));
  PetscCall(DMRestoreLocalVector(gr->da, &alpha_l));
  PetscCall(sb_gas_collect_sources(g));
  PetscCall(sb_gas_turbulence(g));
  PetscCall(sb_gas_momentum(g, dt, &cfl, &dnum));
  PetscCall(SB_EV_END(SB_EV_GAS_MOMENTUM));
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &dnum, 1, MPI_DOUBLE, MPI_MAX, gr->comm));
  g->mon.diffusion_number = dnum;
  double t1 = MPI_Wtime();
  PetscCall(sb_gas_pressure(g, dt));
  g->mon.wall_pressure += MPI_Wtime() - t1;
  g->cfl_out = 0;
  PetscCall(SB_EV_BEGIN(SB_EV_GAS_CORRECT));
  PetscCall(sb_gas_correct(g, dt));
  PetscCall(SB_EV_END(SB_EV_GAS_CORRECT));
  PetscCall(MPIU_Allreduce(&g->cfl_out, &cfl, 1, MPI_DOUBLE, MPI_MAX, gr->comm));
  g->mon.cfl = cfl;
  if (!g->warned && (cfl > 1 || dnum > 1.0 / 6)) {
    sb_warn("gas: time step %g s is beyond the explicit limits at t = %g s (outflow Courant number "
            "%.3g > 1 or "
            "diffusion number %.3g > 1/6): T and y may leave their bounds; reduce gas.timestep",
            dt, g->time, cfl, dnum);
    g->warned = PETSC_TRUE;
  }
  PetscCall(SB_EV_BEGIN(SB_EV_GAS_SCALARS));
  PetscCall(sb_gas_ghosts(g->dmC, g->C));
  PetscCall(sb_gas_scalars(g, dt));
  /* The new alpha becomes the state's. */
  PetscCall(DMDAVecGetArray(g->dmC, g->C, &C));
  for (PetscInt k = gr->gxs[2]; k < gr->gxs[2] + gr->gxm[2]; k++)
    for (PetscInt j = gr->gxs[1]; j < gr->gxs[1] + gr->gxm[1]; j++)
      for (PetscInt i = gr->gxs[0]; i < gr->gxs[0] + gr->gxm[0]; i++)
        C[k][j][i].alpha = C[k][j][i].alpha_new;
  PetscCall(DMDAVecRestoreArray(g->dmC, g->C, &C));
  PetscCall(sb_gas_ghosts(g->dmC, g->C));
  PetscCall(SB_EV_END(SB_EV_GAS_SCALARS));
  g->nsteps++;
  g->time += dt;
  g->mon.time = g->time;
  if (g->averaging) PetscCall(sb_gas_accumulate_average(g, dt));
  g->mon.wall_step += MPI_Wtime() - t0;
  PetscCall(SB_EV_END(SB_EV_GAS_STEP));
  PetscFunctionReturn(0);
}

int sb_gas_cell_state(SbGas g, PetscInt i, PetscInt j, PetscInt k, SbGasSample *s) {
  SbGrid gr = g->grid;
  const PetscInt c[3] = {i, j, k};
  for (int d = 0; d < 3; d++)
    if (c[d] < gr->gxs[d] || c[d] >= gr->gxs[d] + gr->gxm[d]) return 0;
  const SbGasCell *C;
  const PetscScalar *P;
  if (VecGetArrayRead(g->C, (const PetscScalar **)&C)) return 0;
  VecGetArrayRead(g->Pl, &P);
  const SbGasCell *cc = &C[sb_grid_gidx(gr, i, j, k)];
  s->T = cc->T, s->y = cc->y, s->alpha = cc->alpha, s->mu = cc->mu, s->k = cc->k, s->cp = cc->cp,
  s->D = cc->D;
  s->rho = cc->alpha > 0 ? cc->m / cc->alpha : cc->rho_eos;
  s->p = P[sb_grid_gidx(gr, i, j, k)];
  for (int d = 0; d < 3; d++)
    s->u[d] = s->grad_p[d] = 0;
  VecRestoreArrayRead(g->Pl, &P);
  VecRestoreArrayRead(g->C, (const PetscScalar **)&C);
  return 1;
}

/* The pressure gradient along d at the centre of gas cell c: the mean of the gradients on
 * its gas faces (interior faces over h, the outlet face at p = 0 over h/2); P is the local
 * (ghosted) pressure array. */
static double sb_cell_grad_p(SbGas g, const PetscScalar *P, const PetscInt c[3], int d) {
  SbGrid gr = g->grid;
#define GP(a) P[sb_grid_gidx(gr, (a)[0], (a)[1], (a)[2])]
  PetscInt lo[3] = SB_AT(c[0], c[1], c[2], d, -1), hi[3] = SB_AT(c[0], c[1], c[2], d, 1);
  double gsum = 0;
  int nf = 0;
  if (sb_face(g, d, c[0], c[1], c[2]) == FACE_INTERIOR) gsum += (GP(c) - GP(lo)) / gr->h, nf++;
  SbFaceType th = sb_face(g, d, hi[0], hi[1], hi[2]);
  if (th == FACE_INTERIOR)
    gsum += (GP(hi) - GP(c)) / gr->h, nf++;
  else if (th == FACE_OUTLET)
    gsum += (0 - GP(c)) / (0.5 * gr->h), nf++;
#undef GP
  return nf ? gsum / nf : 0;
}

/* sb_gas_sample on raw local arrays; P NULL: p and grad_p are not computed (left 0). */
static int sb_sample_at(SbGas g, const SbGasCell *C, const SbV3 *U, const PetscScalar *P,
                        const double x[3], PetscBool ghost_ok, SbGasSample *s) {
  SbGrid gr = g->grid;
  PetscInt c[3];
  if (!sb_grid_locate(gr, x, c)) return 0;
  if (!ghost_ok && !sb_grid_owns(gr, c[0], c[1], c[2])) return 0;
  for (int d = 0; d < 3; d++) /* the stencil below reaches one cell further */
    if (c[d] < gr->gxs[d] + (gr->gxs[d] > 0) ||
        c[d] > gr->gxs[d] + gr->gxm[d] - 1 - (gr->gxs[d] + gr->gxm[d] < gr->n[d]))
      return 0;
      /* Direct indexing into the local arrays (layout [k][j][i][dof]). */
#define GI(a, b, e) sb_grid_gidx(gr, (a), (b), (e))
  const SbGasCell *cc = &C[GI(c[0], c[1], c[2])];
  s->T = cc->T, s->y = cc->y, s->alpha = cc->alpha, s->mu = cc->mu, s->k = cc->k, s->cp = cc->cp,
  s->D = cc->D;
  s->rho = cc->alpha > 0 ? cc->m / cc->alpha : cc->rho_eos;
  s->p = P ? P[GI(c[0], c[1], c[2])] : 0;
  for (int d = 0; d < 3; d++) {
    /* Trilinear interpolation among the staggered positions of component d. */
    double xi[3];
    PetscInt i0[3];
    for (int e = 0; e < 3; e++) {
      double q = (x[e] - gr->origin[e]) / gr->h - (e == d ? 0 : 0.5);
      i0[e] = (PetscInt)floor(q);
      if (i0[e] < gr->gxs[e]) i0[e] = gr->gxs[e];
      if (i0[e] > gr->gxs[e] + gr->gxm[e] - 2) i0[e] = gr->gxs[e] + gr->gxm[e] - 2;
      xi[e] = PetscMin(PetscMax(q - i0[e], 0), 1);
    }
    double u = 0;
    for (int a = 0; a < 2; a++)
      for (int b = 0; b < 2; b++)
        for (int e = 0; e < 2; e++) {
          double w = (a ? xi[0] : 1 - xi[0]) * (b ? xi[1] : 1 - xi[1]) * (e ? xi[2] : 1 - xi[2]);
          u += w * U[GI(i0[0] + a, i0[1] + b, i0[2] + e)].c[d];
        }
    s->u[d] = u;
    s->grad_p[d] = P ? sb_cell_grad_p(g, P, c, d) : 0;
  }
#undef GI
  return 1;
}

int sb_gas_sample(SbGas g, const double x[3], PetscBool ghost_ok, SbGasSample *s) {
  const SbGasCell *C;
  const SbV3 *U;
  const PetscScalar *P;
  if (VecGetArrayRead(g->C, (const PetscScalar **)&C)) return 0;
  VecGetArrayRead(g->U, (const PetscScalar **)&U);
  VecGetArrayRead(g->Pl, &P);
  int ok = sb_sample_at(g, C, U, P, x, ghost_ok, s);
  VecRestoreArrayRead(g->Pl, &P);
  VecRestoreArrayRead(g->U, (const PetscScalar **)&U);
  VecRestoreArrayRead(g->C, (const PetscScalar **)&C);
  return ok;
}

PetscErrorCode sb_gas_reader_open(SbGas g, SbGasReader *r) {
  PetscFunctionBegin;
  r->gas = g;
  PetscCall(VecGetArrayRead(g->C, &r->cells));
  PetscCall(VecGetArrayRead(g->U, &r->faces));
  PetscFunctionReturn(0);
}

int sb_gas_reader_sample(const SbGasReader *r, const double x[3], PetscBool ghost_ok,
                         SbGasSample *s) {
  return sb_sample_at(r->gas, (const SbGasCell *)r->cells, (const SbV3 *)r->faces, NULL, x,
                      ghost_ok, s);
}

PetscErrorCode sb_gas_reader_close(SbGasReader *r) {
  PetscFunctionBegin;
  PetscCall(VecRestoreArrayRead(r->gas->U, &r->faces));
  PetscCall(VecRestoreArrayRead(r->gas->C, &r->cells));
  r->gas = NULL;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_gas_monitor(SbGas g, SbGasMonitor *m) {
  SbGrid gr = g->grid;
  SbGasCell ***C;
  SbV3 ***F;
  const PetscScalar ***P;
  const double h = gr->h, V = h * h * h;
  PetscFunctionBegin;
  double loc[16] = {g->mon.mass_in,
                    g->mon.mass_out,
                    g->mon.mass_source,
                    g->mon.vapour_in,
                    g->mon.vapour_out,
                    g->mon.vapour_source,
                    g->mon.energy_in,
                    g->mon.energy_out,
                    g->mon.energy_source,
                    0,
                    0,
                    0,
                    0,
                    0,
                    0,
                    0};
  PetscCall(DMDAVecGetArrayRead(g->dmC, g->C, &C));
  PetscCall(DMDAVecGetArrayRead(g->dmV, g->F, &F));
  PetscCall(DMDAVecGetArrayRead(g->dmP, g->Pl, &P));
  LOOP_OWNED(gr) {
    if (sb_grid_cell_type(gr, i, j, k) != SB_CELL_FLUID) continue;
    const SbGasCell *c = &C[k][j][i];
    loc[9] += c->m * V;
    loc[10] += c->m * c->y * V;
    loc[11] += c->m * sb_thermo_enthalpy(c->T, c->y) * V;
    if (sb_face(g, 1, i, j + 1, k) == FACE_OUTLET) {
      double fo = F[k][j + 1][i].c[1] * h * h;
      loc[12] += fo;
      loc[13] += fo * c->T;
      loc[14] += fo * c->y;
    }
    if (j == 0) loc[15] += P[k][j][i] * h * h;
  }
  PetscCall(DMDAVecRestoreArrayRead(g->dmP, g->Pl, &P));
  PetscCall(DMDAVecRestoreArrayRead(g->dmV, g->F, &F));
  PetscCall(DMDAVecRestoreArrayRead(g->dmC, g->C, &C));
  double all[16];
  PetscCall(MPIU_Allreduce(loc, all, 16, MPI_DOUBLE, MPI_SUM, gr->comm));
  *m = g->mon;
  m->mass_in = all[0], m->mass_out = all[1], m->mass_source = all[2];
  m->vapour_in = all[3], m->vapour_out = all[4], m->vapour_source = all[5];
  m->energy_in = all[6], m->energy_out = all[7], m->energy_source = all[8];
  m->mass = all[9], m->vapour = all[10], m->energy = all[11];
  m->T_out = all[12] != 0 ? all[13] / all[12] : 0;
  m->y_out = all[12] != 0 ? all[14] / all[12] : 0;
  double A = sb_grid_inlet_area(gr);
  m->dp = A > 0 ? all[15] / A : 0;
  PetscFunctionReturn(0);
}

const char *sb_gas_field_name(SbGasField f) {
  static const char *names[] = {"p", "T", "y", "rho", "alpha_g", "u_x", "u_y", "u_z", "cell_type"};
  return f < SB_GAS_NFIELDS ? names[f] : "?";
}

/* Cell value of field f at owned cell (i,j,k). */
static double sb_gas_cell_value(SbGas g, SbGasField f, SbGasCell ***C, SbV3 ***U,
                                const PetscScalar ***P, PetscInt i, PetscInt j, PetscInt k) {
  const SbGasCell *c = &C[k][j][i];
  switch (f) {
  case SB_GAS_FIELD_P:
    return P[k][j][i];
  case SB_GAS_FIELD_T:
    return c->T;
  case SB_GAS_FIELD_Y:
    return c->y;
  case SB_GAS_FIELD_RHO:
    return c->alpha > 0 ? c->m / c->alpha : c->rho_eos;
  case SB_GAS_FIELD_ALPHA:
    return c->alpha;
  case SB_GAS_FIELD_UX:
  case SB_GAS_FIELD_UY:
  case SB_GAS_FIELD_UZ: {
    int d = f - SB_GAS_FIELD_UX;
    PetscInt q[3] = SB_AT(i, j, k, d, 1);
    const PetscInt qd = (d == 0 ? i : d == 1 ? j : k) + 1;
    double hi = qd < g->grid->gxs[d] + g->grid->gxm[d] ? U[q[2]][q[1]][q[0]].c[d] : 0;
    return 0.5 * (U[k][j][i].c[d] + hi);
  }
  case SB_GAS_FIELD_FLAG:
    return sb_grid_cell_type(g->grid, i, j, k);
  default:
    return 0;
  }
}

PetscErrorCode sb_gas_get_field(SbGas g, SbGasField f, Vec out) {
  SbGrid gr = g->grid;
  SbGasCell ***C;
  SbV3 ***U;
  const PetscScalar ***P;
  PetscScalar ***O;
  PetscFunctionBegin;
  PetscCall(DMDAVecGetArrayRead(g->dmC, g->C, &C));
  PetscCall(DMDAVecGetArrayRead(g->dmV, g->U, &U));
  PetscCall(DMDAVecGetArrayRead(g->dmP, g->Pl, &P));
  PetscCall(DMDAVecGetArray(gr->da, out, &O));
  LOOP_OWNED(gr) O[k][j][i] = sb_gas_cell_value(g, f, C, U, P, i, j, k);
  PetscCall(DMDAVecRestoreArray(gr->da, out, &O));
  PetscCall(DMDAVecRestoreArrayRead(g->dmP, g->Pl, &P));
  PetscCall(DMDAVecRestoreArrayRead(g->dmV, g->U, &U));
  PetscCall(DMDAVecRestoreArrayRead(g->dmC, g->C, &C));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_gas_get_velocity(SbGas g, Vec out) {
  SbGrid gr = g->grid;
  SbGasCell ***C;
  SbV3 ***U, ***O;
  const PetscScalar ***P;
  PetscFunctionBegin;
  PetscCall(DMDAVecGetArrayRead(g->dmC, g->C, &C));
  PetscCall(DMDAVecGetArrayRead(g->dmV, g->U, &U));
  PetscCall(DMDAVecGetArrayRead(g->dmP, g->Pl, &P));
  PetscCall(VecGetArray(out, (PetscScalar **)&O));
  PetscScalar *o = (PetscScalar *)O;
  PetscInt q = 0;
  LOOP_OWNED(gr)
  for (int d = 0; d < 3; d++)
    o[q++] = sb_gas_cell_value(g, (SbGasField)(SB_GAS_FIELD_UX + d), C, U, P, i, j, k);
  PetscCall(VecRestoreArray(out, (PetscScalar **)&O));
  PetscCall(DMDAVecRestoreArrayRead(g->dmP, g->Pl, &P));
  PetscCall(DMDAVecRestoreArrayRead(g->dmV, g->U, &U));
  PetscCall(DMDAVecRestoreArrayRead(g->dmC, g->C, &C));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_gas_get_pressure_gradient(SbGas g, Vec grad[3]) {
  SbGrid gr = g->grid;
  const PetscScalar *P;
  PetscScalar ***G[3];
  PetscFunctionBegin;
  PetscCall(VecGetArrayRead(g->Pl, &P));
  for (int e = 0; e < 3; e++)
    PetscCall(DMDAVecGetArray(gr->da, grad[e], &G[e]));
#define GI(a, b, e) sb_grid_gidx(gr, (a), (b), (e))
  LOOP_OWNED(gr) {
    if (sb_grid_cell_type(gr, i, j, k) != SB_CELL_FLUID) {
      for (int d = 0; d < 3; d++)
        G[d][k][j][i] = 0;
      continue;
    }
    /* as sb_gas_sample: the mean of the cell's gas faces' gradients along each d */
    const PetscInt c[3] = {i, j, k};
    for (int d = 0; d < 3; d++) {
      G[d][k][j][i] = sb_cell_grad_p(g, P, c, d);
    }
  }
#undef GI
  for (int e = 0; e < 3; e++)
    PetscCall(DMDAVecRestoreArray(gr->da, grad[e], &G[e]));
  PetscCall(VecRestoreArrayRead(g->Pl, &P));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_gas_average_start(SbGas g) {
  PetscFunctionBegin;
  PetscCall(VecSet(g->avg, 0));
  g->avg_time = 0;
  g->avg_dt = 0;
  g->averaging = PETSC_TRUE;
  PetscFunctionReturn(0);
}

PetscBool sb_gas_averaging(SbGas g) {
  return g->averaging;
}

PetscErrorCode sb_gas_average_add_extra(SbGas g, Vec x) {
  PetscFunctionBegin;
  SbGrid gr = g->grid;
  DM dm;
  PetscInt dof;
  const PetscScalar ****X;
  PetscScalar ****A;
  PetscFunctionBegin;
  /* once per step: the weight of the step just added, consumed */
  if (!g->averaging || !(g->avg_dt > 0)) PetscFunctionReturn(0);
  PetscCall(VecGetDM(x, &dm));
  PetscCheck(dm, gr->comm, PETSC_ERR_ARG_WRONG, "the extra averaged fields are not a DMDA vector");
  PetscCall(DMDAGetInfo(dm, NULL, NULL, NULL, NULL, NULL, NULL, NULL, &dof, NULL, NULL, NULL, NULL,
                        NULL));
  PetscCheck(dof == SB_GAS_AVG_EXTRA, gr->comm, PETSC_ERR_ARG_SIZ,
             "%" PetscInt_FMT " extra averaged fields, not %d", dof, SB_GAS_AVG_EXTRA);
  const double dt = g->avg_dt;
  PetscCall(DMDAVecGetArrayDOFRead(dm, x, &X));
  PetscCall(DMDAVecGetArrayDOF(g->dmAvg, g->avg, &A));
  LOOP_OWNED(gr)
  for (int c = 0; c < SB_GAS_AVG_EXTRA; c++)
    A[k][j][i][8 + c] += dt * X[k][j][i][c];
  PetscCall(DMDAVecRestoreArrayDOF(g->dmAvg, g->avg, &A));
  PetscCall(DMDAVecRestoreArrayDOFRead(dm, x, &X));
  g->avg_dt = 0;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_gas_get_average_extra(SbGas g, PetscInt comp, Vec out) {
  PetscFunctionBegin;
  PetscCheck(comp >= 0 && comp < SB_GAS_AVG_EXTRA, g->grid->comm, PETSC_ERR_ARG_OUTOFRANGE,
             "no extra averaged field %" PetscInt_FMT, comp);
  PetscCheck(g->avg_time > 0, g->grid->comm, PETSC_ERR_ORDER, "no time average accumulated yet");
  PetscCall(VecStrideGather(g->avg, 8 + comp, out, INSERT_VALUES));
  PetscCall(VecScale(out, 1.0 / g->avg_time));
  PetscFunctionReturn(0);
}

double sb_gas_average_time(SbGas g) {
  return g->avg_time;
}

static PetscErrorCode sb_gas_accumulate_average(SbGas g, double dt) {
  SbGrid gr = g->grid;
  SbGasCell ***C;
  SbV3 ***U;
  const PetscScalar ***P;
  PetscScalar ****A;
  PetscFunctionBegin;
  PetscCall(DMDAVecGetArrayRead(g->dmC, g->C, &C));
  PetscCall(DMDAVecGetArrayRead(g->dmV, g->U, &U));
  PetscCall(DMDAVecGetArrayRead(g->dmP, g->Pl, &P));
  PetscCall(DMDAVecGetArrayDOF(g->dmAvg, g->avg, &A));
  LOOP_OWNED(gr)
  for (int f = 0; f < 8; f++)
    A[k][j][i][f] += dt * sb_gas_cell_value(g, (SbGasField)f, C, U, P, i, j, k);
  PetscCall(DMDAVecRestoreArrayDOF(g->dmAvg, g->avg, &A));
  PetscCall(DMDAVecRestoreArrayRead(g->dmP, g->Pl, &P));
  PetscCall(DMDAVecRestoreArrayRead(g->dmV, g->U, &U));
  PetscCall(DMDAVecRestoreArrayRead(g->dmC, g->C, &C));
  g->avg_time += dt;
  g->avg_dt = dt;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_gas_get_average(SbGas g, SbGasField f, Vec out) {
  PetscFunctionBegin;
  PetscCheck(f < 8, g->grid->comm, PETSC_ERR_ARG_OUTOFRANGE, "no average of field %s",
             sb_gas_field_name(f));
  PetscCheck(g->avg_time > 0, g->grid->comm, PETSC_ERR_ORDER, "no time average accumulated yet");
  PetscCall(VecStrideGather(g->avg, f, out, INSERT_VALUES));
  PetscCall(VecScale(out, 1.0 / g->avg_time));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_gas_get_exchange_view(SbGas g, Vec s, Vec u) {
  SbGrid gr = g->grid;
  const PetscScalar ***Al;
  SbV3 ***U;
  Vec alpha_l;
  PetscScalar *S, *O;
  PetscFunctionBegin;
  PetscCall(DMGetLocalVector(gr->da, &alpha_l));
  PetscCall(DMGlobalToLocal(gr->da, g->alpha, INSERT_VALUES, alpha_l));
  PetscCall(DMDAVecGetArrayRead(gr->da, alpha_l, &Al));
  PetscCall(DMDAVecGetArrayRead(g->dmV, g->U, &U));
  PetscCall(VecGetArray(s, &S));
  PetscCall(VecGetArray(u, &O));
  PetscInt q = 0;
  LOOP_OWNED(gr)
  for (int d = 0; d < 3; d++, q++) {
    S[q] = O[q] = 0;
    if (sb_grid_cell_type(gr, i, j, k) != SB_CELL_FLUID) continue;
      /* the alpha the next step gives the cells (sb_gas_step: clipped, at most 1) */
#define SB_AN(a, b, c) PetscMin(PetscMax(Al[c][b][a], g->cfg.alpha_min), 1.0)
    double ac = SB_AN(i, j, k);
    for (int side = 0; side < 2; side++) {
      /* side 0: the low face of the cell (the cell is its high cell, weight wh);
       * side 1: the high face (the cell is its low cell, weight w) */
      PetscInt F[3] = SB_AT(i, j, k, d, side);
      if ((d == 0 ? i : d == 1 ? j : k) + side >= gr->n[d]) continue;
      SbFaceType ft = sb_face(g, d, F[0], F[1], F[2]);
      if (ft != FACE_INTERIOR && ft != FACE_OUTLET) continue; /* walls, the inlet */
      int out = ft == FACE_OUTLET;
      double w = out ? 1.0 : 0.5, wh = out ? 0.0 : 0.5;
      PetscInt L[3] = SB_AT(F[0], F[1], F[2], d, -1);
      double af = w * SB_AN(L[0], L[1], L[2]) + wh * (out ? 0 : SB_AN(F[0], F[1], F[2]));
      /* the outlet face's momentum balance spans the half cell below it (the pressure
       * gradient over h/2): its weight 1 counts over half a cell volume */
      double wc = out ? 0.5 * w : side ? w : wh;
      double r = wc * (af / ac) * (af / ac);
      S[q] += r;
      O[q] += r * U[F[2]][F[1]][F[0]].c[d];
    }
#undef SB_AN
  }
  PetscCall(VecRestoreArray(u, &O));
  PetscCall(VecRestoreArray(s, &S));
  PetscCall(DMDAVecRestoreArrayRead(g->dmV, g->U, &U));
  PetscCall(DMDAVecRestoreArrayRead(gr->da, alpha_l, &Al));
  PetscCall(DMRestoreLocalVector(gr->da, &alpha_l));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_gas_exchange_force(SbGas g, double out3[3]) {
  SbGrid gr = g->grid;
  SbGasCell ***C;
  SbV3 ***U;
  SbGasSource ***Q;
  const double V = gr->h * gr->h * gr->h;
  double loc[3] = {0, 0, 0};
  PetscFunctionBegin;
  PetscCall(DMDAVecGetArrayRead(g->dmC, g->C, &C));
  PetscCall(DMDAVecGetArrayRead(g->dmV, g->U, &U));
  PetscCall(DMDAVecGetArrayRead(g->dmQ, g->Qwork, &Q));
  LOOP_OWNED(gr)
  for (int d = 0; d < 3; d++) {
    SbFaceType ft = sb_face(g, d, i, j, k);
    if (ft != FACE_INTERIOR && ft != FACE_OUTLET) continue;
    PetscInt L[3] = SB_AT(i, j, k, d, -1);
    int out = ft == FACE_OUTLET;
    double Kf, ff;
    sb_face_exchange(&C[L[2]][L[1]][L[0]], &C[k][j][i], &Q[L[2]][L[1]][L[0]], &Q[k][j][i], out, d,
                     &Kf, &ff);
    /* the outlet face's momentum balance spans the half cell below it */
    loc[d] += (out ? 0.5 * V : V) * (Kf * U[k][j][i].c[d] - ff);
  }
  PetscCall(DMDAVecRestoreArrayRead(g->dmQ, g->Qwork, &Q));
  PetscCall(DMDAVecRestoreArrayRead(g->dmV, g->U, &U));
  PetscCall(DMDAVecRestoreArrayRead(g->dmC, g->C, &C));
  PetscCall(MPIU_Allreduce(loc, out3, 3, MPI_DOUBLE, MPI_SUM, gr->comm));
  PetscFunctionReturn(0);
}
