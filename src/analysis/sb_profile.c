#include "analysis/sb_profile.h"
#include "analysis/sb_x3p.h"
#include "core/sb_csv.h"
#include "core/sb_error.h"
#include "core/sb_units.h"
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

typedef struct {
  char key[32], value[256];
  int line;
} SbMeta;

#define SB_NMETA 5
static const char *sb_meta_keys[SB_NMETA] = {"dx", "dy", "xy_unit", "z_unit", "id"};

typedef struct {
  SbMeta meta[SB_NMETA]; /* line 0: absent */
  int has_header;        /* first data line is not all numbers */
  int first_line;
} SbScan;

/* A field strtod reads whole (NaN and inf included: they are numbers, just not finite). */
static int sb_numeric_like(const char *s) {
  char *end;
  while (isspace((unsigned char)*s))
    s++;
  if (*s == '"') s++;
  strtod(s, &end);
  if (end == s) return 0;
  while (isspace((unsigned char)*end) || *end == '"')
    end++;
  return *end == 0;
}

/* Comment metadata and the layout, from one pass over the file. */
static PetscErrorCode sb_scan(const char *path, SbScan *sc) {
  PetscFunctionBegin;
  memset(sc, 0, sizeof *sc);
  FILE *fp = fopen(path, "rb");
  SB_USER_CHECK(fp, "%s: cannot open (%s); check the path", path, strerror(errno));
  char *buf = NULL;
  size_t cap = 0;
  int line = 0;
  while (getline(&buf, &cap, fp) >= 0) {
    line++;
    char *s = sb_str_trim(buf);
    if (!*s) continue;
    if (*s != '#') {
      if (!sc->first_line) {
        sc->first_line = line;
        char *tok = s, *comma;
        do {
          comma = strchr(tok, ',');
          if (comma) *comma = 0;
          if (!sb_numeric_like(tok)) sc->has_header = 1;
          if (comma) tok = comma + 1;
        } while (comma);
      }
      continue;
    }
    s = sb_str_trim(s + 1);
    char *sep = strpbrk(s, "=:");
    if (!sep) continue;
    *sep = 0;
    char *key = sb_str_trim(s), *val = sb_str_trim(sep + 1);
    for (int k = 0; k < SB_NMETA; k++)
      if (!strcasecmp(key, sb_meta_keys[k])) {
        if (sc->meta[k].line) {
          fclose(fp);
          free(buf);
          SB_USER_ERROR("%s:%d: '%s' given again (first on line %d); keep one", path, line,
                        sb_meta_keys[k], sc->meta[k].line);
        }
        snprintf(sc->meta[k].key, sizeof sc->meta[k].key, "%s", sb_meta_keys[k]);
        snprintf(sc->meta[k].value, sizeof sc->meta[k].value, "%s", val);
        sc->meta[k].line = line;
      }
  }
  free(buf);
  fclose(fp);
  PetscFunctionReturn(0);
}

/* Metres per unit of `unit`; `where` prefixes the message. */
static PetscErrorCode sb_unit_scale(const char *where, const char *what, const char *unit,
                                    double *scale) {
  char text[300], msg[256];
  PetscFunctionBegin;
  snprintf(text, sizeof text, "1 %s", unit);
  SB_USER_CHECK(*unit && sb_units_parse(text, "m", 0, scale, msg, sizeof msg) && *scale > 0,
                "%s: %s '%s' is not a length unit; give e.g. m, mm, um or nm", where, what, unit);
  PetscFunctionReturn(0);
}

/* One unit from the caller and/or the file; they must agree. */
static PetscErrorCode sb_pick_unit(const char *path, const SbMeta *m, const char *opt,
                                   const char *optname, double *scale) {
  char where[300];
  double a = 1, b;
  PetscFunctionBegin;
  if (opt) PetscCall(sb_unit_scale("option", optname, opt, &a));
  if (m->line) {
    snprintf(where, sizeof where, "%s:%d", path, m->line);
    PetscCall(sb_unit_scale(where, m->key, m->value, &b));
    SB_USER_CHECK(!opt || fabs(a - b) <= 1e-12 * b,
                  "%s:%d: the file says %s = %s but %s is %s; drop one of them", path, m->line,
                  m->key, m->value, optname, opt);
    a = b;
  }
  *scale = a;
  PetscFunctionReturn(0);
}

