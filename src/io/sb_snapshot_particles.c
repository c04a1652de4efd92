#include "io/sb_snapshot_particles.h"
#include "core/sb_text.h"
#include "core/sb_error.h"
#include "io/sb_checkpoint.h"
#include "io/sb_h5files.h"
#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define SB_SNAP_MAX_SCALARS 16

/* A snapshot of the series (stored as bytes in checkpoints: keep the layout). */
typedef struct {
  double t;
  int n;
  int nscalar;
  char scalar[SB_SNAP_MAX_SCALARS][64];
} SbSnapEntry;

struct SbParticleSnapshot_ {
  MPI_Comm comm;
  int rank, size;
  char dir[4096], stem[256];
  SbSnapEntry *e; /* rank 0's: the series (the XDMF, the checkpoint) */
  int n, cap;
  /* the scalars' units and descriptions, by name (of the last snapshot) */
  int nmeta;
  char meta_name[SB_SNAP_MAX_SCALARS][64], meta_units[SB_SNAP_MAX_SCALARS][32],
      meta_desc[SB_SNAP_MAX_SCALARS][160];
};

/* The units and description of the fixed datasets. */
static const struct {
  const char *name, *units, *desc;
} sb_part_fixed[] = {{"position", "m", "parcel centre"},
                     {"velocity", "m/s", "parcel velocity"},
                     {"omega", "rad/s", "parcel angular velocity"},
                     {"diameter", "m", "parcel diameter"},
                     {"id", "1", "parcel id (stable over the run)"},
                     {"vertices", "1", "connectivity of the vertex cells (0 ... n-1)"}};

static void sb_part_meta(SbParticleSnapshot s, const char *name, const char **units,
                         const char **desc) {
  *units = *desc = "";
  for (size_t k = 0; k < sizeof sb_part_fixed / sizeof *sb_part_fixed; k++)
    if (!strcmp(sb_part_fixed[k].name, name)) {
      *units = sb_part_fixed[k].units;
      *desc = sb_part_fixed[k].desc;
      return;
    }
  for (int k = 0; k < s->nmeta; k++)
    if (!strcmp(s->meta_name[k], name)) {
      *units = s->meta_units[k];
      *desc = s->meta_desc[k];
      return;
    }
}

/* String attribute `name` = v on object obj; 0 on success. */
static int sb_part_str_attr(hid_t obj, const char *name, const char *v) {
  hid_t type = H5Tcopy(H5T_C_S1);
  if (type < 0) return -1;
  H5Tset_size(type, strlen(v) + 1);
  hid_t sp = H5Screate(H5S_SCALAR);
  hid_t a = sp >= 0 ? H5Acreate2(obj, name, type, sp, H5P_DEFAULT, H5P_DEFAULT) : -1;
  int st = a >= 0 && H5Awrite(a, type, v) >= 0 ? 0 : -1;
  if (a >= 0) H5Aclose(a);
  if (sp >= 0) H5Sclose(sp);
  H5Tclose(type);
  return st;
}

static int sb_part_num_attr(hid_t obj, const char *name, hid_t type, const void *v) {
  hid_t sp = H5Screate(H5S_SCALAR);
  hid_t a = sp >= 0 ? H5Acreate2(obj, name, type, sp, H5P_DEFAULT, H5P_DEFAULT) : -1;
  int st = a >= 0 && H5Awrite(a, type, v) >= 0 ? 0 : -1;
  if (a >= 0) H5Aclose(a);
  if (sp >= 0) H5Sclose(sp);
  return st;
}

PetscErrorCode sb_snapshot_particles_create(MPI_Comm comm, const char *dir, const char *stem,
                                            SbParticleSnapshot *s) {
  PetscFunctionBegin;
  PetscCall(PetscCalloc1(1, s));
  (*s)->comm = comm;
  PetscCallMPI(MPI_Comm_rank(comm, &(*s)->rank));
  PetscCallMPI(MPI_Comm_size(comm, &(*s)->size));
  snprintf((*s)->dir, sizeof(*s)->dir, "%s", dir);
  snprintf((*s)->stem, sizeof(*s)->stem, "%s", stem);
  PetscFunctionReturn(0);
}

/* Dataset `name` of total rows (of ncomp values): this rank's n rows go to rows off ...
 * off + n - 1 (a hyperslab, none where n is 0; collective on several ranks).  0 on
 * success on this rank. */
