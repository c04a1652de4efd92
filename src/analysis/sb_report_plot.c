#include "analysis/sb_report_plot.h"
#include "core/sb_error.h"
#include <math.h>
#include <plplot/plplot.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

/* Colour map 0: 0 background (white), 1 axes and text (black), 2.. the series. */
static const PLINT pal_r[] = {255, 0, 31, 255, 44, 214, 148, 140, 227, 127, 188, 23, 0, 255};
static const PLINT pal_g[] = {255, 0, 119, 127, 160, 39, 103, 86, 119, 127, 189, 190, 0, 215};
static const PLINT pal_b[] = {255, 0, 180, 14, 44, 40, 189, 75, 194, 127, 34, 207, 128, 0};
#define NPAL ((int)(sizeof pal_r / sizeof pal_r[0]))

PetscErrorCode sb_figure_create(const char *name, const char *title, int nx, int ny, SbFigure **f) {
  PetscFunctionBegin;
  SbFigure *g = calloc(1, sizeof *g);
  PetscCheck(g, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  SbPanel *panel = calloc((size_t)(nx * ny), sizeof *panel);
  if (!panel) free(g);
  PetscCheck(panel, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  g->panel = panel;
  snprintf(g->name, sizeof g->name, "%s", name);
  snprintf(g->title, sizeof g->title, "%s", title);
  g->nx = nx;
  g->ny = ny;
  g->npanel = nx * ny;
  g->width = nx * ny > 1 ? 1200 : 900;
  g->height = nx * ny > 1 ? 300 * ny + 100 : 620;
  *f = g;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_figure_destroy(SbFigure **f) {
  PetscFunctionBegin;
  SbFigure *g = *f;
  if (!g) PetscFunctionReturn(0);
  for (int p = 0; p < g->npanel; p++) {
    for (int s = 0; s < g->panel[p].nseries; s++) {
      free(g->panel[p].series[s].x);
      free(g->panel[p].series[s].y);
      free(g->panel[p].series[s].ylo);
      free(g->panel[p].series[s].yhi);
    }
    free(g->panel[p].series);
    if (g->panel[p].image) free(g->panel[p].image->v);
    free(g->panel[p].image);
  }
  free(g->panel);
  free(g);
  *f = NULL;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_figure_add(SbFigure *f, int p, const char *name, SbSeriesKind kind, int n,
                             const double *x, const double *y) {
  PetscFunctionBegin;
  SbPanel *P = &f->panel[p];
  PetscCheck(P->nseries < SB_REPORT_MAX_SERIES, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
             "more than %d series in one panel", SB_REPORT_MAX_SERIES);
  SbSeries *ns = realloc(P->series, sizeof *ns * (size_t)(P->nseries + 1));
  PetscCheck(ns, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  P->series = ns;
  SbSeries *s = &ns[P->nseries];
  memset(s, 0, sizeof *s);
  snprintf(s->name, sizeof s->name, "%s", name);
  s->kind = kind;
  s->n = n;
  s->x = malloc(sizeof *s->x * (size_t)(n > 0 ? n : 1));
  s->y = malloc(sizeof *s->y * (size_t)(n > 0 ? n : 1));
  PetscCheck(s->x && s->y, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  if (n > 0) {
    memcpy(s->x, x, sizeof *x * (size_t)n);
    memcpy(s->y, y, sizeof *y * (size_t)n);
  }
  P->nseries++;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_figure_set_errors(SbFigure *f, int p, int s, const double *lo, const double *hi) {
  PetscFunctionBegin;
  SbSeries *S = &f->panel[p].series[s];
  size_t n = (size_t)(S->n > 0 ? S->n : 1);
  S->ylo = malloc(sizeof *S->ylo * n);
  S->yhi = malloc(sizeof *S->yhi * n);
  PetscCheck(S->ylo && S->yhi, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  if (S->n > 0) {
    memcpy(S->ylo, lo, sizeof *lo * (size_t)S->n);
    memcpy(S->yhi, hi, sizeof *hi * (size_t)S->n);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode sb_figure_set_image(SbFigure *f, int p, const char *name, int nx, int ny,
                                   const double *v, const double extent[4], const char *label,
                                   const char *note) {
  PetscFunctionBegin;
  SbPanel *P = &f->panel[p];
  PetscCheck(!P->image && nx > 0 && ny > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
             "one image of at least one cell per panel");
  SbImage *im = calloc(1, sizeof *im);
  double *w = malloc(sizeof *w * (size_t)nx * (size_t)ny);
  if (!im || !w) free(im), free(w);
  PetscCheck(im && w, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  memcpy(w, v, sizeof *w * (size_t)nx * (size_t)ny);
  snprintf(im->name, sizeof im->name, "%s", name);
  snprintf(im->label, sizeof im->label, "%s", label);
  snprintf(im->note, sizeof im->note, "%s", note ? note : "");
  im->nx = nx;
  im->ny = ny;
  im->v = w;
  memcpy(im->extent, extent, sizeof im->extent);
  P->image = im;
  PetscFunctionReturn(0);
}

int sb_figure_series_names(const SbFigure *f, const char **names, int max) {
  int n = 0;
  for (int p = 0; p < f->npanel; p++)
    for (int s = -1; s < f->panel[p].nseries; s++) {
      if (s < 0 && !f->panel[p].image) continue;
      const char *nm = s < 0 ? f->panel[p].image->name : f->panel[p].series[s].name;
      int seen = 0;
      for (int k = 0; k < n && !seen; k++)
        seen = !strcmp(names[k], nm);
      if (!seen && n < max) names[n++] = nm;
    }
  return n;
}

static void panel_range(const SbPanel *P, double r[4]) {
  r[0] = r[2] = INFINITY;
  r[1] = r[3] = -INFINITY;
  for (int s = 0; s < P->nseries; s++)
    for (int i = 0; i < P->series[s].n; i++) {
      double x = P->series[s].x[i], y = P->series[s].y[i];
      if (!isfinite(x) || !isfinite(y)) continue;
      double xl = x, xh = x;
      if (P->series[s].kind == SB_SERIES_BARS) xl -= 0.5, xh += 0.5;
      r[0] = fmin(r[0], xl);
      r[1] = fmax(r[1], xh);
      r[2] = fmin(r[2], y);
      r[3] = fmax(r[3], y);
      if (P->series[s].ylo && isfinite(P->series[s].ylo[i]) && isfinite(P->series[s].yhi[i])) {
        r[2] = fmin(r[2], P->series[s].ylo[i]);
        r[3] = fmax(r[3], P->series[s].yhi[i]);
      }
    }
  if (r[0] > r[1]) r[0] = 0, r[1] = 1, r[2] = 0, r[3] = 1;
  if (P->zero_based) r[2] = fmin(r[2], 0), r[3] = fmax(r[3], 0);
  if (P->identity) {
    double lo = fmin(r[0], r[2]), hi = fmax(r[1], r[3]);
    r[0] = r[2] = lo;
    r[1] = r[3] = hi;
  }
  for (int a = 0; a < 4; a += 2) {
    double w = r[a + 1] - r[a], mag = fmax(fabs(r[a]), fabs(r[a + 1]));
    if (w <= 1e-9 * mag || w <= 0) { /* constant (to rounding): a range around it */
      double mid = 0.5 * (r[a] + r[a + 1]);
      w = mag > 0 ? 0.1 * mag : 1;
      r[a] = mid - 0.5 * w;
      r[a + 1] = mid + 0.5 * w;
    }
    int bars = a == 0 && P->nseries && P->series[0].kind == SB_SERIES_BARS;
    double pad = bars ? 0 : 0.05 * w;
    if (a == 2 && P->zero_based && r[2] == 0)
      r[a + 1] += 0.08 * w;
    else
      r[a] -= pad, r[a + 1] += (a == 2 ? 0.18 : 0.05) * w; /* room for the legend */
    if (bars && a == 0) r[a] -= 0.1, r[a + 1] += 0.1;
  }
}

/* The figure being drawn: its series names (each once) and the kind of their first
 * series; a series' colour is that of its name, the same in every panel. */
static const char *fig_names[SB_REPORT_MAX_SERIES];
static SbSeriesKind fig_kinds[SB_REPORT_MAX_SERIES];
static int fig_nnames;

static void figure_names(const SbFigure *f) {
  fig_nnames = sb_figure_series_names(f, fig_names, SB_REPORT_MAX_SERIES);
  for (int k = 0; k < fig_nnames; k++)
    for (int p = f->npanel - 1; p >= 0; p--)
      for (int s = f->panel[p].nseries - 1; s >= 0; s--)
        if (!strcmp(f->panel[p].series[s].name, fig_names[k]))
          fig_kinds[k] = f->panel[p].series[s].kind;
}

static PLINT color_of(const char *name) {
  for (int k = 0; k < fig_nnames; k++)
    if (!strcmp(fig_names[k], name)) return 2 + k % (NPAL - 2);
  return 1;
}

static void draw_legend(void) {
  int n = fig_nnames;
  if (n == 0) return;
  PLINT opt[SB_REPORT_MAX_SERIES], tcol[SB_REPORT_MAX_SERIES], col[SB_REPORT_MAX_SERIES],
      sty[SB_REPORT_MAX_SERIES], pat[SB_REPORT_MAX_SERIES], num[SB_REPORT_MAX_SERIES];
  PLFLT wid[SB_REPORT_MAX_SERIES], scl[SB_REPORT_MAX_SERIES], bsc[SB_REPORT_MAX_SERIES],
      blw[SB_REPORT_MAX_SERIES];
  const char *txt[SB_REPORT_MAX_SERIES], *sym[SB_REPORT_MAX_SERIES];
  for (int s = 0; s < n; s++) {
    SbSeriesKind k = fig_kinds[s];
    opt[s] = k == SB_SERIES_LINE     ? PL_LEGEND_LINE
             : k == SB_SERIES_POINTS ? PL_LEGEND_SYMBOL
                                     : PL_LEGEND_COLOR_BOX;
    tcol[s] = 1;
    col[s] = color_of(fig_names[s]);
    sty[s] = 1;
    pat[s] = 0;
    num[s] = 3;
    wid[s] = 2.0;
    scl[s] = 1.0;
    bsc[s] = 0.8;
    blw[s] = 1.0;
    txt[s] = fig_names[s];
    sym[s] = "#(728)"; /* a filled circle */
  }
  PLFLT lw, lh;
  pllegend(&lw, &lh, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
           PL_POSITION_TOP | PL_POSITION_RIGHT | PL_POSITION_INSIDE, 0.01, 0.01, 0.06, 0, 1, 1, 0,
           0, n, opt, 0.6, 0.75, 1.6, 0.0, tcol, txt, col, pat, bsc, blw, col, sty, wid, col, scl,
           num, sym);
}

static int raster_fill;

/* Colour map 1: viridis at five points. */
static void viridis(void) {
  static const PLFLT pos[5] = {0, 0.25, 0.5, 0.75, 1};
  static const PLFLT r[5] = {68 / 255., 59 / 255., 33 / 255., 94 / 255., 253 / 255.};
  static const PLFLT g[5] = {1 / 255., 82 / 255., 145 / 255., 201 / 255., 231 / 255.};
  static const PLFLT b[5] = {84 / 255., 139 / 255., 140 / 255., 98 / 255., 37 / 255.};
  plscmap1n(256);
  plscmap1l(1, 5, pos, r, g, b, NULL);
}

static void draw_image(const SbPanel *P) {
  const SbImage *im = P->image;
  double lo = INFINITY, hi = -INFINITY;
  for (int i = 0; i < im->nx * im->ny; i++)
    if (isfinite(im->v[i])) lo = fmin(lo, im->v[i]), hi = fmax(hi, im->v[i]);
  if (!(lo <= hi)) lo = 0, hi = 1;
  double mag = fmax(fabs(lo), fabs(hi));
  if (hi - lo <= 1e-9 * mag || hi <= lo) { /* constant: a range around it, [0, 1] for 0 */
    double mid = 0.5 * (lo + hi), w = mag > 0 ? 0.1 * mag : 1;
    lo = mag > 0 ? mid - 0.5 * w : 0;
    hi = lo + w;
  }
  /* plimagefr reads idata[ix][iy] and leaves values outside [lo, hi] blank */
  PLFLT *buf = malloc(sizeof *buf * (size_t)im->nx * (size_t)im->ny);
  PLFLT **col = malloc(sizeof *col * (size_t)im->nx);
  if (!buf || !col) {
    free(buf);
    free(col);
    return;
  }
  double blank = lo - (hi - lo) - 1;
  for (int i = 0; i < im->nx; i++) {
    col[i] = buf + (size_t)i * (size_t)im->ny;
    for (int j = 0; j < im->ny; j++) {
      double v = im->v[(size_t)j * (size_t)im->nx + (size_t)i];
      col[i][j] = isfinite(v) ? v : blank;
    }
  }
  const double *e = im->extent;
  viridis();
  plcol0(1);
  /* the image's viewport at equal aspect in the left 0.1-0.72 of the subpage (mm from
   * plgspa), the colour bar right of it (plcolorbar misplaces bars on later subpages) */
  PLFLT sx0, sx1, sy0, sy1;
  plgspa(&sx0, &sx1, &sy0, &sy1);
  double W = sx1 - sx0, H = sy1 - sy0, aw = 0.62 * W, ah = 0.74 * H,
         A = (e[3] - e[2]) / (e[1] - e[0]), w = aw, hh = aw * A;
  if (hh > ah) hh = ah, w = ah / A;
  double vx0 = 0.1 + 0.5 * (0.62 - w / W), vy0 = 0.12 + 0.5 * (0.74 - hh / H);
  double vx1 = vx0 + w / W, vy1 = vy0 + hh / H;
  plvpor(vx0, vx1, vy0, vy1);
  plwind(e[0], e[1], e[2], e[3]);
  plimagefr((PLFLT_MATRIX)col, im->nx, im->ny, e[0], e[1], e[2], e[3], lo, hi, lo, hi, NULL, NULL);
  plcol0(1);
  plwidth(1.0);
  plbox("bcnst", 0.0, 0, "bcnstv", 0.0, 0);
  pllab(P->xlabel, P->ylabel, "");
  plmtex("t", 3.2, 0.5, 0.5, P->title);
  plmtex("t", 1.7, 0.5, 0.5, im->note);
  /* colour bar: 128 steps from lo to hi, numbers and label on the right */
  enum { NBAR = 128 };
  PLFLT bar[2][NBAR], *bcol[2] = {bar[0], bar[1]}; /* two columns: plimagefr needs them */
  for (int j = 0; j < NBAR; j++)
    bar[0][j] = bar[1][j] = lo + (j + 0.5) / NBAR * (hi - lo);
  plvpor(vx1 + 0.03, vx1 + 0.06, vy0, vy1);
  plwind(0, 1, lo, hi);
  plimagefr((PLFLT_MATRIX)bcol, 2, NBAR, 0, 1, lo, hi, lo, hi, lo, hi, NULL, NULL);
  plcol0(1);
  plbox("bc", 0.0, 0, "bcmstv", 0.0, 0);
  plmtex("r", 5.5, 0.5, 0.5, im->label);
  free(col);
  free(buf);
}

static void draw_panel(const SbPanel *P, int legend) {
  double r[4];
  panel_range(P, r);
  if (legend && P->zero_based) r[3] += 0.25 * (r[3] - r[2]); /* room for the legend */
  if (raster_fill) { /* the mem driver fills in software: lines 0.1 mm apart look solid */
    PLINT inc = 0, del = 100;
    plpat(1, &inc, &del);
  }
  if (P->image) {
    draw_image(P);
    return;
  }
  plcol0(1);
  plvsta();
  { /* room on the left for the y label beside tick numbers of up to 6 characters */
    PLFLT x0, x1, y0, y1, s0, s1, t0, t1;
    plgvpd(&x0, &x1, &y0, &y1); /* the standard viewport, page coordinates */
    plvpor(0, 1, 0, 1);
    plgvpd(&s0, &s1, &t0, &t1); /* the subpage, page coordinates */
    plvpor((x0 - s0) / (s1 - s0) + 0.05, (x1 - s0) / (s1 - s0), (y0 - t0) / (t1 - t0),
           (y1 - t0) / (t1 - t0));
  }
  plwind(r[0], r[1], r[2], r[3]);
  plwidth(1.0);
  plbox(P->no_xticks ? "bc" : "bcnst", 0.0, 0, "bcnstv", 0.0, 0);
  pllab(P->xlabel, "", P->title);
  plmtex("l", 5.2, 0.5, 0.5, P->ylabel); /* clear of tick numbers of 5 characters */
  if (P->identity) {
    PLFLT x[2] = {r[0], r[1]};
    pllsty(2);
    plline(2, x, x);
    pllsty(1);
  }
  for (int s = 0; s < P->nseries; s++) {
    const SbSeries *S = &P->series[s];
    plcol0(color_of(S->name));
    if (S->kind == SB_SERIES_LINE) {
      plwidth(2.0);
      /* lines break at non-finite values */
      for (int i = 0; i < S->n;) {
        while (i < S->n && !(isfinite(S->x[i]) && isfinite(S->y[i])))
          i++;
        int j = i;
        while (j < S->n && isfinite(S->x[j]) && isfinite(S->y[j]))
          j++;
        if (j - i >= 2)
          plline(j - i, S->x + i, S->y + i);
        else if (j - i == 1)
          plstring(1, S->x + i, S->y + i, "#(728)");
        i = j;
      }
      plwidth(1.0);
    } else if (S->kind == SB_SERIES_POINTS) {
      for (int i = 0; i < S->n; i++)
        if (isfinite(S->x[i]) && isfinite(S->y[i])) plstring(1, S->x + i, S->y + i, "#(728)");
    } else
      for (int i = 0; i < S->n; i++) {
        if (!isfinite(S->y[i])) continue;
        PLFLT bx[4] = {S->x[i] - 0.4, S->x[i] + 0.4, S->x[i] + 0.4, S->x[i] - 0.4};
        PLFLT by[4] = {0, 0, S->y[i], S->y[i]};
        plfill(4, bx, by);
      }
  }
  for (int s = 0; s < P->nseries; s++) { /* error bars: a vertical line with end ticks */
    const SbSeries *S = &P->series[s];
    if (!S->ylo) continue;
    plcol0(color_of(S->name));
    plwidth(1.5);
    for (int i = 0; i < S->n; i++)
      if (isfinite(S->x[i]) && isfinite(S->ylo[i]) && isfinite(S->yhi[i])) {
        PLFLT x[1] = {S->x[i]}, lo[1] = {S->ylo[i]}, hi[1] = {S->yhi[i]};
        plerry(1, x, lo, hi);
      }
    plwidth(1.0);
  }
  plcol0(1);
  if (legend) draw_legend();
}

static void draw(const SbFigure *f, int raster) {
  figure_names(f);
  plscmap0(pal_r, pal_g, pal_b, NPAL);
  plssub(f->nx, f->ny);
  plinit();
  plfontld(1);
  plschr(0.0, f->npanel > 1 ? 0.75 : 0.9);
  raster_fill = raster;
  for (int p = 0; p < f->npanel; p++) {
    pladv(p + 1);
    draw_panel(&f->panel[p], p == 0);
  }
  plend1();
}

static void put32(unsigned char *p, unsigned long v) {
  p[0] = (unsigned char)(v >> 24);
  p[1] = (unsigned char)(v >> 16);
  p[2] = (unsigned char)(v >> 8);
  p[3] = (unsigned char)v;
}

static int chunk(FILE *fp, const char *type, const unsigned char *data, size_t n) {
  unsigned char hdr[8];
  put32(hdr, (unsigned long)n);
  memcpy(hdr + 4, type, 4);
  unsigned long crc = crc32(0L, (const Bytef *)type, 4);
  if (n) crc = crc32(crc, data, (uInt)n);
  unsigned char c[4];
  put32(c, crc);
  return fwrite(hdr, 1, 8, fp) == 8 && (!n || fwrite(data, 1, n, fp) == n) &&
         fwrite(c, 1, 4, fp) == 4;
}

PetscErrorCode sb_png_write(const char *path, int w, int h, const unsigned char *rgb) {
  PetscFunctionBegin;
  size_t row = (size_t)w * 3 + 1, raw_n = row * (size_t)h;
  unsigned char *raw = malloc(raw_n);
  uLongf zn = compressBound((uLong)raw_n);
  unsigned char *z = malloc(zn);
  if (!raw || !z) free(raw), free(z);
  PetscCheck(raw && z, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  for (int y = 0; y < h; y++) {
    raw[(size_t)y * row] = 0; /* filter: none */
    memcpy(raw + (size_t)y * row + 1, rgb + (size_t)y * (size_t)w * 3, (size_t)w * 3);
  }
  int zok = compress2(z, &zn, raw, (uLong)raw_n, 6) == Z_OK;
  free(raw);
  FILE *fp = zok ? fopen(path, "wb") : NULL;
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  unsigned char ihdr[13];
  put32(ihdr, (unsigned long)w);
  put32(ihdr + 4, (unsigned long)h);
  ihdr[8] = 8;  /* bit depth */
  ihdr[9] = 2;  /* truecolour RGB */
  ihdr[10] = 0; /* deflate */
  ihdr[11] = 0; /* adaptive filtering, filter type per row */
  ihdr[12] = 0; /* no interlace */
  int ok = fp && fwrite(sig, 1, 8, fp) == 8 && chunk(fp, "IHDR", ihdr, 13) &&
           chunk(fp, "IDAT", z, zn) && chunk(fp, "IEND", NULL, 0);
  if (fp) ok = !fclose(fp) && ok;
  free(z);
  SB_USER_CHECK(ok, "%s: cannot write the PNG file; check the output directory", path);
  PetscFunctionReturn(0);
}

/* 1 when PLplot has the output device `name` (its drivers are loaded at run time). */
static int sb_plot_has_device(const char *name) {
  static int known = -1;
  if (known >= 0) return known;
  const char *menu[128], *dev[128], **pm = menu, **pd = dev;
  int n = 128;
  plgDevs(&pm, &pd, &n);
  known = 0;
  for (int i = 0; i < n; i++)
    if (dev[i] && !strcmp(dev[i], name)) known = 1;
  return known;
}

PetscErrorCode sb_figure_render(const SbFigure *f, const char *dir) {
  PetscFunctionBegin;
  char path[4200];
  snprintf(path, sizeof path, "%s/%s.svg", dir, f->name);
  FILE *probe = fopen(path, "w");
  SB_USER_CHECK(probe, "%s: cannot write; check the output directory", path);
  fclose(probe);
  plsdev("svg");
  plsfnam(path);
  plspage(0.0, 0.0, f->width, f->height, 0, 0);
  draw(f, 0);

  unsigned char *rgb = malloc((size_t)f->width * (size_t)f->height * 3);
  PetscCheck(rgb, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  memset(rgb, 255, (size_t)f->width * (size_t)f->height * 3);
  /* Cairo's memory driver (Debian's plplot-driver-cairo): antialiased, a system font,
   * solid fills; else PLplot's own memory driver (Hershey font, fills drawn as lines) */
  int cairo = sb_plot_has_device("memcairo");
  plsdev(cairo ? "memcairo" : "mem");
  plsmem(f->width, f->height, rgb);
  draw(f, !cairo);
  snprintf(path, sizeof path, "%s/%s.png", dir, f->name);
  PetscErrorCode ierr = sb_png_write(path, f->width, f->height, rgb);
  free(rgb);
  PetscCall(ierr);
  PetscFunctionReturn(0);
}
