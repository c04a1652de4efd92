#include "couple/sb_run_coupled.h"
#include "core/sb_events.h"
#include "core/sb_error.h"
#include "core/sb_log.h"
#include "couple/sb_average.h"
#include "couple/sb_run_checkpoint.h"
#include "couple/sb_run_dem.h"
#include "dem/sb_dem_mpi.h"
#include "io/sb_rundir.h"
#include "io/sb_snapshot_gas.h"
#include "io/sb_snapshot_particles.h"
#include "spray/sb_spray.h"
#include "spray/sb_spray_checkpoint.h"
#include "track/sb_track_check.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

/* One gas snapshot (ParaView): pressure, temperature, vapour mass fraction, density,
 * void fraction, the cell-centred velocity and the cell types (io/sb_snapshot_gas.h). */
typedef struct {
  SbGasSnapshot snap;
  DM dm3;
  Vec sc[5], u;
  int typed; /* the cell types given to the writer */
} SbGasOut;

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

static PetscErrorCode sb_gas_out_create(SbGrid grid, const char *dir, SbGasOut *o) {
  PetscFunctionBegin;
  o->typed = 0;
  PetscCall(
      sb_snapshot_gas_create(grid->comm, dir, "gas", grid->n, grid->origin, grid->h, &o->snap));
  for (int f = 0; f < 5; f++)
    PetscCall(DMCreateGlobalVector(grid->da, &o->sc[f]));
  PetscCall(sb_grid_create_dm(grid, 3, DMDA_STENCIL_BOX, &o->dm3));
  PetscCall(DMCreateGlobalVector(o->dm3, &o->u));
  PetscFunctionReturn(0);
}

