/* Figures for `spraybed report`: a figure is data (panels of named series with axis
 * labels and units), drawn with PLplot twice, to SVG (PLplot's svg driver) and to PNG
 * (PLplot's mem driver into an RGB buffer, written as PNG with zlib: 8-bit RGB, one
 * IDAT, no filtering).  A series' colour is that of its name: the k-th name of the
 * figure (in order of first appearance) has colour k of a fixed palette in every panel,
 * so one legend (in the first panel, every name) serves them all; axes and text are
 * black, reference lines (y = x) dashed black.
 * A panel may instead hold an image (a field on a uniform grid of cells, e.g. a gas
 * mid-plane): drawn cell by cell with PLplot's plimagefr in colour map 1 (viridis, from
 * the smallest to the largest finite value), equal aspect (both axes in one unit),
 * a colour bar with its label on the right; a non-finite cell is left blank (no data,
 * e.g. a solid cell).  The image's name counts as the panel's series name.
 */
#pragma once
#include <petscsys.h>

typedef enum { SB_SERIES_LINE = 0, SB_SERIES_POINTS = 1, SB_SERIES_BARS = 2 } SbSeriesKind;

typedef struct {
  char name[128];
  SbSeriesKind kind;
  int n;
  double *x, *y;     /* owned; bars: x is the bar centre, width 0.8 */
  double *ylo, *yhi; /* owned, NULL: none; error bars from ylo to yhi at each x */
} SbSeries;

typedef struct {
  char name[128];   /* series name (figures.json), e.g. the run */
  int nx, ny;       /* cells */
  double *v;        /* owned: nx*ny values, x fastest, row 0 at the bottom; NAN: no data */
  double extent[4]; /* x0, x1, y0, y1: the outer cell edges */
  char label[128];  /* colour bar: quantity [unit] (PLplot text) */
  char note[192];   /* a line under the panel's title (may be empty) */
} SbImage;

typedef struct {
  char title[256], xlabel[256], ylabel[256]; /* PLplot text: #gm is mu, #d #u sub/sup */
  int nseries;
  SbSeries *series;
  int identity;   /* draw y = x over the panel (parity plots) */
  int no_xticks;  /* bar panels: the x axis carries no numbers */
  int zero_based; /* y axis includes 0 */
  SbImage *image; /* owned; a colour-map panel (no series) when set */
} SbPanel;

#define SB_REPORT_MAX_SERIES 12

typedef struct {
  char name[64];   /* file stem: NAME.svg, NAME.png */
  char title[256]; /* for index.html */
  int nx, ny;      /* panels across, down */
  int npanel;
  SbPanel *panel;
  int width, height; /* pixels */
} SbFigure;

PetscErrorCode sb_figure_create(const char *name, const char *title, int nx, int ny, SbFigure **f);
PetscErrorCode sb_figure_destroy(SbFigure **f);
/* Append a series of n points (copied) to panel p; returns its index. */
PetscErrorCode sb_figure_add(SbFigure *f, int p, const char *name, SbSeriesKind kind, int n,
                             const double *x, const double *y);
/* Error bars for series s of panel p: from lo[i] to hi[i] at x[i] (copied; non-finite:
 * no bar), drawn in the series' colour with end ticks (PLplot's plerry). */
PetscErrorCode sb_figure_set_errors(SbFigure *f, int p, int s, const double *lo, const double *hi);
/* Make panel p an image of nx x ny cells (values copied; see SbImage); note may be NULL. */
PetscErrorCode sb_figure_set_image(SbFigure *f, int p, const char *name, int nx, int ny,
                                   const double *v, const double extent[4], const char *label,
                                   const char *note);
/* The series names of the figure (those of its panels, each name once, in order). */
int sb_figure_series_names(const SbFigure *f, const char **names, int max);
/* Draw to DIR/NAME.svg and DIR/NAME.png. */
PetscErrorCode sb_figure_render(const SbFigure *f, const char *dir);
/* An 8-bit RGB image (w*h*3 bytes, rows top to bottom) as a PNG file. */
PetscErrorCode sb_png_write(const char *path, int w, int h, const unsigned char *rgb);
