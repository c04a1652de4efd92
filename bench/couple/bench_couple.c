/* Coupling drivers run on purpose (not tests):
 *   bench_couple curve [-drag NAME] [-cg N] [-ax M] [-height M] [-bed M] [-t_point S] [-t_avg S]
 *                      [-dt_dem S] [-h M] [-trace_from S] [-seed N]
 *       the defluidisation curve of the paper's particles (650 um, 1400 kg/m3) in dry N2 at
 *       85 degC in a square duct of side ax with cells of h (7.8 mm; Table 4 contacts,
 *       dt 5e-4 / 1e-4 s): the bed of
 *       `bed` m settled height-equivalent is fluidised at 2 u_mf (Wen-Yu), then the gas
 *       velocity steps down; per point the time means over the last t_avg of t_point of
 *       the distributor pressure (less the gas column) and of the fluid force on the
 *       parcels, both less the parcels' momentum change over the window (Pa).  Per point
 *       also the bed's measured voidage and what the drag law predicts from it (sharper
 *       references for u_mf than Wen-Yu's correlation):
 *         eps_bulk   1 - N V_p / (A L), L = 2 <y> (the bed height column);
 *         eps_core   the time-mean gas fraction of the rows wholly inside the bed (row 1
 *                    up to the rows below L - h/2: no floor row, no surface row), all
 *                    columns; eps_inner, eps_wall: the same rows, cells that touch no side
 *                    wall and cells that do;
 *         umf_law, umf_ergun  u_mf of a uniform bed at eps_core by the drag law and by
 *                    Ergun: dp/L(eps, U) = (1 - eps)(rho_p - rho_g) g, with the model-A
 *                    form dp/L = (1 - eps) beta(eps, U/eps) U / (V eps^2);
 *         dp_rows    the drag law's fixed-bed dp at this U over the time-mean row
 *                    voidages, sum_j h dp/L(eps_j, U) (the grid's own fixed-bed
 *                    prediction, floor and surface rows included).
 *         floor, side_walls  the time-mean upward force of the floor and of the side
 *                    walls on the parcels per area over the window (contacts);
 *         unbalanced fluid_force + floor + side_walls - M g / A: the parcels' momentum
 *                    balance (fluid_force is less their momentum change; the fluid force
 *                    carries the buoyancy), zero but for the half steps at the window ends.
 *       -seed N: the insertion's random seed (7).  -trace_from S: from simulated time S
 *       on, one line per coupled step on stderr (Courant number, the fastest parcel, the
 *       lowest parcel), for diagnosing a blow-up.
 *       CSV on stdout, used by scripts/validate-couple.sh.  Under mpirun the parcels are
 *       decomposed with the gas grid, as in a coupled run.
 *   bench_couple cells CASE
 *       gas cells and parcels of a case (for extrapolating timings by counts).
 * Timings of whole runs come from `spraybed run` (timings.json): bench/couple/run.sh. */
#include "closure/sb_closure.h"
#include "core/sb_case.h"
#include "couple/sb_setup.h"
#include "couple/sb_exchange.h"
#include "couple/sb_monitor.h"
#include "dem/sb_dem_mpi.h"
#include "thermo/sb_thermo.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

#define T85 358.15

