#include "couple/sb_average.h"
#include "core/sb_geom.h"
#include "core/sb_log.h"
#include "io/sb_snapshot_gas.h"
#include <math.h>

enum { SB_AVG_EPS, SB_AVG_EPSV }; /* extra components: eps_s, then eps_s v (3) */

struct SbAverage_ {
  SbCouple cpl;
  SbGas gas;
  SbGrid grid;
  long long n_from;
  double dt;
  DM dm4, dm3;
  Vec x;           /* dof 4: this step's eps_s, eps_s v */
  Vec sc[6], u, w; /* output: scalars, gas velocity, particle velocity (dof 3) */
  SbGasSnapshot out;
  int typed;
};

PetscErrorCode sb_average_create(SbCouple c, const char *dir, double t_from, long long n0,
                                 SbAverage *pa) {
  SbAverage a;
  PetscFunctionBegin;
  PetscCall(PetscNew(&a));
  a->cpl = c;
  a->gas = sb_couple_gas(c);
  a->grid = sb_gas_grid(a->gas);
  a->dt = sb_couple_config(c)->dt;
  a->n_from = llround(t_from / a->dt);
  if (a->n_from < 0) a->n_from = 0;
  PetscCall(sb_grid_create_dm(a->grid, SB_GAS_AVG_EXTRA, DMDA_STENCIL_BOX, &a->dm4));
  PetscCall(sb_grid_create_dm(a->grid, 3, DMDA_STENCIL_BOX, &a->dm3));
  PetscCall(DMCreateGlobalVector(a->dm4, &a->x));
  for (int k = 0; k < 6; k++)
    PetscCall(DMCreateGlobalVector(a->grid->da, &a->sc[k]));
  PetscCall(DMCreateGlobalVector(a->dm3, &a->u));
  PetscCall(DMCreateGlobalVector(a->dm3, &a->w));
  PetscCall(sb_snapshot_gas_create_single(a->grid->comm, dir, "average", a->grid->n,
                                          a->grid->origin, a->grid->h, &a->out));
  /* a fresh run averaging from the start opens the window before its first step */
  if (n0 == 0 && a->n_from == 0 && !sb_gas_averaging(a->gas))
    PetscCall(sb_gas_average_start(a->gas));
  /* a restart whose case moves the start (another time.end with the default) continues
   * the window the checkpoint had begun: the sums cannot drop steps */
  long long begun = n0 - llround(sb_gas_average_time(a->gas) / a->dt);
  if (n0 > 0 && sb_gas_averaging(a->gas) && begun != a->n_from)
    sb_warn("time averages: the checkpoint's window began at %g s, the case's time.average_from "
            "is %g s: average.h5 continues the window from %g s (set time.average_from to keep "
            "it across restarts)",
            (double)begun * a->dt, (double)a->n_from * a->dt, (double)begun * a->dt);
  *pa = a;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_average_destroy(SbAverage *pa) {
  SbAverage a = *pa;
  PetscFunctionBegin;
  if (!a) PetscFunctionReturn(0);
  PetscCall(VecDestroy(&a->x));
  for (int k = 0; k < 6; k++)
    PetscCall(VecDestroy(&a->sc[k]));
  PetscCall(VecDestroy(&a->u));
  PetscCall(VecDestroy(&a->w));
  PetscCall(DMDestroy(&a->dm4));
  PetscCall(DMDestroy(&a->dm3));
  PetscCall(sb_snapshot_gas_destroy(&a->out));
  PetscCall(PetscFree(a));
  *pa = NULL;
  PetscFunctionReturn(0);
}

/* eps_s and eps_s v of the current parcels with their kernel weights into a->x. */
static PetscErrorCode sb_average_particles(SbAverage a) {
  SbGrid g = a->grid;
  const SbParticles *p = sb_dem_particles(sb_couple_dem(a->cpl));
  const double Vc = g->h * g->h * g->h;
  Vec xl;
  PetscScalar *L;
  PetscFunctionBegin;
  PetscCall(DMGetLocalVector(a->dm4, &xl));
  PetscCall(VecSet(xl, 0));
  PetscCall(VecGetArray(xl, &L));
  for (int i = 0; i < p->n_owned; i++) {
    const SbKernelWeights *w = sb_couple_weights(a->cpl, i);
    const double V = sb_sphere_volume(p->radius[i]) / Vc;
    for (int q = 0; q < w->n; q++) {
      PetscScalar *c = &L[SB_GAS_AVG_EXTRA * sb_grid_gidx(g, w->c[q][0], w->c[q][1], w->c[q][2])];
      c[SB_AVG_EPS] += w->w[q] * V;
      for (int d = 0; d < 3; d++)
        c[SB_AVG_EPSV + d] += w->w[q] * V * p->v[3 * i + d];
    }
  }
  PetscCall(VecRestoreArray(xl, &L));
  PetscCall(VecSet(a->x, 0));
  PetscCall(DMLocalToGlobal(a->dm4, xl, ADD_VALUES, a->x));
  PetscCall(DMRestoreLocalVector(a->dm4, &xl));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_average_after_step(SbAverage a, long long n) {
  PetscFunctionBegin;
  if (n == a->n_from && !sb_gas_averaging(a->gas)) {
    PetscCall(sb_gas_average_start(a->gas));
    PetscFunctionReturn(0);
  }
  if (!sb_gas_averaging(a->gas)) PetscFunctionReturn(0);
  PetscCall(sb_average_particles(a));
  PetscCall(sb_gas_average_add_extra(a->gas, a->x));
  PetscFunctionReturn(0);
}

static const struct {
  SbGasField f;
  const char *name, *units, *desc;
} sb_average_gas[6] = {
    {SB_GAS_FIELD_ALPHA, "void_fraction", "1", "time average of the gas volume fraction alpha_g"},
    {SB_GAS_FIELD_T, "temperature", "K", "time average of the gas temperature"},
    {SB_GAS_FIELD_Y, "vapour_mass_fraction", "kg/kg",
     "time average of the water vapour mass per mass of humid gas"},
    {SB_GAS_FIELD_P, "pressure_rel_outlet", "Pa",
     "time average of the gas pressure minus the outlet pressure"},
    {SB_GAS_FIELD_RHO, "density", "kg/m3", "time average of the gas density"},
    {SB_GAS_NFIELDS, "solid_fraction", "1",
     "time average of the particles' volume fraction (the void fraction's kernel, unclipped)"}};

PetscErrorCode sb_average_write(SbAverage a, double t) {
  SbSnapshotField f[8];
  PetscFunctionBegin;
  double T = sb_gas_average_time(a->gas);
  if (!sb_gas_averaging(a->gas) || !(T > 0)) PetscFunctionReturn(0);
  if (!a->typed) {
    PetscCall(sb_gas_get_field(a->gas, SB_GAS_FIELD_FLAG, a->sc[0]));
    PetscCall(sb_snapshot_gas_set_cells(a->out, a->sc[0]));
    a->typed = 1;
  }
  for (int k = 0; k < 6; k++) {
    if (sb_average_gas[k].f == SB_GAS_NFIELDS)
      PetscCall(sb_gas_get_average_extra(a->gas, SB_AVG_EPS, a->sc[k]));
    else
      PetscCall(sb_gas_get_average(a->gas, sb_average_gas[k].f, a->sc[k]));
    f[k] = (SbSnapshotField){.name = sb_average_gas[k].name,
                             .v = a->sc[k],
                             .ncomp = 1,
                             .units = sb_average_gas[k].units,
                             .description = sb_average_gas[k].desc};
  }
  /* the gas velocity, component by component; the particles' as <eps_s v> / <eps_s> */
  Vec c;
  PetscCall(DMGetGlobalVector(a->grid->da, &c));
  for (int d = 0; d < 3; d++) {
    PetscCall(sb_gas_get_average(a->gas, (SbGasField)(SB_GAS_FIELD_UX + d), c));
    PetscCall(VecStrideScatter(c, d, a->u, INSERT_VALUES));
    PetscCall(sb_gas_get_average_extra(a->gas, SB_AVG_EPSV + d, c));
    PetscCall(VecStrideScatter(c, d, a->w, INSERT_VALUES));
  }
  PetscCall(DMRestoreGlobalVector(a->grid->da, &c));
  const PetscScalar *eps;
  PetscScalar *w;
  PetscInt n;
  PetscCall(VecGetLocalSize(a->sc[5], &n));
  PetscCall(VecGetArrayRead(a->sc[5], &eps));
  PetscCall(VecGetArray(a->w, &w));
  for (PetscInt q = 0; q < n; q++)
    for (int d = 0; d < 3; d++)
      w[3 * q + d] = eps[q] > 0 ? w[3 * q + d] / eps[q] : NAN;
  PetscCall(VecRestoreArray(a->w, &w));
  PetscCall(VecRestoreArrayRead(a->sc[5], &eps));
  f[6] = (SbSnapshotField){.name = "velocity",
                           .v = a->u,
                           .ncomp = 3,
                           .units = "m/s",
                           .description =
                               "time average of the interstitial gas velocity at the cell centre"};
  f[7] = (SbSnapshotField){.name = "particle_velocity",
                           .v = a->w,
                           .ncomp = 3,
                           .units = "m/s",
                           .description = "solid-volume-weighted mean particle velocity: "
                                          "<eps_s v_p> / <eps_s>; NaN where no parcel came"};
  /* the window's start from the sums' own length (a restart that changed the case's
   * time.end, and with it the default start, continues the window it had begun) */
  sb_snapshot_gas_set_window(a->out, (double)llround((t - T) / a->dt) * a->dt, t);
  PetscCall(sb_snapshot_gas_write(a->out, t, 8, f, NULL));
  PetscFunctionReturn(0);
}
