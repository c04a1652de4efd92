#include "couple/sb_setup.h"
#include "grid/sb_grid.h"
#include <stdio.h>
#include <string.h>

static PetscErrorCode sb_setup_read_time(SbCase c, SbTimeOptions *t) {
  PetscFunctionBegin;
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "time.end",
                                  .unit = "s",
                                  .range = SB_POSITIVE,
                                  .help = "simulated time at which the run ends"},
                         &t->end));
  PetscCall(sb_case_real(
      c,
      &(SbKey){.key = "time.monitor_interval",
               .unit = "s",
               .def = "0.01 s",
               .range = SB_POSITIVE,
               .help = "interval of the rows of monitors.csv (one below the step: every "
                       "step), also at the start and the end"},
      &t->monitor_interval));
  PetscCall(sb_case_real(
      c,
      &(SbKey){.key = "time.snapshot_interval",
               .unit = "s",
               .def = "0 s",
               .range = SB_NONNEG,
               .help = "interval of HDF5/XDMF snapshots (one below the step: every step), "
                       "also at the start and the end; 0: only the final state"},
      &t->snapshot_interval));
  PetscCall(sb_case_real(
      c,
      &(SbKey){.key = "time.checkpoint_interval",
               .unit = "s",
               .def = "0 s",
               .range = SB_NONNEG,
               .help = "simulated-time interval of checkpoints; 0: only at the end and on signals"},
      &t->checkpoint_interval));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "time.checkpoint_wall",
                                  .unit = "s",
                                  .def = "0 s",
                                  .range = SB_NONNEG,
                                  .help = "wall-clock interval of checkpoints; 0: none"},
                         &t->checkpoint_wall));
  PetscCall(sb_case_int(c,
                        &(SbKey){.key = "time.checkpoint_keep",
                                 .def = "2",
                                 .range = SB_GE_MIN,
                                 .min = 1,
                                 .help = "checkpoints kept in the run directory (the newest)"},
                        &t->checkpoint_keep));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "time.walltime",
                                  .unit = "s",
                                  .def = "0 s",
                                  .range = SB_NONNEG,
                                  .help = "wall-clock limit of the command: checkpoint and stop "
                                          "before it (run --walltime HH:MM:SS); 0: none"},
                         &t->walltime));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "time.max_overlap",
                                  .def = "0.1",
                                  .range = SB_POSITIVE,
                                  .help = "guard: the run stops when a particle overlap exceeds "
                                          "this fraction of the diameter"},
                         &t->max_overlap));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "time.max_cfl",
                                  .def = "1",
                                  .range = SB_POSITIVE,
                                  .help = "guard: the coupled run stops when the gas' outflow "
                                          "Courant number exceeds this"},
                         &t->max_cfl));
  PetscCall(sb_case_real(
      c,
      &(SbKey){.key = "time.average_from",
               .unit = "s",
               .def = "-1 s",
               .help = "the time-averaged fields (average.h5) cover this time to time.end; "
                       "negative (the default): the last three quarters of the run, after the "
                       "start-up of the bed inserted at rest"},
      &t->average_from));
  if (t->average_from < 0) t->average_from = 0.25 * t->end;
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_setup_read_all(SbCase c, SbSetup *s) {
  PetscFunctionBegin;
  memset(s, 0, sizeof *s);
  PetscCall(sb_case_string(
      c, &(SbKey){.key = "name", .def = "case", .help = "name of the case (labels in reports)"},
      s->name, sizeof s->name));
  PetscCall(sb_case_int(c,
                        &(SbKey){.key = "seed",
                                 .def = "1",
                                 .range = SB_GE_MIN,
                                 .min = 0,
                                 .help = "seed of the random generators"},
                        &s->seed));
  PetscCall(sb_apparatus_read(c, &s->apparatus));
  PetscCall(sb_dem_read_bed(c, &s->bed));
  PetscCall(sb_dem_read_options(c, &s->dem));
  PetscCall(sb_gas_read_options(c, &s->gas));
  PetscCall(sb_spray_read_liquid(c, &s->liquid));
  PetscCall(sb_spray_read_options(c, &s->spray));
  PetscCall(sb_track_read_options(c, &s->track));
  PetscCall(sb_setup_read_time(c, &s->time));
  PetscFunctionReturn(0);
}

