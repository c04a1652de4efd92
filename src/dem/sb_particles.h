/* The particle store and its table of registered per-particle fields (the pattern of
 * LIGGGHTS' fix property/atom and PETSc's DMSwarm registered fields).
 *
 * The store is a structure of arrays: owned entries [0, n_owned) then halo copies
 * [n_owned, n_owned + n_halo), room for cap.  Every per-particle array is a field of one
 * table: a name, an element type (double, int, int64 or a struct of given size), a width
 * (elements per particle), the value of a new particle, a unit, a description and flags
 * (moved with the entry by migration and halos, checkpointed, written to snapshots).  The
 * table alone drives growing the arrays, freeing them, the values of a new particle
 * (sb_particles_append), sorting (sb_particles_permute), the byte entries that migration
 * and halos send (sb_particles_pack / unpack, sb_particles_entry_bytes), the snapshot
 * gather (dem/sb_dem_mpi.h) and the checkpoint (dem/sb_dem_checkpoint.c: dataset
 * "dem/<name>" per checkpointed field).
 *
 * dem/ registers its own fields (id, x, v, omega, f, torque, radius, mass, inv_mass,
 * inv_inertia, temperature, wall_hist) and keeps typed pointers to them in SbParticles
 * (p->x, ...), refreshed at every grow, for its hot loops.  Another module registers its
 * fields by name when it is created (the spray its films, the coupling its gas state of a
 * CFD step) and keeps the handle; at the start of a loop it fetches the current array
 * (sb_particles_field: arrays move when the store grows).  docs/architecture.md, "Adding a
 * per-particle field".
 */
#pragma once
#include <petscsys.h>
#include <stddef.h>
#include <stdint.h>

#define SB_WALL_SLOTS 4 /* simultaneous wall contacts per particle with history */

typedef struct {
  int wall;        /* wall index, -1: free slot */
  double shear[3]; /* m, tangential displacement */
  double roll[3];  /* N m, rolling spring torque */
} SbWallHist;

typedef struct SbCheckpoint_ *SbCheckpoint;

typedef enum { SB_FIELD_DOUBLE, SB_FIELD_INT, SB_FIELD_INT64, SB_FIELD_STRUCT } SbFieldType;

enum {
  SB_FIELD_MOVE = 1u,       /* sent with the entry by migration and halos (else: default there) */
  SB_FIELD_CHECKPOINT = 2u, /* in checkpoints, dataset "dem/<name>" */
  SB_FIELD_SNAPSHOT = 4u    /* in particle snapshots (double, width 1 only), dataset "<name>" */
};

/* A struct field's checkpoint layout (n particles of width elements at data). */
typedef PetscErrorCode (*SbFieldWrite)(SbCheckpoint ck, const char *name, size_t n,
                                       const void *data);
typedef PetscErrorCode (*SbFieldRead)(SbCheckpoint ck, const char *name, size_t n, void *data);

typedef struct {
  const char *name;        /* unique, e.g. "m_surface" (at most 47 characters) */
  SbFieldType type;        /* element type */
  size_t size;             /* bytes of one element: SB_FIELD_STRUCT only (else from type) */
  int width;               /* elements per particle, >= 1 */
  const void *init;        /* one element: every component of a new particle; NULL: zeros */
  const char *unit;        /* udunits spelling, "1" when dimensionless */
  const char *description; /* one line */
  unsigned flags;          /* SB_FIELD_* */
  SbFieldWrite write;      /* SB_FIELD_STRUCT with SB_FIELD_CHECKPOINT: its layout */
  SbFieldRead read;
} SbFieldSpec;

#define SB_FIELD_MAX      48
#define SB_FIELD_INIT_MAX 64 /* bytes of one element's initial value */

typedef struct {
  char name[48], unit[24], description[120];
  SbFieldType type;
  size_t size;  /* bytes of one element */
  int width;    /* elements per particle */
  size_t bytes; /* bytes per particle: size * width */
  unsigned flags;
  unsigned char init[SB_FIELD_INIT_MAX];
  SbFieldWrite write;
  SbFieldRead read;
  void *data;  /* cap particles */
  size_t bind; /* offset in SbParticles of a typed pointer kept equal to data; 0: none */
} SbFieldEntry;

typedef int SbField; /* a handle: the field's index in the table */

typedef struct {
  int n_owned, n_halo, cap;
  /* dem/'s own fields, typed (the same arrays as their table entries) */
  int64_t *id;
  double *x, *v, *omega; /* 3 per entry, m, m/s, rad/s */
  double *f, *torque;    /* 3 per entry, N, N m: total of the current step */
  double *radius, *mass; /* m, kg */
  double *inv_mass, *inv_inertia;
  /* K: the particle's temperature, shared by the DEM-only run (its initial temperature),
   * the coupling (heat) and the spray (films); registered by dem/ */
  double *temperature;
  SbWallHist *wall_hist; /* SB_WALL_SLOTS per entry */
  int64_t next_id;
  /* the table */
  int nfield;
  SbFieldEntry field[SB_FIELD_MAX];
} SbParticles;

/* Register a field (every rank the same fields in the same order).  Registering a name
 * again with the same type, size and width gives the existing handle; with another, an
 * error.  With particles already in the store their values are the initial one. */
PetscErrorCode sb_particles_register(SbParticles *p, const SbFieldSpec *spec, SbField *h);
/* Register and bind a typed pointer of SbParticles (dem/'s own fields). */
PetscErrorCode sb_particles_register_bound(SbParticles *p, const SbFieldSpec *spec, size_t offset,
                                           SbField *h);
/* The handle of a field by name, -1 when none. */
SbField sb_particles_lookup(const SbParticles *p, const char *name);
/* The field's array now (cap particles times its width; moves when the store grows). */
static inline void *sb_particles_field(const SbParticles *p, SbField h) {
  return p->field[h].data;
}
/* The double array of a field by name, NULL when not registered or not doubles. */
double *sb_particles_doubles(const SbParticles *p, const char *name);

/* Room for cap entries. */
PetscErrorCode sb_particles_reserve(SbParticles *p, int cap);
/* Free every array and forget the table. */
void sb_particles_free(SbParticles *p);
/* Entry i takes every field's initial value. */
void sb_particles_set_default(SbParticles *p, int i);
/* Entries [lo, hi) of field h take its initial value. */
void sb_particles_field_default(SbParticles *p, SbField h, int lo, int hi);
/* a[i] = a[perm[i]] for entries [0, n) of every field. */
PetscErrorCode sb_particles_permute(SbParticles *p, const int *perm, int n);
/* Copy entry `from` over entry `to` (every field). */
void sb_particles_move(SbParticles *p, int to, int from);
/* Bytes of one entry in transit: the fields with SB_FIELD_MOVE. */
size_t sb_particles_entry_bytes(const SbParticles *p);
/* Entry i into buf (sb_particles_entry_bytes bytes), and back into entry i (fields
 * without SB_FIELD_MOVE take their initial value). */
void sb_particles_pack(const SbParticles *p, int i, void *buf);
void sb_particles_unpack(SbParticles *p, int i, const void *buf);
