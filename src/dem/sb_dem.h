/* The particle phase: soft spheres (DESIGN 3), integrated with velocity Verlet.
 *
 *   m dv/dt = sum_c (F_n + F_t) + m g + F_ext,   I dw/dt = sum_c (r n x F_t + M_r) + T_ext,
 *   I = 2/5 m r^2 (solid sphere).  Half kick, drift, forces, half kick (LIGGGHTS nve/sphere).
 * Contacts: Hertz normal force, Mindlin tangential spring with history and Coulomb limit,
 * viscous damping from e, epsd2 rolling resistance (closure/sb_contact.h, the same formulas
 * as LIGGGHTS `pair gran model hertz tangential history rolling_friction epsd2`), with
 * separate particle-particle and particle-wall coefficients; a wall's contact uses the
 * coefficients of its material (SbWall.material: particle_wall, or front_back_wall for a
 * box's walls normal to z).
 * Neighbour search: cell lists and a half Verlet list with skin s; the list is rebuilt when a
 * particle has moved more than s/2 since the last build; contact history (shear displacement
 * and rolling torque) follows the pair across rebuilds and re-sorts.
 * Walls are static geometric primitives (sb_dem_walls.h) with per-particle contact history.
 * The store is a structure of arrays, owned entries [0, n_owned) then halo entries
 * [n_owned, n_owned + n_halo), with stable 64-bit ids, so a decomposition only moves entries;
 * its arrays are the registered fields of dem/sb_particles.h (other modules add theirs).
 * Assumptions: static walls, rigid spheres of constant radius, no cohesion (yet).
 */
#pragma once
#include <petscsys.h>
#include <stdint.h>
#include "closure/sb_contact.h"
#include "dem/sb_dem_options.h"
#include "dem/sb_dem_walls.h"
#include "dem/sb_particles.h"
#include "io/sb_checkpoint.h"

typedef struct {   /* history of a pair (i, j > i) of the Verlet list */
  double shear[3]; /* m, shear displacement of i relative to j */
  double roll[3];  /* N m, rolling torque acting on i */
} SbPair;

typedef struct SbDem_ *SbDem;

/* External forces and torques (drag, ...): add into p->f, p->torque for t. */
typedef PetscErrorCode (*SbDemForceHook)(void *ctx, SbParticles *p, double t);

typedef struct {
  double dt, skin, gravity[3];
  SbHertzCoeffs pp, pw;                 /* particle-particle, particle-wall */
  SbHertzCoeffs fb;                     /* particle-wall of walls with material 1 (a box's
                                           front and back walls, normal to z) */
  int sort_every;                       /* re-sort by cell every this many list builds (0: never) */
  double youngs_modulus, poisson_ratio; /* softer material, for the Rayleigh time step */
} SbDemParams;

typedef struct {
  double kinetic;   /* J, translational + rotational */
  double elastic;   /* J, normal Hertz springs 8/15 Y* sqrt(R*) delta^(5/2) */
  double potential; /* J, gravity relative to x = 0 */
  int contacts;     /* particle-particle + particle-wall in contact */
  int wall_contacts;
  double max_overlap;      /* m, the largest overlap */
  double max_overlap_rel;  /* overlap / diameter, the largest */
  double mean_overlap_rel; /* particle-particle overlap / (r_i + r_j), mean over contacts */
} SbDemStats;

/* Parameters from the case options (Table 4 materials; wall modulus mixed with the
 * particle's as for two LIGGGHTS atom types).  Options whose fb has no Young's modulus
 * (hand-built, zeroed) take pw for the front and back walls. */
SbDemParams sb_dem_params_from_options(const SbDemOptions *o);

PetscErrorCode sb_dem_create(const SbDemParams *par, SbDem *dem);
PetscErrorCode sb_dem_destroy(SbDem *dem);
SbParticles *sb_dem_particles(SbDem dem);
SbDemParams *sb_dem_params(SbDem dem);
double sb_dem_time(SbDem dem);
long long sb_dem_steps(SbDem dem);
long long sb_dem_list_builds(SbDem dem);
void sb_dem_set_hook(SbDem dem, SbDemForceHook hook, void *ctx);

/* Add a particle at rest; returns its index. */
PetscErrorCode sb_dem_add(SbDem dem, const double x[3], double radius, double density, int *idx);
PetscErrorCode sb_dem_add_wall(SbDem dem, const SbWall *w);
int sb_dem_n_walls(SbDem dem);
const SbWall *sb_dem_wall(SbDem dem, int k);
/* The impulse (N s) that wall k has exerted on this rank's own particles since the DEM was
 * created: dt times its contact forces summed over the force evaluations of the time loop
 * (the convention of the coupling's impulse totals); a diagnostic, not checkpointed. */
void sb_dem_wall_impulse(SbDem dem, int k, double J[3]);

/* Advance n steps of dt. The first call computes the forces of the initial state. */
PetscErrorCode sb_dem_run(SbDem dem, long long n);
/* Force a neighbour-list rebuild at the next step (history is kept). */
void sb_dem_invalidate(SbDem dem);
/* After changing positions or velocities by hand: rebuild the lists and recompute the
 * forces of the current state before the next step. */
void sb_dem_refresh(SbDem dem);
/* Energies, contacts and overlaps of the current state (contacts as of the last force
 * evaluation). */
void sb_dem_stats(SbDem dem, SbDemStats *s);

