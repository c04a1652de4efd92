#include "couple/sb_exchange.h"
#include "spray/sb_spray.h"
#include "core/sb_geom.h"
#include "core/sb_error.h"
#include "core/sb_events.h"
#include "thermo/sb_thermo.h"
#include <math.h>
#include <string.h>

enum { F_T, F_Y, F_RHO, F_UX, F_UY, F_UZ, F_ALPHA, F_GX, F_GY, F_GZ, F_N };

/* The per-parcel state of a CFD step: fields of the DEM store (dem/sb_particles.h) that
 * the coupling registers, so that it moves with the parcel (sorting, migration to another
 * rank in the middle of the sub-steps); zero for a new parcel, not checkpointed (set again
 * at the start of every CFD step). */
typedef struct {
  SbField ug, sg, gp, beta, h, vs, ns;
} SbCoupleFields;

/* clang-format off */
static PetscErrorCode sb_couple_fields_register(SbParticles *p, SbCoupleFields *h) {
  const unsigned mv = SB_FIELD_MOVE;
  const struct {
    SbFieldSpec s;
    SbField *h;
  } f[] = {
      {{.name = "couple_ug", .type = SB_FIELD_DOUBLE, .width = 3, .unit = "m/s",
        .description = "the gas' exchange velocity u~ at the parcel", .flags = mv}, &h->ug},
      {{.name = "couple_sg", .type = SB_FIELD_DOUBLE, .width = 3, .unit = "1",
        .description = "the gas' exchange weights s at the parcel", .flags = mv}, &h->sg},
      {{.name = "couple_grad_p", .type = SB_FIELD_DOUBLE, .width = 3, .unit = "Pa/m",
        .description = "pressure gradient at the parcel", .flags = mv}, &h->gp},
      {{.name = "couple_beta", .type = SB_FIELD_DOUBLE, .width = 1, .unit = "kg/s",
        .description = "drag coefficient", .flags = mv}, &h->beta},
      {{.name = "couple_hA", .type = SB_FIELD_DOUBLE, .width = 1, .unit = "W/K",
        .description = "heat transfer coefficient times area", .flags = mv}, &h->h},
      {{.name = "couple_v_sum", .type = SB_FIELD_DOUBLE, .width = 3, .unit = "m/s",
        .description = "sum of the velocities the drag saw in the step", .flags = mv}, &h->vs},
      {{.name = "couple_v_count", .type = SB_FIELD_DOUBLE, .width = 1, .unit = "1",
        .description = "their number", .flags = mv}, &h->ns},
  };
  PetscFunctionBegin;
  for (size_t k = 0; k < sizeof f / sizeof f[0]; k++)
    PetscCall(sb_particles_register(p, &f[k].s, f[k].h));
  PetscFunctionReturn(0);
}
/* clang-format on */

/* Their arrays now (they move when the store grows). */
typedef struct {
  double *ug, *sg, *gp, *beta, *h, *vs, *ns;
} SbCoupleParcel;

struct SbCouple_ {
  SbCoupleFields fld; /* handles of its per-parcel fields */
  SbGas gas;
  SbDem dem;
  SbGrid grid;
  SbCoupleConfig cfg;
  int cap;
  double *vol;
  SbKernelWeights *w; /* of the owned parcels at their current positions */
  Vec f[F_N], tmp, gtmp[3];
  DM dm3;               /* dof 3: the gas' exchange view (sb_gas_get_exchange_view) */
  Vec xs, xu, xsl, xul; /* its s and u~, global and local */
  SbCoupleSourceHook hook;
  void *hook_ctx;
  double hook_time;  /* s spent in the DEM force hook during the current sub-cycle */
  double impulse[3]; /* N s, this rank's drag + pressure impulse of the current step */
  SbCoupleTotals tot;
  SbGasMonitor g0; /* after the first step */
  double heat0, other0;
};