static int write_dataset(SbParticleSnapshot s, hid_t file, hid_t dxpl, const char *name, hid_t type,
                         long long total, long long off, int n, int ncomp, const void *data) {
  const int nd = ncomp > 1 ? 2 : 1; /* the dataspace's dimensions */
  hsize_t dims[2] = {(hsize_t)total, (hsize_t)ncomp}, start[2] = {(hsize_t)off, 0},
          count[2] = {(hsize_t)(n > 0 ? n : 1), (hsize_t)ncomp};
  hid_t space = H5Screate_simple(nd, dims, NULL);
  if (space < 0) return -1;
  hid_t ds = H5Dcreate2(file, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  herr_t st = ds >= 0 ? 0 : -1;
  if (st >= 0 && total > 0) {
    hid_t mem = H5Screate_simple(nd, count, NULL);
    st = mem >= 0 ? 0 : -1;
    if (st >= 0 && n > 0)
      st = H5Sselect_hyperslab(space, H5S_SELECT_SET, start, NULL, count, NULL);
    else if (st >= 0)
      st = H5Sselect_none(space) >= 0 && H5Sselect_none(mem) >= 0 ? 0 : -1;
    if (st >= 0) st = H5Dwrite(ds, type, mem, space, dxpl, data);
    if (mem >= 0) H5Sclose(mem);
  }
  const char *units, *desc;
  sb_part_meta(s, name, &units, &desc);
  if (st >= 0 && *units) st = sb_part_str_attr(ds, "units", units);
  if (st >= 0 && *desc) st = sb_part_str_attr(ds, "description", desc);
  if (ds >= 0) H5Dclose(ds);
  H5Sclose(space);
  return st >= 0 ? 0 : -1;
}

static void information(FILE *f, const char *name, const char *value) {
  if (!*value) return;
  fprintf(f, "        <Information Name=\"%s\" Value=\"", name);
  sb_text_xml(f, value);
  fprintf(f, "\"/>\n");
}

static void attribute(SbParticleSnapshot s, FILE *f, const char *h5, const char *name, int n,
                      int ncomp, int integer) {
  const char *units, *desc;
  sb_part_meta(s, name, &units, &desc);
  fprintf(f, "      <Attribute Name=\"%s\" AttributeType=\"%s\" Center=\"Node\">\n", name,
          ncomp == 3 ? "Vector" : "Scalar");
  information(f, "units", units);
  information(f, "description", desc);
  fprintf(f,
          "        <DataItem Dimensions=\"%d%s\" NumberType=\"%s\" Precision=\"8\" "
          "Format=\"HDF\">%s:/%s</DataItem>\n"
          "      </Attribute>\n",
          n, ncomp == 3 ? " 3" : "", integer ? "Int" : "Float", h5, name);
}

static PetscErrorCode write_xdmf(SbParticleSnapshot s) {
  char path[4400], tmp[4410];
  PetscFunctionBegin;
  snprintf(path, sizeof path, "%s/%s.xmf", s->dir, s->stem);
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  FILE *f = fopen(tmp, "w");
  PetscCheck(f, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot write %s", tmp);
  fprintf(f, "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n  <Domain>\n"
             "  <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
  for (int k = 0; k < s->n; k++) {
    const SbSnapEntry *e = &s->e[k];
    char h5[300];
    snprintf(h5, sizeof h5, "%s_%05d.h5", s->stem, k);
    char tv[32];
    sb_text_double(e->t, tv, sizeof tv);
    fprintf(f,
            "    <Grid Name=\"t%d\" GridType=\"Uniform\">\n"
            "      <Time Value=\"%s\"/>\n"
            "      <Information Name=\"time_units\" Value=\"s\"/>\n"
            "      <Information Name=\"length_units\" Value=\"m\"/>\n"
            "      <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"%d\" "
            "NodesPerElement=\"1\">\n"
            "        <DataItem Dimensions=\"%d 1\" NumberType=\"Int\" Precision=\"4\" "
            "Format=\"HDF\">%s:/vertices</DataItem>\n"
            "      </Topology>\n"
            "      <Geometry GeometryType=\"XYZ\">\n"
            "        <DataItem Dimensions=\"%d 3\" NumberType=\"Float\" Precision=\"8\" "
            "Format=\"HDF\">%s:/position</DataItem>\n"
            "      </Geometry>\n",
            k, tv, e->n, e->n, h5, e->n, h5);
    attribute(s, f, h5, "velocity", e->n, 3, 0);
    attribute(s, f, h5, "omega", e->n, 3, 0);
    attribute(s, f, h5, "diameter", e->n, 1, 0);
    for (int q = 0; q < e->nscalar; q++)
      attribute(s, f, h5, e->scalar[q], e->n, 1, 0);
    attribute(s, f, h5, "id", e->n, 1, 1);
    fprintf(f, "    </Grid>\n");
  }
  fprintf(f, "  </Grid>\n  </Domain>\n</Xdmf>\n");
  int bad = ferror(f);
  bad |= fclose(f);
  PetscCheck(!bad, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot write %s (disk full?)", tmp);
  PetscCheck(rename(tmp, path) == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot rename %s",
             tmp);
  PetscFunctionReturn(0);
}

/* The worst status over the ranks (0: every rank succeeded). */
static int agree(SbParticleSnapshot s, int st) {
  if (s->size > 1 && MPI_Allreduce(MPI_IN_PLACE, &st, 1, MPI_INT, MPI_MIN, s->comm)) return -1;
  return st;
}

PetscErrorCode sb_snapshot_particles_write(SbParticleSnapshot s, double t,
                                           const SbParticleFrame *fr) {
  char path[4400];
  PetscFunctionBegin;
  PetscCheck(fr->nscalar <= SB_SNAP_MAX_SCALARS, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
             "too many particle scalars");
  /* this rank's rows: after those of the ranks before it */
  long long n = fr->n, off = 0, total = n;
  int index = s->n;
  if (s->size > 1) {
    PetscCallMPI(MPI_Exscan(&n, &off, 1, MPI_LONG_LONG, MPI_SUM, s->comm));
    if (s->rank == 0) off = 0; /* MPI_Exscan leaves rank 0's undefined */
    PetscCallMPI(MPI_Allreduce(&n, &total, 1, MPI_LONG_LONG, MPI_SUM, s->comm));
    PetscCallMPI(MPI_Bcast(&index, 1, MPI_INT, 0, s->comm)); /* rank 0 keeps the series */
  }
  PetscCheck(total < 2147483647LL, PETSC_COMM_SELF, PETSC_ERR_SUP,
             "%lld particles: more than a snapshot's int32 vertices hold", total);
  snprintf(path, sizeof path, "%s/%s_%05d.h5", s->dir, s->stem, index);
  /* several ranks: one file through MPI-IO, collective writes; one rank: the POSIX driver */
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS), dxpl = H5Pcreate(H5P_DATASET_XFER);
  PetscCheck(fapl >= 0 && dxpl >= 0, PETSC_COMM_SELF, PETSC_ERR_LIB,
             "HDF5: cannot create a property list");
  if (s->size > 1 && (H5Pset_fapl_mpio(fapl, s->comm, MPI_INFO_NULL) < 0 ||
                      H5Pset_dxpl_mpio(dxpl, H5FD_MPIO_COLLECTIVE) < 0)) {
    H5Pclose(fapl);
    H5Pclose(dxpl);
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_LIB, "HDF5: cannot set the MPI-IO driver");
  }
  hid_t file = H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  H5Pclose(fapl);
  int st = agree(s, file >= 0 ? 0 : -1);
  if (st && file >= 0) H5Fclose(file);
  if (st) H5Pclose(dxpl);
  SB_AGREED_CHECK(!st, s->rank, PETSC_ERR_FILE_OPEN, "HDF5: cannot create %s", path);
  for (int q = 0; q < fr->nscalar; q++) {
    snprintf(s->meta_name[q], sizeof s->meta_name[q], "%s", fr->scalar[q].name);
    snprintf(s->meta_units[q], sizeof s->meta_units[q], "%s",
             fr->scalar[q].units ? fr->scalar[q].units : "");
    snprintf(s->meta_desc[q], sizeof s->meta_desc[q], "%s",
             fr->scalar[q].description ? fr->scalar[q].description : "");
  }
  s->nmeta = fr->nscalar;
  double *diam = malloc((size_t)(fr->n > 0 ? fr->n : 1) * sizeof(double));
  int *vert = malloc((size_t)(fr->n > 0 ? fr->n : 1) * sizeof(int));
  st = agree(s, diam && vert ? 0 : -1);
  if (st) {
    free(diam);
    free(vert);
    H5Pclose(dxpl);
    H5Fclose(file);
    if (s->rank == 0) unlink(path);
    SB_AGREED_CHECK(!st, s->rank, PETSC_ERR_MEM, "out of memory");
  }
  for (int i = 0; i < fr->n; i++)
    diam[i] = 2 * fr->radius[i], vert[i] = (int)off + i;
  /* the datasets in the file's order; a failure on one rank stops every rank before the
   * next collective call */
  const struct {
    const char *name;
    hid_t type;
    int ncomp;
    const void *v;
  } set[] = {{"position", H5T_NATIVE_DOUBLE, 3, fr->x},  {"velocity", H5T_NATIVE_DOUBLE, 3, fr->v},
             {"omega", H5T_NATIVE_DOUBLE, 3, fr->omega}, {"diameter", H5T_NATIVE_DOUBLE, 1, diam},
             {"id", H5T_NATIVE_INT64, 1, fr->id},        {"vertices", H5T_NATIVE_INT, 1, vert}};
  const int nset = (int)(sizeof set / sizeof *set);
  st = 0;
  for (int k = 0; k < nset + fr->nscalar && !st; k++)
    st = agree(s, k < nset
                      ? write_dataset(s, file, dxpl, set[k].name, set[k].type, total, off, fr->n,
                                      set[k].ncomp, set[k].v)
                      : write_dataset(s, file, dxpl, fr->scalar[k - nset].name, H5T_NATIVE_DOUBLE,
                                      total, off, fr->n, 1, fr->scalar[k - nset].v));
  if (!st)
    st = agree(s, sb_part_num_attr(file, "time", H5T_NATIVE_DOUBLE, &t) ||
                          sb_part_str_attr(file, "time_units", "s") ||
                          sb_part_num_attr(file, "particles", H5T_NATIVE_LLONG, &total)
                      ? -1
                      : 0);
  free(diam);
  free(vert);
  H5Pclose(dxpl);
  if (st) { /* HDF5 cannot close a file whose write failed; the partial file goes */
    sb_h5_lost(file);
    if (s->rank == 0) unlink(path);
  }
  SB_AGREED_CHECK(!st, s->rank, PETSC_ERR_FILE_WRITE, "cannot write %s (disk full?)", path);
  st = agree(s, H5Fclose(file) >= 0 ? 0 : -1);
  if (st && s->rank == 0) unlink(path);
  SB_AGREED_CHECK(!st, s->rank, PETSC_ERR_FILE_WRITE, "cannot write %s (disk full?)", path);
  if (s->rank) PetscFunctionReturn(0);
  if (s->n == s->cap) {
    s->cap = s->cap ? 2 * s->cap : 16;
    void *q = realloc(s->e, (size_t)s->cap * sizeof *s->e);
    PetscCheck(q, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
    s->e = q;
  }
  SbSnapEntry *e = &s->e[s->n++];
  e->t = t;
  e->n = (int)total;
  e->nscalar = fr->nscalar;
  for (int q = 0; q < fr->nscalar; q++)
    snprintf(e->scalar[q], sizeof e->scalar[q], "%s", fr->scalar[q].name);
  PetscCall(write_xdmf(s));
  PetscFunctionReturn(0);
}

int sb_snapshot_particles_count(SbParticleSnapshot s) {
  return s->n;
}

PetscErrorCode sb_snapshot_particles_destroy(SbParticleSnapshot *s) {
  PetscFunctionBegin;
  if (!*s) PetscFunctionReturn(0);
  free((*s)->e);
  PetscCall(PetscFree(*s));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_snapshot_particles_checkpoint_write(SbParticleSnapshot s, SbCheckpoint ck,
                                                      const char *prefix) {
  char name[256];
  PetscFunctionBegin;
  snprintf(name, sizeof name, "%s/entries", prefix);
  /* a clean copy: no uninitialised bytes after the names (equal states, equal files) */
  SbSnapEntry *c = calloc((size_t)(s->n > 0 ? s->n : 1), sizeof *c);
  PetscCheck(c, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  for (int k = 0; k < s->n; k++) {
    c[k].t = s->e[k].t;
    c[k].n = s->e[k].n;
    c[k].nscalar = s->e[k].nscalar;
    for (int q = 0; q < s->e[k].nscalar; q++)
      strncpy(c[k].scalar[q], s->e[k].scalar[q], sizeof c[k].scalar[q] - 1);
  }
  PetscErrorCode ierr = sb_checkpoint_write_bytes(ck, name, (size_t)s->n * sizeof(SbSnapEntry), c);
  free(c);
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_snapshot_particles_checkpoint_read(SbParticleSnapshot s, SbCheckpoint ck,
                                                     const char *prefix) {
  char name[256];
  size_t bytes;
  PetscFunctionBegin;
  snprintf(name, sizeof name, "%s/entries", prefix);
  PetscCall(sb_checkpoint_size(ck, name, &bytes));
  SB_USER_CHECK(bytes % sizeof(SbSnapEntry) == 0, "checkpoint %s: damaged %s",
                sb_checkpoint_path(ck), name);
  int n = (int)(bytes / sizeof(SbSnapEntry));
  if (n > s->cap) {
    void *q = realloc(s->e, (size_t)n * sizeof *s->e);
    PetscCheck(q, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
    s->e = q;
    s->cap = n;
  }
  PetscCall(sb_checkpoint_read_bytes(ck, name, bytes, s->e));
  s->n = n;
  if (n > 0) PetscCall(write_xdmf(s));
  PetscFunctionReturn(0);
}

int sb_snapshot_particles_time(hid_t file, double *t) {
  if (H5Aexists(file, "time") <= 0) return -1;
  hid_t a = H5Aopen(file, "time", H5P_DEFAULT);
  if (a < 0) return -1;
  int ok = H5Aread(a, H5T_NATIVE_DOUBLE, t) >= 0;
  H5Aclose(a);
  return ok && isfinite(*t) ? 0 : -1;
}
