#include "track/sb_track_h5.h"
#include "io/sb_checkpoint.h"
#include "track/sb_tracker.h"
#include <stddef.h>
#include <string.h>

/* ---- version 2: packed records ------------------------------------------------ */

/* byte offsets of the packed fields */
enum { I_T = 0, I_PARTICLE = 8, I_XS = 12, I_V = 20, I_MASS = 28, I_X = 32, I_WET = 44 };
enum { D_PARTICLE = 0, D_TWET = 4, D_TDRY = 12, D_WATER = 20, D_IMPACTS = 24 };
enum { O_PARTICLE = 0, O_TWET = 4, O_WATER = 12, O_IMPACTS = 16 };
_Static_assert(O_IMPACTS + 4 == SB_TRACK_OPEN_BYTES, "open-film record layout");
_Static_assert(I_WET + 1 == SB_TRACK_IMPACT_BYTES, "impact record layout");
_Static_assert(D_IMPACTS + 4 == SB_TRACK_DRYOUT_BYTES, "dry-out record layout");

static const char *const impact_names[] = {"t", "particle", "x_s", "v",      "mass",
                                           "x", "y",        "z",   "wetting"};
static const char *const impact_units[] = {"s", "", "1", "m/s", "kg", "m", "m", "m", ""};
static const char *const dryout_names[] = {"particle", "t_wet", "t_dry", "water", "impacts"};
static const char *const dryout_units[] = {"", "s", "s", "kg", ""};
static const char *const open_names[] = {"particle", "t_wet", "water", "impacts"};
static const char *const open_units[] = {"", "s", "kg", ""};

int sb_track_h5_impact_columns(const char *const **names, const char *const **units) {
  *names = impact_names;
  *units = impact_units;
  return (int)(sizeof impact_names / sizeof *impact_names);
}

int sb_track_h5_dryout_columns(const char *const **names, const char *const **units) {
  *names = dryout_names;
  *units = dryout_units;
  return (int)(sizeof dryout_names / sizeof *dryout_names);
}

int sb_track_h5_open_columns(const char *const **names, const char *const **units) {
  *names = open_names;
  *units = open_units;
  return (int)(sizeof open_names / sizeof *open_names);
}

hid_t sb_track_h5_impact_record_type(void) {
  hid_t t = H5Tcreate(H5T_COMPOUND, SB_TRACK_IMPACT_BYTES);
  if (t < 0) return t;
  if (H5Tinsert(t, "t", I_T, H5T_NATIVE_DOUBLE) < 0 ||
      H5Tinsert(t, "particle", I_PARTICLE, H5T_NATIVE_UINT32) < 0 ||
      H5Tinsert(t, "x_s", I_XS, H5T_NATIVE_DOUBLE) < 0 ||
      H5Tinsert(t, "v", I_V, H5T_NATIVE_DOUBLE) < 0 ||
      H5Tinsert(t, "mass", I_MASS, H5T_NATIVE_FLOAT) < 0 ||
      H5Tinsert(t, "x", I_X, H5T_NATIVE_FLOAT) < 0 ||
      H5Tinsert(t, "y", I_X + 4, H5T_NATIVE_FLOAT) < 0 ||
      H5Tinsert(t, "z", I_X + 8, H5T_NATIVE_FLOAT) < 0 ||
      H5Tinsert(t, "wetting", I_WET, H5T_NATIVE_UINT8) < 0) {
    H5Tclose(t);
    return -1;
  }
  return t;
}

hid_t sb_track_h5_dryout_record_type(void) {
  hid_t t = H5Tcreate(H5T_COMPOUND, SB_TRACK_DRYOUT_BYTES);
  if (t < 0) return t;
  if (H5Tinsert(t, "particle", D_PARTICLE, H5T_NATIVE_UINT32) < 0 ||
      H5Tinsert(t, "t_wet", D_TWET, H5T_NATIVE_DOUBLE) < 0 ||
      H5Tinsert(t, "t_dry", D_TDRY, H5T_NATIVE_DOUBLE) < 0 ||
      H5Tinsert(t, "water", D_WATER, H5T_NATIVE_FLOAT) < 0 ||
      H5Tinsert(t, "impacts", D_IMPACTS, H5T_NATIVE_UINT32) < 0) {
    H5Tclose(t);
    return -1;
  }
  return t;
}

hid_t sb_track_h5_open_record_type(void) {
  hid_t t = H5Tcreate(H5T_COMPOUND, SB_TRACK_OPEN_BYTES);
  if (t < 0) return t;
  if (H5Tinsert(t, "particle", O_PARTICLE, H5T_NATIVE_UINT32) < 0 ||
      H5Tinsert(t, "t_wet", O_TWET, H5T_NATIVE_DOUBLE) < 0 ||
      H5Tinsert(t, "water", O_WATER, H5T_NATIVE_FLOAT) < 0 ||
      H5Tinsert(t, "impacts", O_IMPACTS, H5T_NATIVE_UINT32) < 0) {
    H5Tclose(t);
    return -1;
  }
  return t;
}

