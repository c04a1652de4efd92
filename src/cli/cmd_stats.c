/* spraybed stats DIR...: the tracked-quantity statistics of runs (analysis/sb_stats.h). */
#include "analysis/sb_stats.h"
#include "cli/sb_cli.h"
#include "cli/sb_commands.h"
#include "core/sb_error.h"
#include "core/sb_json.h"
#include "core/sb_log.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* "t0:t1", each side a time with an optional unit, an empty side open. */
static PetscErrorCode parse_window(const char *text, double w[2]) {
  PetscFunctionBegin;
  const char *c = strchr(text, ':');
  SB_USER_CHECK(c && !strchr(c + 1, ':'),
                "option --window of 'stats': '%s' is not t0:t1; give e.g. 50:60 or "
                "\"50 s:1 min\"",
                text);
  char a[128], b[128];
  size_t la = (size_t)(c - text), lb = strlen(c + 1);
  SB_USER_CHECK(la < sizeof a && lb < sizeof b, "option --window of 'stats': '%s' is too long",
                text);
  memcpy(a, text, la);
  a[la] = 0;
  memcpy(b, c + 1, lb + 1);
  w[0] = -INFINITY;
  w[1] = INFINITY;
  if (strspn(a, " ") < la) PetscCall(sb_arg_quantity("stats", "--window", a, "s", &w[0]));
  if (strspn(b, " ") < lb) PetscCall(sb_arg_quantity("stats", "--window", b, "s", &w[1]));
  SB_USER_CHECK(w[0] <= w[1],
                "option --window of 'stats': '%s' starts after it ends; give t0 <= t1", text);
  PetscFunctionReturn(0);
}

static PetscErrorCode parse_args(int argc, char **argv, SbStatsOptions *o, PetscBool *json,
                                 PetscBool *csv, const char **dirs, int *ndir) {
  PetscFunctionBegin;
  for (int i = 1; i < argc; i++) {
    const char *v;
    if (sb_arg_flag(argv, i, "--json"))
      *json = PETSC_TRUE;
    else if (sb_arg_flag(argv, i, "--csv"))
      *csv = PETSC_TRUE;
    else if (sb_arg_flag(argv, i, "--events"))
      o->from_events = PETSC_TRUE;
    else if (sb_arg_flag(argv, i, "--no-se"))
      o->uncertainty = PETSC_FALSE;
    else if (sb_arg_value(argc, argv, &i, "--window", &v)) {
      SB_ARG_NEED("stats", "--window", v);
      PetscCall(parse_window(v, o->window));
      o->window_set = PETSC_TRUE;
    } else if (sb_arg_value(argc, argv, &i, "--percentiles", &v)) {
      SB_ARG_NEED("stats", "--percentiles", v);
      PetscCall(sb_stats_parse_percentiles(v, "option --percentiles of 'stats'", o));
    } else if (sb_arg_value(argc, argv, &i, "--hist", &v)) {
      double n;
      SB_ARG_NEED("stats", "--hist", v);
      if (!strcmp(v, "fixed")) { /* the last --hist wins */
        o->hist_fixed = PETSC_TRUE;
        o->nbins = 0;
        continue;
      }
      o->hist_fixed = PETSC_FALSE;
      PetscCall(sb_arg_quantity("stats", "--hist", v, "", &n));
      SB_USER_CHECK(n >= 1 && n <= 100000 && n == floor(n),
                    "option --hist of 'stats': '%s' is not a number of bins; give a whole number "
                    "from 1 to 100000",
                    v);
      o->nbins = (int)n;
    } else if (argv[i][0] == '-' && argv[i][1])
      PetscCall(sb_arg_unknown("stats", argv[i]));
    else
      dirs[(*ndir)++] = argv[i];
  }
  SB_USER_CHECK(!(*json && *csv),
                "options --json and --csv of 'stats' exclude each other; choose one");
  SB_USER_CHECK(*ndir > 0, "'stats' needs at least one run directory; see 'spraybed help stats'");
  PetscFunctionReturn(0);
}

