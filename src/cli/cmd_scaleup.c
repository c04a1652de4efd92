#include "cli/sb_cli.h"
#include "cli/sb_commands.h"
#include "core/sb_error.h"
#include "core/sb_log.h"
#include "couple/sb_setup.h"
#include "workflow/sb_scaleup.h"
#include <errno.h>
#include <libgen.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define SB_MAX_SETS_NOZ 16

/* "1,4" (counting from 1) -> 0-based indices. */
static PetscErrorCode sb_parse_nozzle_set(const char *text, PetscInt *v, int *n) {
  PetscFunctionBegin;
  *n = 0;
  const char *p = text;
  while (*p) {
    char *end;
    long k = strtol(p, &end, 10);
    SB_USER_CHECK(end != p && k >= 1 && *n < SB_MAX_NOZZLES,
                  "--nozzles %s: give nozzle numbers counting from 1, separated by commas, e.g. "
                  "--nozzles 1,4",
                  text);
    for (int i = 0; i < *n; i++)
      SB_USER_CHECK(v[i] != k - 1, "--nozzles %s: nozzle %ld is named twice", text, k);
    v[(*n)++] = (PetscInt)(k - 1);
    p = end;
    if (*p == ',')
      p++;
    else
      SB_USER_CHECK(
          !*p, "--nozzles %s: give nozzle numbers separated by commas, e.g. --nozzles 1,4", text);
  }
  SB_USER_CHECK(*n > 0, "--nozzles needs at least one nozzle number");
  PetscFunctionReturn(0);
}

static void sb_stem(const char *path, char *out, size_t n) {
  char tmp[PETSC_MAX_PATH_LEN];
  snprintf(tmp, sizeof tmp, "%s", path);
  char *b = basename(tmp);
  char *dot = strrchr(b, '.');
  if (dot) *dot = 0;
  snprintf(out, n, "%s", b);
}

PetscErrorCode sb_cmd_scaleup(int argc, char **argv) {
  const char *lab = NULL, *geo = NULL, *dir = NULL, *val;
  const char *nozzle_sets[SB_MAX_SETS_NOZ];
  int nns = 0;
  double factor = 0;
  PetscBool force = PETSC_FALSE;
  SbSetList sets = {.n = 0};
  PetscErrorCode err;
  PetscFunctionBegin;
  for (int i = 1; i < argc; i++) {
    if (sb_arg_value(argc, argv, &i, "--to", &val)) {
      SB_ARG_NEED("scaleup", "--to", val);
      geo = val;
    } else if (sb_arg_value(argc, argv, &i, "--factor", &val)) {
      SB_ARG_NEED("scaleup", "--factor", val);
      PetscCall(sb_arg_quantity("scaleup", "--factor", val, "", &factor));
      SB_USER_CHECK(factor > 0, "--factor %s: give a positive number", val);
    } else if (sb_arg_value(argc, argv, &i, "--nozzles", &val)) {
      SB_ARG_NEED("scaleup", "--nozzles", val);
      SB_USER_CHECK(nns < SB_MAX_SETS_NOZ, "at most %d --nozzles sets", SB_MAX_SETS_NOZ);
      nozzle_sets[nns++] = val;
    } else if (sb_arg_value(argc, argv, &i, "-o", &val)) {
      SB_ARG_NEED("scaleup", "-o", val);
      dir = val;
    } else if (sb_arg_flag(argv, i, "--force"))
      force = PETSC_TRUE;
    else if (sb_arg_set(argc, argv, &i, &sets, &err))
      PetscCall(err);
    else if (argv[i][0] != '-' && !lab)
      lab = argv[i];
    else
      PetscCall(sb_arg_unknown("scaleup", argv[i]));
  }
  SB_USER_CHECK(lab, "scaleup needs the lab case: spraybed scaleup LAB_CASE --to PILOT_GEOMETRY "
                     "--nozzles SET -o DIR");
  SB_USER_CHECK(geo, "scaleup needs --to PILOT_GEOMETRY (a file with apparatus and spray.nozzles, "
                     "e.g. cases/gf25/geometry.cfg)");
  SB_USER_CHECK(
      nns > 0,
      "scaleup needs at least one --nozzles SET, e.g. --nozzles 1 --nozzles 1,4 --nozzles 1,2,3,4");
  SB_USER_CHECK(dir, "scaleup needs -o DIR for the pilot cases");
  if (mkdir(dir, 0777) && errno != EEXIST)
    SB_USER_ERROR("cannot create %s (%s)", dir, strerror(errno));
  char ls[128], gs[128];
  sb_stem(lab, ls, sizeof ls);
  sb_stem(geo, gs, sizeof gs);
  for (int k = 0; k < nns; k++) {
    PetscInt active[SB_MAX_NOZZLES];
    int na;
    PetscCall(sb_parse_nozzle_set(nozzle_sets[k], active, &na));
    char name[300], path[PETSC_MAX_PATH_LEN + 400];
    snprintf(name, sizeof name, "%s-%s-n", ls, gs);
    for (int i = 0; i < na; i++)
      snprintf(name + strlen(name), sizeof name - strlen(name), "%s%d", i ? "-" : "",
               (int)active[i] + 1);
    snprintf(path, sizeof path, "%s/%s.cfg", dir, name);
    SB_USER_CHECK(force || access(path, F_OK),
                  "%s exists; add --force to replace it or choose another -o", path);
    SbCase out;
    SbScaleup info;
    PetscCall(sb_scaleup_make(lab, sets.v, sets.n, geo, factor, active, na, name, &out, &info));
    PetscCall(sb_case_write(out, path, info.summary));
    PetscCall(sb_case_destroy(&out));
    /* What was written must be a valid case. */
    SbCase chk;
    SbSetup s;
    PetscCall(sb_case_load(path, &chk));
    PetscCall(sb_setup_read(chk, &s));
    PetscCall(sb_case_destroy(&chk));
    printf("%s: factor %.6g, %d of %d nozzles, gas %.6g kg/s, spray %.6g g/min, bed %.6g kg\n",
           path, info.factor, na, info.n_nozzles, s.gas.mass_flow, s.spray.rate * 6e4, s.bed.mass);
  }
  PetscFunctionReturn(0);
}
