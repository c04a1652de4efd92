/* spraybed export DIR: a run's raw events as CSV (track/sb_track_read.h).  Headers give
 * each column's unit ("name [unit]", [-] for counts, ids and flags); integer columns hold
 * integers on every row.  A closed output (a pipe whose reader left: `| head`) stops the
 * export at the next batch of records (main() then ends quietly). */
#include "cli/sb_cli.h"
#include "cli/sb_commands.h"
#include "core/sb_csv.h"
#include "core/sb_error.h"
#include "track/sb_track_read.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
  FILE *f;
  const char *name; /* of the output, for messages */
  PetscBool one;
  int64_t id;
  /* --particle: the particle's events, sorted before printing */
  struct SbEv {
    double t;
    int kind; /* 0 impact, 1 dry-out */
    SbImpact imp;
    SbDryout dry;
  } * ev;
  size_t n, cap;
} SbExport;

static PetscErrorCode push(SbExport *x, const struct SbEv *e) {
  PetscFunctionBegin;
  if (x->n == x->cap) {
    size_t cap = x->cap ? 2 * x->cap : 256;
    struct SbEv *t = realloc(x->ev, sizeof *t * cap);
    PetscCheck(t, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory collecting the particle's events");
    x->ev = t;
    x->cap = cap;
  }
  x->ev[x->n++] = *e;
  PetscFunctionReturn(0);
}

static void print_impact(FILE *f, const SbImpact *e) {
  fprintf(f, "%.17g,%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d\n", e->t, (long long)e->particle,
          e->x_s, e->v, e->mass, e->x[0], e->x[1], e->x[2], (int)e->wetting);
}

static void print_dryout(FILE *f, const SbDryout *e) {
  fprintf(f, "%lld,%.17g,%.17g,%.17g,%.17g,%lld\n", (long long)e->particle, e->t_wet, e->t_dry,
          e->t_evap, e->water, (long long)e->impacts);
}

/* Stop when the output failed (disk full, a closed pipe): no point formatting the rest. */
static PetscErrorCode check_output(SbExport *x) {
  PetscFunctionBegin;
  PetscCheck(!ferror(x->f), PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE,
             "%s: write failed; check the disk space", x->name);
  PetscFunctionReturn(0);
}

static PetscErrorCode on_impacts(void *ctx, const SbImpact *e, size_t n) {
  PetscFunctionBegin;
  SbExport *x = ctx;
  PetscCall(check_output(x));
  for (size_t i = 0; i < n; i++) {
    if (!x->one)
      print_impact(x->f, &e[i]);
    else if (e[i].particle == x->id)
      PetscCall(push(x, &(struct SbEv){.t = e[i].t, .kind = 0, .imp = e[i]}));
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode on_dryouts(void *ctx, const SbDryout *e, size_t n) {
  PetscFunctionBegin;
  SbExport *x = ctx;
  PetscCall(check_output(x));
  for (size_t i = 0; i < n; i++) {
    if (!x->one)
      print_dryout(x->f, &e[i]);
    else if (e[i].particle == x->id)
      PetscCall(push(x, &(struct SbEv){.t = e[i].t_dry, .kind = 1, .dry = e[i]}));
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode on_open_films(void *ctx, const SbOpenFilm *f, size_t n) {
  PetscFunctionBegin;
  SbExport *x = ctx;
  PetscCall(check_output(x));
  for (size_t i = 0; i < n; i++)
    fprintf(x->f, "%lld,%.17g,%.17g,%lld\n", (long long)f[i].particle, f[i].t_wet, f[i].water,
            (long long)f[i].impacts);
  PetscFunctionReturn(0);
}

/* By time; at one time the deposits before the dry-out they lead to. */
static int cmp_ev(const void *pa, const void *pb) {
  const struct SbEv *a = pa, *b = pb;
  if (a->t != b->t) return a->t < b->t ? -1 : 1;
  return a->kind - b->kind;
}

static void print_particle(SbExport *x) {
  qsort(x->ev, x->n, sizeof *x->ev, cmp_ev);
  fprintf(x->f, "t [s],event,x_s [kg/kg],v [m/s],mass [kg],x [m],y [m],z [m],t_wet [s],"
                "t_evap [s],water [kg],impacts [-]\n");
  for (size_t i = 0; i < x->n; i++) {
    const struct SbEv *e = &x->ev[i];
    if (e->kind == 0)
      fprintf(x->f, "%.17g,%s,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,,,,1\n", e->t,
              e->imp.wetting ? "wetting" : "impact", e->imp.x_s, e->imp.v, e->imp.mass, e->imp.x[0],
              e->imp.x[1], e->imp.x[2]);
    else
      fprintf(x->f, "%.17g,dryout,,,,,,,%.17g,%.17g,%.17g,%lld\n", e->t, e->dry.t_wet,
              e->dry.t_evap, e->dry.water, (long long)e->dry.impacts);
  }
}

static PetscErrorCode export_run(const char *dir, const char *events, SbExport *x) {
  PetscFunctionBegin;
  SbTrackRun run;
  PetscCall(sb_track_run_open(dir, &run));
  PetscErrorCode ierr = 0;
  if (x->one) {
    ierr = sb_track_run_impacts(run, on_impacts, x);
    if (!ierr) ierr = sb_track_run_dryouts(run, on_dryouts, x);
    if (!ierr) print_particle(x);
  } else if (!strcmp(events, "impacts")) {
    fprintf(x->f, "t [s],particle [-],x_s [kg/kg],v [m/s],mass [kg],x [m],y [m],z [m],"
                  "wetting [-]\n");
    ierr = sb_track_run_impacts(run, on_impacts, x);
  } else if (!strcmp(events, "dryouts")) {
    fprintf(x->f, "particle [-],t_wet [s],t_dry [s],t_evap [s],water [kg],impacts [-]\n");
    ierr = sb_track_run_dryouts(run, on_dryouts, x);
  } else {
    PetscBool found;
    fprintf(x->f, "particle [-],t_wet [s],water [kg],impacts [-]\n");
    ierr = sb_track_run_open_films(run, on_open_films, x, &found);
    if (!ierr && !found) {
      PetscCall(sb_track_run_close(&run));
      SB_USER_ERROR("%s: the track files have no open_films table (an unfinished run, or one "
                    "written by an older spraybed); rerun the case",
                    dir);
    }
  }
  PetscCall(sb_track_run_close(&run));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_cmd_export(int argc, char **argv) {
  PetscFunctionBegin;
  const char *dir = NULL, *events = "impacts", *out = NULL, *v;
  SbExport x = {.f = stdout, .name = "standard output"};
  for (int i = 1; i < argc; i++) {
    if (sb_arg_flag(argv, i, "--csv"))
      continue; /* the only format */
    else if (sb_arg_value(argc, argv, &i, "--events", &v)) {
      SB_ARG_NEED("export", "--events", v);
      SB_USER_CHECK(!strcmp(v, "impacts") || !strcmp(v, "dryouts") || !strcmp(v, "open_films"),
                    "option --events of 'export': '%s' is not a table; give impacts, dryouts or "
                    "open_films",
                    v);
      events = v;
    } else if (sb_arg_value(argc, argv, &i, "--particle", &v)) {
      SB_ARG_NEED("export", "--particle", v);
      char *end;
      long long id = strtoll(v, &end, 10);
      SB_USER_CHECK(*v && !*end,
                    "option --particle of 'export': '%s' is not a particle id; give an integer", v);
      x.one = PETSC_TRUE;
      x.id = id;
    } else if (sb_arg_value(argc, argv, &i, "-o", &v) ||
               sb_arg_value(argc, argv, &i, "--output", &v)) {
      SB_ARG_NEED("export", "-o", v);
      out = v;
    } else if (argv[i][0] == '-' && argv[i][1])
      PetscCall(sb_arg_unknown("export", argv[i]));
    else {
      SB_USER_CHECK(!dir, "'export' takes one run directory ('%s' and '%s' given)", dir, argv[i]);
      dir = argv[i];
    }
  }
  SB_USER_CHECK(dir, "'export' needs a run directory; see 'spraybed help export'");
  if (out) {
    x.f = fopen(out, "w");
    x.name = out;
    SB_USER_CHECK(x.f, "%s: cannot write; check the path given with -o", out);
  }
  PetscErrorCode ierr = export_run(dir, events, &x);
  free(x.ev);
  int bad = ferror(x.f);
  if (out)
    bad |= fclose(x.f);
  else
    bad |= fflush(x.f);
  PetscCall(ierr);
  PetscCheck(!bad, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "%s: write failed; check the disk space",
             out ? out : "standard output");
  PetscFunctionReturn(0);
}
