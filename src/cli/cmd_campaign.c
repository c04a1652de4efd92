/* spraybed campaign PLAN.csv BASE_CASE -o DIR: one `spraybed run` per plan row, N at a
 * time, resumable, and the joined statistics table (analysis/sb_campaign.h). */
#include "analysis/sb_campaign.h"
#include "analysis/sb_model.h"
#include "analysis/sb_stats.h"
#include "cli/campaign_jobs.h"
#include "cli/sb_cli.h"
#include "cli/sb_commands.h"
#include "core/sb_case.h"
#include "core/sb_csv.h"
#include "core/sb_error.h"
#include "core/sb_log.h"
#include "couple/sb_setup.h"
#include "track/sb_track_options.h"
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

typedef struct {
  const char *plan, *base, *dir, *program, *mpiexec;
  int jobs, np;
  double walltime; /* s of wall clock for the whole campaign, 0: none */
  double w0;       /* its start */
  PetscBool dry_run;
  SbSetList sets;
  /* --until-se X --model M --max-time T: extend each finished run from its checkpoint
   * until the SE of its predicted target is below X */
  double until_se, max_time;
  const char *model_path;
  SbModel *model;
  double *ext_end; /* per row: the time.end of its next extension (0: none) */
  int *extensions; /* per row: extensions made */
} Args;

static PetscErrorCode whole_number(const char *opt, const char *v, int lo, int hi, int *n) {
  PetscFunctionBegin;
  double x;
  PetscCall(sb_arg_quantity("campaign", opt, v, "", &x));
  SB_USER_CHECK(x >= lo && x <= hi && x == floor(x),
                "option %s of 'campaign': '%s' is not a whole number from %d to %d", opt, v, lo,
                hi);
  *n = (int)x;
  PetscFunctionReturn(0);
}

static PetscErrorCode parse_args(int argc, char **argv, Args *a) {
  PetscFunctionBegin;
  for (int i = 1; i < argc; i++) {
    const char *v;
    PetscErrorCode err;
    if (sb_arg_flag(argv, i, "--dry-run"))
      a->dry_run = PETSC_TRUE;
    else if (sb_arg_set(argc, argv, &i, &a->sets, &err))
      PetscCall(err);
    else if (sb_arg_value(argc, argv, &i, "-o", &v) ||
             sb_arg_value(argc, argv, &i, "--output", &v)) {
      SB_ARG_NEED("campaign", "-o", v);
      a->dir = v;
    } else if (sb_arg_value(argc, argv, &i, "--jobs", &v) ||
               sb_arg_value(argc, argv, &i, "-j", &v)) {
      SB_ARG_NEED("campaign", "--jobs", v);
      PetscCall(whole_number("--jobs", v, 1, 1024, &a->jobs));
    } else if (sb_arg_value(argc, argv, &i, "--np", &v)) {
      SB_ARG_NEED("campaign", "--np", v);
      PetscCall(whole_number("--np", v, 1, 100000, &a->np));
    } else if (sb_arg_value(argc, argv, &i, "--walltime", &v)) {
      SB_ARG_NEED("campaign", "--walltime", v);
      PetscCall(sb_cmd_parse_walltime(v, &a->walltime));
    } else if (sb_arg_value(argc, argv, &i, "--until-se", &v)) {
      SB_ARG_NEED("campaign", "--until-se", v);
      SB_USER_CHECK(sb_parse_double(v, &a->until_se) && a->until_se > 0 && isfinite(a->until_se),
                    "option --until-se of 'campaign': '%s'; give the standard error wanted of "
                    "the predicted target, in the model's unit (e.g. 0.25 for Sa in um)",
                    v);
    } else if (sb_arg_value(argc, argv, &i, "--model", &v)) {
      SB_ARG_NEED("campaign", "--model", v);
      a->model_path = v;
    } else if (sb_arg_value(argc, argv, &i, "--max-time", &v)) {
      SB_ARG_NEED("campaign", "--max-time", v);
      PetscCall(sb_arg_quantity("campaign", "--max-time", v, "s", &a->max_time));
      SB_USER_CHECK(a->max_time > 0 && isfinite(a->max_time),
                    "option --max-time of 'campaign': '%s'; give the longest simulated time a "
                    "run may be extended to, e.g. '20 s'",
                    v);
    } else if (sb_arg_value(argc, argv, &i, "--program", &v)) {
      SB_ARG_NEED("campaign", "--program", v);
      a->program = v;
    } else if (sb_arg_value(argc, argv, &i, "--mpiexec", &v)) {
      SB_ARG_NEED("campaign", "--mpiexec", v);
      a->mpiexec = v;
    } else if (argv[i][0] == '-' && argv[i][1])
      PetscCall(sb_arg_unknown("campaign", argv[i]));
    else if (!a->plan)
      a->plan = argv[i];
    else if (!a->base)
      a->base = argv[i];
    else
      SB_USER_ERROR("'campaign' takes one plan and one base case; '%s' is one too many", argv[i]);
  }
  SB_USER_CHECK(a->plan && a->base && a->dir,
                "'campaign' needs PLAN.csv BASE_CASE -o DIR; see 'spraybed help campaign'");
  SB_USER_CHECK(!(a->until_se > 0) || (a->model_path && a->max_time > 0),
                "--until-se needs --model MODEL.json (the mapping whose prediction's SE is "
                "wanted) and --max-time T (the longest a run may be extended to)");
  SB_USER_CHECK(a->until_se > 0 || (!a->model_path && !(a->max_time > 0)),
                "--model and --max-time go with --until-se X");
  PetscFunctionReturn(0);
}