static SbCoupleParcel sb_couple_parcel(SbCouple c, const SbParticles *p) {
  return (SbCoupleParcel){.ug = sb_particles_field(p, c->fld.ug),
                          .sg = sb_particles_field(p, c->fld.sg),
                          .gp = sb_particles_field(p, c->fld.gp),
                          .beta = sb_particles_field(p, c->fld.beta),
                          .h = sb_particles_field(p, c->fld.h),
                          .vs = sb_particles_field(p, c->fld.vs),
                          .ns = sb_particles_field(p, c->fld.ns)};
}

static PetscErrorCode sb_couple_reserve(SbCouple c, int n) {
  PetscFunctionBegin;
  if (n > c->cap) {
    int cap = n + n / 4 + 16;
    PetscCall(PetscFree2(c->vol, c->w));
    PetscCall(PetscCalloc2(cap, &c->vol, cap, &c->w));
    c->cap = cap;
  }
  PetscFunctionReturn(0);
}

/* Drag and pressure-gradient force at every DEM sub-step: per direction d the adjoint of
 * the gas' face exchange, beta (u~_d - s_d v_d) (sb_couple_interpolate), which is
 * beta (u - v) where alpha is uniform. */
static PetscErrorCode sb_couple_force_hook(void *ctx, SbParticles *p, double t) {
  SbCouple c = ctx;
  double t0 = MPI_Wtime();
  (void)t;
  PetscFunctionBegin;
  PetscCall(SB_EV_BEGIN(SB_EV_DRAG));
  const double dt = sb_dem_params(c->dem)->dt;
  const SbCoupleParcel a = sb_couple_parcel(c, p);
  for (int i = 0; i < p->n_owned; i++) {
    const double *v = &p->v[3 * i];
    double vol = sb_sphere_volume(p->radius[i]);
    for (int d = 0; d < 3; d++) {
      const int id = 3 * i + d;
      double F = a.beta[i] * (a.ug[id] - a.sg[id] * v[d]) - vol * a.gp[id];
      p->f[id] += F;
      a.vs[id] += v[d];
      c->impulse[d] += F * dt;
    }
    a.ns[i] += 1;
  }
  PetscCall(SB_EV_END(SB_EV_DRAG));
  c->hook_time += MPI_Wtime() - t0;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_couple_update_voidfrac(SbCouple c) {
  SbParticles *p = sb_dem_particles(c->dem);
  SbVoidFracStats st;
  PetscFunctionBegin;
  PetscCall(SB_EV_BEGIN(SB_EV_VOIDFRAC));
  int n = p->n_owned;
  PetscCall(sb_couple_reserve(c, n));
  for (int i = 0; i < n; i++)
    c->vol[i] = sb_sphere_volume(p->radius[i]);
  SbVoidFracInput in = {.kind = c->cfg.kernel,
                        .alpha_min = c->cfg.alpha_min,
                        .n = n,
                        .x = p->x,
                        .volume = c->vol,
                        .w = c->w};
  PetscCall(sb_couple_voidfrac(c->grid, &in, sb_gas_alpha(c->gas), &st));
  c->tot.uncoupled = st.uncoupled;
  c->tot.alpha_min_seen = st.alpha_min_seen;
  PetscCall(SB_EV_END(SB_EV_VOIDFRAC));
  PetscFunctionReturn(0);
}

/* Local ghosted copies of the gas fields the particles need; the pressure gradient as the
 * cell-centred mean of the face gradients (sb_gas_sample), so that its kernel interpolation
 * gives the parcels the (1 - alpha) share of the -grad p the gas sees on its faces. */
static PetscErrorCode sb_couple_fetch(SbCouple c, int only_T) {
  static const SbGasField gf[F_ALPHA] = {SB_GAS_FIELD_T,  SB_GAS_FIELD_Y,  SB_GAS_FIELD_RHO,
                                         SB_GAS_FIELD_UX, SB_GAS_FIELD_UY, SB_GAS_FIELD_UZ};
  SbGrid g = c->grid;
  PetscFunctionBegin;
  for (int q = 0; q < (only_T ? 1 : F_ALPHA); q++) {
    PetscCall(sb_gas_get_field(c->gas, gf[q], c->tmp));
    PetscCall(DMGlobalToLocal(g->da, c->tmp, INSERT_VALUES, c->f[q]));
  }
  if (only_T) PetscFunctionReturn(0);
  PetscCall(DMGlobalToLocal(g->da, sb_gas_alpha(c->gas), INSERT_VALUES, c->f[F_ALPHA]));
  /* the gradient of each owned cell, then its ghost copies (a ghost cell's own stencil would
   * reach beyond this rank's ghost layer) */
  PetscCall(sb_gas_get_pressure_gradient(c->gas, c->gtmp));
  for (int e = 0; e < 3; e++)
    PetscCall(DMGlobalToLocal(g->da, c->gtmp[e], INSERT_VALUES, c->f[F_GX + e]));
  PetscFunctionReturn(0);
}

/* The gas' exchange view s, u~ (sb_gas_get_exchange_view) as ghosted local arrays, plus
 * the strip y < h/2 of the bottom row below the first momentum faces, which no gas
 * momentum equation holds: weight 1/2, a_f = alpha_c, at the row's cell-centred
 * velocity (the monitors add its drag, drag_low, to the distributor pressure). */
static PetscErrorCode sb_couple_fetch_exchange(SbCouple c) {
  SbGrid g = c->grid;
  PetscFunctionBegin;
  if (!c->dm3) {
    PetscCall(sb_grid_create_dm(g, 3, DMDA_STENCIL_BOX, &c->dm3));
    PetscCall(DMCreateGlobalVector(c->dm3, &c->xs));
    PetscCall(DMCreateGlobalVector(c->dm3, &c->xu));
    PetscCall(DMCreateLocalVector(c->dm3, &c->xsl));
    PetscCall(DMCreateLocalVector(c->dm3, &c->xul));
  }
  PetscCall(sb_gas_get_exchange_view(c->gas, c->xs, c->xu));
  PetscCall(DMGlobalToLocal(c->dm3, c->xs, INSERT_VALUES, c->xsl));
  PetscCall(DMGlobalToLocal(c->dm3, c->xu, INSERT_VALUES, c->xul));
  if (g->gxs[1] == 0) {
    PetscScalar *S, *U;
    const PetscScalar *UY;
    PetscCall(VecGetArray(c->xsl, &S));
    PetscCall(VecGetArray(c->xul, &U));
    PetscCall(VecGetArrayRead(c->f[F_UY], &UY));
    for (PetscInt k = g->gxs[2]; k < g->gxs[2] + g->gxm[2]; k++)
      for (PetscInt i = g->gxs[0]; i < g->gxs[0] + g->gxm[0]; i++) {
        if (sb_grid_cell_type(g, i, 0, k) != SB_CELL_FLUID) continue;
        PetscInt q = sb_grid_gidx(g, i, 0, k);
        S[3 * q + 1] += 0.5;
        U[3 * q + 1] += 0.5 * UY[q];
      }
    PetscCall(VecRestoreArrayRead(c->f[F_UY], &UY));
    PetscCall(VecRestoreArray(c->xul, &U));
    PetscCall(VecRestoreArray(c->xsl, &S));
  }
  PetscFunctionReturn(0);
}

/* Step 1: gas at the parcels, frozen drag and heat coefficients.  The drag sees the
 * adjoint of the gas' face weighting (s, u~ per direction, sb_gas_get_exchange_view):
 * what the gas loses at its faces from the deposited K and f is what the parcels get;
 * the drag law's slip is taken with the cell-centred velocity. */
static PetscErrorCode sb_couple_interpolate(SbCouple c) {
  SbParticles *p = sb_dem_particles(c->dem);
  const SbCoupleParcel ax = sb_couple_parcel(c, p);
  const PetscScalar *F[F_N];
  const SbCoupleConfig *cf = &c->cfg;
  const double d = cf->d_p, cg3 = cf->cg * cf->cg * cf->cg;
  PetscFunctionBegin;
  const PetscScalar *XS, *XU;
  PetscCall(sb_couple_fetch(c, 0));
  PetscCall(sb_couple_fetch_exchange(c));
  for (int q = 0; q < F_N; q++)
    PetscCall(VecGetArrayRead(c->f[q], &F[q]));
  PetscCall(VecGetArrayRead(c->xsl, &XS));
  PetscCall(VecGetArrayRead(c->xul, &XU));
  for (int i = 0; i < p->n_owned; i++) {
    const SbKernelWeights *w = &c->w[i];
    for (int e = 0; e < 3; e++)
      ax.ug[3 * i + e] = ax.sg[3 * i + e] = ax.gp[3 * i + e] = ax.vs[3 * i + e] = 0;
    ax.beta[i] = ax.h[i] = ax.ns[i] = 0;
    if (!w->n) continue;
    /* the kernel's cells once, then every field over them (sb_couple_interp's sums, in
     * its order) */
    PetscInt id[SB_KERNEL_MAX];
    for (int q = 0; q < w->n; q++)
      id[q] = sb_grid_gidx(c->grid, w->c[q][0], w->c[q][1], w->c[q][2]);
    double v[F_N], ug[3], sg[3];
    for (int f = 0; f < F_N; f++) {
      double s = 0;
      for (int q = 0; q < w->n; q++)
        s += w->w[q] * F[f][id[q]];
      v[f] = s;
    }
    for (int e = 0; e < 3; e++) {
      double su = 0, ss = 0;
      for (int q = 0; q < w->n; q++) {
        su += w->w[q] * XU[3 * id[q] + e];
        ss += w->w[q] * XS[3 * id[q] + e];
      }
      ug[e] = su, sg[e] = ss;
    }
    double T = v[F_T], y = v[F_Y], rho = v[F_RHO], a = v[F_ALPHA];
    double slip2 = 0;
    for (int e = 0; e < 3; e++) {
      double s = v[F_UX + e] - p->v[3 * i + e];
      slip2 += s * s;
      ax.ug[3 * i + e] = ug[e];
      ax.sg[3 * i + e] = sg[e];
    }
    double mu = sb_thermo_viscosity(T, y);
    SbDragInput din = {
        .eps_g = a, .slip = sqrt(slip2), .d = d, .rho_g = rho, .mu_g = mu, .cg = cf->cg};
    ax.beta[i] = cf->drag(&din);
    if (cf->heat) {
      double k = sb_thermo_conductivity(T, y), cp = sb_thermo_cp(T, y);
      double re = sb_closure_reynolds(a, rho, din.slip, d, mu);
      double nu = sb_closure_gunn_nu(a, re, cp * mu / k);
      ax.h[i] = cg3 * M_PI * d * d * sb_closure_heat_coeff(nu, k, d);
    }
    for (int e = 0; e < 3; e++)
      ax.gp[3 * i + e] = v[F_GX + e];
  }
  PetscCall(VecRestoreArrayRead(c->xul, &XU));
  PetscCall(VecRestoreArrayRead(c->xsl, &XS));
  for (int q = 0; q < F_N; q++)
    PetscCall(VecRestoreArrayRead(c->f[q], &F[q]));
  PetscFunctionReturn(0);
}

/* Step 4: drag and heat sources at the new positions (weights of the new void fraction). */
static PetscErrorCode sb_couple_deposit(SbCouple c) {
  SbParticles *p = sb_dem_particles(c->dem);
  const SbCoupleParcel ax = sb_couple_parcel(c, p);
  SbGasSource ***Q;
  const double V = c->grid->h * c->grid->h * c->grid->h;
  const PetscScalar *UY;
  PetscFunctionBegin;
  PetscCall(VecGetArrayRead(c->f[F_UY], &UY)); /* of step 1 */
  PetscCall(sb_gas_sources_zero(c->gas));
  PetscCall(sb_gas_sources_get(c->gas, &Q));
  double drag_low = 0;
  if (c->cfg.two_way)
    for (int i = 0; i < p->n_owned; i++) {
      const SbKernelWeights *w = &c->w[i];
      double vb[3];
      for (int e = 0; e < 3; e++)
        vb[e] = ax.ns[i] > 0 ? ax.vs[3 * i + e] / ax.ns[i] : p->v[3 * i + e];
      for (int q = 0; q < w->n; q++) {
        SbGasSource *s = &Q[w->c[q][2]][w->c[q][1]][w->c[q][0]];
        double b = w->w[q] * ax.beta[i] / V, hh = w->w[q] * ax.h[i] / V;
        s->K += b;
        for (int e = 0; e < 3; e++)
          s->f[e] += b * vb[e];
        s->h_im += hh;
        s->h_ex += hh * p->temperature[i];
        if (w->c[q][1] == 0) /* the strip of sb_couple_fetch_exchange */
          drag_low += 0.5 * w->w[q] * ax.beta[i] *
                      (UY[sb_grid_gidx(c->grid, w->c[q][0], 0, w->c[q][2])] - vb[1]);
      }
    }
  PetscCall(MPIU_Allreduce(&drag_low, &c->tot.drag_low, 1, MPI_DOUBLE, MPI_SUM, c->grid->comm));
  if (c->hook) { /* the spray's sources: its own events */
    PetscCall(SB_EV_END(SB_EV_EXCHANGE));
    PetscCall(c->hook(c->hook_ctx, c, Q, c->tot.time, c->cfg.dt));
    PetscCall(SB_EV_BEGIN(SB_EV_EXCHANGE));
  }
  PetscCall(sb_gas_sources_restore(c->gas, &Q));
  PetscCall(VecRestoreArrayRead(c->f[F_UY], &UY));
  PetscFunctionReturn(0);
}

/* Step 6: particle temperatures with the new gas temperature (the heat the gas lost). */
static PetscErrorCode sb_couple_heat(SbCouple c) {
  SbParticles *p = sb_dem_particles(c->dem);
  const PetscScalar *T;
  const double dt = c->cfg.dt;
  double gain = 0;
  PetscFunctionBegin;
  PetscCall(sb_couple_fetch(c, 1));
  PetscCall(VecGetArrayRead(c->f[F_T], &T));
  const double *Hs = sb_particles_field(p, c->fld.h);
  /* the spray's films, when it runs (else no water and no solids on the parcels) */
  const double *ms = sb_particles_doubles(p, "m_solid"), *mw = sb_particles_doubles(p, "m_surface");
  for (int i = 0; i < p->n_owned; i++) {
    const double H = Hs[i];
    if (!c->w[i].n || H == 0) continue;
    double Tg = sb_couple_interp(c->grid, &c->w[i], T, 1, 0);
    double q = dt * H * (Tg - p->temperature[i]);
    p->temperature[i] += q / sb_spray_heat_capacity(p->mass[i], ms ? ms[i] : 0, mw ? mw[i] : 0,
                                                    c->cfg.cp_p, c->cfg.cp_solid, c->cfg.cp_liquid);
    gain += q;
  }
  PetscCall(VecRestoreArrayRead(c->f[F_T], &T));
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &gain, 1, MPI_DOUBLE, MPI_SUM, c->grid->comm));
  c->tot.heat_to_particles += gain;
  c->tot.heat_from_gas += gain; /* by construction; the gas' own total is in its monitor */
  PetscFunctionReturn(0);
}