/* The snapshot at time t (the step count times the gas step). */
static PetscErrorCode sb_gas_out_write(SbGasOut *o, SbGas gas, double t) {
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

static PetscErrorCode sb_gas_out_destroy(SbGasOut *o) {
  PetscFunctionBegin;
  for (int f = 0; f < 5; f++)
    PetscCall(VecDestroy(&o->sc[f]));
  PetscCall(VecDestroy(&o->u));
  PetscCall(DMDestroy(&o->dm3));
  PetscCall(sb_snapshot_gas_destroy(&o->snap));
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_run_monitor(FILE *f, SbCouple c, SbSpray spray, SbCoupleMonitor *m) {
  PetscFunctionBegin;
  PetscCall(sb_couple_monitor(c, m)); /* collective; several ranks: rank 0 writes (f) */
  if (f) sb_couple_monitor_row(f, m, spray ? "" : "\n");
  if (spray) {
    PetscCall(sb_spray_monitor_row(spray, f));
    if (f) fputc('\n', f);
  }
  if (f) fflush(f);
  PetscFunctionReturn(0);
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

static PetscErrorCode sb_run_write_balance(SbSpray spray, const char *dir, double t) {
  char path[4200], *text = NULL;
  size_t len = 0;
  PetscFunctionBegin;
  int rank;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  PetscCall(sb_spray_balance_json(spray, t, &text, &len)); /* collective */
  snprintf(path, sizeof path, "%s/balance.json", dir);
  PetscErrorCode ierr = rank == 0 ? sb_file_write_atomic(path, text, len) : 0;
  free(text);
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

/* The spray of the case (NULL without active nozzles) and its tracker. */
static PetscErrorCode sb_run_spray_create(const SbSetup *s, const char *dir, SbGas gas, SbDem dem,
                                          SbDemMpi mp, SbCheckpoint ck, SbTracker *tr,
                                          SbSpray *spray) {
  int rank, size;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  *tr = NULL;
  *spray = NULL;
  if (s->spray.n_active == 0) PetscFunctionReturn(0);
  const SbNozzle *nz0 = &s->spray.nozzles[s->spray.active[0]];
  double thr = sb_track_dry_threshold_mass(s->track.dry_threshold, nz0->droplet_median,
                                           s->liquid.density, s->spray.solids_fraction);
  if (s->spray.rate > 0 && s->track.enabled) {
    SbTrackerSetup ts = {.rundir = dir,
                         .rank = rank,
                         .nranks = size,
                         .options = &s->track,
                         .t_start = 0,
                         .t_end = s->time.end,
                         .n_droplet = (double)s->spray.droplets_per_parcel,
                         .threshold = thr};
    if (ck)
      PetscCall(sb_run_checkpoint_tracker(&ts, ck, tr));
    else
      PetscCall(sb_tracker_create(&ts, tr));
  }
  SbSprayConfig sc = {.spray = &s->spray,
                      .liquid = &s->liquid,
                      .d_p = s->bed.particle_diameter,
                      .cg = (double)s->bed.coarse_graining,
                      .cp_p = s->bed.heat_capacity,
                      .gravity = {0, -s->dem.gravity, 0},
                      .threshold = thr,
                      .seed = (uint64_t)s->seed,
                      .tracker = *tr,
                      .mpi = mp};
  PetscCall(sb_spray_create(gas, dem, &sc, spray));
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

/* Checkpoint after step n: DEM, coupling, gas, the snapshot series, spray and tracker. */
static PetscErrorCode sb_run_coupled_checkpoint_fill(SbCheckpoint ck, SbCouple cpl, SbDemMpi mp,
                                                     SbSpray spray, SbTracker tracker,
                                                     SbParticleSnapshot snap, SbGasOut *gout) {
  PetscFunctionBegin;
  PetscCall(sb_dem_checkpoint_write(sb_couple_dem(cpl), ck));
  if (mp) PetscCall(sb_dem_mpi_checkpoint_write(mp, ck));
  PetscCall(sb_couple_checkpoint_write(cpl, ck));
  PetscCall(sb_gas_checkpoint_write(sb_couple_gas(cpl), ck));
  PetscCall(sb_snapshot_particles_checkpoint_write(snap, ck, "snapshots/particles"));
  PetscCall(sb_snapshot_gas_checkpoint_write(gout->snap, ck, "snapshots/gas"));
  if (spray) PetscCall(sb_spray_checkpoint_write(spray, ck));
  if (tracker) PetscCall(sb_tracker_checkpoint_write(tracker, ck));
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_run_coupled_checkpoint(SbRunControl *rc, SbCouple cpl, SbDemMpi mp,
                                                SbSpray spray, SbTracker tracker,
                                                SbParticleSnapshot snap, SbGasOut *gout,
                                                long long n) {
  SbCheckpoint ck;
  PetscFunctionBegin;
  PetscCall(sb_run_checkpoint_begin(rc, n, n * rc->dt, &ck));
  PetscErrorCode ierr = sb_run_coupled_checkpoint_fill(ck, cpl, mp, spray, tracker, snap, gout);
  ierr = sb_checkpoint_agree(PETSC_COMM_WORLD, ierr); /* a rank that failed fails them all */
  if (ierr) sb_checkpoint_abandon(&ck);               /* no .tmp left, no open file at exit */
  PetscCall(ierr);
  if (spray) PetscCall(sb_run_write_balance(spray, rc->dir, n * rc->dt));
  PetscCall(sb_run_checkpoint_end(rc, &ck));
  PetscFunctionReturn(0);
}

/* The state of checkpoint ck into the freshly built run (DEM first: the coupling
 * recomputes the void fraction from its particles, then the gas takes its own). */
static PetscErrorCode sb_run_coupled_restore(SbCheckpoint ck, SbCouple cpl, SbDemMpi mp,
                                             SbSpray spray, SbParticleSnapshot snap,
                                             SbGasOut *gout) {
  PetscFunctionBegin;
  PetscCall(sb_dem_checkpoint_read(sb_couple_dem(cpl), ck));
  if (mp) PetscCall(sb_dem_mpi_checkpoint_read(mp, ck));
  PetscCall(sb_couple_checkpoint_read(cpl, ck));
  PetscCall(sb_gas_checkpoint_read(sb_couple_gas(cpl), ck));
  PetscCall(sb_snapshot_particles_checkpoint_read(snap, ck, "snapshots/particles"));
  PetscCall(sb_snapshot_gas_checkpoint_read(gout->snap, ck, "snapshots/gas"));
  if (spray) PetscCall(sb_spray_checkpoint_read(spray, ck));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_run_coupled(const SbSetup *s, const char *dir, PetscBool restart,
                              SbRunCoupledResult *res) {
  SbGrid grid = NULL;
  SbGas gas = NULL;
  SbDem dem = NULL;
  SbCouple cpl = NULL;
  SbParticleSnapshot snap = NULL;
  SbProgress pg = NULL;
  SbSpray spray = NULL;
  SbTracker tracker = NULL;
  SbDemMpi mp = NULL;
  char path[4200];
  int rank, size, nsnap = 0;
  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  const double dt = s->gas.timestep, dt_dem = s->dem.timestep;
  long long sub = llround(dt / dt_dem);
  SB_USER_CHECK(sub >= 1 && fabs(sub * dt_dem - dt) <= 1e-9 * dt,
                "gas.timestep = %g s is not a whole multiple of dem.timestep = %g s; make it one "
                "(Table 4: 5e-4 s and 1e-4 s)",
                dt, dt_dem);
  SbDragLaw drag = sb_closure_drag_find(s->gas.drag);
  SB_USER_CHECK(drag, "gas.drag = \"%s\" is not a drag law; use one of %s", s->gas.drag,
                sb_closure_drag_names());
  double w0 = sb_wtime();
  PetscCall(sb_grid_create(PETSC_COMM_WORLD, &s->apparatus, s->gas.cell_size, &grid));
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
  sb_gas_config_from_options(&s->gas, &gc);
  gc.gravity[1] = -s->dem.gravity;
  PetscCall(sb_gas_create(grid, &gc, &gas));
  PetscCall(sb_run_dem_build(s, &dem));
  if (size > 1) {
    /* the DEM's boxes are the gas grid's: a parcel and its cells live on one rank */
    PetscBool set;
    PetscCall(PetscOptionsHasName(NULL, NULL, "-dem_processors", &set));
    SB_USER_CHECK(!set, "-dem_processors is for DEM-only runs: the coupled run decomposes the "
                        "particles with the gas grid (docs/parallel.md)");
    PetscCall(sb_dem_mpi_create_da(dem, grid->da, grid->origin, grid->h, 1, &mp));
    PetscCall(sb_dem_mpi_distribute(mp));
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
  PetscCall(sb_couple_create(gas, dem, &cc, &cpl));
  res->parcels = sb_dem_particles(dem)->n_owned;
  if (mp) PetscCall(sb_dem_mpi_count(mp, &res->parcels));
  res->cells = grid->n_fluid;
  sb_info("CFD-DEM: %lld parcels of %.3g mm, %lld gas cells of %.3g mm, dt %g s with %lld DEM "
          "sub-steps (%.2f of the Rayleigh step), drag %s",
          res->parcels, 1e3 * sb_bed_parcel_diameter(&s->bed), res->cells, 1e3 * grid->h, dt, sub,
          dt_dem / sb_dem_rayleigh_dt(dem), s->gas.drag);
  if (mp) {
    int no = sb_dem_particles(dem)->n_owned, mn, mx;
    PetscCallMPI(MPI_Allreduce(&no, &mn, 1, MPI_INT, MPI_MIN, PETSC_COMM_WORLD));
    PetscCallMPI(MPI_Allreduce(&no, &mx, 1, MPI_INT, MPI_MAX, PETSC_COMM_WORLD));
    sb_info("decomposed with the gas grid over %d ranks: %d to %d parcels per rank", size, mn, mx);
  }

  SbRunControl rc;
  PetscCall(sb_run_control_setup(s, dir, dt, &rc));
  snprintf(path, sizeof path, "%s/monitors.csv", dir);
  FILE *mon = NULL;
  PetscCall(sb_snapshot_particles_create(dir, "particles", &snap));
  SbGasOut gout;
  PetscCall(sb_gas_out_create(grid, dir, &gout));
  long long total = llround(s->time.end / dt);
  long long every_mon = llround(s->time.monitor_interval / dt);
  long long every_snap =
      s->time.snapshot_interval > 0 ? llround(s->time.snapshot_interval / dt) : 0;
  if (every_mon < 1) every_mon = 1;
  long long n0 = 0;
  if (restart) {
    SbCheckpoint ck;
    double t_ck;
    PetscCall(sb_run_checkpoint_open(dir, &ck, &n0, &t_ck));
    PetscBool other = sb_run_checkpoint_other_ranks(ck); /* then redistributed */
    PetscCall(sb_run_checkpoint_check_end(ck, dir, n0, total, dt));
    if (other) PetscCall(sb_run_checkpoint_remap_dem(ck, s, dem, &mp));
    PetscCall(sb_run_spray_create(s, dir, gas, dem, mp, ck, &tracker, &spray));
    if (spray) sb_couple_set_source_hook(cpl, sb_run_spray_hook, spray);
    if (other)
      PetscCall(sb_run_checkpoint_remap_coupled(ck, cpl, spray, snap, gout.snap));
    else
      PetscCall(sb_run_coupled_restore(ck, cpl, mp, spray, snap, &gout));
    PetscCall(sb_checkpoint_close(&ck));
    PetscCall(sb_run_monitors_resume(path, t_ck, dt, &mon));
    nsnap = sb_snapshot_particles_count(snap); /* rank 0 keeps the series */
    PetscCallMPI(MPI_Bcast(&nsnap, 1, MPI_INT, 0, PETSC_COMM_WORLD));
    rc.last = n0;
  } else {
    PetscCall(sb_run_spray_create(s, dir, gas, dem, mp, NULL, &tracker, &spray));
    if (spray) sb_couple_set_source_hook(cpl, sb_run_spray_hook, spray);
    PetscCall(sb_run_monitors_create(path, &mon));
    if (mon) {
      sb_couple_monitor_header(mon, spray ? "" : "\n");
      if (spray) {
        sb_spray_monitor_header(mon);
        fputc('\n', mon);
      }
    }
    PetscCall(sb_run_monitor(mon, cpl, spray, &res->last));
    if (every_snap > 0) {
      PetscCall(sb_run_dem_snapshot(snap, dem, mp, 0, &nsnap));
      PetscCall(sb_gas_out_write(&gout, gas, 0));
    }
  }
  /* time averages (couple/sb_average.h): the window's state is the gas' (checkpointed) */
  SbAverage avg = NULL;
  PetscCall(sb_average_create(cpl, dir, s->time.average_from, n0, &avg));
  PetscCall(sb_progress_create("cfd-dem", total * dt, "s simulated", &pg));
  sb_run_signals_catch();
  PetscErrorCode ierr = 0;
  double t_after = 0, ev0[SB_EV_N];
  PetscCall(sb_events_start()); /* timings.json's phases */
  sb_events_snapshot(ev0);
  res->interrupted = 0;
  for (long long n = n0 + 1; !ierr && n <= total; n++) {
    ierr = sb_couple_step(cpl);
    if (!ierr) ierr = sb_average_after_step(avg, n); /* time averages: this step's particles */
    double w_after = sb_wtime();
    if (!ierr && spray) ierr = sb_spray_after_step(spray, n * dt);
    t_after += sb_wtime() - w_after; /* the spray's films and deposition: coupling time */
    if (!ierr && spray && n == 1) ierr = sb_spray_balance_reference(spray, n * dt);
    if (!ierr) ierr = sb_run_dem_guard(&rc, dem, mp, n);
    if (!ierr) ierr = sb_run_guard_gas(&rc, gas, n);
    if (!ierr && (n % every_mon == 0 || n == total))
      ierr = sb_run_monitor(mon, cpl, spray, &res->last);
    if (!ierr && ((every_snap > 0 && n % every_snap == 0) ||
                  (n == total && (every_snap == 0 || total % every_snap != 0)))) {
      ierr = sb_run_dem_snapshot(snap, dem, mp, n * dt, &nsnap);
      if (!ierr) ierr = sb_gas_out_write(&gout, gas, n * dt);
    }
    int due = 0;
    if (!ierr) ierr = sb_run_control_due(&rc, n, &due); /* the same on every rank */
    if (!ierr && (due || n == total))
      ierr = sb_run_coupled_checkpoint(&rc, cpl, mp, spray, tracker, snap, &gout, n);
    if (!ierr && (due || n == total)) ierr = sb_average_write(avg, n * dt); /* average.h5 */
    if (!ierr) ierr = sb_progress_update(pg, n * dt);
    if (due == 2 && n < total) { /* a signal after the last step: the run is finished */
      res->interrupted = sb_run_signal();
      break;
    }
  }
  sb_run_signals_restore();
  if (mon) fclose(mon);
  PetscCall(ierr);
  PetscCall(sb_progress_destroy(&pg));
  PetscCall(sb_gas_out_destroy(&gout));
  PetscCall(sb_average_destroy(&avg));
  res->checkpoint = rc.last;
  SbCoupleTotals tot;
  sb_couple_totals(cpl, &tot);
  res->steps = tot.steps;
  res->t_end = tot.time;
  res->t_dem = tot.t_dem;
  res->t_couple = tot.t_couple + t_after;
  res->t_gas = tot.t_gas;
  /* the series' count (continued by a restart); several ranks: rank 0 writes, all count */
  res->snapshots = mp ? nsnap : sb_snapshot_particles_count(snap);
  res->wall = sb_wtime() - w0;
  snprintf(path, sizeof path, "%s/timings.json", dir);
  res->steps_run = tot.steps - n0; /* the wall-clock totals are rank 0's */
  double ns = res->steps_run > 0 ? (double)res->steps_run : 1;
  FILE *tj = rank == 0 ? fopen(path, "w") : NULL;
  PetscCheck(tj || rank != 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot write %s", path);
  if (tj)
    fprintf(
        tj,
        "{\"parcels\": %lld, \"gas_cells\": %lld, \"steps\": %lld, \"dem_substeps\": %lld, "
        "\"simulated_s\": %.6g, \"wall_s\": %.6g, \"per_step_s\": {\"dem\": %.6g, \"coupling\": "
        "%.6g, \"gas\": %.6g}, ",
        res->parcels, res->cells, res->steps, sub, res->t_end, res->wall, tot.t_dem / ns,
        res->t_couple / ns, tot.t_gas / ns);
  if (tj) {
    sb_events_json(tj, ev0, ns);
    fprintf(tj, "}\n");
  }
  if (tj) fclose(tj);
  /* interrupted: the checkpoint wrote balance.json; the events are checked at the end
   * of the continued run (a scheduler gives little time after its signal) */
  if (spray && !res->interrupted) {
    PetscCall(sb_run_write_balance(spray, dir, total * dt));
    PetscCall(sb_run_print_balance(spray, dir));
    if (tracker) PetscCall(sb_spray_record_open_films(spray, tracker));
  }
  if (tracker && res->interrupted) PetscCall(sb_tracker_destroy(&tracker));
  if (tracker) {
    /* the recorded events account for every deposit (the acceptance of issue 6) */
    SbSprayTotals st;
    SbTrackBalance tb;
    PetscBool ok;
    char why[512];
    PetscCall(sb_spray_totals(spray, &st));
    PetscCall(sb_tracker_destroy(&tracker));
    /* every rank's file closed; rank 0 reads them all */
    PetscCallMPI(MPI_Barrier(PETSC_COMM_WORLD));
    memset(&tb, 0, sizeof tb);
    why[0] = 0;
    ok = PETSC_TRUE;
    PetscCall(sb_checkpoint_agree(/* a damaged file stops every rank, not rank 0 alone */
                                  PETSC_COMM_WORLD,
                                  rank == 0 ? sb_track_check_run(dir, st.water_deposited,
                                                                 st.solids_deposited, 1e-9, &tb,
                                                                 &ok, why, sizeof why)
                                            : 0));
    PetscCallMPI(MPI_Bcast(&ok, 1, MPIU_BOOL, 0, PETSC_COMM_WORLD));
    PetscCallMPI(MPI_Bcast(why, sizeof why, MPI_CHAR, 0, PETSC_COMM_WORLD));
    PetscCheck(ok, PETSC_COMM_SELF, PETSC_ERR_PLIB, "tracked events inconsistent: %s", why);
    sb_info("tracked: %lld impacts (%lld wetting a dry particle), %lld dry-outs, %lld films open; "
            "they account for the deposited water and solids",
            tb.impacts, tb.wettings, tb.dryouts, tb.open_films);
  }
  PetscCall(sb_spray_destroy(&spray));
  PetscCall(sb_snapshot_particles_destroy(&snap));
  PetscCall(sb_couple_destroy(&cpl));
  PetscCall(sb_dem_mpi_destroy(&mp));
  PetscCall(sb_dem_destroy(&dem));
  PetscCall(sb_gas_destroy(&gas));
  PetscCall(sb_grid_destroy(&grid));
  PetscFunctionReturn(0);
}