/* Hooks of the decomposition (dem/sb_dem_mpi.h; serial runs use none of them).
 * The sync hook runs at the start of sb_dem_run and after the drift of every step, in
 * place of the serial list rebuild; `rebuild` is this rank's wish (an owned particle moved
 * more than skin/2 since the last build, or the lists were invalidated).  It refreshes the
 * halo copies, or migrates entries and rebuilds the lists itself (sb_dem_rebuild_lists with
 * carry = 0, then sb_dem_history_import: the pair history follows the ids). */
typedef PetscErrorCode (*SbDemSyncHook)(void *ctx, SbDem dem, int rebuild);
void sb_dem_set_sync(SbDem dem, SbDemSyncHook sync, void *ctx);
/* Room for cap entries (owned + halo) in the store. */
PetscErrorCode sb_dem_reserve(SbDem dem, int cap);
/* Rebuild the lists now; carry = 0: the entries were reordered since the last build, so
 * the history is not carried over by index (sb_dem_history_import restores it). */
PetscErrorCode sb_dem_rebuild_lists(SbDem dem, int carry);
typedef struct {
  int64_t id[2]; /* the pair's particles; the history is id[0]'s view */
  int idx[2]; /* their local indices (export: of the current list; import: resolved, -1: absent) */
  SbPair h;
} SbPairRecord;
/* The history of every touching pair of the current list with an owned partner, n records
 * into *rec: a buffer of *cap records from an earlier call (realloc'd when too small) or
 * NULL (malloc'd); free() it. */
PetscErrorCode sb_dem_history_export(SbDem dem, SbPairRecord **rec, long *cap, long *n);
/* Set the history of the listed pairs (by idx) in the lists just rebuilt. */
void sb_dem_history_import(SbDem dem, const SbPairRecord *rec, long n);
/* sb_dem_stats of this rank's share, for a sum over ranks: owned particles, their wall
 * contacts, pairs of two owned particles and pairs with a halo whose owned partner has the
 * smaller id (maxima over every pair with an owned partner); also the sum of the relative
 * overlaps and the number of pair contacts counted (for the mean). */
void sb_dem_stats_share(SbDem dem, SbDemStats *s, double *sum_rel, int *pair_contacts);

/* Wall-clock seconds spent in each phase since creation (a profile for bench/). */
typedef struct {
  double pairs, walls, lists, integrate, hook;
  long pairs_in_list;
} SbDemTiming;
void sb_dem_timing(SbDem dem, SbDemTiming *t);

/* Stable time step: the Rayleigh time of the smallest particle of the softer material. */
double sb_dem_rayleigh_dt(SbDem dem);

/* Insertion: fill a region on a jittered cubic lattice of spacing (1 + gap) d, lowest
 * layers first, with `n` parcels that do not overlap each other or the walls. `inside`
 * says whether a sphere of radius r at x lies in the apparatus. */
typedef int (*SbDemInside)(void *ctx, const double x[3], double r);
typedef struct {
  long long n;
  double radius, density;
  double lo[3], hi[3]; /* bounding box to fill */
  double gap;          /* relative lattice gap, e.g. 0.05 */
  double speed;        /* m/s, random initial velocity magnitude (0: at rest) */
  uint64_t seed;
  SbDemInside inside;
  void *ctx;
} SbDemInsert;
PetscErrorCode sb_dem_insert(SbDem dem, const SbDemInsert *ins);
/* Give every owned particle a random velocity of the given magnitude and direction. */
void sb_dem_randomize_velocities(SbDem dem, double speed, uint64_t seed);
/* Sphere overlapping any wall by more than `tol` m? (insertion check) */
int sb_dem_wall_overlaps(SbDem dem, const double x[3], double r, double tol);

/* The integrator's state beyond the particle store, for checkpoints
 * (dem/sb_dem_checkpoint.c): the half Verlet list with its pair history, the positions
 * and wall candidates of the last build, counters and the contact statistics.  With the
 * store, the forces f, torque of the last evaluation and this, a restored DEM continues
 * bit for bit as the original would have. */
typedef struct {
  int list_n;              /* particles in the list */
  long npairs;             /* entries */
  int *nb_start;           /* list_n + 1 */
  int *nb_j;               /* npairs */
  unsigned char *nb_touch; /* npairs */
  SbPair *pairs;           /* npairs */
  double *x0;              /* 3 list_n */
  uint32_t *wall_mask;     /* list_n */
  long long steps, builds;
  double t;
  double elastic, max_overlap, max_overlap_rel, mean_overlap_rel;
  int contacts, wall_contacts;
  int need_build, forces_valid;
} SbDemState;
/* Pointers into the DEM (valid until the next step). */
void sb_dem_state_view(SbDem dem, SbDemState *st);
/* Copy a state in (the store must already hold list_n entries). */
PetscErrorCode sb_dem_state_restore(SbDem dem, const SbDemState *st);
/* Make room for n owned entries and set n_owned = n (contents undefined: a restore
 * fills them). */
PetscErrorCode sb_dem_particles_resize(SbDem dem, int n);

/* Checkpoints (io/sb_checkpoint.h): the store (owned entries), walls' history, the list
 * and counters under "dem/".  Read checks the walls and parameters of the run match. */
PetscErrorCode sb_dem_checkpoint_write(SbDem dem, SbCheckpoint ck);
PetscErrorCode sb_dem_checkpoint_read(SbDem dem, SbCheckpoint ck);
/* One checkpointed field of the table (dataset "dem/<name>", n particles) into dst (n
 * times its bytes per particle); a checkpoint without it is a user error naming it. */
PetscErrorCode sb_dem_checkpoint_read_field(SbCheckpoint ck, const SbFieldEntry *e, size_t n,
                                            void *dst);
