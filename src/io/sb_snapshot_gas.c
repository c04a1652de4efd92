#include "io/sb_snapshot_gas.h"
#include "core/sb_text.h"
#include "core/sb_error.h"
#include "io/sb_checkpoint.h"
#include "io/sb_h5files.h"
#include <math.h>
#include <petscdmda.h>
#include <petscviewerhdf5.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define SB_SNAP_MAXF 32

struct SbGasSnapshot_ {
  MPI_Comm comm;
  char dir[PETSC_MAX_PATH_LEN], stem[64];
  PetscInt n[3];
  double origin[3], h;
  PetscInt count, cap;
  double *times;
  int nf; /* fields of the first snapshot (the collection repeats them) */
  char names[SB_SNAP_MAXF][64];
  int ncomp[SB_SNAP_MAXF];
  char units[SB_SNAP_MAXF][32], desc[SB_SNAP_MAXF][160]; /* of the last snapshot */
  Vec type;         /* the refined cell types (sb_snapshot_gas_set_cells), or NULL */
  int single;       /* one file DIR/<stem>.h5 + .xmf, rewritten (sb_snapshot_gas_create_single) */
  double window[2]; /* single: the averaging window (root attributes), when has_window */
  int has_window;
};

PetscErrorCode sb_snapshot_gas_create(MPI_Comm comm, const char *dir, const char *stem,
                                      const PetscInt n[3], const double origin[3], double h,
                                      SbGasSnapshot *out) {
  SbGasSnapshot s;
  PetscFunctionBegin;
  PetscCall(PetscNew(&s));
  s->comm = comm;
  PetscCall(PetscStrncpy(s->dir, dir, sizeof s->dir));
  PetscCall(PetscStrncpy(s->stem, stem, sizeof s->stem));
  for (int d = 0; d < 3; d++)
    s->n[d] = n[d], s->origin[d] = origin[d];
  s->h = h;
  *out = s;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_snapshot_gas_create_single(MPI_Comm comm, const char *dir, const char *stem,
                                             const PetscInt n[3], const double origin[3], double h,
                                             SbGasSnapshot *out) {
  PetscFunctionBegin;
  PetscCall(sb_snapshot_gas_create(comm, dir, stem, n, origin, h, out));
  (*out)->single = 1;
  PetscFunctionReturn(0);
}

void sb_snapshot_gas_set_window(SbGasSnapshot s, double t0, double t1) {
  s->window[0] = t0, s->window[1] = t1;
  s->has_window = 1;
}

/* The HDF5 file of snapshot q, relative to the directory. */
static void sb_snap_h5name(SbGasSnapshot s, PetscInt q, char *buf, size_t n) {
  if (s->single)
    snprintf(buf, n, "%s.h5", s->stem);
  else
    snprintf(buf, n, "%s_%06d.h5", s->stem, (int)q);
}

PetscErrorCode sb_snapshot_gas_destroy(SbGasSnapshot *s) {
  PetscFunctionBegin;
  if (!*s) PetscFunctionReturn(0);
  PetscCall(PetscFree((*s)->times));
  PetscCall(VecDestroy(&(*s)->type));
  PetscCall(PetscFree(*s));
  PetscFunctionReturn(0);
}

static void sb_snap_info(FILE *f, const char *indent, const char *name, const char *value) {
  if (!value || !*value) return;
  fprintf(f, "%s<Information Name=\"%s\" Value=\"", indent, name);
  sb_text_xml(f, value);
  fprintf(f, "\"/>\n");
}

/* One cell attribute of snapshot q. */
static void sb_snap_attr(SbGasSnapshot s, FILE *f, PetscInt q, const char *indent, const char *name,
                         int ncomp, const char *units, const char *desc) {
  const PetscInt *n = s->n;
  char in2[64];
  snprintf(in2, sizeof in2, "%s    ", indent);
  fprintf(f, "%s  <Attribute Name=\"%s\" AttributeType=\"%s\" Center=\"Cell\">\n", indent, name,
          ncomp == 3 ? "Vector" : "Scalar");
  sb_snap_info(f, in2, "units", units);
  sb_snap_info(f, in2, "description", desc);
  if (ncomp == 3)
    fprintf(f, "%s    <DataItem Dimensions=\"%d %d %d 3\"", indent, (int)n[2], (int)n[1],
            (int)n[0]);
  else
    fprintf(f, "%s    <DataItem Dimensions=\"%d %d %d\"", indent, (int)n[2], (int)n[1], (int)n[0]);
  char h5[96];
  sb_snap_h5name(s, q, h5, sizeof h5);
  fprintf(f, " NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">%s:/%s</DataItem>\n", h5, name);
  fprintf(f, "%s  </Attribute>\n", indent);
}

static const char sb_snap_cell_desc[] =
    "0 solid, 1 fluid, 2 outlet row, 3 wall (solid next to fluid), 4 inlet (fluid cell above the "
    "distributor); the fields are NaN where no gas is (0, 2, 3)";

/* The <Grid> element of snapshot q. */
static void sb_snap_grid(SbGasSnapshot s, FILE *f, PetscInt q, const char *indent) {
  const PetscInt *n = s->n;
  fprintf(f, "%s<Grid Name=\"%s\" GridType=\"Uniform\">\n", indent, s->stem);
  char tv[32];
  sb_text_double(s->times[q], tv, sizeof tv);
  fprintf(f, "%s  <Time Value=\"%s\"/>\n", indent, tv);
  char in2[64];
  snprintf(in2, sizeof in2, "%s  ", indent);
  sb_snap_info(f, in2, "time_units", "s");
  sb_snap_info(f, in2, "length_units", "m");
  if (s->has_window) {
    char w[96], a[32], b[32];
    sb_text_double(s->window[0], a, sizeof a);
    sb_text_double(s->window[1], b, sizeof b);
    snprintf(w, sizeof w, "%s %s", a, b);
    sb_snap_info(f, in2, "average_window", w);
  }
  fprintf(f, "%s  <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"%d %d %d\"/>\n", indent,
          (int)n[2] + 1, (int)n[1] + 1, (int)n[0] + 1);
  fprintf(f, "%s  <Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n", indent);
  fprintf(f,
          "%s    <DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" "
          "Format=\"XML\">%.12g %.12g %.12g</DataItem>\n",
          indent, s->origin[2], s->origin[1], s->origin[0]);
  fprintf(f,
          "%s    <DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" "
          "Format=\"XML\">%.12g %.12g %.12g</DataItem>\n",
          indent, s->h, s->h, s->h);
  fprintf(f, "%s  </Geometry>\n", indent);
  for (int k = 0; k < s->nf; k++)
    sb_snap_attr(s, f, q, indent, s->names[k], s->ncomp[k], s->units[k], s->desc[k]);
  if (s->type) sb_snap_attr(s, f, q, indent, "cell_type", 1, "1", sb_snap_cell_desc);
  fprintf(f, "%s</Grid>\n", indent);
}

static PetscErrorCode sb_snap_xmf(SbGasSnapshot s, PetscInt q) {
  char path[PETSC_MAX_PATH_LEN + 96];
  FILE *f;
  PetscFunctionBegin;
  if (s->single) {
    snprintf(path, sizeof path, "%s/%s.xmf.tmp", s->dir, s->stem);
  } else if (q >= 0) {
    snprintf(path, sizeof path, "%s/%s_%06d.xmf", s->dir, s->stem, (int)q);
  } else {
    snprintf(path, sizeof path, "%s/%s.xmf", s->dir, s->stem);
  }
  f = fopen(path, "w");
  PetscCheck(f, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot write %s", path);
  fprintf(f, "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf "
             "Version=\"3.0\">\n  <Domain>\n");
  if (q >= 0)
    sb_snap_grid(s, f, q, "    ");
  else {
    fprintf(f,
            "    <Grid Name=\"%s_series\" GridType=\"Collection\" CollectionType=\"Temporal\">\n",
            s->stem);
    for (PetscInt r = 0; r < s->count; r++)
      sb_snap_grid(s, f, r, "      ");
    fprintf(f, "    </Grid>\n");
  }
  fprintf(f, "  </Domain>\n</Xdmf>\n");
  PetscCheck(fclose(f) == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot write %s", path);
  if (s->single) { /* replaced whole: a reader never sees half a description */
    char final[PETSC_MAX_PATH_LEN + 96];
    snprintf(final, sizeof final, "%s/%s.xmf", s->dir, s->stem);
    PetscCheck(rename(path, final) == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE,
               "cannot rename %s to %s", path, final);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode sb_snapshot_gas_set_cells(SbGasSnapshot s, Vec types) {
  DM da;
  Vec loc;
  const PetscScalar ***T;
  PetscScalar ***R;
  PetscInt xs, ys, zs, xm, ym, zm, M, N, P;
  PetscFunctionBegin;
  PetscCall(VecGetDM(types, &da));
  PetscCheck(da, s->comm, PETSC_ERR_ARG_WRONG, "the cell types are not a vector of the grid");
  PetscCall(
      DMDAGetInfo(da, NULL, &M, &N, &P, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL));
  PetscCheck(M == s->n[0] && N == s->n[1] && P == s->n[2], s->comm, PETSC_ERR_ARG_SIZ,
             "the cell types are of another grid");
  if (!s->type) PetscCall(DMCreateGlobalVector(da, &s->type));
  PetscCall(DMGetLocalVector(da, &loc));
  PetscCall(DMGlobalToLocalBegin(da, types, INSERT_VALUES, loc));
  PetscCall(DMGlobalToLocalEnd(da, types, INSERT_VALUES, loc));
  PetscCall(DMDAVecGetArrayRead(da, loc, &T));
  PetscCall(DMDAVecGetArray(da, s->type, &R));
  PetscCall(DMDAGetCorners(da, &xs, &ys, &zs, &xm, &ym, &zm));
  for (PetscInt k = zs; k < zs + zm; k++)
    for (PetscInt j = ys; j < ys + ym; j++)
      for (PetscInt i = xs; i < xs + xm; i++) {
        double t = PetscRealPart(T[k][j][i]);
        if (t == SB_SNAP_CELL_SOLID) {
          int wall = (i > 0 && T[k][j][i - 1] == SB_SNAP_CELL_FLUID) ||
                     (i + 1 < M && T[k][j][i + 1] == SB_SNAP_CELL_FLUID) ||
                     (j > 0 && T[k][j - 1][i] == SB_SNAP_CELL_FLUID) ||
                     (j + 1 < N && T[k][j + 1][i] == SB_SNAP_CELL_FLUID) ||
                     (k > 0 && T[k - 1][j][i] == SB_SNAP_CELL_FLUID) ||
                     (k + 1 < P && T[k + 1][j][i] == SB_SNAP_CELL_FLUID);
          if (wall) t = SB_SNAP_CELL_WALL;
        } else if (t == SB_SNAP_CELL_FLUID && j == 0)
          t = SB_SNAP_CELL_INLET;
        R[k][j][i] = t;
      }
  PetscCall(DMDAVecRestoreArray(da, s->type, &R));
  PetscCall(DMDAVecRestoreArrayRead(da, loc, &T));
  PetscCall(DMRestoreLocalVector(da, &loc));
  PetscFunctionReturn(0);
}

/* Attribute `name` of the root group: n values of HDF5 type `type` (collective: every
 * rank writes the same). */
static PetscErrorCode sb_snap_root_attr(PetscViewer v, const char *name, hid_t type, int n,
                                        const void *val) {
  hid_t fid;
  hsize_t dims = (hsize_t)n;
  PetscFunctionBegin;
  PetscCall(PetscViewerHDF5GetFileId(v, &fid));
  hid_t sp = H5Screate_simple(1, &dims, NULL);
  PetscCheck(sp >= 0, PETSC_COMM_SELF, PETSC_ERR_LIB, "HDF5: cannot create a dataspace");
  hid_t a = H5Acreate2(fid, name, type, sp, H5P_DEFAULT, H5P_DEFAULT);
  herr_t st = a >= 0 ? H5Awrite(a, type, val) : -1;
  if (a >= 0) H5Aclose(a);
  H5Sclose(sp);
  PetscCheck(st >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot write attribute %s", name);
  PetscFunctionReturn(0);
}

/* Vector w (of fl's DMDA) named `name` into the viewer, with its units and description. */
static PetscErrorCode sb_snap_view(PetscViewer v, Vec w, const char *name, const char *units,
                                   const char *desc) {
  char path[80];
  PetscFunctionBegin;
  PetscCall(PetscObjectSetName((PetscObject)w, name));
  PetscCall(VecView(w, v));
  snprintf(path, sizeof path, "/%s", name);
  if (units && *units)
    PetscCall(PetscViewerHDF5WriteAttribute(v, path, "units", PETSC_STRING, units));
  if (desc && *desc)
    PetscCall(PetscViewerHDF5WriteAttribute(v, path, "description", PETSC_STRING, desc));
  PetscFunctionReturn(0);
}

/* w = NaN in the cells that hold no gas (s->type known), for a field of ncomp components. */
static PetscErrorCode sb_snap_blank(SbGasSnapshot s, Vec w, int ncomp, const char *name) {
  const PetscScalar *ty;
  PetscScalar *a;
  PetscInt nty, nl;
  PetscFunctionBegin;
  PetscCall(VecGetLocalSize(s->type, &nty));
  PetscCall(VecGetLocalSize(w, &nl));
  PetscCheck(nl == nty * ncomp, PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ,
             "field %s: another layout than the cell types", name);
  PetscCall(VecGetArrayRead(s->type, &ty));
  PetscCall(VecGetArray(w, &a));
  for (PetscInt c = 0; c < nty; c++)
    if (!sb_snapshot_cell_is_gas(PetscRealPart(ty[c])))
      for (int d = 0; d < ncomp; d++)
        a[c * ncomp + d] = NAN;
  PetscCall(VecRestoreArray(w, &a));
  PetscCall(VecRestoreArrayRead(s->type, &ty));
  PetscFunctionReturn(0);
}

/* The fields (under their snapshot names, blanked outside the gas when the cell types are
 * known), the cell types, the time and the grid into an open viewer. */
static PetscErrorCode sb_snap_fields(SbGasSnapshot s, PetscViewer v, int nf,
                                     const SbSnapshotField *fl, double t) {
  PetscFunctionBegin;
  for (int k = 0; k < nf; k++) {
    DM dm;
    Vec w;
    PetscCall(VecGetDM(fl[k].v, &dm));
    PetscCheck(dm, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "field %s is not a vector of a DMDA",
               fl[k].name);
    PetscCall(DMGetGlobalVector(dm, &w));
    PetscErrorCode ierr = VecCopy(fl[k].v, w);
    if (!ierr && s->type) ierr = sb_snap_blank(s, w, fl[k].ncomp, fl[k].name);
    if (!ierr) ierr = sb_snap_view(v, w, fl[k].name, fl[k].units, fl[k].description);
    PetscCall(DMRestoreGlobalVector(dm, &w));
    PetscCall(ierr);
  }
  if (s->type) PetscCall(sb_snap_view(v, s->type, "cell_type", "1", sb_snap_cell_desc));
  int cells[3] = {(int)s->n[0], (int)s->n[1], (int)s->n[2]};
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "time", PETSC_DOUBLE, &t));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "time_units", PETSC_STRING, "s"));
  PetscCall(sb_snap_root_attr(v, "grid_cells", H5T_NATIVE_INT, 3, cells));
  PetscCall(sb_snap_root_attr(v, "grid_origin", H5T_NATIVE_DOUBLE, 3, s->origin));
  PetscCall(sb_snap_root_attr(v, "grid_cell_size", H5T_NATIVE_DOUBLE, 1, &s->h));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "length_units", PETSC_STRING, "m"));
  if (s->has_window) {
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "average_from", PETSC_DOUBLE, &s->window[0]));
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "average_to", PETSC_DOUBLE, &s->window[1]));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode sb_snapshot_gas_write(SbGasSnapshot s, double t, int nf, const SbSnapshotField *fl,
                                     PetscInt *index) {
  char path[PETSC_MAX_PATH_LEN + 96];
  PetscViewer v;
  PetscMPIInt rank;
  PetscFunctionBegin;
  PetscCheck(nf > 0 && nf <= SB_SNAP_MAXF, s->comm, PETSC_ERR_ARG_OUTOFRANGE,
             "1 to %d fields per snapshot", SB_SNAP_MAXF);
  if (s->count == 0) {
    s->nf = nf;
    for (int k = 0; k < nf; k++) {
      PetscCall(PetscStrncpy(s->names[k], fl[k].name, sizeof s->names[k]));
      s->ncomp[k] = fl[k].ncomp;
    }
  } else {
    PetscCheck(nf == s->nf, s->comm, PETSC_ERR_ARG_WRONG,
               "every snapshot of a series has the same fields");
  }
  for (int k = 0; k < nf; k++) {
    PetscCall(PetscStrncpy(s->units[k], fl[k].units ? fl[k].units : "", sizeof s->units[k]));
    PetscCall(
        PetscStrncpy(s->desc[k], fl[k].description ? fl[k].description : "", sizeof s->desc[k]));
  }
  if (s->count == s->cap) {
    double *n;
    s->cap = s->cap ? 2 * s->cap : 16;
    PetscCall(PetscMalloc1(s->cap, &n));
    if (s->count) PetscCall(PetscArraycpy(n, s->times, s->count));
    PetscCall(PetscFree(s->times));
    s->times = n;
  }
  if (s->single) s->count = 0; /* one file, rewritten */
  PetscInt q = s->count;
  s->times[q] = t;
  if (s->single) /* written beside, renamed when complete */
    snprintf(path, sizeof path, "%s/%s.h5.tmp", s->dir, s->stem);
  else
    snprintf(path, sizeof path, "%s/%s_%06d.h5", s->dir, s->stem, (int)q);
  PetscCall(PetscViewerHDF5Open(s->comm, path, FILE_MODE_WRITE, &v));
  PetscErrorCode ierr = sb_snap_fields(s, v, nf, fl, t);
  if (ierr) {
    /* a failed write (disk full): HDF5 cannot close that file again, so the viewer is
     * left open, its file marked lost; the partial snapshot goes */
    hid_t fid;
    if (!PetscViewerHDF5GetFileId(v, &fid)) sb_h5_lost(fid);
    PetscCallMPI(MPI_Comm_rank(s->comm, &rank));
    if (rank == 0) unlink(path);
    sb_error_clear();
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot write %s (disk full?)", path);
  }
  PetscCall(PetscViewerDestroy(&v));
  s->count++;
  PetscCallMPI(MPI_Comm_rank(s->comm, &rank));
  if (rank == 0 && s->single) {
    char final[PETSC_MAX_PATH_LEN + 96];
    snprintf(final, sizeof final, "%s/%s.h5", s->dir, s->stem);
    PetscCheck(rename(path, final) == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE,
               "cannot rename %s to %s", path, final);
    PetscCall(sb_snap_xmf(s, 0));
  } else if (rank == 0) {
    PetscCall(sb_snap_xmf(s, q));
    PetscCall(sb_snap_xmf(s, -1));
  }
  if (index) *index = q;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_snapshot_gas_checkpoint_write(SbGasSnapshot s, SbCheckpoint ck,
                                                const char *prefix) {
  char name[256];
  PetscFunctionBegin;
  snprintf(name, sizeof name, "%s/times", prefix);
  PetscCall(sb_checkpoint_write_doubles(ck, name, (size_t)s->count, s->times));
  snprintf(name, sizeof name, "%s/ncomp", prefix);
  PetscCall(sb_checkpoint_write_ints(ck, name, (size_t)s->nf, s->ncomp));
  snprintf(name, sizeof name, "%s/names", prefix);
  PetscCall(sb_checkpoint_write_bytes(ck, name, sizeof s->names, s->names));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_snapshot_gas_checkpoint_read(SbGasSnapshot s, SbCheckpoint ck,
                                               const char *prefix) {
  char name[256];
  size_t n, nf;
  PetscFunctionBegin;
  snprintf(name, sizeof name, "%s/times", prefix);
  PetscCall(sb_checkpoint_size(ck, name, &n));
  PetscCall(PetscFree(s->times));
  s->cap = (PetscInt)n + 16;
  PetscCall(PetscMalloc1(s->cap, &s->times));
  PetscCall(sb_checkpoint_read_doubles(ck, name, n, s->times));
  s->count = (PetscInt)n;
  snprintf(name, sizeof name, "%s/ncomp", prefix);
  PetscCall(sb_checkpoint_size(ck, name, &nf));
  SB_USER_CHECK(nf <= SB_SNAP_MAXF, "checkpoint %s: damaged %s", sb_checkpoint_path(ck), name);
  PetscCall(sb_checkpoint_read_ints(ck, name, nf, s->ncomp));
  s->nf = (int)nf;
  snprintf(name, sizeof name, "%s/names", prefix);
  PetscCall(sb_checkpoint_read_bytes(ck, name, sizeof s->names, s->names));
  if (s->count > 0) PetscCall(sb_snap_xmf(s, -1));
  PetscFunctionReturn(0);
}

/* ---- reading back ---- */

static int sb_snap_read_attr(hid_t file, const char *name, hid_t type, int n, void *v) {
  if (H5Aexists(file, name) <= 0) return -1;
  hid_t a = H5Aopen(file, name, H5P_DEFAULT);
  if (a < 0) return -1;
  hid_t sp = H5Aget_space(a);
  int ok = sp >= 0 && H5Sget_simple_extent_npoints(sp) == n && H5Aread(a, type, v) >= 0;
  if (sp >= 0) H5Sclose(sp);
  H5Aclose(a);
  return ok ? 0 : -1;
}

int sb_snapshot_gas_info(hid_t file, SbGasSnapInfo *g) {
  memset(g, 0, sizeof *g);
  if (sb_snap_read_attr(file, "grid_cells", H5T_NATIVE_INT, 3, g->n) ||
      sb_snap_read_attr(file, "grid_origin", H5T_NATIVE_DOUBLE, 3, g->origin) ||
      sb_snap_read_attr(file, "grid_cell_size", H5T_NATIVE_DOUBLE, 1, &g->h) ||
      sb_snap_read_attr(file, "time", H5T_NATIVE_DOUBLE, 1, &g->t))
    return -1;
  return g->n[0] > 0 && g->n[1] > 0 && g->n[2] > 0 && g->h > 0 && isfinite(g->t) ? 0 : -1;
}

int sb_snapshot_gas_read_layer(hid_t f, const char *name, const SbGasSnapInfo *g, int k, int ncomp,
                               double *v) {
  if (H5Lexists(f, name, H5P_DEFAULT) <= 0) return 1;
  hid_t ds = H5Dopen2(f, name, H5P_DEFAULT);
  if (ds < 0) return -1;
  hid_t sp = H5Dget_space(ds);
  hsize_t dims[4] = {0, 0, 0, 1};
  int rank = H5Sget_simple_extent_ndims(sp);
  int ok = (rank == 3 || rank == 4) && H5Sget_simple_extent_dims(sp, dims, NULL) == rank &&
           dims[0] == (hsize_t)g->n[2] && dims[1] == (hsize_t)g->n[1] &&
           dims[2] == (hsize_t)g->n[0] && dims[3] == (hsize_t)ncomp && (rank == 4 || ncomp == 1) &&
           k >= 0 && k < g->n[2];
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