PetscErrorCode sb_couple_create(SbGas gas, SbDem dem, const SbCoupleConfig *cfg, SbCouple *out) {
  SbCouple c;
  PetscFunctionBegin;
  /* the checks before anything is allocated: a refused configuration leaks nothing */
  PetscCheck(cfg->drag, PETSC_COMM_SELF, PETSC_ERR_ARG_NULL, "no drag law");
  PetscCheck(cfg->substeps >= 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "substeps %d < 1",
             cfg->substeps);
  SbCoupleFields fld;
  PetscCall(sb_events_register());
  PetscCall(sb_couple_fields_register(sb_dem_particles(dem), &fld));
  PetscCall(PetscNew(&c));
  c->fld = fld;
  c->gas = gas;
  c->dem = dem;
  c->grid = sb_gas_grid(gas);
  c->cfg = *cfg;
  for (int q = 0; q < F_N; q++)
    PetscCall(DMCreateLocalVector(c->grid->da, &c->f[q]));
  PetscCall(DMCreateGlobalVector(c->grid->da, &c->tmp));
  for (int e = 0; e < 3; e++)
    PetscCall(DMCreateGlobalVector(c->grid->da, &c->gtmp[e]));
  PetscCall(sb_couple_update_voidfrac(c));
  sb_dem_set_hook(dem, sb_couple_force_hook, c);
  *out = c;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_couple_destroy(SbCouple *pc) {
  SbCouple c = *pc;
  PetscFunctionBegin;
  if (!c) PetscFunctionReturn(0);
  sb_dem_set_hook(c->dem, NULL, NULL);
  for (int q = 0; q < F_N; q++)
    PetscCall(VecDestroy(&c->f[q]));
  PetscCall(VecDestroy(&c->tmp));
  for (int e = 0; e < 3; e++)
    PetscCall(VecDestroy(&c->gtmp[e]));
  PetscCall(VecDestroy(&c->xs));
  PetscCall(VecDestroy(&c->xu));
  PetscCall(VecDestroy(&c->xsl));
  PetscCall(VecDestroy(&c->xul));
  PetscCall(DMDestroy(&c->dm3));
  PetscCall(PetscFree2(c->vol, c->w));
  PetscCall(PetscFree(c));
  *pc = NULL;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_couple_step(SbCouple c) {
  PetscFunctionBegin;
  double t0 = MPI_Wtime();
  PetscCall(SB_EV_BEGIN(SB_EV_EXCHANGE));
  PetscCall(sb_couple_interpolate(c));
  PetscCall(SB_EV_END(SB_EV_EXCHANGE));
  double t1 = MPI_Wtime();
  c->hook_time = 0;
  for (int d = 0; d < 3; d++)
    c->impulse[d] = 0;
  PetscCall(sb_dem_run(c->dem, c->cfg.substeps));
  double imp[3];
  PetscCall(MPIU_Allreduce(c->impulse, imp, 3, MPI_DOUBLE, MPI_SUM, c->grid->comm));
  for (int d = 0; d < 3; d++)
    c->tot.impulse_particles[d] += imp[d];
  double t2 = MPI_Wtime();
  PetscCall(sb_couple_update_voidfrac(c));
  PetscCall(SB_EV_BEGIN(SB_EV_EXCHANGE));
  PetscCall(sb_couple_deposit(c));
  PetscCall(SB_EV_END(SB_EV_EXCHANGE));
  double t3 = MPI_Wtime();
  PetscCall(sb_gas_step(c->gas, c->cfg.dt));
  double t4 = MPI_Wtime();
  PetscCall(SB_EV_BEGIN(SB_EV_EXCHANGE));
  if (c->cfg.heat) PetscCall(sb_couple_heat(c));
  PetscCall(SB_EV_END(SB_EV_EXCHANGE));
  double t5 = MPI_Wtime();
  c->tot.t_dem += (t2 - t1) - c->hook_time;
  c->tot.t_couple += (t1 - t0) + c->hook_time + (t3 - t2) + (t5 - t4);
  c->tot.t_gas += t4 - t3;
  c->tot.time += c->cfg.dt;
  c->tot.steps++;
  if (c->tot.steps == 1) {
    PetscCall(sb_gas_monitor(c->gas, &c->g0));
    c->heat0 = c->tot.heat_to_particles;
    c->other0 = c->tot.energy_other;
  }
  PetscFunctionReturn(0);
}

void sb_couple_set_source_hook(SbCouple c, SbCoupleSourceHook hook, void *ctx) {
  c->hook = hook;
  c->hook_ctx = ctx;
}

void sb_couple_note_source_energy(SbCouple c, double J) {
  c->tot.energy_other += J;
}
double sb_couple_other_reference(SbCouple c) {
  return c->other0;
}

void sb_couple_totals(SbCouple c, SbCoupleTotals *t) {
  *t = c->tot;
}
const SbCoupleConfig *sb_couple_config(SbCouple c) {
  return &c->cfg;
}
const SbKernelWeights *sb_couple_weights(SbCouple c, int i) {
  return &c->w[i];
}
SbGas sb_couple_gas(SbCouple c) {
  return c->gas;
}
SbDem sb_couple_dem(SbCouple c) {
  return c->dem;
}
const SbGasMonitor *sb_couple_gas_reference(SbCouple c) {
  return &c->g0;
}
double sb_couple_heat_reference(SbCouple c) {
  return c->heat0;
}

#define SB_COUPLE_CK_N 18

PetscErrorCode sb_couple_checkpoint_write(SbCouple c, SbCheckpoint ck) {
  const SbCoupleTotals *t = &c->tot;
  double g0[SB_GAS_MONITOR_N];
  PetscFunctionBegin;
  double v[SB_COUPLE_CK_N] = {t->time,
                              (double)t->steps,
                              t->heat_to_particles,
                              t->heat_from_gas,
                              t->impulse_particles[0],
                              t->impulse_particles[1],
                              t->impulse_particles[2],
                              0, /* wall clock (t_dem, t_couple, t_gas): the process' own */
                              0,
                              0,
                              (double)t->uncoupled,
                              t->drag_low,
                              t->alpha_min_seen,
                              c->heat0,
                              c->cfg.dt,
                              (double)c->cfg.substeps,
                              t->energy_other,
                              c->other0};
  PetscCall(sb_checkpoint_write_doubles(ck, "couple/totals", SB_COUPLE_CK_N, v));
  SbGasMonitor m0 = c->g0;
  m0.wall_step = m0.wall_pressure = 0;
  sb_gas_monitor_pack(&m0, g0);
  PetscCall(sb_checkpoint_write_doubles(ck, "couple/gas_reference", SB_GAS_MONITOR_N, g0));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_couple_checkpoint_read(SbCouple c, SbCheckpoint ck) {
  SbCoupleTotals *t = &c->tot;
  double v[SB_COUPLE_CK_N], g0[SB_GAS_MONITOR_N];
  PetscFunctionBegin;
  PetscCall(sb_checkpoint_read_doubles(ck, "couple/totals", SB_COUPLE_CK_N, v));
  SB_USER_CHECK(v[14] == c->cfg.dt && v[15] == (double)c->cfg.substeps,
                "checkpoint %s: gas.timestep %g s with %g DEM sub-steps, the case has %g s and "
                "%d; restart with the run's own case",
                sb_checkpoint_path(ck), v[14], v[15], c->cfg.dt, c->cfg.substeps);
  PetscCall(sb_checkpoint_read_doubles(ck, "couple/gas_reference", SB_GAS_MONITOR_N, g0));
  t->time = v[0];
  t->steps = (long long)v[1];
  t->heat_to_particles = v[2];
  t->heat_from_gas = v[3];
  for (int d = 0; d < 3; d++)
    t->impulse_particles[d] = v[4 + d];
  t->uncoupled = (int)v[10];
  t->drag_low = v[11];
  t->alpha_min_seen = v[12];
  c->heat0 = v[13];
  t->energy_other = v[16];
  c->other0 = v[17];
  sb_gas_monitor_unpack(g0, &c->g0);
  int uncoupled = t->uncoupled;
  double amin = t->alpha_min_seen;
  PetscCall(sb_couple_update_voidfrac(c));
  t->uncoupled = uncoupled; /* the same numbers; keep the stored ones exactly */
  t->alpha_min_seen = amin;
  PetscFunctionReturn(0);
}