/* runs of one case (resolved.cfg equal but for the seed), pooled */
static PetscErrorCode print_pooled(int ndir, const char **dirs, const SbRunStats *s) {
  PetscFunctionBegin;
  char **key = calloc((size_t)ndir, sizeof *key);
  const SbRunStats **grp = calloc((size_t)ndir, sizeof *grp);
  int *done = calloc((size_t)ndir, sizeof *done);
  PetscErrorCode ierr = key && grp && done ? 0 : PETSC_ERR_MEM;
  for (int r = 0; !ierr && r < ndir; r++)
    ierr = sb_stats_case_key(dirs[r], &key[r]);
  for (int r = 0; !ierr && r < ndir; r++) {
    if (done[r] || !key[r]) continue;
    int k = 0;
    for (int q = r; q < ndir; q++)
      if (key[q] && !strcmp(key[q], key[r])) {
        grp[k++] = &s[q];
        done[q] = 1;
      }
    if (k > 1) sb_stats_print_pooled(stdout, k, grp);
  }
  for (int r = 0; key && r < ndir; r++)
    free(key[r]);
  free(key);
  free(grp);
  free(done);
  PetscCheck(ierr != PETSC_ERR_MEM, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

static PetscErrorCode output(int ndir, const char **dirs, const SbRunStats *s,
                             const SbStatsOptions *o, PetscBool json, PetscBool csv) {
  PetscFunctionBegin;
  for (int r = 0; r < ndir; r++) {
    if (!s[r].complete)
      sb_warn("%s: track files incomplete (the run is going or stopped early); every event is used",
              dirs[r]);
    for (int q = 0; q < SB_TRACK_NQ; q++)
      if (s[r].q[q].m.n == 0)
        sb_warn("%s: no %s events in the window %g:%g s", dirs[r], sb_track_quantity_name(q),
                s[r].q[q].window[0], s[r].q[q].window[1]);
  }
  if (csv) {
    sb_stats_csv_header(stdout, o);
    for (int r = 0; r < ndir; r++)
      sb_stats_csv_row(stdout, &s[r], o);
  } else if (json) {
    SbJson j;
    PetscCall(sb_json_create(stdout, &j));
    if (ndir > 1) {
      sb_json_begin_object(j, NULL);
      sb_json_begin_array(j, "runs");
    }
    for (int r = 0; r < ndir; r++) {
      sb_json_begin_object(j, NULL);
      sb_stats_json(j, &s[r], o);
      sb_json_end_object(j);
    }
    PetscCall(sb_json_destroy(&j));
  } else {
    for (int r = 0; r < ndir; r++)
      sb_stats_print(stdout, &s[r], o);
    PetscCall(print_pooled(ndir, dirs, s));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode sb_cmd_stats(int argc, char **argv) {
  PetscFunctionBegin;
  SbStatsOptions o;
  sb_stats_options_default(&o);
  o.uncertainty = PETSC_TRUE;
  PetscBool json = PETSC_FALSE, csv = PETSC_FALSE;
  const char **dirs = malloc(sizeof *dirs * (size_t)argc);
  SbRunStats *s = calloc((size_t)argc, sizeof *s);
  int ndir = 0, done = 0;
  PetscErrorCode ierr = dirs && s ? 0 : PETSC_ERR_MEM;
  if (!ierr) ierr = parse_args(argc, argv, &o, &json, &csv, dirs, &ndir);
  for (; !ierr && done < ndir; done++)
    ierr = sb_stats_compute(dirs[done], &o, &s[done]);
  if (!ierr) ierr = output(ndir, dirs, s, &o, json, csv);
  for (int r = 0; r < done; r++)
    sb_stats_free(&s[r]);
  free(s);
  free(dirs);
  PetscCheck(ierr != PETSC_ERR_MEM, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  PetscCall(ierr);
  PetscFunctionReturn(0);
}