static void put_f64(unsigned char *r, double x) {
  memcpy(r, &x, 8);
}
static void put_f32(unsigned char *r, double x) {
  float f = (float)x;
  memcpy(r, &f, 4);
}
static void put_u32(unsigned char *r, int64_t x) {
  uint32_t u = (uint32_t)x;
  memcpy(r, &u, 4);
}
static double get_f64(const unsigned char *r) {
  double x;
  memcpy(&x, r, 8);
  return x;
}
static double get_f32(const unsigned char *r) {
  float f;
  memcpy(&f, r, 4);
  return (double)f;
}
static int64_t get_u32(const unsigned char *r) {
  uint32_t u;
  memcpy(&u, r, 4);
  return (int64_t)u;
}

void sb_track_h5_pack_impact(const SbImpact *e, unsigned char *r) {
  put_f64(r + I_T, e->t);
  put_u32(r + I_PARTICLE, e->particle);
  put_f64(r + I_XS, e->x_s);
  put_f64(r + I_V, e->v);
  put_f32(r + I_MASS, e->mass);
  for (int k = 0; k < 3; k++)
    put_f32(r + I_X + 4 * k, e->x[k]);
  r[I_WET] = e->wetting ? 1 : 0;
}

void sb_track_h5_unpack_impact(const unsigned char *r, SbImpact *e) {
  memset(e, 0, sizeof *e);
  e->t = get_f64(r + I_T);
  e->particle = get_u32(r + I_PARTICLE);
  e->x_s = get_f64(r + I_XS);
  e->v = get_f64(r + I_V);
  e->mass = get_f32(r + I_MASS);
  for (int k = 0; k < 3; k++)
    e->x[k] = get_f32(r + I_X + 4 * k);
  e->wetting = r[I_WET];
}

void sb_track_h5_pack_dryout(const SbDryout *e, unsigned char *r) {
  put_u32(r + D_PARTICLE, e->particle);
  put_f64(r + D_TWET, e->t_wet);
  put_f64(r + D_TDRY, e->t_dry);
  put_f32(r + D_WATER, e->water);
  put_u32(r + D_IMPACTS, e->impacts);
}

void sb_track_h5_unpack_dryout(const unsigned char *r, SbDryout *e) {
  memset(e, 0, sizeof *e);
  e->particle = get_u32(r + D_PARTICLE);
  e->t_wet = get_f64(r + D_TWET);
  e->t_dry = get_f64(r + D_TDRY);
  e->t_evap = e->t_dry - e->t_wet; /* as sb_track_film_update computed it */
  e->water = get_f32(r + D_WATER);
  e->impacts = get_u32(r + D_IMPACTS);
}

void sb_track_h5_pack_open(const SbOpenFilm *f, unsigned char *r) {
  put_u32(r + O_PARTICLE, f->particle);
  put_f64(r + O_TWET, f->t_wet);
  put_f32(r + O_WATER, f->water);
  put_u32(r + O_IMPACTS, f->impacts);
}

void sb_track_h5_unpack_open(const unsigned char *r, SbOpenFilm *f) {
  memset(f, 0, sizeof *f);
  f->particle = get_u32(r + O_PARTICLE);
  f->t_wet = get_f64(r + O_TWET);
  f->water = get_f32(r + O_WATER);
  f->impacts = get_u32(r + O_IMPACTS);
}

/* ---- version 1: the structs' native layout (read only) -------------------------- */

hid_t sb_track_h5_impact_type_v1(void) {
  hid_t t = H5Tcreate(H5T_COMPOUND, sizeof(SbImpact));
  if (t < 0) return t;
  hsize_t three = 3;
  hid_t vec = H5Tarray_create2(H5T_NATIVE_DOUBLE, 1, &three);
  if (vec < 0 || H5Tinsert(t, "t", offsetof(SbImpact, t), H5T_NATIVE_DOUBLE) < 0 ||
      H5Tinsert(t, "particle", offsetof(SbImpact, particle), H5T_NATIVE_INT64) < 0 ||
      H5Tinsert(t, "x_s", offsetof(SbImpact, x_s), H5T_NATIVE_DOUBLE) < 0 ||
      H5Tinsert(t, "v", offsetof(SbImpact, v), H5T_NATIVE_DOUBLE) < 0 ||
      H5Tinsert(t, "mass", offsetof(SbImpact, mass), H5T_NATIVE_DOUBLE) < 0 ||
      H5Tinsert(t, "position", offsetof(SbImpact, x), vec) < 0 ||
      H5Tinsert(t, "wetting", offsetof(SbImpact, wetting), H5T_NATIVE_INT32) < 0) {
    if (vec >= 0) H5Tclose(vec);
    H5Tclose(t);
    return -1;
  }
  H5Tclose(vec);
  return t;
}