/* Row r's full case: the base, the command line's --set, the row's keys; read by every
 * module.  A failure becomes one line naming the plan file and line. */
static PetscErrorCode validate_row(const Args *a, const SbPlan *p, int r) {
  PetscFunctionBegin;
  SbCase c = NULL;
  SbSetup s;
  char as[2048];
  const char *bad = NULL;
  PetscErrorCode ierr = sb_cli_case_open(a->base, &a->sets, &c);
  PetscCall(ierr); /* the base case itself: its own file and line */
  for (int k = 0; !ierr && k < p->nkey; k++) {
    if (!sb_campaign_assignment(p, r, k, as, sizeof as)) {
      bad = p->key[k];
      break;
    }
    ierr = sb_case_set(c, as);
  }
  if (!ierr && !bad) ierr = sb_setup_read(c, &s);
  SbTrackOptions to;
  if (!ierr && !bad && a->until_se > 0) ierr = sb_track_read_options(c, &to);
  PetscCall(sb_case_destroy(&c));
  if (!ierr && !bad && a->until_se > 0) {
    /* an extension keeps the windows' start only when they cover the whole run: a restart
     * refuses a window that would move (sb_tracker_resume) */
    const char *wk = NULL;
    double wv = 0;
    if (to.t_evap_window > 0 && to.t_evap_window < a->max_time) {
      wk = "track.t_evap_window";
      wv = to.t_evap_window;
    } else if (to.impact_window > 0 && to.impact_window < a->max_time) {
      wk = "track.impact_window";
      wv = to.impact_window;
    }
    SB_USER_CHECK(!wk,
                  "%s:%d: row '%s': %s = %g s is shorter than --max-time %g s: extending the "
                  "run would move the sampling window, not lengthen it (and a restart refuses "
                  "that); set %s = 0 s (the whole run) or >= --max-time, e.g. --set '%s=0 s'",
                  p->path, p->line[r], p->id[r], wk, wv, a->max_time, wk, wk);
  }
  SB_USER_CHECK(!bad, "%s:%d: the value of %s is too long", p->path, p->line[r], bad);
  if (ierr) {
    char msg[2048];
    snprintf(msg, sizeof msg, "%s", sb_error_message());
    sb_error_clear();
    SB_USER_ERROR("%s:%d: row '%s': %s", p->path, p->line[r], p->id[r], msg);
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode mkdirs(const char *path) {
  PetscFunctionBegin;
  char buf[PATH_MAX];
  snprintf(buf, sizeof buf, "%s", path);
  for (char *q = buf + 1; *q; q++)
    if (*q == '/') {
      *q = 0;
      SB_USER_CHECK(!mkdir(buf, 0777) || errno == EEXIST, "cannot create %s: %s", buf,
                    strerror(errno));
      *q = '/';
    }
  SB_USER_CHECK(!mkdir(buf, 0777) || errno == EEXIST, "cannot create %s: %s; check -o", buf,
                strerror(errno));
  PetscFunctionReturn(0);
}

typedef enum { ROW_NEW, ROW_AGAIN, ROW_CONTINUE } RowMode;

/* How row r's run goes on from the state of its directory: absent, a new run; interrupted
 * with a checkpoint, `run --restart` continues it; failed (or interrupted before its first
 * checkpoint), it runs again from the start with --force. */
static RowMode row_mode(const char *rundir, SbRunState st) {
  if (st == SB_RUN_ABSENT) return ROW_NEW;
  return sb_campaign_can_restart(rundir, st) ? ROW_CONTINUE : ROW_AGAIN;
}

/* The command line of row r (an argv of strings owned by the caller: free with free_argv). */
static char **row_argv(const Args *a, const char *program, const SbPlan *p, int r,
                       const char *rundir, RowMode mode, double left) {
  int n = 0, cap = 20 + 2 * (a->sets.n + p->nkey);
  char **v = calloc((size_t)cap, sizeof *v), np[32], as[2048], wt[64], te[64];
  if (!v) return NULL;
#define PUSH(s) (v[n++] = strdup(s))
  if (a->np > 0) {
    snprintf(np, sizeof np, "%d", a->np);
    PUSH(a->mpiexec);
    PUSH("-np");
    PUSH(np);
  }
  PUSH(program);
  PUSH("run");
  if (left > 0) { /* the campaign's limit, what is left of it, passed on */
    long long sec = (long long)floor(left);
    snprintf(wt, sizeof wt, "%lld:%02lld:%02lld", sec / 3600, sec / 60 % 60, sec % 60);
    PUSH("--walltime");
    PUSH(wt);
  }
  if (mode == ROW_CONTINUE) { /* the resolved case with the row's values is in restart.cfg */
    PUSH("--restart");
    PUSH(rundir);
    if (a->ext_end && a->ext_end[r] > 0) { /* --until-se: the extension's end */
      snprintf(te, sizeof te, "time.end=%.6g s", a->ext_end[r]);
      PUSH("--set");
      PUSH(te);
    }
  } else {
    PUSH(a->base);
    PUSH("-o");
    PUSH(rundir);
    if (mode == ROW_AGAIN) PUSH("--force");
    for (int k = 0; k < a->sets.n; k++) {
      PUSH("--set");
      PUSH(a->sets.v[k]);
    }
    for (int k = 0; k < p->nkey; k++) {
      sb_campaign_assignment(p, r, k, as, sizeof as);
      PUSH("--set");
      PUSH(as);
    }
  }
#undef PUSH
  for (int i = 0; i < n; i++)
    if (!v[i]) {
      for (int j = 0; j < n; j++)
        free(v[j]);
      free(v);
      return NULL;
    }
  return v;
}

static void free_argv(char **v) {
  for (int i = 0; v && v[i]; i++)
    free(v[i]);
  free(v);
}

/* Shell-quoted command line, for --dry-run and the log. */
static void print_argv(FILE *f, char **v) {
  for (int i = 0; v[i]; i++) {
    const char *s = v[i];
    fputs(i ? " " : "", f);
    if (*s && !strpbrk(s, " \t'\"\\$`*?[]{}()<>|&;!#~"))
      fputs(s, f);
    else {
      fputc('\'', f);
      for (; *s; s++)
        *s == '\'' ? fputs("'\\''", f) : fputc(*s, f);
      fputc('\'', f);
    }
  }
  fputc('\n', f);
}

/* --until-se: the run's sampling SE of the model's prediction, and whether (and to when)
 * to extend it.  Prints one line: the time, the SE, the time the target would need. */
static PetscErrorCode until_se_check(Args *a, const SbPlan *p, int r, const char *rundir,
                                     int *extend) {
  PetscFunctionBegin;
  *extend = 0;
  const SbModel *m = a->model;
  double se, w[2];
  PetscBool found;
  char why[512];
  SbBlocking bl;
  PetscCall(sb_stats_run_sampling_window(rundir, m->p, (const char *const *)m->names, m->coef, &se,
                                         &bl, &found, why, sizeof why, w));
  if (!found) {
    sb_warn("campaign: run-%s: the SE of %s is not known (%s); not extended", p->id[r], m->target,
            why);
    PetscFunctionReturn(0);
  }
  const char *u = m->target_unit ? m->target_unit : "";
  double L = w[1] - w[0], f = (se / a->until_se) * (se / a->until_se), need = w[0] + L * f;
  if (se <= a->until_se) {
    sb_info("campaign: run-%s at t = %.6g s: SE(%s) = %.4g %s <= %g: target met", p->id[r], w[1],
            m->target, se, u, a->until_se);
    PetscFunctionReturn(0);
  }
  if (w[1] >= a->max_time * (1 - 1e-9)) {
    sb_warn("campaign: run-%s at t = %.6g s: SE(%s) = %.4g %s > %g at --max-time; not met: it "
            "would need about %.4g s (SE ~ 1/sqrt(T))",
            p->id[r], w[1], m->target, se, u, a->until_se, need);
    PetscFunctionReturn(0);
  }
  /* the SE's own estimate is noisy: at most 4 times the window per extension, at least 1.1 */
  double g = 1.05 * f;
  g = g < 1.1 ? 1.1 : g > 4 ? 4 : g;
  double end = w[0] + L * g;
  if (end > a->max_time) end = a->max_time;
  a->ext_end[r] = end;
  a->extensions[r]++;
  sb_info("campaign: run-%s at t = %.6g s: SE(%s) = %.4g %s > %g (needs about %.4g s, SE ~ "
          "1/sqrt(T)): extension %d to %.6g s from its checkpoint",
          p->id[r], w[1], m->target, se, u, a->until_se, need, a->extensions[r], end);
  /* the row's statistics change: the join computes them again */
  char path[PATH_MAX + 16];
  snprintf(path, sizeof path, "%s/stats.csv", rundir);
  unlink(path);
  *extend = 1;
  PetscFunctionReturn(0);
}

typedef struct {
  int total, skipped, finished, failed, running;
  char failed_ids[1024];
  SbJoinResult join; /* of the last join */
} Tally;

static PetscErrorCode join(const SbPlan *p, const Args *a, SbJoinResult *res) {
  PetscFunctionBegin;
  char out[PATH_MAX + 16];
  snprintf(out, sizeof out, "%s/stats.csv", a->dir);
  PetscCall(sb_campaign_join(p, a->dir, out, res));
  PetscFunctionReturn(0);
}

static PetscErrorCode run_all(Args *a, const char *program, const SbPlan *p, int *todo, int ntodo,
                              Tally *t) {
  PetscFunctionBegin;
  SbJob *jobs = calloc((size_t)a->jobs, sizeof *jobs);
  PetscCheck(jobs, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  char logs[4200], rundir[PATH_MAX];
  snprintf(logs, sizeof logs, "%s/logs", a->dir);
  PetscErrorCode ierr = mkdirs(logs);
  int next = 0;
  sb_jobs_signals_catch();
  while (!ierr && !sb_jobs_stop_signal() && (next < ntodo || t->running > 0)) {
    for (int s = 0; !ierr && s < a->jobs && next < ntodo && !sb_jobs_stop_signal(); s++) {
      if (jobs[s].pid > 0) continue;
      double left = a->walltime > 0 ? a->walltime - (sb_wtime() - a->w0) : 0;
      if (a->walltime > 0 && left < 60) {
        /* no time for another run: the rest waits for the next campaign (it resumes) */
        sb_info("campaign: %d run(s) not started: less than a minute of --walltime left; "
                "the next 'campaign' with the same arguments runs them",
                ntodo - next);
        next = ntodo;
        break;
      }
      int r = todo[next++];
      sb_campaign_run_dir(a->dir, p->id[r], rundir, sizeof rundir);
      SbRunState st = sb_campaign_run_state(rundir);
      if (st == SB_RUN_ABSENT) rmdir(rundir); /* an empty leftover; a full one the run refuses */
      free_argv(jobs[s].argv);
      RowMode mode = a->ext_end && a->ext_end[r] > 0 ? ROW_CONTINUE : row_mode(rundir, st);
      jobs[s].argv = row_argv(a, program, p, r, rundir, mode, left);
      jobs[s].row = r;
      snprintf(jobs[s].log, sizeof jobs[s].log, "%s/run-%s.log", logs, p->id[r]);
      if (!jobs[s].argv) ierr = PETSC_ERR_MEM;
      if (!ierr) ierr = sb_jobs_start(&jobs[s]);
      if (ierr) break;
      t->running++;
      sb_info("campaign: started  run-%s%s (%d running, %d of %d done)", p->id[r],
              mode == ROW_NEW ? ""
              : a->ext_end && a->ext_end[r] > 0 && st == SB_RUN_FINISHED
                  ? ", finished before: extended (--until-se)"
              : mode == ROW_CONTINUE ? ", interrupted before: continues from its checkpoint"
              : st == SB_RUN_FAILED  ? ", failed before: again"
                                     : ", interrupted before its first checkpoint: again",
              t->running, t->finished + t->skipped, t->total);
    }
    if (ierr) break;
    int status, i = sb_jobs_wait(jobs, a->jobs, &status);
    if (i < 0) continue;
    t->running--;
    int r = jobs[i].row;
    sb_campaign_run_dir(a->dir, p->id[r], rundir, sizeof rundir);
    SbRunState st = sb_campaign_run_state(rundir);
    int ext = 0;
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && st == SB_RUN_FINISHED && a->until_se > 0) {
      a->ext_end[r] = 0;
      ierr = until_se_check(a, p, r, rundir, &ext);
      double left = a->walltime > 0 ? a->walltime - (sb_wtime() - a->w0) : 0;
      if (!ierr && ext && a->walltime > 0 && left < 60) {
        sb_info("campaign: run-%s: less than a minute of --walltime left; the next 'campaign' "
                "with the same arguments extends it",
                p->id[r]);
        ext = 0;
      }
      if (!ierr && ext) { /* the same slot continues the run */
        free_argv(jobs[i].argv);
        jobs[i].argv = row_argv(a, program, p, r, rundir, ROW_CONTINUE, left);
        snprintf(jobs[i].log, sizeof jobs[i].log, "%s/run-%s-extension-%d.log", logs, p->id[r],
                 a->extensions[r]);
        if (!jobs[i].argv) ierr = PETSC_ERR_MEM;
        if (!ierr) ierr = sb_jobs_start(&jobs[i]);
        if (!ierr) t->running++;
        continue;
      }
      if (ierr) break;
    }
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && st == SB_RUN_FINISHED) {
      t->finished++;
      sb_info("campaign: finished run-%s (%d running, %d of %d done)", p->id[r], t->running,
              t->finished + t->skipped, t->total);
      int bad = t->join.nbad;
      ierr = join(p, a, &t->join);
      if (!ierr && t->join.nbad > bad)
        sb_warn("campaign: left out of the table: %s", t->join.first_bad);
    } else {
      t->failed++;
      size_t l = strlen(t->failed_ids);
      snprintf(t->failed_ids + l, sizeof t->failed_ids - l, "%srun-%s", l ? ", " : "", p->id[r]);
      char how[64];
      if (WIFSIGNALED(status))
        snprintf(how, sizeof how, "killed by signal %d", WTERMSIG(status));
      else
        snprintf(how, sizeof how, "exit status %d", WEXITSTATUS(status));
      sb_warn("campaign: failed   run-%s (%s, run.json: %s); see %s", p->id[r], how,
              sb_campaign_state_name(st), jobs[i].log);
    }
  }
  int sig = sb_jobs_stop_signal();
  if (sig) {
    sb_warn("campaign: %s: stopping %d run%s", sig == SIGINT ? "interrupt" : "terminated",
            t->running, t->running == 1 ? "" : "s");
    sb_jobs_stop(jobs, a->jobs, 30.0);
  } else if (ierr)
    sb_jobs_stop(jobs, a->jobs, 30.0);
  sb_jobs_signals_restore();
  for (int s = 0; s < a->jobs; s++)
    free_argv(jobs[s].argv);
  free(jobs);
  PetscCheck(ierr != PETSC_ERR_MEM, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  PetscCall(ierr);
  PetscCall(join(p, a, &t->join));
  SB_USER_CHECK(!sig,
                "campaign %s stopped by a signal with %d of %d runs done; run the same command "
                "again to go on (finished runs are kept)",
                a->dir, t->finished + t->skipped, t->total);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_cmd_campaign(int argc, char **argv) {
  PetscFunctionBegin;
  Args a = {.jobs = 1,
            .np = 0,
            .w0 = sb_wtime(),
            .mpiexec = getenv("MPIEXEC") ? getenv("MPIEXEC") : "mpirun"};
  PetscCall(parse_args(argc, argv, &a));
  char self[PATH_MAX];
  const char *program = a.program;
  if (!program) {
    ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    SB_USER_CHECK(n > 0, "cannot find the running program; give --program PATH");
    self[n] = 0;
    program = self;
  }
  SbPlan *p;
  PetscCall(sb_campaign_plan_read(a.plan, &p));
  PetscErrorCode ierr = 0;
  for (int r = 0; !ierr && r < p->nrow; r++)
    ierr = validate_row(&a, p, r);
  if (!ierr && a.until_se > 0) {
    ierr = sb_model_read(a.model_path, &a.model);
    for (int j = 0; !ierr && j < a.model->p; j++) {
      int q, k;
      if (!sb_stats_feature_moment(a.model->names[j], &q, &k)) {
        char name[256];
        snprintf(name, sizeof name, "%s", a.model->names[j]);
        PetscCall(sb_model_destroy(&a.model));
        PetscCall(sb_campaign_plan_destroy(&p));
        SB_USER_ERROR("--until-se: feature '%s' of %s is not a moment of a tracked quantity; the "
                      "run's SE needs a model of moments (mu0_*, mu1_*, mu2_*)",
                      name, a.model_path);
      }
    }
    if (!ierr) {
      a.ext_end = calloc((size_t)p->nrow, sizeof *a.ext_end);
      a.extensions = calloc((size_t)p->nrow, sizeof *a.extensions);
      if (!a.ext_end || !a.extensions) ierr = PETSC_ERR_MEM;
    }
  }
  int *todo = ierr ? NULL : calloc((size_t)p->nrow, sizeof *todo), ntodo = 0;
  if (!ierr && !todo) ierr = PETSC_ERR_MEM;
  Tally t = {.total = p->nrow};
  char rundir[PATH_MAX];
  if (!ierr && !a.dry_run) ierr = mkdirs(a.dir);
  int lock = -1; /* one campaign per directory at a time (released at exit) */
  if (!ierr && !a.dry_run) {
    char lp[PATH_MAX + 16];
    snprintf(lp, sizeof lp, "%s/campaign.lock", a.dir);
    lock = open(lp, O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (lock < 0 || flock(lock, LOCK_EX | LOCK_NB)) {
      int busy = lock >= 0 && errno == EWOULDBLOCK;
      if (lock >= 0) close(lock);
      free(todo);
      PetscCall(sb_campaign_plan_destroy(&p));
      SB_USER_CHECK(!busy,
                    "%s: another campaign is running in this directory; wait for it or "
                    "stop it (SIGTERM) first",
                    a.dir);
      SB_USER_ERROR("%s: cannot create the lock file: %s", lp, strerror(errno));
    }
  }
  for (int r = 0; !ierr && r < p->nrow; r++) {
    sb_campaign_run_dir(a.dir, p->id[r], rundir, sizeof rundir);
    SbRunState st = sb_campaign_run_state(rundir);
    int ext = 0;
    if (st == SB_RUN_FINISHED && a.until_se > 0 && !a.dry_run)
      ierr = until_se_check(&a, p, r, rundir, &ext);
    if (ierr) break;
    if (st == SB_RUN_FINISHED && !ext) {
      t.skipped++;
      sb_info("campaign: skipped  run-%s (finished before)", p->id[r]);
    } else
      todo[ntodo++] = r;
    if (a.dry_run) {
      char **v = row_argv(&a, program, p, r, rundir, row_mode(rundir, st), a.walltime);
      if (!v) {
        ierr = PETSC_ERR_MEM;
        break;
      }
      printf("# run-%s (plan line %d): %s\n", p->id[r], p->line[r], sb_campaign_state_name(st));
      if (st != SB_RUN_FINISHED) print_argv(stdout, v);
      free_argv(v);
    }
  }
  if (!ierr && a.dry_run)
    printf("# %d of %d rows to run, %d at a time; every row's case is valid\n", ntodo, p->nrow,
           a.jobs);
  else if (!ierr) {
    sb_info("campaign: %d runs, %d finished before, %d to run, %d at a time%s", p->nrow, t.skipped,
            ntodo, a.jobs, a.np ? " (under mpirun)" : "");
    ierr = run_all(&a, program, p, todo, ntodo, &t);
  }
  free(todo);
  free(a.ext_end);
  free(a.extensions);
  PetscCall(sb_model_destroy(&a.model));
  if (lock >= 0) close(lock);
  char dir[PATH_MAX];
  snprintf(dir, sizeof dir, "%s", a.dir);
  PetscCall(sb_campaign_plan_destroy(&p));
  PetscCheck(ierr != PETSC_ERR_MEM, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  PetscCall(ierr);
  SB_USER_CHECK(a.dry_run || !t.join.nbad,
                "campaign %s: %d finished run%s without statistics, left out of %s/stats.csv; "
                "first: %s",
                dir, t.join.nbad, t.join.nbad == 1 ? "" : "s", dir, t.join.first_bad);
  SB_USER_CHECK(!t.failed,
                "campaign %s: %d of %d runs failed (%s); their logs are in %s/logs; run the same "
                "command again to retry them",
                dir, t.failed, t.total, t.failed_ids, dir);
  if (!a.dry_run) sb_info("campaign: all %d runs finished; table %s/stats.csv", t.total, dir);
  PetscFunctionReturn(0);
}
