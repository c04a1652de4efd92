#include "track/sb_track_options.h"
#include <string.h>

PetscErrorCode sb_track_read_options(SbCase c, SbTrackOptions *o) {
  PetscFunctionBegin;
  memset(o, 0, sizeof *o);
  PetscCall(sb_case_bool(c,
                         &(SbKey){.key = "track.enabled",
                                  .def = "true",
                                  .help = "record every impact and dry-out (track_*.h5); false "
                                          "only to measure the recording's cost (bench/track)"},
                         &o->enabled));
  PetscCall(sb_case_real(
      c,
      &(SbKey){.key = "track.t_evap_window",
               .unit = "s",
               .def = "10 s",
               .range = SB_NONNEG,
               .help =
                   "film dry-outs are sampled over the last this many seconds of the run (0: all)"},
      &o->t_evap_window));
  PetscCall(sb_case_real(
      c,
      &(SbKey){.key = "track.impact_window",
               .unit = "s",
               .def = "2.5 s",
               .range = SB_NONNEG,
               .help = "droplet impacts are sampled over the last this many seconds (0: all)"},
      &o->impact_window));
  PetscCall(sb_case_real(
      c,
      &(SbKey){.key = "track.dry_threshold",
               .unit = "",
               .def = "0.01",
               .range = SB_POSITIVE,
               .help = "a film is dry below this fraction of the median droplet's water"},
      &o->dry_threshold));
  PetscCall(
      sb_case_int(c,
                  &(SbKey){.key = "track.buffer",
                           .def = "4096",
                           .range = SB_GE_MIN,
                           .min = 16,
                           .help = "event records buffered in memory before they are written"},
                  &o->buffer));
  PetscCall(sb_case_int(c,
                        &(SbKey){.key = "track.hist_bins",
                                 .def = "100",
                                 .range = SB_GE_MIN | SB_LE_MAX,
                                 .min = 1,
                                 .max = 1000000,
                                 .help = "bins of the summary histograms kept while the run goes"},
                        &o->hist_bins));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "track.hist_t_evap_max",
                                  .unit = "s",
                                  .def = "30 s",
                                  .range = SB_POSITIVE,
                                  .help = "upper end of the summary histogram of t_evap"},
                         &o->hist_t_evap_max));
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "track.hist_v_imp_max",
                                  .unit = "m/s",
                                  .def = "50 m/s",
                                  .range = SB_POSITIVE,
                                  .help = "upper end of the summary histogram of v_imp"},
                         &o->hist_v_imp_max));
  char rec[16];
  PetscCall(sb_case_string(
      c,
      &(SbKey){.key = "track.record",
               .def = "windows",
               .choices = "windows|all",
               .help = "raw events written to track_*.h5: windows (those inside the sampling "
                       "windows, which the statistics use) or all (the whole run, e.g. for "
                       "particle histories); the summaries always see every event"},
      rec, sizeof rec));
  o->record_windows = strcmp(rec, "windows") == 0 ? PETSC_TRUE : PETSC_FALSE;
  PetscCall(sb_case_int(c,
                        &(SbKey){.key = "track.impact_stride",
                                 .def = "1",
                                 .range = SB_GE_MIN,
                                 .min = 1,
                                 .help = "write every this-th impact (the stride is stored in "
                                         "the file; the summaries see every impact)"},
                        &o->impact_stride));
  PetscCall(sb_case_int(c,
                        &(SbKey){.key = "track.deflate",
                                 .def = "1",
                                 .range = SB_GE_MIN | SB_LE_MAX,
                                 .min = 0,
                                 .max = 9,
                                 .help = "deflate level of the event tables, with HDF5's shuffle "
                                         "filter (0: uncompressed)"},
                        &o->deflate));
  PetscFunctionReturn(0);
}
