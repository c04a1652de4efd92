#include "io/sb_snapshot_gas.h"
#include "core/sb_error.h"
#include "io/sb_checkpoint.h"
#include "io/sb_h5files.h"
#include <petscviewerhdf5.h>
#include <stdio.h>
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

PetscErrorCode sb_snapshot_gas_destroy(SbGasSnapshot *s) {
  PetscFunctionBegin;
  if (!*s) PetscFunctionReturn(0);
  PetscCall(PetscFree((*s)->times));
  PetscCall(PetscFree(*s));
  PetscFunctionReturn(0);
}

/* The <Grid> element of snapshot q. */
static void sb_snap_grid(SbGasSnapshot s, FILE *f, PetscInt q, const char *indent) {
  const PetscInt *n = s->n;
  fprintf(f, "%s<Grid Name=\"%s\" GridType=\"Uniform\">\n", indent, s->stem);
  fprintf(f, "%s  <Time Value=\"%.10g\"/>\n", indent, s->times[q]);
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
  for (int k = 0; k < s->nf; k++) {
    fprintf(f, "%s  <Attribute Name=\"%s\" AttributeType=\"%s\" Center=\"Cell\">\n", indent,
            s->names[k], s->ncomp[k] == 3 ? "Vector" : "Scalar");
    if (s->ncomp[k] == 3)
      fprintf(f, "%s    <DataItem Dimensions=\"%d %d %d 3\"", indent, (int)n[2], (int)n[1],
              (int)n[0]);
    else
      fprintf(f, "%s    <DataItem Dimensions=\"%d %d %d\"", indent, (int)n[2], (int)n[1],
              (int)n[0]);
    fprintf(f, " NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">%s_%06d.h5:/%s</DataItem>\n",
            s->stem, (int)q, s->names[k]);
    fprintf(f, "%s  </Attribute>\n", indent);
  }
  fprintf(f, "%s</Grid>\n", indent);
}

static PetscErrorCode sb_snap_xmf(SbGasSnapshot s, PetscInt q) {
  char path[PETSC_MAX_PATH_LEN + 96];
  FILE *f;
  PetscFunctionBegin;
  if (q >= 0) {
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
  PetscFunctionReturn(0);
}

/* The fields (under their snapshot names) and the time into an open viewer. */
static PetscErrorCode sb_snap_fields(PetscViewer v, int nf, const SbSnapshotField *fl, double t) {
  PetscFunctionBegin;
  for (int k = 0; k < nf; k++) {
    const char *old;
    char keep[128] = "";
    PetscCall(PetscObjectGetName((PetscObject)fl[k].v, &old));
    if (old) PetscCall(PetscStrncpy(keep, old, sizeof keep));
    PetscCall(PetscObjectSetName((PetscObject)fl[k].v, fl[k].name));
    PetscCall(VecView(fl[k].v, v));
    PetscCall(PetscObjectSetName((PetscObject)fl[k].v, keep));
  }
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "time", PETSC_DOUBLE, &t));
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
  if (s->count == s->cap) {
    double *n;
    s->cap = s->cap ? 2 * s->cap : 16;
    PetscCall(PetscMalloc1(s->cap, &n));
    if (s->count) PetscCall(PetscArraycpy(n, s->times, s->count));
    PetscCall(PetscFree(s->times));
    s->times = n;
  }
  PetscInt q = s->count;
  s->times[q] = t;
  snprintf(path, sizeof path, "%s/%s_%06d.h5", s->dir, s->stem, (int)q);
  PetscCall(PetscViewerHDF5Open(s->comm, path, FILE_MODE_WRITE, &v));
  PetscErrorCode ierr = sb_snap_fields(v, nf, fl, t);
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
  if (rank == 0) {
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
