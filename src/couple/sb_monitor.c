#include "couple/sb_monitor.h"
#include "core/sb_geom.h"
#include <math.h>

/* Area-mean p of rows 0 and 1 over the gas cells of row 0. */
static PetscErrorCode sb_distributor_pressure(SbGas gas, double *p0, double *prow, double *arow) {
  SbGrid g = sb_gas_grid(gas);
  Vec P, Pl;
  const PetscScalar ***A;
  double loc[4] = {0, 0, 0, 0}, all[4];
  const PetscScalar ***Al;
  PetscFunctionBegin;
  PetscCall(DMGetGlobalVector(g->da, &P));
  PetscCall(DMGetLocalVector(g->da, &Pl));
  PetscCall(sb_gas_get_field(gas, SB_GAS_FIELD_P, P));
  PetscCall(DMGlobalToLocal(g->da, P, INSERT_VALUES, Pl));
  PetscCall(DMDAVecGetArrayRead(g->da, Pl, &A));
  PetscCall(DMDAVecGetArrayRead(g->da, sb_gas_alpha(gas), &Al));
  if (g->xs[1] == 0)
    for (PetscInt k = g->xs[2]; k < g->xs[2] + g->xm[2]; k++)
      for (PetscInt i = g->xs[0]; i < g->xs[0] + g->xm[0]; i++) {
        if (sb_grid_cell_type(g, i, 0, k) != SB_CELL_FLUID) continue;
        double p = A[k][0][i];
        if (sb_grid_cell_type(g, i, 1, k) == SB_CELL_FLUID) p = 1.5 * A[k][0][i] - 0.5 * A[k][1][i];
        loc[0] += p;
        loc[1] += 1;
        loc[2] += A[k][0][i];
        loc[3] += Al[k][0][i];
      }
  PetscCall(DMDAVecRestoreArrayRead(g->da, sb_gas_alpha(gas), &Al));
  PetscCall(DMDAVecRestoreArrayRead(g->da, Pl, &A));
  PetscCall(DMRestoreLocalVector(g->da, &Pl));
  PetscCall(DMRestoreGlobalVector(g->da, &P));
  PetscCall(MPIU_Allreduce(loc, all, 4, MPI_DOUBLE, MPI_SUM, g->comm));
  *p0 = all[1] > 0 ? all[0] / all[1] : 0;
  *prow = all[1] > 0 ? all[2] / all[1] : 0;
  *arow = all[1] > 0 ? all[3] / all[1] : 1;
  PetscFunctionReturn(0);
}

/* Sum over the parcels of m g (1 - rho_g/rho_p) / (gas area of the row holding the centre),
 * grav = |g| (along -y). */