hid_t sb_track_h5_dryout_type_v1(void) {
  hid_t t = H5Tcreate(H5T_COMPOUND, sizeof(SbDryout));
  if (t < 0) return t;
  if (H5Tinsert(t, "particle", offsetof(SbDryout, particle), H5T_NATIVE_INT64) < 0 ||
      H5Tinsert(t, "t_wet", offsetof(SbDryout, t_wet), H5T_NATIVE_DOUBLE) < 0 ||
      H5Tinsert(t, "t_dry", offsetof(SbDryout, t_dry), H5T_NATIVE_DOUBLE) < 0 ||
      H5Tinsert(t, "t_evap", offsetof(SbDryout, t_evap), H5T_NATIVE_DOUBLE) < 0 ||
      H5Tinsert(t, "water", offsetof(SbDryout, water), H5T_NATIVE_DOUBLE) < 0 ||
      H5Tinsert(t, "impacts", offsetof(SbDryout, impacts), H5T_NATIVE_INT64) < 0) {
    H5Tclose(t);
    return -1;
  }
  return t;
}

hid_t sb_track_h5_impact_type(void) {
  return sb_track_h5_impact_type_v1();
}

hid_t sb_track_h5_dryout_type(void) {
  return sb_track_h5_dryout_type_v1();
}

void sb_track_h5_quiet(void) {
  H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}

static herr_t put(hid_t obj, const char *name, hid_t type, hsize_t n, const void *v) {
  hid_t space = n ? H5Screate_simple(1, &n, NULL) : H5Screate(H5S_SCALAR);
  if (space < 0) return -1;
  if (H5Aexists(obj, name) > 0) H5Adelete(obj, name);
  hid_t a = H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  herr_t e = a < 0 ? -1 : H5Awrite(a, type, v);
  if (a >= 0) H5Aclose(a);
  H5Sclose(space);
  return e;
}

/* Reads an attribute of `n` elements (0: scalar) converted to `type`. */
static herr_t get(hid_t obj, const char *name, hid_t type, hssize_t n, void *v) {
  if (H5Aexists(obj, name) <= 0) return -1;
  hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
  if (a < 0) return -1;
  herr_t e = -1;
  hid_t space = H5Aget_space(a);
  if (space >= 0) {
    hssize_t np = H5Sget_simple_extent_npoints(space);
    if (np == (n ? n : 1)) e = H5Aread(a, type, v);
    H5Sclose(space);
  }
  H5Aclose(a);
  return e;
}

herr_t sb_track_h5_put_doubles(hid_t obj, const char *name, int n, const double *v) {
  return put(obj, name, H5T_NATIVE_DOUBLE, (hsize_t)n, v);
}

herr_t sb_track_h5_get_doubles(hid_t obj, const char *name, int n, double *v) {
  return get(obj, name, H5T_NATIVE_DOUBLE, n, v);
}

herr_t sb_track_h5_put_int64(hid_t obj, const char *name, long long v) {
  return put(obj, name, H5T_NATIVE_LLONG, 0, &v);
}

herr_t sb_track_h5_get_int64(hid_t obj, const char *name, long long *v) {
  return get(obj, name, H5T_NATIVE_LLONG, 0, v);
}

herr_t sb_track_h5_put_string(hid_t obj, const char *name, const char *s) {
  hid_t t = H5Tcopy(H5T_C_S1);
  if (t < 0) return -1;
  herr_t e = H5Tset_size(t, strlen(s) + 1);
  if (e >= 0) e = put(obj, name, t, 0, s);
  H5Tclose(t);
  return e;
}

herr_t sb_track_h5_get_string(hid_t obj, const char *name, char *buf, size_t n) {
  if (H5Aexists(obj, name) <= 0) return -1;
  hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
  if (a < 0) return -1;
  herr_t e = -1;
  hid_t ft = H5Aget_type(a);
  if (ft >= 0 && H5Tget_class(ft) == H5T_STRING && !H5Tis_variable_str(ft) &&
      H5Tget_size(ft) <= n) {
    hid_t t = H5Tcopy(H5T_C_S1);
    if (t >= 0 && H5Tset_size(t, n) >= 0) {
      memset(buf, 0, n);
      e = H5Aread(a, t, buf);
      buf[n - 1] = 0;
    }
    if (t >= 0) H5Tclose(t);
  }
  if (ft >= 0) H5Tclose(ft);
  H5Aclose(a);
  return e;
}

herr_t sb_track_h5_put_strings(hid_t obj, const char *name, int n, const char *const *s) {
  hid_t t = H5Tcopy(H5T_C_S1);
  if (t < 0) return -1;
  herr_t e = H5Tset_size(t, H5T_VARIABLE);
  if (e >= 0) e = H5Tset_cset(t, H5T_CSET_UTF8);
  if (e >= 0) e = put(obj, name, t, (hsize_t)n, s);
  H5Tclose(t);
  return e;
}

uint64_t sb_track_h5_rows_sum(const unsigned char *rows, size_t size, uint64_t first, size_t n) {
  uint64_t sum = 0;
  for (size_t k = 0; k < n; k++)
    sum += sb_checkpoint_checksum(rows + k * size, size) * (2 * (first + k) + 1);
  return sum;
}
