#include "io/sb_snapshot_particles.h"
#include "core/sb_error.h"
#include "io/sb_checkpoint.h"
#include "io/sb_h5files.h"
#include <hdf5.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define SB_SNAP_MAX_SCALARS 16

typedef struct {
  double t;
  int n;
  int nscalar;
  char scalar[SB_SNAP_MAX_SCALARS][64];
} SbSnapEntry;

struct SbParticleSnapshot_ {
  char dir[4096], stem[256];
  SbSnapEntry *e;
  int n, cap;
};

PetscErrorCode sb_snapshot_particles_create(const char *dir, const char *stem,
                                            SbParticleSnapshot *s) {
  PetscFunctionBegin;
  PetscCall(PetscCalloc1(1, s));
  snprintf((*s)->dir, sizeof(*s)->dir, "%s", dir);
  snprintf((*s)->stem, sizeof(*s)->stem, "%s", stem);
  PetscFunctionReturn(0);
}

static PetscErrorCode write_dataset(hid_t file, const char *name, hid_t type, int n, int ncomp,
                                    const void *data) {
  hsize_t dims[2] = {(hsize_t)n, (hsize_t)ncomp};
  PetscFunctionBegin;
  hid_t space = H5Screate_simple(ncomp > 1 ? 2 : 1, dims, NULL);
  PetscCheck(space >= 0, PETSC_COMM_SELF, PETSC_ERR_LIB, "HDF5: cannot create a dataspace");
  hid_t ds = H5Dcreate2(file, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  PetscCheck(ds >= 0, PETSC_COMM_SELF, PETSC_ERR_LIB, "HDF5: cannot create dataset %s", name);
  herr_t st = n > 0 ? H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) : 0;
  H5Dclose(ds);
  H5Sclose(space);
  PetscCheck(st >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot write dataset %s", name);
  PetscFunctionReturn(0);
}

static void attribute(FILE *f, const char *h5, const char *name, int n, int ncomp) {
  fprintf(f,
          "      <Attribute Name=\"%s\" AttributeType=\"%s\" Center=\"Node\">\n"
          "        <DataItem Dimensions=\"%d%s\" NumberType=\"Float\" Precision=\"8\" "
          "Format=\"HDF\">%s:/%s</DataItem>\n"
          "      </Attribute>\n",
          name, ncomp == 3 ? "Vector" : "Scalar", n, ncomp == 3 ? " 3" : "", h5, name);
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
    fprintf(f,
            "    <Grid Name=\"t%d\" GridType=\"Uniform\">\n"
            "      <Time Value=\"%.17g\"/>\n"
            "      <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"%d\"/>\n"
            "      <Geometry GeometryType=\"XYZ\">\n"
            "        <DataItem Dimensions=\"%d 3\" NumberType=\"Float\" Precision=\"8\" "
            "Format=\"HDF\">%s:/position</DataItem>\n"
            "      </Geometry>\n",
            k, e->t, e->n, e->n, h5);
    attribute(f, h5, "velocity", e->n, 3);
    attribute(f, h5, "omega", e->n, 3);
    attribute(f, h5, "diameter", e->n, 1);
    for (int q = 0; q < e->nscalar; q++)
      attribute(f, h5, e->scalar[q], e->n, 1);
    fprintf(f,
            "      <Attribute Name=\"id\" AttributeType=\"Scalar\" Center=\"Node\">\n"
            "        <DataItem Dimensions=\"%d\" NumberType=\"Int\" Precision=\"8\" "
            "Format=\"HDF\">%s:/id</DataItem>\n      </Attribute>\n    </Grid>\n",
            e->n, h5);
  }
  fprintf(f, "  </Grid>\n  </Domain>\n</Xdmf>\n");
  int bad = ferror(f);
  bad |= fclose(f);
  PetscCheck(!bad, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot write %s (disk full?)", tmp);
  PetscCheck(rename(tmp, path) == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot rename %s",
             tmp);
  PetscFunctionReturn(0);
}

PetscErrorCode sb_snapshot_particles_write(SbParticleSnapshot s, double t,
                                           const SbParticleFrame *fr) {
  char path[4400];
  PetscFunctionBegin;
  PetscCheck(fr->nscalar <= SB_SNAP_MAX_SCALARS, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
             "too many particle scalars");
  snprintf(path, sizeof path, "%s/%s_%05d.h5", s->dir, s->stem, s->n);
  hid_t file = H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  PetscCheck(file >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "HDF5: cannot create %s", path);
  double *diam = malloc((size_t)(fr->n > 0 ? fr->n : 1) * sizeof(double));
  PetscCheck(diam, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  for (int i = 0; i < fr->n; i++)
    diam[i] = 2 * fr->radius[i];
  PetscErrorCode err = write_dataset(file, "position", H5T_NATIVE_DOUBLE, fr->n, 3, fr->x);
  if (!err) err = write_dataset(file, "velocity", H5T_NATIVE_DOUBLE, fr->n, 3, fr->v);
  if (!err) err = write_dataset(file, "omega", H5T_NATIVE_DOUBLE, fr->n, 3, fr->omega);
  if (!err) err = write_dataset(file, "diameter", H5T_NATIVE_DOUBLE, fr->n, 1, diam);
  if (!err) err = write_dataset(file, "id", H5T_NATIVE_INT64, fr->n, 1, fr->id);
  for (int q = 0; q < fr->nscalar && !err; q++)
    err = write_dataset(file, fr->scalar[q].name, H5T_NATIVE_DOUBLE, fr->n, 1, fr->scalar[q].v);
  free(diam);
  if (err) { /* HDF5 cannot close a file whose write failed; the partial file goes */
    sb_h5_lost(file);
    unlink(path);
  }
  PetscCheck(!err, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot write %s (disk full?)", path);
  herr_t st = H5Fclose(file);
  if (st < 0) unlink(path);
  PetscCheck(st >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot write %s (disk full?)", path);
  if (s->n == s->cap) {
    s->cap = s->cap ? 2 * s->cap : 16;
    void *q = realloc(s->e, (size_t)s->cap * sizeof *s->e);
    PetscCheck(q, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
    s->e = q;
  }
  SbSnapEntry *e = &s->e[s->n++];
  e->t = t;
  e->n = fr->n;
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
