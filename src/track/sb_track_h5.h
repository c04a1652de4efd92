/* The HDF5 layout shared by the tracker's writer and reader (docs/tracking.md):
 * record layouts, the names of datasets and attributes.
 *
 * Version 2 (this spraybed's writer): packed compound records, no padding, one scalar
 * field per column (pandas builds a DataFrame from them directly), single precision
 * where the quantity allows (not for t, t_wet, t_dry, x_s, v: the statistics and the
 * film checks use them exactly):
 *   impacts (45 bytes): t f8, particle u4, x_s f8, v f8, mass f4, x f4, y f4, z f4,
 *                       wetting u1
 *   dryouts (28 bytes): particle u4, t_wet f8, t_dry f8, water f4, impacts u4
 *                       (t_evap = t_dry - t_wet is computed on reading, exactly as the
 *                       film state machine computed it)
 *   open_films (20 bytes): particle u4, t_wet f8, water f4, impacts u4 (the films still
 *                       wet at the end of the run; written with the summary)
 * Version 1 (read only): SbImpact / SbDryout in their native layout (72 / 48 bytes),
 * the impact position a double[3] member. */
#pragma once
#include "track/sb_tracker.h"
#include <hdf5.h>
#include <stdint.h>

#define SB_TRACK_FORMAT  "spraybed-track"
#define SB_TRACK_VERSION 2
#define SB_TRACK_IMPACTS "impacts"
#define SB_TRACK_DRYOUTS "dryouts"
#define SB_TRACK_SUMMARY "summary"
#define SB_TRACK_OPEN    "open_films"

/* Bytes of one record of version 2. */
#define SB_TRACK_IMPACT_BYTES 45
#define SB_TRACK_DRYOUT_BYTES 28
#define SB_TRACK_OPEN_BYTES   20

/* The packed record types of version 2 (memory = file layout; caller closes them). */
hid_t sb_track_h5_impact_record_type(void);
hid_t sb_track_h5_dryout_record_type(void);
hid_t sb_track_h5_open_record_type(void);
/* The column names and SI units of the version-2 records, in column order. */
int sb_track_h5_impact_columns(const char *const **names, const char *const **units);
int sb_track_h5_dryout_columns(const char *const **names, const char *const **units);
int sb_track_h5_open_columns(const char *const **names, const char *const **units);
/* One record to / from its packed bytes.  Packing rounds the single-precision fields to
 * nearest; unpacking converts them back exactly (and sets t_evap = t_dry - t_wet). */
void sb_track_h5_pack_impact(const SbImpact *e, unsigned char *rec);
void sb_track_h5_unpack_impact(const unsigned char *rec, SbImpact *e);
void sb_track_h5_pack_dryout(const SbDryout *e, unsigned char *rec);
void sb_track_h5_unpack_dryout(const unsigned char *rec, SbDryout *e);
void sb_track_h5_pack_open(const SbOpenFilm *f, unsigned char *rec);
void sb_track_h5_unpack_open(const unsigned char *rec, SbOpenFilm *f);
/* The value a single-precision field holds: x rounded to float and back. */
static inline double sb_track_h5_f32(double x) {
  return (double)(float)x;
}

/* The memory types of SbImpact and SbDryout as version 1 stored them (caller closes). */
hid_t sb_track_h5_impact_type_v1(void);
hid_t sb_track_h5_dryout_type_v1(void);
/* Kept for callers of the version-1 names: the same as the _v1 types. */
hid_t sb_track_h5_impact_type(void);
hid_t sb_track_h5_dryout_type(void);
/* Turn HDF5's automatic error stack printing off (idempotent). */
void sb_track_h5_quiet(void);
/* Attributes of an object: n doubles, one int64, a string, n variable-length UTF-8
 * strings (h5py reads them as str).  Return < 0 on failure (missing attribute, wrong
 * size or type). */
herr_t sb_track_h5_put_doubles(hid_t obj, const char *name, int n, const double *v);
herr_t sb_track_h5_get_doubles(hid_t obj, const char *name, int n, double *v);
herr_t sb_track_h5_put_int64(hid_t obj, const char *name, long long v);
/* The checksum of a table's rows (attribute "sum" of the impacts and dry-outs tables,
 * docs/tracking.md): the sum over rows k of checksum(row k) * (2 k + 1), mod 2^64, so
 * that the rows can be summed in any chunks and a change of any one row always changes
 * it.  n rows of `size` bytes, the first of which is row `first`. */
uint64_t sb_track_h5_rows_sum(const unsigned char *rows, size_t size, uint64_t first, size_t n);
herr_t sb_track_h5_get_int64(hid_t obj, const char *name, long long *v);
herr_t sb_track_h5_put_string(hid_t obj, const char *name, const char *s);
herr_t sb_track_h5_get_string(hid_t obj, const char *name, char *buf, size_t n);
herr_t sb_track_h5_put_strings(hid_t obj, const char *name, int n, const char *const *s);
