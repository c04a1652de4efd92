#include "analysis/sb_report_gas.h"
#include <dirent.h>
#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
  int n[3];         /* cells x, y, z */
  double origin[3]; /* x, y, z */
  double h;
  double t;
} GasGrid;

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

/* The grid and time of snapshot `h5` from the XDMF file beside it; 0 when found. */
static int read_xmf(const char *h5, GasGrid *g) {
  char path[4200];
  size_t l = strlen(h5);
  if (l < 3 || l + 2 > sizeof path) return -1;
  snprintf(path, sizeof path, "%.*s.xmf", (int)(l - 3), h5);
  FILE *f = fopen(path, "r");
  if (!f) return -1;
  char buf[16384];
  size_t n = fread(buf, 1, sizeof buf - 1, f);
  fclose(f);
  buf[n] = 0;
  const char *t = strstr(buf, "<Time Value=\"");
  const char *top = strstr(buf, "TopologyType=\"3DCoRectMesh\" Dimensions=\"");
  const char *geo = strstr(buf, "GeometryType=\"ORIGIN_DXDYDZ\"");
  const char *o = geo ? strstr(geo, "Format=\"XML\">") : NULL;
  const char *s = o ? strstr(o + 1, "Format=\"XML\">") : NULL;
  int d[3];
  double org[3], sp[3];
  if (!t || !top || !o || !s || sscanf(t + 13, "%lf", &g->t) != 1 ||
      sscanf(top + 40, "%d %d %d", &d[0], &d[1], &d[2]) != 3 ||
      sscanf(o + 13, "%lf %lf %lf", &org[0], &org[1], &org[2]) != 3 ||
      sscanf(s + 13, "%lf %lf %lf", &sp[0], &sp[1], &sp[2]) != 3)
    return -1;
  for (int k = 0; k < 3; k++) { /* XDMF order z y x, point counts */
    g->n[k] = d[2 - k] - 1;
    g->origin[k] = org[2 - k];
  }
  g->h = sp[0];
  if (!(g->h > 0) || fabs(sp[1] - g->h) > 1e-9 * g->h || fabs(sp[2] - g->h) > 1e-9 * g->h)
    return -1;
  return g->n[0] > 0 && g->n[1] > 0 && g->n[2] > 0 ? 0 : -1;
}

/* Layer k of dataset `name` ([n2][n1][n0], or [n2][n1][n0][ncomp]) into v (n1*n0*ncomp
 * doubles); 0 on success, 1 when the dataset is absent, -1 when its shape is wrong. */
static int read_layer(hid_t f, const char *name, const GasGrid *g, int k, int ncomp, double *v) {
  if (H5Lexists(f, name, H5P_DEFAULT) <= 0) return 1;
  hid_t ds = H5Dopen2(f, name, H5P_DEFAULT);
  if (ds < 0) return -1;
  hid_t sp = H5Dget_space(ds);
  hsize_t dims[4] = {0, 0, 0, 1};
  int rank = H5Sget_simple_extent_ndims(sp);
  int ok = (rank == 3 || rank == 4) && H5Sget_simple_extent_dims(sp, dims, NULL) == rank &&
           dims[0] == (hsize_t)g->n[2] && dims[1] == (hsize_t)g->n[1] &&
           dims[2] == (hsize_t)g->n[0] && dims[3] == (hsize_t)ncomp && (rank == 4 || ncomp == 1);
  if (ok) {
    hsize_t start[4] = {(hsize_t)k, 0, 0, 0}, count[4] = {1, dims[1], dims[2], dims[3]};
    hid_t mem = H5Screate_simple(rank, count, NULL);
    ok = mem >= 0 && H5Sselect_hyperslab(sp, H5S_SELECT_SET, start, NULL, count, NULL) >= 0 &&
         H5Dread(ds, H5T_NATIVE_DOUBLE, mem, sp, H5P_DEFAULT, v) >= 0;
    if (mem >= 0) H5Sclose(mem);
  }
  H5Sclose(sp);
  H5Dclose(ds);
  return ok ? 0 : -1;
}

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
    if (read_xmf(files[q], &g)) {
      snprintf(why, nwhy, "%s: no grid beside it (its .xmf file with a 3DCoRectMesh)", files[q]);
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
        break;
      }
    } else if (memcmp(g.n, g0.n, sizeof g.n) || g.h != g0.h ||
               memcmp(g.origin, g0.origin, sizeof g.origin)) {
      snprintf(why, nwhy, "%s: another grid than %s", files[q], files[0]);
      rc = -1;
      break;
    }
    int in = !window || (g.t >= window[0] && g.t <= window[1]);
    hid_t f = H5Fopen(files[q], H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) {
      snprintf(why, nwhy, "%s: not an HDF5 file", files[q]);
      rc = -1;
      break;
    }
    for (int l = 0; l < nl && !rc; l++) {
      unsigned char *G = gas + l * nc;
      int e = read_layer(f, "cell_type", &g, k[l], 1, buf);
      if (e < 0) rc = -1;
      if (e == 0 && !typed[l]) { /* the grid says which cells hold gas */
        typed[l] = 1;
        for (size_t c = 0; c < nc; c++)
          G[c] = buf[c] == 1;
      }
      if (!rc && !typed[l]) {
        if (read_layer(f, "p", &g, k[l], 1, buf) || read_layer(f, "velocity", &g, k[l], 3, vel))
          rc = -1;
        for (size_t c = 0; !rc && c < nc; c++)
          G[c] |= buf[c] != 0 || vel[3 * c] != 0 || vel[3 * c + 1] != 0 || vel[3 * c + 2] != 0;
      }
      if (!rc && in) {
        if (read_layer(f, "T", &g, k[l], 1, buf)) rc = -1;
        for (size_t c = 0; !rc && c < nc; c++)
          sT[l * nc + c] += buf[c];
        if (!rc && read_layer(f, "y", &g, k[l], 1, buf)) rc = -1;
        for (size_t c = 0; !rc && c < nc; c++)
          sY[l * nc + c] += buf[c];
      }
      if (rc)
        snprintf(why, nwhy,
                 "%s: no cell datasets p, T, y (%d x %d x %d) and velocity (x 3) of the gas grid",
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