/* The gas grid must fit the apparatus: a box base that is no whole number of cells
 * would leave gas cells beyond the particle walls (docs/coupling.md, "Grid"). */
static PetscErrorCode sb_setup_check_grid(SbCase c, const SbSetup *s) {
  const SbApparatus *a = &s->apparatus;
  double h = s->gas.cell_size;
  PetscFunctionBegin;
  if (!s->gas.enabled || !(h > 0) || sb_apparatus_cells_fit(a, h)) PetscFunctionReturn(0);
  double fit = sb_apparatus_fitting_cell(a, h), A = sb_apparatus_base_area(a);
  double Ag = sb_grid_layout_base_area(a, h);
  char hint[96] = "a size that divides both sides";
  if (fit > 0) snprintf(hint, sizeof hint, "%.6g mm (the nearest that divides both)", fit * 1e3);
  PetscCall(sb_case_error(c, "gas.cell_size",
                          "%.6g mm cells do not fit the box's base of %.6g x %.6g mm: the gas "
                          "section would be %.4g m2 against the apparatus' %.4g m2, gas "
                          "bypassing the bed beside the walls; use %s",
                          h * 1e3, a->base_length * 1e3, a->base_width * 1e3, Ag, A, hint));
  PetscFunctionReturn(0);
}

/* The time averages of a coupled run must hold a step (couple/sb_average.h). */
static PetscErrorCode sb_setup_check_window(SbCase c, const SbSetup *s) {
  PetscFunctionBegin;
  if (!s->gas.enabled || s->time.average_from < s->time.end) PetscFunctionReturn(0);
  PetscCall(sb_case_error(c, "time.average_from",
                          "%.6g s is not before time.end = %.6g s: the time averages "
                          "(average.h5) would hold no step; give an earlier time, or leave it "
                          "out (the default: %.6g s, the last three quarters of the run)",
                          s->time.average_from, s->time.end, 0.25 * s->time.end));
  PetscFunctionReturn(0);
}

/* dem.front_back_wall is the material of a box's walls normal to z (couple/sb_walls_build.h):
 * a cylinder or frustum has no such walls, so a value there would be silently unused. */
static PetscErrorCode sb_setup_check_walls(SbCase c, const SbSetup *s) {
  static const char *const names[] = {"youngs_modulus", "poisson_ratio", "restitution", "friction",
                                      "rolling_friction"};
  char key[96];
  PetscFunctionBegin;
  if (s->apparatus.shape == SB_SHAPE_BOX) PetscFunctionReturn(0);
  for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
    snprintf(key, sizeof key, "dem.front_back_wall.%s", names[i]);
    if (sb_case_has(c, key))
      PetscCall(sb_case_error(c, key,
                              "applies only to apparatus.shape = \"box\" (its walls normal to "
                              "z), this apparatus is a %s; remove it, or set "
                              "dem.particle_wall.%s for every wall",
                              s->apparatus.shape == SB_SHAPE_CYLINDER ? "cylinder" : "frustum",
                              names[i]));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode sb_setup_read(SbCase c, SbSetup *s) {
  PetscFunctionBegin;
  if (!sb_case_explaining(c)) {
    /* Unknown keys first: a misspelt key must not surface as a missing one. */
    SbCase all;
    PetscCall(sb_case_create_explain(&all));
    PetscCall(sb_setup_read_all(all, s));
    PetscCall(sb_case_adopt_registry(c, all));
    PetscCall(sb_case_destroy(&all));
    PetscCall(sb_case_check_unknown(c));
  }
  PetscCall(sb_setup_read_all(c, s));
  if (!sb_case_explaining(c)) PetscCall(sb_setup_check_grid(c, s));
  if (!sb_case_explaining(c)) PetscCall(sb_setup_check_window(c, s));
  if (!sb_case_explaining(c)) PetscCall(sb_setup_check_walls(c, s));
  PetscFunctionReturn(0);
}