/* Sum over the ranks' parcels of m v_y. */
static double momentum_y(SbDem dem) {
  SbParticles *p = sb_dem_particles(dem);
  double s = 0;
  for (int i = 0; i < p->n_owned; i++)
    s += p->mass[i] * p->v[3 * i + 1];
  MPI_Allreduce(MPI_IN_PLACE, &s, 1, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
  return s;
}

/* One line per coupled step from -trace_from on (diagnosing a blow-up): time, the gas'
 * outflow Courant number, the fastest parcel (speed, id, position, velocity, its rank) and
 * the lowest parcel height, all over the ranks. */
static PetscErrorCode trace(SbDem dem, SbGas gas, double t) {
  SbParticles *p = sb_dem_particles(dem);
  int rank;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  struct {
    double v;
    int r;
  } loc = {-1, rank}, glob;
  int imax = -1;
  double ymin = 1e300, cfl = sb_gas_last_cfl(gas);
  for (int i = 0; i < p->n_owned; i++) {
    const double *v = p->v + 3 * i;
    double s = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (s > loc.v) loc.v = s, imax = i;
    if (p->x[3 * i + 1] < ymin) ymin = p->x[3 * i + 1];
  }
  PetscCallMPI(MPI_Allreduce(&loc, &glob, 1, MPI_DOUBLE_INT, MPI_MAXLOC, PETSC_COMM_WORLD));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &ymin, 1, MPI_DOUBLE, MPI_MIN, PETSC_COMM_WORLD));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &cfl, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD));
  double b[7] = {0};
  if (rank == glob.r && imax >= 0) {
    b[0] = (double)p->id[imax];
    for (int d = 0; d < 3; d++)
      b[1 + d] = p->x[3 * imax + d], b[4 + d] = p->v[3 * imax + d];
  }
  PetscCallMPI(MPI_Bcast(b, 7, MPI_DOUBLE, glob.r, PETSC_COMM_WORLD));
  PetscCall(PetscFPrintf(PETSC_COMM_WORLD, stderr,
                         "trace t %.4f cfl %.3f vmax %.4g id %.0f x %.5f %.5f %.5f v %.4g %.4g "
                         "%.4g rank %d ymin %.5f\n",
                         t, cfl, glob.v, b[0], b[1], b[2], b[3], b[4], b[5], b[6], glob.r, ymin));
  PetscFunctionReturn(0);
}

/* The upward impulse of the floor (wall 2 of the box, its y- face) and of the four side
 * walls on the parcels, summed over the ranks (N s). */
static PetscErrorCode wall_impulse_y(SbDem dem, double J[2]) {
  PetscFunctionBegin;
  J[0] = J[1] = 0;
  for (int w = 0; w < sb_dem_n_walls(dem); w++) {
    double j[3];
    sb_dem_wall_impulse(dem, w, j);
    if (w == 2)
      J[0] += j[1];
    else
      J[1] += j[1];
  }
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, J, 2, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD));
  PetscFunctionReturn(0);
}

/* Model-A pressure gradient of a uniform fixed bed: (1 - eps) beta U / (V eps^2), Pa/m. */
static double law_dpdy(SbDragLaw law, double eps, double U, double d, double rho, double mu) {
  SbDragInput in = {.eps_g = eps, .slip = U / eps, .d = d, .rho_g = rho, .mu_g = mu, .cg = 1};
  return (1 - eps) * law(&in) * U / (M_PI / 6 * d * d * d * eps * eps);
}

/* u_mf of a uniform bed at eps: law_dpdy = (1 - eps)(rho_p - rho) g, by bisection. */
static double law_umf(SbDragLaw law, double eps, double d, double rho_p, double rho, double mu) {
  double lo = 0, hi = 10, W = (1 - eps) * (rho_p - rho) * 9.81;
  for (int it = 0; it < 100; it++) {
    double U = 0.5 * (lo + hi);
    if (law_dpdy(law, eps, U, d, rho, mu) > W)
      hi = U;
    else
      lo = U;
  }
  return 0.5 * (lo + hi);
}

/* Ergun (1952) for spheres in the model-A form of sb_closure_drag_gidaspow (eps <= 0.8). */
static double ergun_beta(const SbDragInput *in) {
  double e = in->eps_g, d = in->d;
  return M_PI / 6 * d * d * d *
         (150 * (1 - e) * in->mu_g / (e * d * d) + 1.75 * in->rho_g * fabs(in->slip) / d);
}

#define MAXROWS 256

/* Add the area-mean gas fraction of every gas row to rows[], and the sums over the cells
 * touching a side wall and over the others to wall[] and inner[] (counts in nw[], ni[]);
 * over the cells of every rank. */