/* A spacing: "0.5 um" or a bare number in the lateral unit. */
static PetscErrorCode sb_spacing(const char *where, const char *what, const char *text, double xy,
                                 double *v) {
  char msg[256];
  PetscFunctionBegin;
  double x;
  if (sb_parse_double(text, &x))
    x *= xy;
  else
    SB_USER_CHECK(sb_units_parse(text, "m", 0, &x, msg, sizeof msg),
                  "%s: %s '%s': %s; give e.g. '0.5 um'", where, what, text, msg);
  SB_USER_CHECK(x > 0 && isfinite(x), "%s: %s '%s' must be a positive length", where, what, text);
  *v = x;
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_pick_spacing(const char *path, const SbMeta *m, const char *opt,
                                      const char *optname, double xy, double *v) {
  char where[300];
  double a = 0, b;
  PetscFunctionBegin;
  if (opt) PetscCall(sb_spacing("option", optname, opt, xy, &a));
  if (m->line) {
    snprintf(where, sizeof where, "%s:%d", path, m->line);
    PetscCall(sb_spacing(where, m->key, m->value, xy, &b));
    SB_USER_CHECK(!opt || fabs(a - b) <= 1e-9 * b,
                  "%s:%d: the file says %s = %s but %s is %s; drop one of them", path, m->line,
                  m->key, m->value, optname, opt);
    a = b;
  }
  *v = a;
  PetscFunctionReturn(0);
}

static int sb_column_ci(const SbCsv *c, const char *name) {
  for (int i = 0; i < c->ncol; i++)
    if (!strcasecmp(c->header[i], name)) return i;
  return -1;
}

/* The profile of the table c into s (s->z allocated here; the caller frees the surface
 * on error). */
static PetscErrorCode sb_profile_from_csv(const SbCsv *c, const char *path, double xy, double zs,
                                          double dx_given, double *x, SbSurface *s) {
  int cx = sb_column_ci(c, "x"), cz = sb_column_ci(c, "z"), n = c->nrow;
  PetscFunctionBegin;
  SB_USER_CHECK(cz >= 0,
                "%s:%d: no column 'z'; a profile needs the columns x,z (or z and '# dx = ...')",
                path, c->header_line);
  SB_USER_CHECK(
      cx >= 0 || dx_given > 0,
      "%s:%d: no column 'x' and no spacing; add the column x, a '# dx = ...' line or --dx", path,
      c->header_line);
  s->nx = n;
  s->ny = 1;
  s->dy = 0;
  PetscCall(PetscMalloc1(n, &s->z));
  for (int i = 0; i < n; i++) {
    PetscCall(sb_csv_number(c, i, cz, &s->z[i]));
    s->z[i] *= zs;
  }
  if (cx < 0) {
    s->dx = dx_given;
    PetscFunctionReturn(0);
  }
  for (int i = 0; i < n; i++) {
    PetscCall(sb_csv_number(c, i, cx, &x[i]));
    x[i] *= xy;
  }
  for (int i = 1; i < n; i++)
    SB_USER_CHECK(x[i] > x[i - 1], "%s:%d: x = %s does not increase; sort the profile by x", path,
                  c->line[i], sb_csv_cell(c, i, cx));
  double dx = (x[n - 1] - x[0]) / (n - 1), *step;
  char g[2][32]; /* PETSc's %g writes "2." for 2 */
  /* Each step within 10 % of the median step (a gap or a repeat shows at its line), each
   * point within half a spacing of the uniform grid (no slow drift). */
  PetscCall(PetscMalloc1(n - 1, &step));
  for (int i = 1; i < n; i++)
    step[i - 1] = x[i] - x[i - 1];
  double med = sb_roughness_median(step, n - 1);
  PetscCall(PetscFree(step));
  snprintf(g[0], sizeof g[0], "%.6g", med / xy);
  for (int i = 1; i < n; i++)
    SB_USER_CHECK(fabs(x[i] - x[i - 1] - med) <= 0.1 * med &&
                      fabs(x[i] - x[0] - i * dx) <= 0.5 * dx,
                  "%s:%d: x = %s is off the uniform grid of spacing %s (in the file's unit); "
                  "resample the profile to uniform spacing",
                  path, c->line[i], sb_csv_cell(c, i, cx), g[0]);
  snprintf(g[0], sizeof g[0], "%.6g", dx);
  snprintf(g[1], sizeof g[1], "%.6g", dx_given);
  SB_USER_CHECK(!(dx_given > 0) || fabs(dx_given - dx) <= 0.01 * dx,
                "%s: the spacing of the x column (%s m) differs from dx (%s m); drop dx", path,
                g[0], g[1]);
  s->dx = dx;
  PetscFunctionReturn(0);
}

/* One cleanup path: the table and the x column are freed whatever the profile's fault. */
static PetscErrorCode sb_read_profile(const char *path, double xy, double zs, double dx_given,
                                      SbSurface *s) {
  SbCsv *c;
  double *x;
  PetscFunctionBegin;
  PetscCall(sb_csv_read(path, 3, &c));
  PetscCall(PetscMalloc1(c->nrow, &x));
  PetscErrorCode ierr = sb_profile_from_csv(c, path, xy, zs, dx_given, x, s);
  PetscCall(PetscFree(x));
  PetscCall(sb_csv_destroy(&c));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_map_from_csv(const SbCsv *c, const char *path, double zs, double dx,
                                      double dy, SbSurface *s) {
  PetscFunctionBegin;
  SB_USER_CHECK(dx > 0, "%s: a height map needs its spacing; add '# dx = 0.5 um' or give --dx",
                path);
  s->nx = c->ncol;
  s->ny = c->nrow;
  s->dx = dx;
  s->dy = dy > 0 ? dy : dx;
  size_t N = (size_t)s->nx * s->ny;
  PetscCall(PetscMalloc1(N, &s->z));
  for (int j = 0; j < s->ny; j++)
    for (int i = 0; i < s->nx; i++) {
      const char *t = sb_csv_cell(c, j, i);
      double v;
      SB_USER_CHECK(sb_parse_double(t, &v),
                    "%s:%d: column %d: '%s' is not a finite number; fill or crop missing points",
                    path, c->line[j], i + 1, t);
      s->z[(size_t)j * s->nx + i] = v * zs;
    }
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_read_map(const char *path, double zs, double dx, double dy, SbSurface *s) {
  SbCsv *c;
  PetscFunctionBegin;
  PetscCall(sb_csv_read_noheader(path, &c));
  PetscErrorCode ierr = sb_map_from_csv(c, path, zs, dx, dy, s);
  PetscCall(sb_csv_destroy(&c));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_profile_read(const char *path, const SbProfileReadOptions *o, SbProfile **out) {
  SbScan sc;
  SbProfile *p;
  double xy, zs, dx, dy;
  PetscFunctionBegin;
  if (sb_x3p_is_zip(path)) {
    PetscCall(PetscNew(&p));
    PetscCall(PetscStrallocpy(path, &p->path));
    PetscErrorCode ierr = sb_x3p_read(path, &p->s);
    if (ierr) {
      PetscCall(sb_profile_destroy(&p));
      PetscCall(ierr);
    }
    *out = p;
    PetscFunctionReturn(0);
  }
  PetscCall(sb_scan(path, &sc));
  SB_USER_CHECK(sc.first_line, "%s:1: the file is empty; give a profile (x,z) or a height map",
                path);
  PetscCall(sb_pick_unit(path, &sc.meta[2], o->xy_unit, "--xy-unit", &xy));
  PetscCall(sb_pick_unit(path, &sc.meta[3], o->z_unit, "--z-unit", &zs));
  PetscCall(sb_pick_spacing(path, &sc.meta[0], o->dx, "--dx", xy, &dx));
  PetscCall(sb_pick_spacing(path, &sc.meta[1], o->dy, "--dy", xy, &dy));
  PetscCall(PetscNew(&p));
  PetscCall(PetscStrallocpy(path, &p->path));
  if (sc.meta[4].line) {
    SB_USER_CHECK(sc.meta[4].value[0], "%s:%d: empty id; give '# id = NAME'", path,
                  sc.meta[4].line);
    PetscCall(PetscStrallocpy(sc.meta[4].value, &p->id));
  }
  PetscErrorCode ierr = sc.has_header ? sb_read_profile(path, xy, zs, dx, &p->s)
                                      : sb_read_map(path, zs, dx, dy, &p->s);
  if (ierr) {
    PetscCall(sb_profile_destroy(&p));
    PetscCall(ierr);
  }
  *out = p;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_profile_destroy(SbProfile **p) {
  PetscFunctionBegin;
  if (!*p) PetscFunctionReturn(0);
  PetscCall(PetscFree((*p)->s.z));
  PetscCall(PetscFree((*p)->path));
  PetscCall(PetscFree((*p)->id));
  PetscCall(PetscFree(*p));
  PetscFunctionReturn(0);
}
