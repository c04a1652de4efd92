#include "analysis/sb_report_gas.h"
#include "io/sb_snapshot_gas.h"
#include <dirent.h>
#include <float.h>
#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef SbGasSnapInfo GasGrid;

static int cmp_name(const void *a, const void *b) {
  return strcmp(*(char *const *)a, *(char *const *)b);
}

/* DIR/gas_<k>.h5, sorted; the caller frees them. */
static int list_gas(const char *dir, char ***names) {
  DIR *d = opendir(dir);
  *names = NULL;
  if (!d) return 0;
  int n = 0, cap = 0;
  struct dirent *e;
  while ((e = readdir(d))) {
    size_t l = strlen(e->d_name);
    if (l <= 7 || strncmp(e->d_name, "gas_", 4) || strcmp(e->d_name + l - 3, ".h5")) continue;
    if (n == cap) {
      char **nn = realloc(*names, sizeof *nn * (size_t)(cap = cap ? 2 * cap : 16));
      if (!nn) break;
      *names = nn;
    }
    size_t m = strlen(dir) + l + 2;
    if (!((*names)[n] = malloc(m))) break;
    snprintf((*names)[n++], m, "%s/%s", dir, e->d_name);
  }
  closedir(d);
  if (n > 1) qsort(*names, (size_t)n, sizeof **names, cmp_name);
  return n;
}

#define read_layer sb_snapshot_gas_read_layer

void sb_report_gas_midplane_free(SbGasMidplane *m) {
  free(m->T);
  free(m->Y);
  m->T = m->Y = NULL;
}