static PetscErrorCode row_alpha(SbGas gas, double *rows, double *wall, double *inner, int *nw,
                                int *ni) {
  SbGrid g = sb_gas_grid(gas);
  const PetscScalar ***A;
  double lw[MAXROWS] = {0}, li[MAXROWS] = {0}, ls[MAXROWS] = {0};
  int lnw[MAXROWS] = {0}, lni[MAXROWS] = {0}, ln[MAXROWS] = {0};
  PetscFunctionBegin;
  PetscCall(DMDAVecGetArrayRead(g->da, sb_gas_alpha(gas), &A));
  for (PetscInt j = g->xs[1]; j < g->xs[1] + g->xm[1] && j < g->ny_fluid && j < MAXROWS; j++) {
    for (PetscInt k = g->xs[2]; k < g->xs[2] + g->xm[2]; k++)
      for (PetscInt i = g->xs[0]; i < g->xs[0] + g->xm[0]; i++) {
        if (sb_grid_cell_type(g, i, j, k) != SB_CELL_FLUID) continue;
        int at_wall = 0;
        for (int q = 0; q < 4; q++) {
          PetscInt a = i + (q == 0) - (q == 1), b = k + (q == 2) - (q == 3);
          at_wall |= a < 0 || b < 0 || a >= g->n[0] || b >= g->n[2] ||
                     sb_grid_cell_type(g, a, j, b) != SB_CELL_FLUID;
        }
        ls[j] += A[k][j][i], ln[j]++;
        if (at_wall)
          lw[j] += A[k][j][i], lnw[j]++;
        else
          li[j] += A[k][j][i], lni[j]++;
      }
  }
  PetscCall(DMDAVecRestoreArrayRead(g->da, sb_gas_alpha(gas), &A));
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, ls, MAXROWS, MPI_DOUBLE, MPI_SUM, g->comm));
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, lw, MAXROWS, MPI_DOUBLE, MPI_SUM, g->comm));
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, li, MAXROWS, MPI_DOUBLE, MPI_SUM, g->comm));
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, ln, MAXROWS, MPI_INT, MPI_SUM, g->comm));
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, lnw, MAXROWS, MPI_INT, MPI_SUM, g->comm));
  PetscCall(MPIU_Allreduce(MPI_IN_PLACE, lni, MAXROWS, MPI_INT, MPI_SUM, g->comm));
  for (PetscInt j = 0; j < g->ny_fluid && j < MAXROWS; j++) {
    rows[j] += ln[j] ? ls[j] / ln[j] : 1;
    wall[j] += lw[j], nw[j] += lnw[j];
    inner[j] += li[j], ni[j] += lni[j];
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode curve(void) {
  char drag[32] = "beetstra";
  PetscInt cg = 4;
  double ax = 0.0546, H = 0.2, bed = 0.03, t_point = 0.25, t_avg = 0.15, h = 0.0078, dt_dem = 1e-4,
         trace_from = -1;
  PetscInt seed = 7;
  const double dp = 650e-6, rho_p = 1400;
  PetscFunctionBegin;
  PetscCall(PetscOptionsGetString(NULL, NULL, "-drag", drag, sizeof drag, NULL));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-cg", &cg, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-ax", &ax, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-height", &H, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-bed", &bed, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-t_point", &t_point, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-t_avg", &t_avg, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-dt_dem", &dt_dem, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-h", &h, NULL));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-trace_from", &trace_from, NULL));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-seed", &seed, NULL));
  double rho = sb_thermo_density(T85, 101325, 0), mu = sb_thermo_viscosity(T85, 0);
  double umf = sb_closure_umf_wenyu(dp, rho_p, rho, mu), A = ax * ax, dpar = cg * dp;
  long long N = llround(bed * A * 0.6 / (M_PI / 6 * dpar * dpar * dpar));
  SbApparatus app;
  memset(&app, 0, sizeof app);
  app.shape = SB_SHAPE_BOX;
  app.base_length = app.top_length = app.base_width = app.top_width = ax;
  app.taper_height = app.height = H;
  SbGasConfig gc;
  memset(&gc, 0, sizeof gc);
  gc.pressure = 101325;
  gc.gravity[1] = -9.81;
  gc.inlet_T = gc.initial_T = T85;
  gc.alpha_min = 0.3;
  gc.sc_t = gc.pr_t = 0.7;
  gc.mass_flow = rho * 2 * umf * A;
  SbDemOptions o;
  memset(&o, 0, sizeof o);
  o.timestep = dt_dem;
  o.skin = 1e-3;
  o.gravity = 9.81;
  o.pp = (SbMaterial){1e6, 0.22, 0.051, 0.3, 0.083};
  o.pw = (SbMaterial){2e6, 0.22, 0.051, 0.3, 0.028};
  SbDemParams par = sb_dem_params_from_options(&o);
  SbGrid grid;
  SbGas gas;
  SbDem dem;
  SbCouple cpl;
  PetscCall(sb_grid_create(PETSC_COMM_WORLD, &app, h, &grid));
  PetscCall(sb_grid_finalize(grid));
  PetscCall(sb_gas_create(grid, &gc, &gas));
  PetscCall(sb_dem_create(&par, &dem));
  SbWall w[6];
  double lo[3] = {-ax / 2, 0, -ax / 2}, hi[3] = {ax / 2, H, ax / 2};
  int nw = sb_dem_wall_box(lo, hi, w);
  for (int q = 0; q < nw; q++)
    PetscCall(sb_dem_add_wall(dem, &w[q]));
  SbDemInsert ins = {
      .n = N, .radius = dpar / 2, .density = rho_p, .gap = 0.05, .seed = (unsigned)seed};
  for (int d = 0; d < 3; d++)
    ins.lo[d] = lo[d], ins.hi[d] = hi[d];
  PetscCall(sb_dem_insert(dem, &ins));
  SbDemMpi mp = NULL;
  int size;
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  if (size > 1) { /* the parcels decomposed with the gas grid, as a coupled run does */
    PetscCall(sb_dem_mpi_create_da(dem, grid->da, grid->origin, grid->h, 1, &mp));
    PetscCall(sb_dem_mpi_distribute(mp));
  }
  SbCoupleConfig cc = {.drag = sb_closure_drag_find(drag),
                       .kernel = SB_KERNEL_CIC,
                       .d_p = dp,
                       .cg = (double)cg,
                       .cp_p = 1250,
                       .alpha_min = 0.3,
                       .dt = 5e-4,
                       .substeps = (int)llround(5e-4 / dt_dem),
                       .heat = PETSC_FALSE,
                       .two_way = PETSC_TRUE};
  PetscCheck(cc.drag, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "unknown drag %s", drag);
  PetscCall(sb_couple_create(gas, dem, &cc, &cpl));
  SbParticles *p = sb_dem_particles(dem);
  double M = 0;
  for (int i = 0; i < p->n_owned; i++)
    M += p->mass[i];
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &M, 1, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD));
  double W = M * o.gravity * (1 - rho / rho_p) / A;
  PetscCall(PetscPrintf(
      PETSC_COMM_WORLD,
      "# drag %s cg %d parcels %lld duct %.4f m cells %.4f m; u_mf(Wen-Yu) %.5f m/s; buoyant W/A "
      "%.4f Pa\n",
      drag, (int)cg, N, ax, h, umf, W));
  PetscCall(PetscPrintf(
      PETSC_COMM_WORLD,
      "U [m/s],U/u_mf_wenyu [-],dp [Pa],fluid_force [Pa],bed_height [m],W/A [Pa],"
      "eps_bulk [-],eps_core [-],eps_inner [-],eps_wall [-],umf_law [m/s],umf_ergun [m/s],"
      "dp_rows [Pa],floor [Pa],side_walls [Pa],unbalanced [Pa]\n"));
  fflush(stdout);
  const double fr[] = {2.0, 1.6, 1.3, 1.15, 1.0, 0.9, 0.8, 0.6, 0.4, 0.2};
  int na = (int)llround(t_avg / cc.dt), np = (int)llround(t_point / cc.dt);
  for (size_t q = 0; q < sizeof fr / sizeof fr[0]; q++) {
    double U = fr[q] * umf;
    PetscCall(sb_gas_set_inlet(gas, rho * U * A, T85, 0));
    int n = q == 0 ? 2 * np : np, k = 0;
    double s = 0, P0 = 0, I0 = 0, J0[2] = {0, 0}, hb = 0, rows[MAXROWS] = {0}, wall[MAXROWS] = {0},
           inner[MAXROWS] = {0};
    int nw[MAXROWS] = {0}, ni[MAXROWS] = {0};
    for (int step = 0; step < n; step++) {
      PetscCall(sb_couple_step(cpl));
      if (trace_from >= 0 && sb_dem_time(dem) >= trace_from)
        PetscCall(trace(dem, gas, sb_dem_time(dem)));
      if (step == n - na - 1) { /* the state before the window's first step */
        SbCoupleTotals t;
        sb_couple_totals(cpl, &t);
        P0 = momentum_y(dem);
        I0 = t.impulse_particles[1];
        PetscCall(wall_impulse_y(dem, J0));
      }
      if (step >= n - na) {
        SbCoupleMonitor m;
        PetscCall(sb_couple_monitor(cpl, &m));
        s += m.dp_bed - m.dp_gas;
        hb += m.bed_height;
        PetscCall(row_alpha(gas, rows, wall, inner, nw, ni));
        k++;
      }
    }
    SbCoupleTotals t;
    sb_couple_totals(cpl, &t);
    double dP = (momentum_y(dem) - P0) / (A * t_avg);
    double Ff = (t.impulse_particles[1] - I0) / (A * t_avg), J[2];
    PetscCall(wall_impulse_y(dem, J));
    double Pfloor = (J[0] - J0[0]) / (A * t_avg), Pside = (J[1] - J0[1]) / (A * t_avg);
    double L = hb / k, eb = 1 - N * M_PI / 6 * dpar * dpar * dpar / (A * L);
    double sc = 0, sw = 0, si = 0, dpr = 0;
    int nc = 0, cw = 0, ci = 0;
    for (PetscInt j = 0; j < grid->ny_fluid && j < MAXROWS; j++) {
      double e = rows[j] / k;
      if (e < 1) dpr += h * law_dpdy(cc.drag, e, U, dp, rho, mu);
      if (j >= 1 && (j + 1) * h <= L - 0.5 * h)
        sc += e, nc++, sw += wall[j], cw += nw[j], si += inner[j], ci += ni[j];
    }
    double ec = nc ? sc / nc : eb;
    PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                          "%.5f,%.3f,%.4f,%.4f,%.5f,%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.4f,%.4f,"
                          "%.4f,%.3g\n",
                          U, fr[q], s / k - dP, Ff - dP, L, W, eb, ec, ci ? si / ci : ec,
                          cw ? sw / cw : ec, law_umf(cc.drag, ec, dp, rho_p, rho, mu),
                          law_umf(ergun_beta, ec, dp, rho_p, rho, mu), dpr, Pfloor, Pside,
                          Ff - dP + Pfloor + Pside - M * o.gravity / A));
    fflush(stdout);
  }
  PetscCall(sb_couple_destroy(&cpl));
  PetscCall(sb_dem_mpi_destroy(&mp));
  PetscCall(sb_dem_destroy(&dem));
  PetscCall(sb_gas_destroy(&gas));
  PetscCall(sb_grid_destroy(&grid));
  PetscFunctionReturn(0);
}

