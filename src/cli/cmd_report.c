/* spraybed report DIR... [--fit MODEL --table CSV]... -o OUT: figures and an index.html
 * (analysis/sb_report.h). */
#include "analysis/sb_report.h"
#include "cli/sb_cli.h"
#include "cli/sb_commands.h"
#include "core/sb_error.h"
#include "core/sb_log.h"
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* "t0:t1" in simulated time, units allowed, an empty side open. */
static PetscErrorCode parse_window(const char *text, double w[2]) {
  PetscFunctionBegin;
  const char *c = strchr(text, ':');
  SB_USER_CHECK(c && !strchr(c + 1, ':') && strlen(text) < 200,
                "option --window of 'report': '%s' is not t0:t1; give e.g. 50:60 or \"50 s:1 min\"",
                text);
  char a[200], b[200];
  snprintf(a, sizeof a, "%.*s", (int)(c - text), text);
  snprintf(b, sizeof b, "%s", c + 1);
  w[0] = -INFINITY;
  w[1] = INFINITY;
  if (strspn(a, " ") < strlen(a)) PetscCall(sb_arg_quantity("report", "--window", a, "s", &w[0]));
  if (strspn(b, " ") < strlen(b)) PetscCall(sb_arg_quantity("report", "--window", b, "s", &w[1]));
  SB_USER_CHECK(w[0] <= w[1], "option --window of 'report': %g s is after %g s; give t0 <= t1",
                w[0], w[1]);
  PetscFunctionReturn(0);
}

static PetscErrorCode parse_args(int argc, char **argv, SbReportInput *in, const char **runs,
                                 const char **models, const char **tables, const char **out) {
  PetscFunctionBegin;
  int ntab = 0;
  for (int i = 1; i < argc; i++) {
    const char *v;
    if (sb_arg_value(argc, argv, &i, "-o", &v) || sb_arg_value(argc, argv, &i, "--output", &v)) {
      SB_ARG_NEED("report", "-o", v);
      *out = v;
    } else if (sb_arg_value(argc, argv, &i, "--fit", &v)) {
      SB_ARG_NEED("report", "--fit", v);
      SB_USER_CHECK(in->nfit == ntab,
                    "option --fit %s of 'report': the --fit before it has no "
                    "--table; give --fit MODEL --table CSV pairs",
                    v);
      models[in->nfit++] = v;
    } else if (sb_arg_value(argc, argv, &i, "--table", &v)) {
      SB_ARG_NEED("report", "--table", v);
      SB_USER_CHECK(ntab == in->nfit - 1,
                    "option --table %s of 'report' needs a --fit MODEL "
                    "before it",
                    v);
      tables[ntab++] = v;
    } else if (sb_arg_value(argc, argv, &i, "--model", &v)) {
      SB_ARG_NEED("report", "--model", v);
      in->model = v;
    } else if (sb_arg_value(argc, argv, &i, "--id", &v)) {
      SB_ARG_NEED("report", "--id", v);
      in->id_col = v;
    } else if (sb_arg_value(argc, argv, &i, "--window", &v)) {
      SB_ARG_NEED("report", "--window", v);
      PetscCall(parse_window(v, in->window));
      in->window_set = 1;
    } else if (sb_arg_value(argc, argv, &i, "--bins", &v)) {
      double n;
      SB_ARG_NEED("report", "--bins", v);
      PetscCall(sb_arg_quantity("report", "--bins", v, "", &n));
      SB_USER_CHECK(n >= 2 && n <= 10000 && n == floor(n),
                    "option --bins of 'report': '%s' is not a whole number from 2 to 10000", v);
      in->nbins = (int)n;
    } else if (argv[i][0] == '-' && argv[i][1])
      PetscCall(sb_arg_unknown("report", argv[i]));
    else
      runs[in->nrun++] = argv[i];
  }
  SB_USER_CHECK(ntab == in->nfit, "option --fit %s of 'report' has no --table CSV after it",
                in->nfit ? models[in->nfit - 1] : "");
  SB_USER_CHECK(*out, "'report' needs -o OUT (a directory for the figures)");
  PetscFunctionReturn(0);
}

PetscErrorCode sb_cmd_report(int argc, char **argv) {
  PetscFunctionBegin;
  const char **runs = calloc((size_t)argc, sizeof *runs),
             **models = calloc((size_t)argc, sizeof *models),
             **tables = calloc((size_t)argc, sizeof *tables), *out = NULL;
  SbReportInput in = {
      .runs = runs, .fit_model = models, .fit_table = tables, .id_col = "id", .nbins = 40};
  PetscErrorCode ierr = runs && models && tables ? 0 : PETSC_ERR_MEM;
  if (!ierr) ierr = parse_args(argc, argv, &in, runs, models, tables, &out);
  if (!ierr && mkdir(out, 0777) && errno != EEXIST) {
    free(runs), free(models), free(tables);
    SB_USER_ERROR("cannot create %s: %s; check -o", out, strerror(errno));
  }
  if (!ierr) ierr = sb_report_make(&in, out);
  if (!ierr) sb_info("report: %s/index.html", out);
  free(runs);
  free(models);
  free(tables);
  PetscCheck(ierr != PETSC_ERR_MEM, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  PetscCall(ierr);
  PetscFunctionReturn(0);
}