int sb_report_gas_midplane(const char *dir, const double *window, SbGasMidplane *m, char *why,
                           size_t nwhy) {
  memset(m, 0, sizeof *m);
  char **files;
  int nf = list_gas(dir, &files);
  m->nfiles = nf;
  if (nf == 0) {
    snprintf(why, nwhy,
             "no gas snapshots (gas_*.h5 of a coupled run; set time.snapshot_interval for a "
             "time average)");
    free(files);
    return -1;
  }
  GasGrid g0;
  memset(&g0, 0, sizeof g0);
  int rc = 0, k[2] = {0, 0}, nl = 1;
  size_t nc = 0;
  double *sT = NULL, *sY = NULL, *buf = NULL, *vel = NULL;
  unsigned char *gas = NULL; /* 1: a gas cell in some layer read; per layer */
  int *typed = NULL;         /* per layer: cell_type read */
  m->t0 = INFINITY;
  m->t1 = -INFINITY;
  for (int q = 0; q < nf && !rc; q++) {
    GasGrid g;
    hid_t f = H5Fopen(files[q], H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) {
      snprintf(why, nwhy, "%s: not an HDF5 file", files[q]);
      rc = -1;
      break;
    }
    if (sb_snapshot_gas_info(f, &g)) {
      snprintf(why, nwhy,
               "%s: no grid and time attributes (grid_cells, grid_origin, grid_cell_size, time: "
               "a snapshot of spraybed 0.9 or later)",
               files[q]);
      H5Fclose(f);
      rc = -1;
      break;
    }
    if (q == 0) {
      g0 = g;
      double zc = -g.origin[2] / g.h; /* z = 0 in cells from the low edge */
      int kc = (int)floor(zc);
      double frac = zc - kc;
      if (zc < 0 || zc > g.n[2]) {
        snprintf(why, nwhy, "%s: z = 0 lies outside the grid (%g to %g m)", files[q], g.origin[2],
                 g.origin[2] + g.n[2] * g.h);
        rc = -1;
        H5Fclose(f);
        break;
      }
      if ((frac < 1e-6 && kc > 0) || (frac > 1 - 1e-6 && kc + 1 < g.n[2])) {
        if (frac > 0.5) kc++;
        k[0] = kc - 1, k[1] = kc, nl = 2;
      } else
        k[0] = kc < g.n[2] ? kc : g.n[2] - 1, nl = 1;
      nc = (size_t)g.n[0] * (size_t)g.n[1];
      sT = calloc(nc * 2, sizeof *sT);
      sY = calloc(nc * 2, sizeof *sY);
      buf = malloc(sizeof *buf * nc);
      vel = malloc(sizeof *vel * nc * 3);
      gas = calloc(nc * 2, 1);
      typed = calloc(2, sizeof *typed);
      if (!sT || !sY || !buf || !vel || !gas || !typed) {
        snprintf(why, nwhy, "out of memory");
        rc = -1;
        H5Fclose(f);
        break;
      }
    } else if (memcmp(g.n, g0.n, sizeof g.n) || g.h != g0.h ||
               memcmp(g.origin, g0.origin, sizeof g.origin)) {
      snprintf(why, nwhy, "%s: another grid than %s", files[q], files[0]);
      rc = -1;
      H5Fclose(f);
      break;
    }
    int in = sb_report_in_window(g.t, window);
    for (int l = 0; l < nl && !rc; l++) {
      unsigned char *G = gas + l * nc;
      int e = read_layer(f, "cell_type", &g, k[l], 1, buf);
      if (e < 0) rc = -1;
      if (e == 0 && !typed[l]) { /* the grid says which cells hold gas */
        typed[l] = 1;
        for (size_t c = 0; c < nc; c++)
          G[c] = sb_snapshot_cell_is_gas(buf[c]);
      }
      if (!rc && !typed[l]) {
        if (read_layer(f, "pressure_rel_outlet", &g, k[l], 1, buf) ||
            read_layer(f, "velocity", &g, k[l], 3, vel))
          rc = -1;
        for (size_t c = 0; !rc && c < nc; c++)
          G[c] |= buf[c] != 0 || vel[3 * c] != 0 || vel[3 * c + 1] != 0 || vel[3 * c + 2] != 0;
      }
      if (!rc && in) {
        if (read_layer(f, "temperature", &g, k[l], 1, buf)) rc = -1;
        for (size_t c = 0; !rc && c < nc; c++)
          sT[l * nc + c] += buf[c];
        if (!rc && read_layer(f, "vapour_mass_fraction", &g, k[l], 1, buf)) rc = -1;
        for (size_t c = 0; !rc && c < nc; c++)
          sY[l * nc + c] += buf[c];
      }
      if (rc)
        snprintf(why, nwhy,
                 "%s: no cell datasets temperature, vapour_mass_fraction (%d x %d x %d) and "
                 "cell_type (or pressure_rel_outlet and velocity) of the gas grid",
                 files[q], g.n[2], g.n[1], g.n[0]);
    }
    H5Fclose(f);
    if (!rc && in) {
      m->nsnap++;
      m->t0 = fmin(m->t0, g.t);
      m->t1 = fmax(m->t1, g.t);
    }
  }
  if (!rc && m->nsnap == 0) {
    if (window[0] <= DBL_MIN && isinf(window[1]))
      snprintf(why, nwhy, "no gas snapshot after t = 0 (only the start-up state)");
    else
      snprintf(why, nwhy, "no gas snapshot in the window %g:%g s", window[0], window[1]);
    rc = -1;
  }
  /* the bounding box of the gas cells of the layer(s), the outlet row left out */
  int i0 = g0.n[0], i1 = -1, j0 = g0.n[1], j1 = -1;
  for (int l = 0; !rc && l < nl; l++)
    for (int j = 0; j < g0.n[1] - 1; j++)
      for (int i = 0; i < g0.n[0]; i++)
        if (gas[l * nc + (size_t)j * (size_t)g0.n[0] + (size_t)i]) {
          i0 = i < i0 ? i : i0, i1 = i > i1 ? i : i1;
          j0 = j < j0 ? j : j0, j1 = j > j1 ? j : j1;
        }
  if (!rc && i1 < 0) {
    snprintf(why, nwhy,
             "the gas snapshots hold no gas cell at z = 0 (zero pressure and velocity "
             "everywhere)");
    rc = -1;
  }
  if (!rc) {
    m->nx = i1 - i0 + 1;
    m->ny = j1 - j0 + 1;
    m->h = g0.h;
    m->extent[0] = g0.origin[0] + i0 * g0.h;
    m->extent[1] = g0.origin[0] + (i1 + 1) * g0.h;
    m->extent[2] = g0.origin[1] + j0 * g0.h;
    m->extent[3] = g0.origin[1] + (j1 + 1) * g0.h;
    m->nlayer = nl;
    for (int l = 0; l < nl; l++)
      m->z[l] = g0.origin[2] + (k[l] + 0.5) * g0.h;
    m->T = malloc(sizeof *m->T * (size_t)m->nx * (size_t)m->ny);
    m->Y = malloc(sizeof *m->Y * (size_t)m->nx * (size_t)m->ny);
    if (!m->T || !m->Y) {
      snprintf(why, nwhy, "out of memory");
      sb_report_gas_midplane_free(m);
      rc = -1;
    }
  }
  for (int j = 0; !rc && j < m->ny; j++)
    for (int i = 0; i < m->nx; i++) {
      size_t c = (size_t)(j + j0) * (size_t)g0.n[0] + (size_t)(i + i0), o = (size_t)j * m->nx + i;
      double t = 0, y = 0;
      int n = 0;
      for (int l = 0; l < nl; l++)
        if (gas[l * nc + c]) t += sT[l * nc + c], y += sY[l * nc + c], n++;
      m->T[o] = n ? t / (n * m->nsnap) : NAN;
      m->Y[o] = n ? y / (n * m->nsnap) : NAN;
    }
  free(sT);
  free(sY);
  free(buf);
  free(vel);
  free(gas);
  free(typed);
  for (int q = 0; q < nf; q++)
    free(files[q]);
  free(files);
  return rc;
}
