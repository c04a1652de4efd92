#include "analysis/sb_x3p.h"
#include "core/sb_csv.h"
#include "core/sb_error.h"
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

static uint32_t sb_le16(const unsigned char *p) {
  return (uint32_t)p[0] | (uint32_t)p[1] << 8;
}

static uint32_t sb_le32(const unsigned char *p) {
  return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

int sb_x3p_is_zip(const char *path) {
  unsigned char m[4];
  FILE *f = fopen(path, "rb");
  if (!f) return 0;
  size_t n = fread(m, 1, 4, f);
  fclose(f);
  return n == 4 && m[0] == 'P' && m[1] == 'K' && m[2] == 3 && m[3] == 4;
}

typedef struct {
  const char *path;
  unsigned char *buf;
  size_t size;
  size_t cd, ncd; /* central directory offset and entry count */
} SbZip;

/* The end of the central directory of the archive read into z->buf. */
static PetscErrorCode sb_zip_find_directory(SbZip *z) {
  PetscFunctionBegin;
  /* End of central directory: the last signature within 64 KiB + 22 of the end. */
  size_t lo = z->size > 22 + 65535 ? z->size - 22 - 65535 : 0;
  for (size_t p = z->size - 22 + 1; p-- > lo;)
    if (sb_le32(z->buf + p) == 0x06054b50) {
      z->ncd = sb_le16(z->buf + p + 10);
      z->cd = sb_le32(z->buf + p + 16);
      SB_USER_CHECK(z->cd < z->size && z->ncd > 0,
                    "%s: the zip directory is damaged or empty (ZIP64 is not supported); "
                    "export the X3P file again",
                    z->path);
      PetscFunctionReturn(0);
    }
  SB_USER_ERROR("%s: no zip directory found: not an X3P file or truncated; export it again",
                z->path);
  PetscFunctionReturn(0);
}

/* The archive read whole; on any error nothing stays allocated. */
static PetscErrorCode sb_zip_open(const char *path, SbZip *z) {
  PetscFunctionBegin;
  memset(z, 0, sizeof *z);
  z->path = path;
  FILE *f = fopen(path, "rb");
  SB_USER_CHECK(f, "%s: cannot open (%s); check the path", path, strerror(errno));
  fseek(f, 0, SEEK_END);
  long sz = ftell(f);
  fseek(f, 0, SEEK_SET);
  if (sz < 22) {
    fclose(f);
    SB_USER_ERROR("%s: not a complete zip archive (X3P); export the file again", path);
  }
  z->size = (size_t)sz;
  PetscCall(PetscMalloc1(z->size, &z->buf));
  size_t got = fread(z->buf, 1, z->size, f);
  fclose(f);
  PetscErrorCode ierr = got == z->size ? sb_zip_find_directory(z) : 0;
  if (got != z->size || ierr) PetscCall(PetscFree(z->buf));
  SB_USER_CHECK(got == z->size, "%s: read error; check the file", path);
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

/* Inflate (or copy) member `name`'s data into out (usize bytes), checking its CRC. */
static PetscErrorCode sb_zip_extract(const SbZip *z, const char *name, uint32_t method,
                                     uint32_t crc, size_t data, uint32_t csize, uint32_t usize,
                                     unsigned char *out) {
  PetscFunctionBegin;
  if (method == 0) {
    SB_USER_CHECK(csize == usize, "%s: member %s: stored sizes differ; export it again", z->path,
                  name);
    memcpy(out, z->buf + data, usize);
  } else if (method == 8) {
    z_stream s;
    memset(&s, 0, sizeof s);
    SB_USER_CHECK(inflateInit2(&s, -MAX_WBITS) == Z_OK, "%s: zlib failed to start", z->path);
    s.next_in = z->buf + data;
    s.avail_in = csize;
    s.next_out = out;
    s.avail_out = usize;
    int rc = inflate(&s, Z_FINISH);
    size_t total = s.total_out;
    inflateEnd(&s);
    SB_USER_CHECK(rc == Z_STREAM_END && total == usize,
                  "%s: member %s does not inflate (damaged archive); export it again", z->path,
                  name);
  } else
    SB_USER_ERROR("%s: member %s uses zip compression method %u; only stored and "
                  "deflated members are supported",
                  z->path, name, (unsigned)method);
  SB_USER_CHECK(crc32(0L, out, usize) == crc,
                "%s: member %s fails its CRC check (damaged archive); export it again", z->path,
                name);
  PetscFunctionReturn(0);
}

/* The member `name` inflated into *out (PetscMalloc, NUL-terminated beyond *n); *found 0
 * when absent. */
static PetscErrorCode sb_zip_member(const SbZip *z, const char *name, unsigned char **out,
                                    size_t *n, int *found) {
  PetscFunctionBegin;
  *found = 0;
  size_t p = z->cd, len = strlen(name);
  for (size_t k = 0; k < z->ncd; k++) {
    SB_USER_CHECK(p + 46 <= z->size && sb_le32(z->buf + p) == 0x02014b50,
                  "%s: the zip directory is damaged; export the X3P file again", z->path);
    uint32_t flags = sb_le16(z->buf + p + 8), method = sb_le16(z->buf + p + 10);
    uint32_t crc = sb_le32(z->buf + p + 16), csize = sb_le32(z->buf + p + 20);
    uint32_t usize = sb_le32(z->buf + p + 24), nlen = sb_le16(z->buf + p + 28);
    uint32_t xlen = sb_le16(z->buf + p + 30), clen = sb_le16(z->buf + p + 32);
    uint32_t loc = sb_le32(z->buf + p + 42);
    SB_USER_CHECK(p + 46 + nlen <= z->size, "%s: the zip directory is damaged; export again",
                  z->path);
    if (nlen == len && !memcmp(z->buf + p + 46, name, len)) {
      SB_USER_CHECK(!(flags & 1), "%s: member %s is encrypted; export an unencrypted X3P", z->path,
                    name);
      SB_USER_CHECK(csize != 0xffffffffu && usize != 0xffffffffu,
                    "%s: member %s needs ZIP64, which is not supported; export a smaller "
                    "surface or CSV",
                    z->path, name);
      SB_USER_CHECK(loc + 30 <= z->size && sb_le32(z->buf + loc) == 0x04034b50,
                    "%s: member %s: damaged local header; export the X3P file again", z->path,
                    name);
      size_t data = loc + 30 + sb_le16(z->buf + loc + 26) + sb_le16(z->buf + loc + 28);
      SB_USER_CHECK(data + csize <= z->size, "%s: member %s is truncated; export it again", z->path,
                    name);
      PetscCall(PetscMalloc1(usize + 1, out));
      PetscErrorCode ierr = sb_zip_extract(z, name, method, crc, data, csize, usize, *out);
      if (ierr) PetscCall(PetscFree(*out));
      PetscCall(ierr);
      (*out)[usize] = 0;
      *n = usize;
      *found = 1;
      PetscFunctionReturn(0);
    }
    p += 46 + nlen + xlen + clen;
  }
  PetscFunctionReturn(0);
}

/* The first element with local name `name` in [b, e): its content in [*cs, *ce). */
static int sb_xml_find(const char *b, const char *e, const char *name, const char **cs,
                       const char **ce) {
  size_t len = strlen(name);
  for (const char *p = b; p < e; p++) {
    if (*p != '<') continue;
    if (p + 1 < e && (p[1] == '/' || p[1] == '?' || p[1] == '!')) continue;
    const char *t = p + 1, *te = t;
    while (te < e && !strchr(" \t\r\n/>", *te))
      te++;
    const char *local = t;
    for (const char *q = t; q < te; q++)
      if (*q == ':') local = q + 1;
    if ((size_t)(te - local) != len || memcmp(local, name, len)) continue;
    const char *gt = te;
    while (gt < e && *gt != '>')
      gt++;
    if (gt >= e) return 0;
    if (gt[-1] == '/') {
      *cs = *ce = gt;
      return 1;
    }
    size_t tl = (size_t)(te - t);
    for (const char *q = gt + 1; q + 2 + tl < e; q++)
      if (q[0] == '<' && q[1] == '/' && !memcmp(q + 2, t, tl) && q[2 + tl] == '>') {
        *cs = gt + 1;
        *ce = q;
        return 1;
      }
    return 0;
  }
  return 0;
}

/* The element at a '/'-separated path below [b, e). */
static int sb_xml_path(const char *b, const char *e, const char *path, const char **cs,
                       const char **ce) {
  char part[64];
  while (*path) {
    const char *sl = strchr(path, '/');
    size_t n = sl ? (size_t)(sl - path) : strlen(path);
    snprintf(part, sizeof part, "%.*s", (int)n, path);
    if (!sb_xml_find(b, e, part, &b, &e)) return 0;
    path += n + (sl ? 1 : 0);
  }
  *cs = b;
  *ce = e;
  return 1;
}

/* Trimmed text of the element at `path` into buf; 0 when absent. */
static int sb_xml_text(const char *xml, size_t n, const char *path, char *buf, size_t bn) {
  const char *cs, *ce;
  if (!sb_xml_path(xml, xml + n, path, &cs, &ce)) return 0;
  while (cs < ce && strchr(" \t\r\n", *cs))
    cs++;
  while (ce > cs && strchr(" \t\r\n", ce[-1]))
    ce--;
  snprintf(buf, bn, "%.*s", (int)(ce - cs), cs);
  return 1;
}

static PetscErrorCode sb_xml_number(const char *path, const char *xml, size_t n, const char *key,
                                    int required, double def, double *v) {
  char t[128];
  PetscFunctionBegin;
  if (!sb_xml_text(xml, n, key, t, sizeof t)) {
    SB_USER_CHECK(!required, "%s: X3P main.xml has no %s; the file is incomplete", path, key);
    *v = def;
    PetscFunctionReturn(0);
  }
  SB_USER_CHECK(sb_parse_double(t, v), "%s: X3P main.xml: %s = '%s' is not a finite number", path,
                key, t);
  PetscFunctionReturn(0);
}

static double sb_decode(const unsigned char *p, char type) {
  uint32_t u;
  switch (type) {
  case 'I':
    return (double)(int16_t)sb_le16(p);
  case 'L':
    return (double)(int32_t)sb_le32(p);
  case 'F': {
    float f;
    u = sb_le32(p);
    memcpy(&f, &u, 4);
    return f;
  }
  default: {
    uint64_t w = (uint64_t)sb_le32(p) | (uint64_t)sb_le32(p + 4) << 32;
    double d;
    memcpy(&d, &w, 8);
    return d;
  }
  }
}

/* The buffers of one read, freed by sb_x3p_read whatever the file's fault. */
typedef struct {
  SbZip z;
  unsigned char *xmlb, *bin, *valid;
} SbX3pRead;

static PetscErrorCode sb_x3p_parse(const char *path, SbX3pRead *r, SbSurface *s) {
  SbZip z = r->z;
  unsigned char *xmlb = NULL, *bin = NULL, *valid = NULL;
  size_t nx_ml, nbin = 0, nvalid = 0;
  int found;
  char t[256];
  PetscFunctionBegin;
  PetscCall(sb_zip_member(&z, "main.xml", &r->xmlb, &nx_ml, &found));
  xmlb = r->xmlb;
  SB_USER_CHECK(found, "%s: a zip archive without main.xml: not an X3P file", path);
  const char *xml = (const char *)xmlb;
  const char *r1b, *r1e;
  SB_USER_CHECK(sb_xml_path(xml, xml + nx_ml, "Record1", &r1b, &r1e),
                "%s: X3P main.xml has no Record1; the file is incomplete", path);
  char ft[16] = "";
  sb_xml_text(xml, nx_ml, "Record1/FeatureType", ft, sizeof ft);
  SB_USER_CHECK(!strcmp(ft, "SUR") || !strcmp(ft, "PRF"),
                "%s: X3P feature type '%s'; only SUR (surface) and PRF (profile) are supported",
                path, ft);
  const char *ax[2] = {"CX", "CY"};
  double inc[2] = {0, 0};
  for (int a = 0; a < (strcmp(ft, "PRF") ? 2 : 1); a++) { /* a profile needs no CY */
    char key[64];
    snprintf(key, sizeof key, "Record1/Axes/%s/AxisType", ax[a]);
    SB_USER_CHECK(sb_xml_text(xml, nx_ml, key, t, sizeof t) && !strcmp(t, "I"),
                  "%s: X3P axis %s is not incremental (AxisType I); point clouds with "
                  "absolute axes are not supported",
                  path, ax[a]);
    snprintf(key, sizeof key, "Record1/Axes/%s/Increment", ax[a]);
    PetscCall(sb_xml_number(path, xml, nx_ml, key, 1, 0, &inc[a]));
  }
  char type = 0;
  if (sb_xml_text(xml, nx_ml, "Record1/Axes/CZ/DataType", t, sizeof t) && strlen(t) == 1)
    type = t[0];
  SB_USER_CHECK(type && strchr("ILFD", type), "%s: X3P axis CZ: data type '%s'; give I, L, F or D",
                path, t);
  double zinc, zoff, sx, sy, sz;
  PetscCall(sb_xml_number(path, xml, nx_ml, "Record1/Axes/CZ/Increment", 0, 1, &zinc));
  PetscCall(sb_xml_number(path, xml, nx_ml, "Record1/Axes/CZ/Offset", 0, 0, &zoff));
  if (type == 'F' || type == 'D') zinc = 1;
  PetscCall(sb_xml_number(path, xml, nx_ml, "Record3/MatrixDimension/SizeX", 1, 0, &sx));
  PetscCall(sb_xml_number(path, xml, nx_ml, "Record3/MatrixDimension/SizeY", 1, 0, &sy));
  PetscCall(sb_xml_number(path, xml, nx_ml, "Record3/MatrixDimension/SizeZ", 0, 1, &sz));
  SB_USER_CHECK(sx >= 1 && sy >= 1 && sx == floor(sx) && sy == floor(sy) && sx * sy < 1e9,
                "%s: X3P matrix dimensions SizeX, SizeY are not valid sizes", path);
  SB_USER_CHECK(strcmp(ft, "PRF") || sy == 1,
                "%s: X3P profile (PRF) with SizeY = %lld; a profile has SizeY = 1", path,
                (long long)sy);
  SB_USER_CHECK(sz == 1, "%s: X3P file with %lld layers; only one layer (SizeZ = 1) is supported",
                path, (long long)sz);
  SB_USER_CHECK(inc[0] > 0 && (sy == 1 || inc[1] > 0), "%s: X3P axis increments must be positive",
                path);
  size_t N = (size_t)sx * (size_t)sy;
  int nbytes = type == 'I' ? 2 : type == 'D' ? 8 : 4;

  PetscCall(PetscMalloc1(N, &s->z));
  s->nx = (int)sx;
  s->ny = (int)sy;
  s->dx = inc[0];
  s->dy = sy > 1 ? inc[1] : 0;
  char link[256];
  if (sb_xml_text(xml, nx_ml, "Record3/DataLink/PointDataLink", link, sizeof link)) {
    PetscCall(sb_zip_member(&z, link, &r->bin, &nbin, &found));
    bin = r->bin;
    SB_USER_CHECK(found, "%s: X3P point data %s is missing from the archive", path, link);
    SB_USER_CHECK(nbin == N * nbytes,
                  "%s: X3P point data %s has %lld bytes, %lld expected for %lld points of type %c",
                  path, link, (long long)nbin, (long long)(N * nbytes), (long long)N, type);
    for (size_t k = 0; k < N; k++)
      s->z[k] = zoff + zinc * sb_decode(bin + k * nbytes, type);
    if (sb_xml_text(xml, nx_ml, "Record3/DataLink/ValidPointsLink", link, sizeof link)) {
      PetscCall(sb_zip_member(&z, link, &r->valid, &nvalid, &found));
      valid = r->valid;
      SB_USER_CHECK(found, "%s: X3P valid-points mask %s is missing from the archive", path, link);
      /* Point k is bit k % 8 (least significant first) of byte k / 8; 1 = valid. */
      SB_USER_CHECK(nvalid * 8 >= N, "%s: X3P valid-points mask %s is too short", path, link);
      size_t nbad = 0;
      for (size_t k = 0; k < N; k++)
        nbad += !(valid[k / 8] >> (k % 8) & 1);
      SB_USER_CHECK(!nbad,
                    "%s: X3P file marks %lld of %lld points invalid; crop or fill missing points "
                    "first",
                    path, (long long)nbad, (long long)N);
    }
  } else {
    const char *db, *de, *cs, *ce;
    SB_USER_CHECK(sb_xml_path(xml, xml + nx_ml, "Record3/DataList", &db, &de),
                  "%s: X3P file has neither DataLink nor DataList; the file is incomplete", path);
    size_t k = 0;
    while (k < N && sb_xml_find(db, de, "Datum", &cs, &ce)) {
      snprintf(t, sizeof t, "%.*s", (int)(ce - cs), cs);
      double v;
      SB_USER_CHECK(sb_parse_double(t, &v),
                    "%s: X3P DataList point %lld is '%s', not a finite number; crop or fill "
                    "missing points first",
                    path, (long long)k + 1, t);
      s->z[k++] = zoff + zinc * v;
      db = ce;
    }
    SB_USER_CHECK(k == N, "%s: X3P DataList has %lld points, %lld expected", path, (long long)k,
                  (long long)N);
  }
  for (size_t k = 0; k < N; k++)
    SB_USER_CHECK(isfinite(s->z[k]),
                  "%s: X3P point %lld (x index %lld, y index %lld) is not a finite number; crop "
                  "or fill missing points first",
                  path, (long long)k + 1, (long long)(k % (size_t)sx), (long long)(k / (size_t)sx));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_x3p_read(const char *path, SbSurface *s) {
  SbX3pRead r = {.xmlb = NULL, .bin = NULL, .valid = NULL};
  PetscFunctionBegin;
  PetscCall(sb_zip_open(path, &r.z));
  PetscErrorCode ierr = sb_x3p_parse(path, &r, s);
  PetscCall(PetscFree(r.valid));
  PetscCall(PetscFree(r.bin));
  PetscCall(PetscFree(r.xmlb));
  PetscCall(PetscFree(r.z.buf));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}
