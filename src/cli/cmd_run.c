#include "cli/sb_cli.h"
#include "cli/sb_commands.h"
#include "core/sb_case.h"
#include "core/sb_error.h"
#include "core/sb_log.h"
#include "couple/sb_run.h"
#include "couple/sb_run_checkpoint.h"
#include "couple/sb_setup.h"
#include "io/sb_rundir.h"
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

PetscErrorCode sb_cmd_parse_walltime(const char *v, double *sec) {
  int h = 0, m = 0, n = 0;
  double sx = 0;
  PetscFunctionBegin;
  /* HH:MM:SS (Slurm's form; also D-HH:MM:SS), or MM:SS */
  int d = 0;
  if (sscanf(v, "%d-%d:%d:%lf%n", &d, &h, &m, &sx, &n) == 4 && !v[n])
    *sec = ((d * 24.0 + h) * 60 + m) * 60 + sx;
  else if (sscanf(v, "%d:%d:%lf%n", &h, &m, &sx, &n) == 3 && !v[n])
    *sec = (h * 60.0 + m) * 60 + sx;
  else if (sscanf(v, "%d:%lf%n", &m, &sx, &n) == 2 && !v[n])
    *sec = m * 60.0 + sx;
  else
    *sec = -1;
  SB_USER_CHECK(*sec > 0 && h >= 0 && m >= 0 && sx >= 0 && d >= 0,
                "--walltime %s: give the wall-clock limit as HH:MM:SS (e.g. 23:50:00)", v);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_cmd_run(int argc, char **argv) {
  const char *path = NULL, *out = NULL, *restart = NULL;
  char rpath[PETSC_MAX_PATH_LEN + 16];
  PetscBool force = PETSC_FALSE;
  SbSetList sets = {.n = 0};
  SbCase c;
  SbSetup s;
  SbRunDir rd;
  PetscErrorCode err;
  char dflt[256], wt[64];
  PetscFunctionBegin;
  sb_run_walltime_start(); /* the limit counts from here */
  /* a file-size limit (ulimit -f) makes a write fail (EFBIG) instead of killing the
   * process: the run then stops with one line naming the file, run.json "failed" */
  signal(SIGXFSZ, SIG_IGN);
  for (int i = 1; i < argc; i++) {
    const char *v;
    if (sb_arg_flag(argv, i, "--force"))
      force = PETSC_TRUE;
    else if (sb_arg_value(argc, argv, &i, "-o", &v) ||
             sb_arg_value(argc, argv, &i, "--output", &v)) {
      SB_ARG_NEED("run", "-o", v);
      out = v;
    } else if (sb_arg_value(argc, argv, &i, "--restart", &v)) {
      SB_ARG_NEED("run", "--restart", v);
      restart = v;
    } else if (sb_arg_value(argc, argv, &i, "--walltime", &v)) {
      SB_ARG_NEED("run", "--walltime", v);
      double sec;
      PetscCall(sb_cmd_parse_walltime(v, &sec));
      SB_USER_CHECK(sets.n < SB_MAX_SETS, "too many --set options (at most %d)", SB_MAX_SETS);
      snprintf(wt, sizeof wt, "time.walltime=%.17g s", sec);
      sets.v[sets.n++] = wt;
    } else if (sb_arg_set(argc, argv, &i, &sets, &err))
      PetscCall(err);
    else if (argv[i][0] != '-' && !path)
      path = argv[i];
    else
      PetscCall(sb_arg_unknown("run", argv[i]));
  }
  if (restart) {
    SB_USER_CHECK(!path && !out && !force,
                  "run --restart DIR continues the run in DIR with DIR/restart.cfg; give no case "
                  "file, -o or --force");
    /* only the time keys of a run can change when it continues (time.end to extend it,
     * the output and checkpoint intervals, the limits): any other key would apply from
     * the restart on, or not at all, while the run records it for the whole run */
    for (int k = 0; k < sets.n; k++) {
      const char *kv = sets.v[k], *eq = strchr(kv, '=');
      while (*kv == ' ')
        kv++;
      int kl = eq ? (int)(eq - kv) : (int)strlen(kv);
      while (kl > 0 && kv[kl - 1] == ' ')
        kl--;
      SB_USER_CHECK(kl > 5 && !strncmp(kv, "time.", 5),
                    "run --restart %s --set %.*s: only time.* keys can change when a run "
                    "continues (%.*s would hold from the restart on while the run records it "
                    "for the whole run); start a new run with -o to change it",
                    restart, kl, kv, kl, kv);
    }
    snprintf(rpath, sizeof rpath, "%s/restart.cfg", restart);
    SB_USER_CHECK(!access(rpath, R_OK), "%s is not a run directory (no restart.cfg) to restart",
                  restart);
    path = rpath;
    out = restart;
  }
  SB_USER_CHECK(path, "run needs a case file: spraybed run CASE [-o DIR]");
  PetscCall(sb_cli_case_open(path, &sets, &c));
  PetscCall(sb_setup_read(c, &s));
  PetscCall(sb_cli_case_physical(path, &s)); /* what `check` refuses, run refuses */
  /* Never ignore a spray silently: droplets dry in the gas. */
  SB_USER_CHECK(s.spray.rate <= 0 || s.gas.enabled,
                "%s: spray.rate = %g g/min needs the gas phase (gas.enabled = false runs DEM "
                "only); set gas.enabled = true or spray.rate = \"0 g/min\"",
                path, s.spray.rate * 6e4);
  if (!out) {
    snprintf(dflt, sizeof dflt, "run-%s", s.name[0] ? s.name : "case");
    out = dflt;
  }
  if (restart)
    PetscCall(sb_rundir_reopen(out, &rd));
  else
    PetscCall(sb_rundir_create(out, force, &rd));
  PetscCall(sb_rundir_start(rd, c, argc, argv));
  /* the case as run, overrides included: what a restart reads */
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  if (rank == 0)
    PetscCall(sb_case_write(c, sb_rundir_file(rd, "restart.cfg"),
                            "the case as run (with its --set overrides): spraybed run --restart "
                            "reads it"));
  SbRunResult res;
  err = sb_run(&s, sb_rundir_path(rd), restart ? PETSC_TRUE : PETSC_FALSE, &res);
  if (err) {
    /* the run's own error is the line to print, even when run.json cannot be updated (a
     * full disk): say so in the same line */
    char msg[2048], fmsg[2048] = "";
    snprintf(msg, sizeof msg, "%s", sb_error_message());
    PetscErrorCode fe = sb_rundir_finish(rd, "failed", msg);
    if (fe) snprintf(fmsg, sizeof fmsg, "%s", sb_error_message());
    PetscCall(sb_rundir_destroy(&rd));
    PetscCall(sb_case_destroy(&c));
    PetscCheck(!fe, PETSC_COMM_SELF, err,
               "%s; and run.json could not be updated (%s): it still says \"running\"", msg, fmsg);
    PetscCheck(!strcmp(msg, sb_error_message()), PETSC_COMM_SELF, err, "%s", msg);
    PetscCall(err);
  }
  int sig = res.interrupted;
  if (sig) {
    char why[PETSC_MAX_PATH_LEN + 200];
    snprintf(why, sizeof why,
             "interrupted by %s at t = %g s; checkpoint_%lld.h5 written; continue with spraybed "
             "run --restart %s",
             sb_run_signal_name(sig), res.t_end, res.checkpoint, sb_rundir_path(rd));
    PetscCall(sb_rundir_finish(rd, "interrupted", why));
    PetscCall(sb_rundir_destroy(&rd));
    PetscCall(sb_case_destroy(&c));
    SB_USER_ERROR("%s", why);
  }
  PetscCall(sb_rundir_finish(rd, "finished", NULL));
  if (s.gas.enabled) {
    double ns = res.steps_run > 0 ? (double)res.steps_run : 1;
    sb_info("finished %g s simulated in %.1f s: %lld parcels, %lld gas cells, %lld steps of "
            "%.3g ms (DEM %.3g, coupling %.3g, gas %.3g); bed dp %.4g Pa, mean T_p %.2f K, in %s",
            res.t_end, res.wall, res.parcels, res.cells, res.steps,
            1e3 * (res.t_dem + res.t_couple + res.t_gas) / ns, 1e3 * res.t_dem / ns,
            1e3 * res.t_couple / ns, 1e3 * res.t_gas / ns, res.last.dp_bed - res.last.dp_gas,
            res.last.T_p, sb_rundir_path(rd));
  } else
    sb_info("finished %g s simulated in %.1f s: %lld parcels, %lld steps (%.3g particle-steps/s), "
            "bed height %.4g m, max overlap %.2f %% of d, %d snapshots in %s",
            res.t_end, res.wall, res.parcels, res.steps,
            res.wall > 0 ? (double)res.parcels * res.steps / res.wall : 0.0, res.bed_height,
            100 * res.dem.max_overlap_rel, res.snapshots, sb_rundir_path(rd));
  PetscCall(sb_rundir_destroy(&rd));
  PetscCall(sb_case_destroy(&c));
  PetscFunctionReturn(0);
}