static PetscErrorCode cells(const char *path) {
  SbCase c;
  SbSetup s;
  SbGrid g;
  PetscFunctionBegin;
  PetscCall(sb_case_load(path, &c));
  PetscCall(sb_setup_read(c, &s));
  PetscCall(sb_grid_create(PETSC_COMM_WORLD, &s.apparatus, s.gas.cell_size, &g));
  for (int k = 0; k < s.spray.n_nozzles; k++) {
    const SbNozzle *nz = &s.spray.nozzles[k];
    if (nz->shaft_diameter <= 0) continue;
    double p0[3] = {nz->position[0], 0, nz->position[2]};
    PetscCall(sb_grid_add_solid_cylinder(g, p0, nz->position, 0.5 * nz->shaft_diameter));
  }
  PetscCall(sb_grid_finalize(g));
  printf("{\"case\": \"%s\", \"gas_cells\": %lld, \"parcels\": %lld, \"inlet_area\": %.8g}\n", path,
         (long long)g->n_fluid, sb_bed_parcel_count(&s.bed), sb_grid_inlet_area(g));
  PetscCall(sb_grid_destroy(&g));
  PetscCall(sb_case_destroy(&c));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv) {
  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  if (argc > 1 && !strcmp(argv[1], "curve"))
    PetscCall(curve());
  else if (argc > 2 && !strcmp(argv[1], "cells"))
    PetscCall(cells(argv[2]));
  else
    PetscCall(
        PetscPrintf(PETSC_COMM_WORLD, "usage: bench_couple curve [-drag NAME] [-cg N] ...\n"));
  PetscCall(PetscFinalize());
  return 0;
}
