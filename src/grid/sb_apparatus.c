#include "grid/sb_apparatus.h"
#include <math.h>
#include <string.h>

PetscErrorCode sb_apparatus_read(SbCase c, SbApparatus *a) {
  char shape[32];
  PetscFunctionBegin;
  memset(a, 0, sizeof *a);
  PetscCall(sb_case_string(c,
                           &(SbKey){.key = "apparatus.shape",
                                    .def = "cylinder",
                                    .choices = "box|cylinder|frustum",
                                    .help = "cross-section of the product container"},
                           shape, sizeof shape));
  a->shape = !strcmp(shape, "box")       ? SB_SHAPE_BOX
             : !strcmp(shape, "frustum") ? SB_SHAPE_FRUSTUM
                                         : SB_SHAPE_CYLINDER;
  PetscCall(sb_case_real(
      c,
      &(SbKey){.key = "apparatus.height",
               .unit = "m",
               .def = "0.6 m",
               .range = SB_POSITIVE,
               .help = "height of the simulated domain above the distributor (outlet)"},
      &a->height));
  if (a->shape == SB_SHAPE_BOX || sb_case_explaining(c)) {
    PetscCall(sb_case_real(c,
                           &(SbKey){.key = "apparatus.base_length",
                                    .unit = "m",
                                    .def = NULL,
                                    .range = SB_POSITIVE,
                                    .help = "box: distributor extent along x"},
                           &a->base_length));
    PetscCall(sb_case_real(c,
                           &(SbKey){.key = "apparatus.base_width",
                                    .unit = "m",
                                    .def = NULL,
                                    .range = SB_POSITIVE,
                                    .help = "box: distributor extent along z"},
                           &a->base_width));
    char dl[64], dw[64];
    snprintf(dl, sizeof dl, "%.10g m", a->base_length);
    snprintf(dw, sizeof dw, "%.10g m", a->base_width);
    PetscCall(sb_case_real(
        c,
        &(SbKey){.key = "apparatus.top_length",
                 .unit = "m",
                 .def = dl,
                 .range = SB_POSITIVE,
                 .help = "box: extent along x at taper_height and above (default: base_length)"},
        &a->top_length));
    PetscCall(sb_case_real(
        c,
        &(SbKey){.key = "apparatus.top_width",
                 .unit = "m",
                 .def = dw,
                 .range = SB_POSITIVE,
                 .help = "box: extent along z at taper_height and above (default: base_width)"},
        &a->top_width));
  }
  if (a->shape != SB_SHAPE_BOX || sb_case_explaining(c)) {
    PetscCall(sb_case_real(c,
                           &(SbKey){.key = "apparatus.base_diameter",
                                    .unit = "m",
                                    .def = NULL,
                                    .range = SB_POSITIVE,
                                    .help = "cylinder/frustum: distributor diameter"},
                           &a->base_diameter));
    char dd[64];
    snprintf(dd, sizeof dd, "%.10g m", a->base_diameter);
    PetscCall(sb_case_real(c,
                           &(SbKey){.key = "apparatus.top_diameter",
                                    .unit = "m",
                                    .def = dd,
                                    .range = SB_POSITIVE,
                                    .help = "frustum: diameter at taper_height and above"},
                           &a->top_diameter));
  }
  char dh[64];
  snprintf(dh, sizeof dh, "%.10g m", a->height);
  PetscCall(sb_case_real(c,
                         &(SbKey){.key = "apparatus.taper_height",
                                  .unit = "m",
                                  .def = dh,
                                  .range = SB_POSITIVE,
                                  .help = "frustum/box: height at which the widening section ends"},
                         &a->taper_height));
  if (!sb_case_explaining(c) && a->taper_height > a->height)
    PetscCall(sb_case_error(c, "apparatus.taper_height",
                            "lies above apparatus.height; make it <= %g m", a->height));
  if (a->shape == SB_SHAPE_CYLINDER) a->top_diameter = a->base_diameter;
  PetscFunctionReturn(0);
}

/* Linear widening up to taper_height, straight above. */
static double sb_lerp_size(double base, double top, double taper, double y) {
  if (y <= 0) return base;
  if (y >= taper) return top;
  return base + (top - base) * y / taper;
}

static void sb_section(const SbApparatus *a, double y, double *lx, double *lz, double *d) {
  *d = sb_lerp_size(a->base_diameter, a->top_diameter, a->taper_height, y);
  *lx = sb_lerp_size(a->base_length, a->top_length, a->taper_height, y);
  *lz = sb_lerp_size(a->base_width, a->top_width, a->taper_height, y);
}

double sb_apparatus_area_at(const SbApparatus *a, double y) {
  double lx, lz, d;
  sb_section(a, y, &lx, &lz, &d);
  return a->shape == SB_SHAPE_BOX ? lx * lz : 0.25 * M_PI * d * d;
}

double sb_apparatus_base_area(const SbApparatus *a) {
  return sb_apparatus_area_at(a, 0);
}

double sb_apparatus_volume_below(const SbApparatus *a, double y) {
  /* Simpson's rule is exact for the quadratic area of a linear taper. */
  double ym = y < a->taper_height ? y : a->taper_height;
  double v = ym / 6 *
             (sb_apparatus_area_at(a, 0) + 4 * sb_apparatus_area_at(a, ym / 2) +
              sb_apparatus_area_at(a, ym));
  if (y > ym) v += (y - ym) * sb_apparatus_area_at(a, ym);
  return v;
}

void sb_apparatus_bounds(const SbApparatus *a, double lo[3], double hi[3]) {
  double hx, hz;
  if (a->shape == SB_SHAPE_BOX) {
    hx = 0.5 * fmax(a->base_length, a->top_length);
    hz = 0.5 * fmax(a->base_width, a->top_width);
  } else {
    hx = hz = 0.5 * fmax(a->base_diameter, a->top_diameter);
  }
  lo[0] = -hx, lo[1] = 0, lo[2] = -hz;
  hi[0] = hx, hi[1] = a->height, hi[2] = hz;
}

int sb_apparatus_inside(const SbApparatus *a, const double x[3]) {
  if (x[1] < 0 || x[1] > a->height) return 0;
  double lx, lz, d;
  sb_section(a, x[1], &lx, &lz, &d);
  if (a->shape == SB_SHAPE_BOX) return fabs(x[0]) <= 0.5 * lx && fabs(x[2]) <= 0.5 * lz;
  return x[0] * x[0] + x[2] * x[2] <= 0.25 * d * d;
}

/* |L/h - round(L/h)| small: L is a whole number of cells. */
static int sb_whole_cells(double L, double h) {
  double q = L / h;
  return fabs(q - round(q)) < 1e-6 * fmax(1, q);
}

int sb_apparatus_cells_fit(const SbApparatus *a, double h) {
  if (a->shape != SB_SHAPE_BOX) return 1;
  return sb_whole_cells(a->base_length, h) && sb_whole_cells(a->base_width, h);
}

double sb_apparatus_fitting_cell(const SbApparatus *a, double h) {
  if (sb_apparatus_cells_fit(a, h)) return h;
  if (a->shape != SB_SHAPE_BOX || !(h > 0)) return 0;
  /* search outwards from the cell count nearest to h along the longer side */
  double L = fmax(a->base_length, a->base_width);
  long n0 = lround(L / h);
  if (n0 < 1) n0 = 1;
  for (long dn = 0; dn <= 3 * n0; dn++)
    for (int sgn = -1; sgn <= 1; sgn += 2) {
      long n = n0 + sgn * dn;
      if (2 * n >= n0 && sb_apparatus_cells_fit(a, L / n)) return L / n;
    }
  return 0;
}
