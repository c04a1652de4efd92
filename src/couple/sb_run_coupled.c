#include "core/sb_error.h"
#include "couple/sb_run_private.h"
#include "dem/sb_dem_mpi.h"
#include "io/sb_rundir.h"
#include "track/sb_track_check.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

/* The coupled run's part of sb_run.h: the grid of gas.cell_size over the apparatus with the
 * nozzle shafts solid, the gas from the `gas` section, the bed of sb_run_dem_build(), the
 * coupling (sb_exchange.h: gas.timestep / dem.timestep DEM sub-steps, an integer ratio)
 * and the spray through its source hook. */

static const struct {
  SbGasField f;
  const char *name, *units, *desc;
} sb_gas_out_fields[5] = {
    {SB_GAS_FIELD_P, "pressure_rel_outlet", "Pa",
     "gas pressure minus the outlet pressure (the hydrostatic head included)"},
    {SB_GAS_FIELD_T, "temperature", "K", "gas temperature"},
    {SB_GAS_FIELD_Y, "vapour_mass_fraction", "kg/kg", "water vapour mass per mass of humid gas"},
    {SB_GAS_FIELD_RHO, "density", "kg/m3", "gas density"},
    {SB_GAS_FIELD_ALPHA, "void_fraction", "1", "gas volume fraction alpha_g of the cell"}};

PetscErrorCode sb_gas_out_create(SbGrid grid, const char *dir, SbGasOut *o) {
  PetscFunctionBegin;
  PetscCall(
      sb_snapshot_gas_create(grid->comm, dir, "gas", grid->n, grid->origin, grid->h, &o->snap));
  for (int f = 0; f < 5; f++)
    PetscCall(DMCreateGlobalVector(grid->da, &o->sc[f]));
  PetscCall(sb_grid_create_dm(grid, 3, DMDA_STENCIL_BOX, &o->dm3));
  PetscCall(DMCreateGlobalVector(o->dm3, &o->u));
  PetscFunctionReturn(0);
}