static PetscErrorCode sb_weight_over_area(SbGrid g, const SbParticles *p, double gas_mass,
                                          double grav, double *out) {
  PetscInt ny = g->n[1];
  double *area, vol = 0, loc, all;
  PetscFunctionBegin;
  PetscCall(PetscCalloc1(ny, &area));
  for (PetscInt k = g->xs[2]; k < g->xs[2] + g->xm[2]; k++)
    for (PetscInt j = g->xs[1]; j < g->xs[1] + g->xm[1]; j++)
      for (PetscInt i = g->xs[0]; i < g->xs[0] + g->xm[0]; i++)
        if (sb_grid_cell_type(g, i, j, k) == SB_CELL_FLUID) area[j] += g->h * g->h;
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, area, (PetscMPIInt)ny, MPI_DOUBLE, MPI_SUM, g->comm));
  for (int i = 0; i < p->n_owned; i++)
    vol += sb_sphere_volume(p->radius[i]);
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &vol, 1, MPI_DOUBLE, MPI_SUM, g->comm));
  double rho_g = gas_mass / fmax((double)g->n_fluid * g->h * g->h * g->h - vol, 1e-30);
  loc = 0;
  for (int i = 0; i < p->n_owned; i++) {
    PetscInt j = (PetscInt)floor((p->x[3 * i + 1] - g->origin[1]) / g->h);
    j = PetscMin(PetscMax(j, 0), ny - 1);
    while (j > 0 && area[j] == 0)
      j--;
    double rho_p = p->mass[i] / sb_sphere_volume(p->radius[i]);
    if (area[j] > 0) loc += p->mass[i] * grav * (1 - rho_g / rho_p) / area[j];
  }
  PetscCall(MPIU_Allreduce(&loc, &all, 1, MPI_DOUBLE, MPI_SUM, g->comm));
  *out = all;
  PetscCall(PetscFree(area));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_couple_monitor(SbCouple c, SbCoupleMonitor *m) {
  SbGas gas = sb_couple_gas(c);
  SbParticles *p = sb_dem_particles(sb_couple_dem(c));
  SbGasMonitor gm;
  SbCoupleTotals tot;
  PetscFunctionBegin;
  /* |g| of the case (dem.gravity, along -y): the DEM's and the gas' gravity are both set
   * from it */
  const double *gv = sb_dem_params(sb_couple_dem(c))->gravity;
  const double grav = sqrt(gv[0] * gv[0] + gv[1] * gv[1] + gv[2] * gv[2]);
  PetscCall(sb_gas_monitor(gas, &gm));
  sb_couple_totals(c, &tot);
  double alpha0 = 1, pex = 0;
  PetscCall(sb_distributor_pressure(gas, &pex, &m->p_row0, &alpha0));
  double A = sb_grid_inlet_area(sb_gas_grid(gas));
  m->dp_bed = m->p_row0 + (A > 0 ? tot.drag_low / (A * alpha0) : 0);
  m->dp_extrapolated = pex;
  m->dp_gas = A > 0 ? gm.mass * grav / A : 0;
  PetscCall(sb_weight_over_area(sb_gas_grid(gas), p, gm.mass, grav, &m->dp_weight));
  double loc[3] = {0, 0, 0}, all[3], tmin = INFINITY, tmax = -INFINITY;
  for (int i = 0; i < p->n_owned; i++) {
    loc[0] += p->mass[i];
    loc[1] += p->mass[i] * p->temperature[i];
    loc[2] += p->x[3 * i + 1];
    tmin = fmin(tmin, p->temperature[i]);
    tmax = fmax(tmax, p->temperature[i]);
  }
  long long n = p->n_owned, nall;
  PetscCall(MPIU_Allreduce(loc, all, 3, MPI_DOUBLE, MPI_SUM, sb_gas_grid(gas)->comm));
  PetscCall(MPIU_Allreduce(&n, &nall, 1, MPI_LONG_LONG, MPI_SUM, sb_gas_grid(gas)->comm));
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &tmin, 1, MPI_DOUBLE, MPI_MIN, sb_gas_grid(gas)->comm));
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, &tmax, 1, MPI_DOUBLE, MPI_MAX, sb_gas_grid(gas)->comm));
  m->t = tot.time;
  m->bed_height = nall ? 2 * all[2] / nall : 0;
  m->T_p = all[0] > 0 ? all[1] / all[0] : 0;
  m->T_p_min = nall ? tmin : 0;
  m->T_p_max = nall ? tmax : 0;
  m->T_out = gm.T_out;
  m->alpha_min = tot.alpha_min_seen;
  m->heat = tot.heat_to_particles;
  m->energy_error = m->energy_scale = m->energy_residual = 0;
  if (tot.steps >= 1) {
    const SbGasMonitor *g0 = sb_couple_gas_reference(c);
    double lost = (gm.energy_in - g0->energy_in) - (gm.energy_out - g0->energy_out) -
                  (gm.energy - g0->energy) + (tot.energy_other - sb_couple_other_reference(c));
    double gain = tot.heat_to_particles - sb_couple_heat_reference(c);
    /* relative to the particles' gain where it means something; a bed at the inlet
     * temperature (isothermal) exchanges round-off, and the ratio would be noise over
     * noise: then relative to the enthalpy the gas carried through (inlet and outlet,
     * J), and where that is 0 too (isothermal at the enthalpy's reference 298.15 K) in
     * J (docs/coupling.md, "Monitors") */
    double through = fabs(gm.energy_in - g0->energy_in) + fabs(gm.energy_out - g0->energy_out);
    double scale = fabs(gain) > SB_MONITOR_GAIN_MIN * through ? fabs(gain) : through;
    m->energy_error = (lost - gain) / (scale > 0 ? scale : 1.0);
    m->energy_scale = scale;
    m->energy_residual = lost - gain;
  }
  m->cfl = gm.cfl;
  m->ksp_its = (int)gm.ksp_its;
  m->uncoupled = tot.uncoupled;
  PetscFunctionReturn(0);
}

void sb_couple_monitor_header(FILE *f, const char *end) {
  fprintf(f,
          "t [s],dp_bed [Pa],dp_gas [Pa],bed_height [m],T_p [K],T_p_min [K],T_p_max [K],T_out [K],"
          "alpha_min [-],heat_to_particles [J],energy_error [-],cfl [-],ksp_its [-],uncoupled [-],"
          "dp_weight [Pa]%s",
          end);
}

void sb_couple_monitor_row(FILE *f, const SbCoupleMonitor *m, const char *end) {
  fprintf(f, "%.6g,%.6g,%.6g,%.6g,%.6f,%.6f,%.6f,%.6f,%.5f,%.8e,%.3e,%.4f,%d,%d,%.6g%s", m->t,
          m->dp_bed, m->dp_gas, m->bed_height, m->T_p, m->T_p_min, m->T_p_max, m->T_out,
          m->alpha_min, m->heat, m->energy_error, m->cfl, m->ksp_its, m->uncoupled, m->dp_weight,
          end);
}