/* The snapshot at time t (the step count times the gas step). */
PetscErrorCode sb_gas_out_write(SbGasOut *o, SbGas gas, double t) {
  SbSnapshotField f[6];
  PetscFunctionBegin;
  if (!o->typed) {
    PetscCall(sb_gas_get_field(gas, SB_GAS_FIELD_FLAG, o->sc[0]));
    PetscCall(sb_snapshot_gas_set_cells(o->snap, o->sc[0]));
    o->typed = 1;
  }
  for (int k = 0; k < 5; k++) {
    PetscCall(sb_gas_get_field(gas, sb_gas_out_fields[k].f, o->sc[k]));
    f[k] = (SbSnapshotField){.name = sb_gas_out_fields[k].name,
                             .v = o->sc[k],
                             .ncomp = 1,
                             .units = sb_gas_out_fields[k].units,
                             .description = sb_gas_out_fields[k].desc};
  }
  PetscCall(sb_gas_get_velocity(gas, o->u));
  f[5] = (SbSnapshotField){.name = "velocity",
                           .v = o->u,
                           .ncomp = 3,
                           .units = "m/s",
                           .description = "interstitial gas velocity at the cell centre"};
  PetscCall(sb_snapshot_gas_write(o->snap, t, 6, f, NULL));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_gas_out_destroy(SbGasOut *o) {
  PetscFunctionBegin;
  for (int f = 0; f < 5; f++)
    PetscCall(VecDestroy(&o->sc[f]));
  PetscCall(VecDestroy(&o->u));
  PetscCall(DMDestroy(&o->dm3));
  PetscCall(sb_snapshot_gas_destroy(&o->snap));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_run_coupled_monitor(SbRun *r, SbRunResult *res) {
  FILE *f = r->mon; /* several ranks: rank 0 writes */
  PetscFunctionBegin;
  PetscCall(sb_couple_monitor(r->cpl, &res->last)); /* collective */
  if (f) sb_couple_monitor_row(f, &res->last, r->spray ? "" : "\n");
  if (r->spray) PetscCall(sb_spray_monitor_row(r->spray, f));
  if (f && r->spray) fputc('\n', f);
  if (f) fflush(f);
  PetscFunctionReturn(0);
}

void sb_run_coupled_monitor_header(SbRun *r, FILE *f) {
  sb_couple_monitor_header(f, r->spray ? "" : "\n");
  if (r->spray) sb_spray_monitor_header(f);
  if (r->spray) fputc('\n', f);
}

/* The coupling's source hook: droplets and films add their gas sources. */
static PetscErrorCode sb_run_spray_hook(void *ctx, SbCouple c, SbGasSource ***Q, double t,
                                        double dt) {
  SbSprayTotals a, b;
  PetscFunctionBegin;
  PetscCall(sb_spray_totals((SbSpray)ctx, &a));
  PetscCall(sb_spray_sources((SbSpray)ctx, Q, t, dt));
  PetscCall(sb_spray_totals((SbSpray)ctx, &b));
  sb_couple_note_source_energy(c, b.energy_to_gas - a.energy_to_gas);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_run_write_balance(SbSpray spray, const char *dir, double t) {
  char path[4200], *text = NULL;
  size_t len = 0;
  int rank;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  PetscCall(sb_spray_balance_json(spray, t, &text, &len)); /* collective */
  snprintf(path, sizeof path, "%s/balance.json", dir);
  PetscErrorCode ierr = rank == 0 ? sb_file_write_atomic(path, text, len) : 0;
  free(text);
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

/* The spray of the case (none without active nozzles) and its tracker (resumed from ck). */
PetscErrorCode sb_run_coupled_spray(SbRun *r, SbCheckpoint ck) {
  const SbSetup *s = r->s;
  PetscFunctionBegin;
  if (s->spray.n_active == 0) PetscFunctionReturn(0);
  const SbNozzle *nz0 = &s->spray.nozzles[s->spray.active[0]];
  double thr = sb_track_dry_threshold_mass(s->track.dry_threshold, nz0->droplet_median,
                                           s->liquid.density, s->spray.solids_fraction);
  if (s->spray.rate > 0 && s->track.enabled) {
    SbTrackerSetup ts = {.rundir = r->dir,
                         .rank = r->rank,
                         .nranks = r->size,
                         .options = &s->track,
                         .t_start = 0,
                         .t_end = s->time.end,
                         .n_droplet = (double)s->spray.droplets_per_parcel,
                         .threshold = thr};
    if (ck)
      PetscCall(sb_run_checkpoint_tracker(&ts, ck, &r->tracker));
    else
      PetscCall(sb_tracker_create(&ts, &r->tracker));
  }
  SbSprayConfig sc = {.spray = &s->spray,
                      .liquid = &s->liquid,
                      .d_p = s->bed.particle_diameter,
                      .cg = (double)s->bed.coarse_graining,
                      .cp_p = s->bed.heat_capacity,
                      .gravity = {0, -s->dem.gravity, 0},
                      .threshold = thr,
                      .seed = (uint64_t)s->seed,
                      .tracker = r->tracker,
                      .mpi = r->mp};
  PetscCall(sb_spray_create(r->gas, r->dem, &sc, &r->spray));
  sb_couple_set_source_hook(r->cpl, sb_run_spray_hook, r->spray);
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_run_print_balance(SbSpray spray, const char *dir) {
  SbSprayBalances b;
  SbSprayTotals t;
  PetscFunctionBegin;
  PetscCall(sb_spray_balances(spray, &b));
  PetscCall(sb_spray_totals(spray, &t));
  sb_info("spray: %lld droplet parcels, %lld deposited, %lld dry fines, %lld lost to walls, "
          "%lld through the outlet; %lld film dry-outs",
          t.parcels_injected, t.parcels_deposited, t.fines, t.parcels_wall, t.parcels_outlet,
          t.dryouts);
  sb_info("water balance: sprayed %.6g g = held %.6g g + evaporated %.6g g + lost %.6g g "
          "(relative error %.2e)",
          1e3 * b.water.in, 1e3 * b.water.held, 1e3 * b.water.evaporated, 1e3 * b.water.lost,
          b.water.relative_error);
  sb_info("solids balance: sprayed %.6g g = on particles and in flight %.6g g + fines and lost "
          "%.6g g (relative error %.2e)",
          1e3 * b.solids.in, 1e3 * b.solids.held, 1e3 * b.solids.lost, b.solids.relative_error);
  sb_info("energy balance since t = %g s: in %.6g J = change held %.6g J + latent %.6g J + out "
          "%.6g J (relative error %.2e); gas vapour gain vs evaporated %.2e",
          b.t0, b.energy.in, b.energy.held, b.energy.evaporated, b.energy.lost,
          b.energy.relative_error, b.gas_vapour_error);
  sb_info("balances written to %s/balance.json", dir);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_run_coupled_setup(SbRun *r) {
  const SbSetup *s = r->s;
  PetscFunctionBegin;
  /* the refusals that need nothing built come first */
  const double dt = r->dt = s->gas.timestep, dt_dem = s->dem.timestep;
  const long long sub = r->sub = llround(dt / dt_dem);
  SB_USER_CHECK(sub >= 1 && fabs(sub * dt_dem - dt) <= 1e-9 * dt,
                "gas.timestep = %g s is not a whole multiple of dem.timestep = %g s; make it one "
                "(Table 4: 5e-4 s and 1e-4 s)",
                dt, dt_dem);
  SbDragLaw drag = sb_closure_drag_find(s->gas.drag);
  SB_USER_CHECK(drag, "gas.drag = \"%s\" is not a drag law; use one of %s", s->gas.drag,
                sb_closure_drag_names());
  if (r->size > 1) {
    /* the DEM's boxes are the gas grid's: a parcel and its cells live on one rank */
    PetscBool set;
    PetscCall(PetscOptionsHasName(NULL, NULL, "-dem_processors", &set));
    SB_USER_CHECK(!set, "-dem_processors is for DEM-only runs: the coupled run decomposes the "
                        "particles with the gas grid (docs/parallel.md)");
  }
  PetscCall(sb_grid_create(PETSC_COMM_WORLD, &s->apparatus, s->gas.cell_size, &r->grid));
  SbGrid grid = r->grid;
  for (int k = 0; k < s->spray.n_nozzles; k++) {
    const SbNozzle *nz = &s->spray.nozzles[k];
    if (nz->shaft_diameter <= 0) continue;
    double p0[3] = {nz->position[0], 0, nz->position[2]};
    PetscCall(sb_grid_add_solid_cylinder(grid, p0, nz->position, 0.5 * nz->shaft_diameter));
  }
  PetscCall(sb_grid_finalize(grid));
  int outlet = 0, any;
  for (PetscInt k = grid->xs[2]; k < grid->xs[2] + grid->xm[2]; k++)
    for (PetscInt i = grid->xs[0]; i < grid->xs[0] + grid->xm[0]; i++)
      if (sb_grid_owns(grid, i, grid->ny_fluid, k) &&
          sb_grid_cell_type(grid, i, grid->ny_fluid, k) == SB_CELL_OUTLET)
        outlet = 1;
  PetscCall(MPIU_Allreduce(&outlet, &any, 1, MPI_INT, MPI_MAX, PETSC_COMM_WORLD));
  /* ceil(height/h) rows: when the top row's centres lie above the height it is solid and
   * no gas reaches the outlet (singular pressure system) */
  SB_USER_CHECK(
      any,
      "apparatus.height = %g m: the top row of %g m cells lies above it and the gas "
      "grid has no outlet; set it so that the top row's centres lie below it, e.g. %.5g m",
      s->apparatus.height, grid->h, (floor(s->apparatus.height / grid->h) + 0.75) * grid->h);
  SbGasConfig gc;
  sb_gas_config_from_options(&s->gas, s->dem.gravity, &gc); /* the gravity of the DEM */
  PetscCall(sb_gas_create(grid, &gc, &r->gas));
  PetscCall(sb_run_dem_build(s, &r->dem));
  if (r->size > 1) {
    PetscCall(sb_dem_mpi_create_da(r->dem, grid->da, grid->origin, grid->h, 1, &r->mp));
    PetscCall(sb_dem_mpi_distribute(r->mp));
  }
  SbCoupleConfig cc = {.drag = drag,
                       .kernel = SB_KERNEL_CIC,
                       .d_p = s->bed.particle_diameter,
                       .cg = (double)s->bed.coarse_graining,
                       .cp_p = s->bed.heat_capacity,
                       .cp_solid = s->spray.solute_heat_capacity,
                       .cp_liquid = s->liquid.heat_capacity,
                       .alpha_min = s->gas.alpha_min,
                       .dt = dt,
                       .substeps = (int)sub,
                       .heat = PETSC_TRUE,
                       .two_way = PETSC_TRUE};
  PetscCall(sb_couple_create(r->gas, r->dem, &cc, &r->cpl));
  long long parcels = sb_dem_particles(r->dem)->n_owned;
  if (r->mp) PetscCall(sb_dem_mpi_count(r->mp, &parcels));
  sb_info("CFD-DEM: %lld parcels of %.3g mm, %lld gas cells of %.3g mm, dt %g s with %lld DEM "
          "sub-steps (%.2f of the Rayleigh step), drag %s",
          parcels, 1e3 * sb_bed_parcel_diameter(&s->bed), (long long)grid->n_fluid, 1e3 * grid->h,
          dt, sub, dt_dem / sb_dem_rayleigh_dt(r->dem), s->gas.drag);
  if (r->mp) {
    int no = sb_dem_particles(r->dem)->n_owned, mn, mx;
    PetscCallMPI(MPI_Allreduce(&no, &mn, 1, MPI_INT, MPI_MIN, PETSC_COMM_WORLD));
    PetscCallMPI(MPI_Allreduce(&no, &mx, 1, MPI_INT, MPI_MAX, PETSC_COMM_WORLD));
    sb_info("decomposed with the gas grid over %d ranks: %d to %d parcels per rank", r->size, mn,
            mx);
  }
  PetscFunctionReturn(0);
}

/* One coupled step (sb_couple_step), then the films and deposition of the spray. */
PetscErrorCode sb_run_coupled_step(SbRun *r, long long n) {
  PetscFunctionBegin;
  PetscCall(sb_couple_step(r->cpl));
  PetscCall(sb_average_after_step(r->avg, n)); /* time averages: this step's particles */
  if (!r->spray) PetscFunctionReturn(0);
  double w = sb_wtime();
  PetscCall(sb_spray_after_step(r->spray, n * r->dt));
  r->t_after += sb_wtime() - w; /* the spray's films and deposition: coupling time */
  if (n == 1) PetscCall(sb_spray_balance_reference(r->spray, n * r->dt));
  PetscFunctionReturn(0);
}

/* timings.json: wall seconds per coupled step (rank 0's) and the events' phases. */
static PetscErrorCode sb_run_write_timings(SbRun *r, const SbRunResult *res) {
  char path[PETSC_MAX_PATH_LEN + 32];
  PetscFunctionBegin;
  if (r->rank != 0) PetscFunctionReturn(0);
  snprintf(path, sizeof path, "%s/timings.json", r->dir);
  double ns = res->steps_run > 0 ? (double)res->steps_run : 1;
  FILE *tj = fopen(path, "w");
  PetscCheck(tj, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot write %s", path);
  fprintf(tj,
          "{\"parcels\": %lld, \"gas_cells\": %lld, \"steps\": %lld, \"dem_substeps\": %lld, "
          "\"simulated_s\": %.6g, \"wall_s\": %.6g, \"per_step_s\": {\"dem\": %.6g, \"coupling\": "
          "%.6g, \"gas\": %.6g}, ",
          res->parcels, res->cells, res->steps, r->sub, res->t_end, res->wall, res->t_dem / ns,
          res->t_couple / ns, res->t_gas / ns);
  sb_events_json(tj, r->ev0, ns);
  fprintf(tj, "}\n");
  fclose(tj);
  PetscFunctionReturn(0);
}

/* The recorded events account for every deposit (the acceptance of issue 6): the tracker
 * closed on every rank, rank 0 reads all their files. */
static PetscErrorCode sb_run_check_tracks(SbRun *r) {
  SbSprayTotals st;
  SbTrackBalance tb;
  PetscBool ok = PETSC_TRUE;
  char why[512] = "";
  PetscFunctionBegin;
  PetscCall(sb_spray_totals(r->spray, &st));
  PetscCall(sb_tracker_destroy(&r->tracker));
  PetscCallMPI(MPI_Barrier(PETSC_COMM_WORLD));
  memset(&tb, 0, sizeof tb);
  PetscCall(sb_checkpoint_agree(/* a damaged file stops every rank, not rank 0 alone */
                                PETSC_COMM_WORLD,
                                r->rank == 0 ? sb_track_check_run(r->dir, st.water_deposited,
                                                                  st.solids_deposited, 1e-9, &tb,
                                                                  &ok, why, sizeof why)
                                             : 0));
  PetscCallMPI(MPI_Bcast(&ok, 1, MPIU_BOOL, 0, PETSC_COMM_WORLD));
  PetscCallMPI(MPI_Bcast(why, sizeof why, MPI_CHAR, 0, PETSC_COMM_WORLD));
  PetscCheck(ok, PETSC_COMM_SELF, PETSC_ERR_PLIB, "tracked events inconsistent: %s", why);
  sb_info("tracked: %lld impacts (%lld wetting a dry particle), %lld dry-outs, %lld films open; "
          "they account for the deposited water and solids",
          tb.impacts, tb.wettings, tb.dryouts, tb.open_films);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_run_coupled_finish(SbRun *r, SbRunResult *res) {
  SbCoupleTotals tot;
  PetscFunctionBegin;
  sb_couple_totals(r->cpl, &tot);
  res->steps = tot.steps;
  res->steps_run = tot.steps - r->n0; /* the wall-clock totals are this process' */
  res->t_end = tot.time;
  res->t_dem = tot.t_dem;
  res->t_couple = tot.t_couple + r->t_after;
  res->t_gas = tot.t_gas;
  res->cells = r->grid->n_fluid;
  res->parcels = sb_dem_particles(r->dem)->n_owned;
  if (r->mp) PetscCall(sb_dem_mpi_count(r->mp, &res->parcels));
  PetscCall(sb_run_write_timings(r, res));
  /* interrupted: the checkpoint wrote balance.json; the events are checked at the end
   * of the continued run (a scheduler gives little time after its signal) */
  if (!r->spray) PetscFunctionReturn(0);
  if (!res->interrupted) {
    PetscCall(sb_run_write_balance(r->spray, r->dir, r->sch.total * r->dt));
    PetscCall(sb_run_print_balance(r->spray, r->dir));
    if (r->tracker) PetscCall(sb_spray_record_open_films(r->spray, r->tracker));
  }
  if (r->tracker && res->interrupted) PetscCall(sb_tracker_destroy(&r->tracker));
  if (r->tracker) PetscCall(sb_run_check_tracks(r));
  PetscFunctionReturn(0);
}
