#include "spray/sb_spray.h"
#include "spray/sb_sizes.h"
#include "spray/sb_spray_checkpoint.h"
#include "closure/sb_closure.h"
#include "dem/sb_dem_mpi.h"
#include "core/sb_error.h"
#include "core/sb_events.h"
#include "core/sb_json.h"
#include "core/sb_rng.h"
#include "thermo/sb_thermo.h"
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
  double x[3], axis[3], e1[3], e2[3];
  double cos_max, speed;
  double rate;   /* kg/s of solution */
  double budget; /* kg not yet sprayed */
  double next_d; /* diameter of the next parcel */
  SbSizeTable sizes;
  PetscInt air_id;
  double air_rate, air_h; /* kg/s, J/kg */
  int mine;               /* this rank owns the injection cell: it sprays */
} SbSprayNozzle;

typedef struct { /* a wet parcel's film exchange of the current step */
  int i;
  PetscInt c[3];
  double A, ys, m_pred, hv;
} SbFilmStep;

/* A deposit on a parcel owned by another rank (its halo copy was hit), applied there. */
typedef struct {
  int64_t particle;
  double t, water, solids, energy; /* kg, kg, J of the N droplets */
  double x_s, v, mass, x[3];       /* the impact record */
} SbRemoteImpact;

typedef struct {
  SbField m_surface, m_solid, time_wetted, wet, water_received, impacts;
} SbSprayFields;

/* The spray's per-parcel fields (dem/sb_particles.h), registered at create time: the film
 * (surface water, deposited solids) and the film's tracking state (track/sb_film.h's
 * SbFilmState of each parcel: when it was wetted, the water and deposits received since). */
/* clang-format off */
static PetscErrorCode sb_spray_fields_handles(SbParticles *p, SbSprayFields *h) {
  const unsigned mc = SB_FIELD_MOVE | SB_FIELD_CHECKPOINT, snap = SB_FIELD_SNAPSHOT;
  const double dry = -1;
  const struct {
    SbFieldSpec s;
    SbField *h;
  } f[] = {
      {{.name = "m_surface", .type = SB_FIELD_DOUBLE, .width = 1, .unit = "kg",
        .description = "liquid water on the parcel's surface", .flags = mc | snap},
       &h->m_surface},
      {{.name = "m_solid", .type = SB_FIELD_DOUBLE, .width = 1, .unit = "kg",
        .description = "solid deposited on the parcel from the sprayed liquid", .flags = mc | snap},
       &h->m_solid},
      {{.name = "time_wetted", .type = SB_FIELD_DOUBLE, .width = 1, .init = &dry, .unit = "s",
        .description = "when the film appeared; -1 when dry", .flags = mc},
       &h->time_wetted},
      {{.name = "wet", .type = SB_FIELD_INT, .width = 1, .unit = "1",
        .description = "0 dry, 1 wet", .flags = mc},
       &h->wet},
      {{.name = "water_received", .type = SB_FIELD_DOUBLE, .width = 1, .unit = "kg",
        .description = "water deposited since time_wetted", .flags = mc},
       &h->water_received},
      {{.name = "impacts", .type = SB_FIELD_INT64, .width = 1, .unit = "1",
        .description = "deposits received since time_wetted", .flags = mc},
       &h->impacts},
  };
  PetscFunctionBegin;
  for (size_t k = 0; k < sizeof f / sizeof f[0]; k++)
    PetscCall(sb_particles_register(p, &f[k].s, f[k].h));
  PetscFunctionReturn(0);
}
/* clang-format on */

PetscErrorCode sb_spray_fields_register(SbParticles *p) {
  SbSprayFields h;
  PetscFunctionBegin;
  PetscCall(sb_spray_fields_handles(p, &h));
  PetscFunctionReturn(0);
}

struct SbSpray_ {
  SbGas gas;
  SbSprayFields fld; /* handles of its per-parcel fields */
  SbDem dem;
  SbGrid grid;
  int rank, size;
  DM dm3;     /* 3 components on the grid's layout: the cell-centred gas velocity */
  Vec ug, ul; /* global and ghosted local */
  SbSprayConfig cfg;
  SbSprayOptions opt;
  SbLiquid liq;
  SbDropletParams dp;
  SbRng rng;
  double V, n_drop, cg3, d_wet, c_s;
  int nn;
  SbSprayNozzle noz[SB_MAX_NOZZLES];
  SbDroplet *d;
  double *first; /* per droplet: the part of the step it flies (new parcels), else < 0 */
  int nd, capd;
  SbFilmStep *film;
  int nf, capf;
  SbRemoteImpact *remote; /* deposits on halo copies of the current step */
  int *remote_rank, nremote, capremote;
  int *cstart, *clist;
  PetscInt ncell;
  int capl;
  double dt_last;
  SbSprayTotals tot;
  /* energy balance reference */
  int have_ref;
  double t0, E0, air0, sprayed0, lost0, evap0, vsrc0;
  SbGasMonitor g0;
};

double sb_spray_heat_capacity(double mass, double m_solid, double m_surface, double cp_p,
                              double c_s, double c_l) {
  return mass * cp_p + m_solid * c_s + m_surface * c_l;
}

/* The arrays of the spray's fields now (they move when the store grows). */
typedef struct {
  double *m_surface, *m_solid, *time_wetted, *water_received;
  int *wet;
  int64_t *impacts;
} SbSprayFilm;

static SbSprayFilm sb_spray_film(SbSpray s, const SbParticles *p) {
  return (SbSprayFilm){.m_surface = sb_particles_field(p, s->fld.m_surface),
                       .m_solid = sb_particles_field(p, s->fld.m_solid),
                       .time_wetted = sb_particles_field(p, s->fld.time_wetted),
                       .water_received = sb_particles_field(p, s->fld.water_received),
                       .wet = sb_particles_field(p, s->fld.wet),
                       .impacts = sb_particles_field(p, s->fld.impacts)};
}

static double sb_spray_cp(SbSpray s, const SbParticles *p, int i) {
  const double *ms = sb_particles_field(p, s->fld.m_solid);
  const double *mw = sb_particles_field(p, s->fld.m_surface);
  return sb_spray_heat_capacity(p->mass[i], ms[i], mw[i], s->cfg.cp_p, s->c_s,
                                s->liq.heat_capacity);
}

static double sb_spray_draw_d(SbSpray s, const SbSprayNozzle *z) {
  return sb_spray_sizes_draw(&z->sizes, sb_rng_uniform(&s->rng));
}

static double sb_spray_solution_density(SbSpray s) {
  double x = s->opt.solids_fraction;
  return 1.0 / ((1 - x) / s->liq.density + x / s->opt.solute_density);
}

static int sb_spray_fluid(SbSpray s, const double x[3], PetscInt c[3]) {
  if (!sb_grid_locate(s->grid, x, c)) return 0;
  return sb_grid_cell_type(s->grid, c[0], c[1], c[2]) == SB_CELL_FLUID;
}

static void sb_cross(const double a[3], const double b[3], double c[3]) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

static void sb_normalise(double a[3]) {
  double l = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  for (int e = 0; e < 3; e++)
    a[e] /= l;
}

static PetscErrorCode sb_spray_nozzle_setup(SbSpray s, int k, const SbNozzle *nz) {
  SbSprayNozzle *z = &s->noz[k];
  PetscInt c[3];
  PetscFunctionBegin;
  for (int e = 0; e < 3; e++) {
    z->axis[e] = nz->direction[e];
    z->x[e] = nz->position[e];
  }
  sb_normalise(z->axis);
  /* the first point along the axis (quarter cells from the tip) in a gas cell; each point
   * judged by the rank owning its cell (the others do not know the cell) */
  enum { WALK = 33 };
  int gas[WALK], step = 0;
  for (int q = 0; q < WALK; q++) {
    double x[3];
    for (int e = 0; e < 3; e++)
      x[e] = z->x[e] + 0.25 * q * s->grid->h * z->axis[e];
    gas[q] = sb_spray_fluid(s, x, c) && sb_grid_owns(s->grid, c[0], c[1], c[2]);
  }
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, gas, WALK, MPI_INT, MPI_MAX, s->grid->comm));
  while (step < WALK - 1 && !gas[step])
    step++;
  for (int e = 0; e < 3; e++)
    z->x[e] += 0.25 * step * s->grid->h * z->axis[e];
  z->mine = sb_spray_fluid(s, z->x, c) && sb_grid_owns(s->grid, c[0], c[1], c[2]);
  SB_USER_CHECK(gas[step],
                "spray.nozzles.[%d]: no gas cell along its direction within 8 cells of the tip "
                "(%g, %g, %g) m; move the nozzle into the apparatus",
                (int)s->opt.active[k], nz->position[0], nz->position[1], nz->position[2]);
  double ref[3] = {1, 0, 0};
  if (fabs(z->axis[0]) > 0.9) ref[0] = 0, ref[1] = 1;
  sb_cross(z->axis, ref, z->e1);
  sb_normalise(z->e1);
  sb_cross(z->axis, z->e1, z->e2);
  z->cos_max = cos(nz->cone_half_angle);
  z->speed = nz->injection_speed;
  z->rate = s->opt.rate / s->opt.n_active;
  z->budget = 0;
  sb_spray_sizes_init(&z->sizes, nz->droplet_median, nz->droplet_spread);
  z->next_d = sb_spray_draw_d(s, z);
  z->air_rate = nz->air_rate;
  z->air_h = sb_thermo_enthalpy(nz->air_temperature, 0);
  z->air_id = -1;
  if (nz->air_rate > 0) {
    SbGasPointSource ps = {
        .radius = nz->air_radius, .mass_rate = nz->air_rate, .T = nz->air_temperature, .y = 0};
    for (int e = 0; e < 3; e++) {
      ps.x[e] = z->x[e];
      ps.velocity[e] = z->speed * z->axis[e];
    }
    PetscCall(sb_gas_point_source_add(s->gas, &ps, &z->air_id));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode sb_spray_create(SbGas gas, SbDem dem, const SbSprayConfig *cfg, SbSpray *out) {
  SbSpray s;
  PetscFunctionBegin;
  PetscCall(sb_events_register());
  PetscCall(PetscNew(&s));
  PetscErrorCode ierr = sb_spray_fields_handles(sb_dem_particles(dem), &s->fld);
  if (ierr) PetscCall(PetscFree(s));
  PetscCall(ierr);
  s->gas = gas;
  s->dem = dem;
  s->grid = sb_gas_grid(gas);
  s->cfg = *cfg;
  s->opt = *cfg->spray;
  s->liq = *cfg->liquid;
  s->V = s->grid->h * s->grid->h * s->grid->h;
  s->n_drop = (double)s->opt.droplets_per_parcel;
  s->cg3 = cfg->cg * cfg->cg * cfg->cg;
  s->c_s = s->opt.solute_heat_capacity;
  s->dp = (SbDropletParams){.rho_l = s->liq.density,
                            .rho_s = s->opt.solute_density,
                            .c_l = s->liq.heat_capacity,
                            .c_s = s->c_s,
                            .latent = s->liq.latent_heat,
                            .x_sat = s->opt.saturation,
                            .x_dry = s->opt.dry_limit,
                            .crust_factor = s->opt.crust_factor};
  for (int e = 0; e < 3; e++)
    s->dp.gravity[e] = cfg->gravity[e];
  PetscCallMPI(MPI_Comm_rank(s->grid->comm, &s->rank));
  PetscCallMPI(MPI_Comm_size(s->grid->comm, &s->size));
  PetscCheck(s->size == 1 || cfg->mpi, s->grid->comm, PETSC_ERR_ARG_WRONG,
             "the spray on %d ranks needs the DEM decomposition", s->size);
  /* one stream per rank (rank 0: the serial run's) */
  sb_rng_seed(&s->rng, cfg->seed, 7 + (uint64_t)s->rank);
  PetscCall(sb_grid_create_dm(s->grid, 3, DMDA_STENCIL_BOX, &s->dm3));
  PetscCall(DMCreateGlobalVector(s->dm3, &s->ug));
  PetscCall(DMCreateLocalVector(s->dm3, &s->ul));
  s->nn = s->opt.n_active;
  s->d_wet = 0;
  for (int k = 0; k < s->nn; k++) {
    const SbNozzle *nz = &s->opt.nozzles[s->opt.active[k]];
    PetscCall(sb_spray_nozzle_setup(s, k, nz));
    s->d_wet += nz->droplet_median / s->nn;
  }
  s->ncell = s->grid->gxm[0] * s->grid->gxm[1] * s->grid->gxm[2];
  PetscCall(PetscMalloc1(s->ncell + 1, &s->cstart));
  *out = s;
  PetscFunctionReturn(0);
}

PetscErrorCode sb_spray_destroy(SbSpray *ps) {
  SbSpray s = *ps;
  PetscFunctionBegin;
  if (!s) PetscFunctionReturn(0);
  PetscCall(PetscFree(s->d));
  PetscCall(PetscFree(s->first));
  PetscCall(PetscFree(s->film));
  PetscCall(PetscFree(s->remote));
  PetscCall(PetscFree(s->remote_rank));
  PetscCall(PetscFree(s->cstart));
  PetscCall(PetscFree(s->clist));
  PetscCall(VecDestroy(&s->ug));
  PetscCall(VecDestroy(&s->ul));
  PetscCall(DMDestroy(&s->dm3));
  PetscCall(PetscFree(s));
  *ps = NULL;
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_spray_reserve(SbSpray s, int n) {
  PetscFunctionBegin;
  if (n > s->capd) {
    int cap = n + n / 2 + 256;
    PetscCall(PetscRealloc(sizeof(SbDroplet) * cap, &s->d));
    PetscCall(PetscRealloc(sizeof(double) * cap, &s->first));
    s->capd = cap;
  }
  PetscFunctionReturn(0);
}

/* New parcels of step [t, t + dt] (spraying from opt.start on). */
static PetscErrorCode sb_spray_inject(SbSpray s, double t, double dt) {
  PetscFunctionBegin;
  double t_on = PetscMax(t, s->opt.start), span = t + dt - t_on;
  if (span <= 0 || s->opt.rate <= 0) PetscFunctionReturn(0);
  const double rho = sb_spray_solution_density(s), x0 = s->opt.solids_fraction;
  for (int k = 0; k < s->nn; k++) {
    SbSprayNozzle *z = &s->noz[k];
    if (!z->mine) continue; /* the rank owning the injection cell sprays */
    z->budget += z->rate * span;
    for (;;) {
      double m1 = rho * M_PI * pow(z->next_d, 3) / 6.0;
      if (s->n_drop * m1 > z->budget) break;
      z->budget -= s->n_drop * m1;
      PetscCall(sb_spray_reserve(s, s->nd + 1));
      SbDroplet *d = &s->d[s->nd];
      double ct = 1 - sb_rng_uniform(&s->rng) * (1 - z->cos_max), st = sqrt(fmax(0, 1 - ct * ct));
      double ph = 2 * M_PI * sb_rng_uniform(&s->rng);
      for (int e = 0; e < 3; e++) {
        d->x[e] = z->x[e];
        d->v[e] = z->speed * (ct * z->axis[e] + st * (cos(ph) * z->e1[e] + sin(ph) * z->e2[e]));
      }
      d->m_w = (1 - x0) * m1;
      d->m_s = x0 * m1;
      d->T = s->opt.temperature;
      d->d_crust = 0;
      s->first[s->nd] = span * sb_rng_uniform(&s->rng);
      s->nd++;
      s->tot.water_sprayed += s->n_drop * d->m_w;
      s->tot.solids_sprayed += s->n_drop * d->m_s;
      s->tot.energy_sprayed += s->n_drop * sb_droplet_energy(d, &s->dp);
      s->tot.parcels_injected++;
      z->next_d = sb_spray_draw_d(s, z);
    }
  }
  PetscFunctionReturn(0);
}

static void sb_spray_remove(SbSpray s, int k) {
  s->nd--;
  if (k != s->nd) {
    s->d[k] = s->d[s->nd];
    s->first[k] = s->first[s->nd];
  }
}

static int sb_spray_gas_at(const SbGasReader *rd, const double x[3], SbDropletGas *g) {
  SbGasSample smp;
  if (!sb_gas_reader_sample(rd, x, PETSC_TRUE, &smp)) return 0;
  for (int e = 0; e < 3; e++)
    g->u[e] = smp.u[e];
  g->T = smp.T, g->y = smp.y, g->rho = smp.rho, g->mu = smp.mu, g->k = smp.k, g->cp = smp.cp;
  g->D = smp.D;
  return 1;
}

/* A droplet parcel leaves the system with everything it holds. */
static void sb_spray_lose(SbSpray s, const SbDroplet *d, int outlet) {
  double N = s->n_drop;
  if (outlet) {
    s->tot.water_lost_outlet += N * d->m_w;
    s->tot.solids_lost_outlet += N * d->m_s;
    s->tot.parcels_outlet++;
  } else {
    s->tot.water_lost_wall += N * d->m_w;
    s->tot.solids_lost_wall += N * d->m_s;
    s->tot.parcels_wall++;
  }
  s->tot.energy_lost += N * sb_droplet_energy(d, &s->dp);
}

/* The rank owning the cell of x (the DEM boxes are the gas grid's); 0 on one rank. */
static int sb_spray_owner(SbSpray s, const double x[3]) {
  return s->size > 1 ? sb_dem_mpi_owner(s->cfg.mpi, x) : 0;
}

/* n items of es bytes, item q to rank dest[q] (< 0: nowhere); *recv (PetscMalloc'd) gets
 * what arrived, ordered by source rank, then by the senders' order. Collective. */
static PetscErrorCode sb_spray_exchange(SbSpray s, const void *items, const int *dest, int n,
                                        size_t es, void **recv, int *nrecv) {
  int P = s->size, *sc, *rc, *sd, *rd, *off;
  char *send;
  PetscFunctionBegin;
  PetscCall(PetscMalloc4(P, &sc, P, &rc, P, &sd, P, &rd));
  PetscCall(PetscCalloc1(P + 1, &off));
  for (int q = 0; q < n; q++)
    if (dest[q] >= 0) off[dest[q] + 1]++;
  for (int r = 0; r < P; r++) {
    sc[r] = off[r + 1];
    off[r + 1] += off[r];
  }
  PetscCall(PetscMalloc((size_t)(off[P] > 0 ? off[P] : 1) * es, &send));
  for (int q = 0; q < n; q++)
    if (dest[q] >= 0) memcpy(send + (size_t)off[dest[q]]++ * es, (const char *)items + q * es, es);
  PetscCallMPI(MPI_Alltoall(sc, 1, MPI_INT, rc, 1, MPI_INT, s->grid->comm));
  int ns = 0, nr = 0;
  for (int r = 0; r < P; r++) {
    sd[r] = ns * (int)es, rd[r] = nr * (int)es;
    ns += sc[r], nr += rc[r];
    sc[r] *= (int)es, rc[r] *= (int)es;
  }
  PetscCall(PetscMalloc((size_t)(nr > 0 ? nr : 1) * es, recv));
  PetscCallMPI(MPI_Alltoallv(send, sc, sd, MPI_BYTE, *recv, rc, rd, MPI_BYTE, s->grid->comm));
  *nrecv = nr;
  PetscCall(PetscFree(send));
  PetscCall(PetscFree(off));
  PetscCall(PetscFree4(sc, rc, sd, rd));
  PetscFunctionReturn(0);
}

/* Droplets whose cell another rank owns go there (after the flight, before deposition);
 * arrivals outside the gas are lost as in the flight. */
typedef struct {
  SbDroplet d;
  double first;
} SbDropletEntry;

static PetscErrorCode sb_spray_migrate(SbSpray s) {
  int *dest, nout = 0, nin;
  SbDropletEntry *out, *in;
  PetscFunctionBegin;
  if (s->size == 1) PetscFunctionReturn(0);
  PetscCall(PetscMalloc1(s->nd + 1, &dest));
  PetscCall(PetscMalloc1(s->nd + 1, &out));
  int kept = 0;
  for (int k = 0; k < s->nd; k++) {
    int r = sb_spray_owner(s, s->d[k].x);
    if (r == s->rank) {
      s->d[kept] = s->d[k];
      s->first[kept++] = s->first[k];
    } else {
      dest[nout] = r;
      out[nout++] = (SbDropletEntry){s->d[k], s->first[k]};
    }
  }
  s->nd = kept;
  PetscCall(sb_spray_exchange(s, out, dest, nout, sizeof *out, (void **)&in, &nin));
  PetscCall(sb_spray_reserve(s, s->nd + nin));
  for (int q = 0; q < nin; q++) {
    PetscInt c[3];
    if (!sb_spray_fluid(s, in[q].d.x, c)) {
      sb_spray_lose(s, &in[q].d, in[q].d.x[1] >= s->grid->ny_fluid * s->grid->h);
      continue;
    }
    s->d[s->nd] = in[q].d;
    s->first[s->nd++] = in[q].first;
  }
  PetscCall(PetscFree(in));
  PetscCall(PetscFree(out));
  PetscCall(PetscFree(dest));
  PetscFunctionReturn(0);
}

/* Droplets over the step: move, exchange with the gas of their start cell, leave. */
static PetscErrorCode sb_spray_fly(SbSpray s, SbGasSource ***Q, double dt) {
  const double N = s->n_drop, r = 1.0 / (s->V * dt);
  SbGasReader rd;
  PetscFunctionBegin;
  PetscCall(sb_gas_reader_open(s->gas, &rd));
  for (int k = 0; k < s->nd;) {
    SbDroplet *d = &s->d[k];
    PetscInt c[3];
    SbDropletGas g;
    if (!sb_spray_fluid(s, d->x, c) || !sb_spray_gas_at(&rd, d->x, &g)) {
      sb_spray_lose(s, d, d->x[1] >= s->grid->ny_fluid * s->grid->h);
      sb_spray_remove(s, k);
      continue;
    }
    double step = s->first[k] >= 0 ? s->first[k] : dt;
    s->first[k] = -1;
    SbDropletExchange ex;
    SbDropletFate fate = sb_droplet_step(d, &s->dp, &g, step, &ex);
    SbGasSource *q = &Q[c[2]][c[1]][c[0]];
    q->mass += N * ex.water * r;
    q->y_ex += N * ex.water * r;
    q->h_ex += N * (ex.enthalpy - ex.heat) * r;
    s->tot.energy_to_gas += N * (ex.enthalpy - ex.heat);
    for (int e = 0; e < 3; e++)
      q->f[e] += N * (ex.water * d->v[e] - ex.impulse[e]) * r;
    s->tot.water_evap_droplets += N * ex.water;
    if (fate == SB_DROPLET_DRY) {
      s->tot.water_fines += N * d->m_w;
      s->tot.solids_fines += N * d->m_s;
      s->tot.energy_lost += N * sb_droplet_energy(d, &s->dp);
      s->tot.fines++;
      sb_spray_remove(s, k);
      continue;
    }
    if (fate == SB_DROPLET_GONE) {
      s->tot.gone++;
      sb_spray_remove(s, k);
      continue;
    }
    /* a cell of another rank: judged there after the migration */
    if (sb_spray_owner(s, d->x) == s->rank && !sb_spray_fluid(s, d->x, c)) {
      sb_spray_lose(s, d, d->x[1] >= s->grid->ny_fluid * s->grid->h);
      sb_spray_remove(s, k);
      continue;
    }
    k++;
  }
  PetscCall(sb_gas_reader_close(&rd));
  PetscCall(sb_spray_migrate(s));
  PetscFunctionReturn(0);
}

/* The gas cell of a particle: its own, or the nearest fluid neighbour when its centre
 * lies in a wall cell (staircase walls); 0 when none. */
static int sb_spray_particle_cell(SbSpray s, const double x[3], PetscInt c[3]) {
  SbGrid g = s->grid;
  PetscInt o[3];
  if (sb_grid_locate(g, x, o) && sb_grid_cell_type(g, o[0], o[1], o[2]) == SB_CELL_FLUID) {
    for (int e = 0; e < 3; e++)
      c[e] = o[e];
    return 1;
  }
  double best = INFINITY;
  for (int a = -1; a <= 1; a++)
    for (int b = -1; b <= 1; b++)
      for (int e = -1; e <= 1; e++) {
        PetscInt q[3] = {o[0] + a, o[1] + b, o[2] + e};
        if (sb_grid_cell_type(g, q[0], q[1], q[2]) != SB_CELL_FLUID) continue;
        double cc[3], r2 = 0;
        sb_grid_cell_center(g, q[0], q[1], q[2], cc);
        for (int f = 0; f < 3; f++)
          r2 += (cc[f] - x[f]) * (cc[f] - x[f]);
        if (r2 < best) {
          best = r2;
          for (int f = 0; f < 3; f++)
            c[f] = q[f];
        }
      }
  return best < INFINITY;
}

/* Film sources of every wet parcel from the state at t (implicit in y). */
static PetscErrorCode sb_spray_film_sources(SbSpray s, SbGasSource ***Q, double dt) {
  SbParticles *p = sb_dem_particles(s->dem);
  const SbSprayFilm F = sb_spray_film(s, p);
  const double dp = s->cfg.d_p, r = 1.0 / (s->V * dt);
  PetscFunctionBegin;
  s->nf = 0;
  const PetscScalar ****U;
  PetscCall(sb_gas_get_velocity(s->gas, s->ug));
  PetscCall(DMGlobalToLocal(s->dm3, s->ug, INSERT_VALUES, s->ul));
  PetscCall(DMDAVecGetArrayDOFRead(s->dm3, s->ul, (void *)&U));
  SbGasReader rd;
  PetscCall(sb_gas_reader_open(s->gas, &rd));
  for (int i = 0; i < p->n_owned; i++) {
    if (!(F.m_surface[i] > 0)) continue;
    PetscInt c[3];
    SbGasSample g;
    double xc[3];
    if (!sb_spray_particle_cell(s, &p->x[3 * i], c)) continue;
    sb_grid_cell_center(s->grid, c[0], c[1], c[2], xc);
    /* the gas at the cell centre; in the outer ghost layer (a parcel that drifted across
     * since the last migration) the cell's own state and its centred velocity.  Both
     * agree to round-off, yet the 5 s demo's statistics differ systematically between
     * the two reads (docs/validation.md, "Spray"): the serial run keeps the first. */
    if (!sb_gas_reader_sample(&rd, xc, PETSC_TRUE, &g)) {
      if (!sb_gas_cell_state(s->gas, c[0], c[1], c[2], &g)) continue;
      for (int e = 0; e < 3; e++)
        g.u[e] = U[c[2]][c[1]][c[0]][e];
    }
    double slip2 = 0;
    for (int e = 0; e < 3; e++)
      slip2 += (g.u[e] - p->v[3 * i + e]) * (g.u[e] - p->v[3 * i + e]);
    double re = sb_closure_reynolds(g.alpha, g.rho, sqrt(slip2), dp, g.mu);
    double sh = sb_closure_gunn_nu(g.alpha, re, g.mu / (g.rho * g.D));
    double phi = sb_closure_wet_fraction(F.m_surface[i] / s->cg3, s->d_wet, dp, s->liq.density);
    double A = s->cg3 * sb_closure_mass_coeff(sh, g.D, dp) * M_PI * dp * dp * phi * g.rho;
    double ys = sb_thermo_ysat_surface(p->temperature[i], g.T, g.rho);
    if (ys > 0 && A * dt * ys > F.m_surface[i]) A = F.m_surface[i] / (dt * ys);
    if (!(A > 0)) continue;
    if (s->nf == s->capf) {
      s->capf = 2 * s->capf + 256;
      PetscCall(PetscRealloc(sizeof(SbFilmStep) * s->capf, &s->film));
    }
    SbFilmStep *f = &s->film[s->nf++];
    f->i = i;
    for (int e = 0; e < 3; e++)
      f->c[e] = c[e];
    f->A = A;
    f->ys = ys;
    f->m_pred = A * (ys - g.y) * dt;
    f->hv = sb_thermo_enthalpy_h2o(p->temperature[i]);
    SbGasSource *q = &Q[c[2]][c[1]][c[0]];
    q->y_ex += A * ys / s->V;
    q->y_im += A / s->V;
    q->mass += f->m_pred * r;
    q->h_ex += f->m_pred * f->hv * r;
    s->tot.energy_to_gas += f->m_pred * f->hv;
    for (int e = 0; e < 3; e++)
      q->f[e] += f->m_pred * p->v[3 * i + e] * r;
  }
  PetscCall(sb_gas_reader_close(&rd));
  PetscCall(DMDAVecRestoreArrayDOFRead(s->dm3, s->ul, (void *)&U));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_spray_sources(SbSpray s, SbGasSource ***Q, double t, double dt) {
  PetscFunctionBegin;
  s->dt_last = dt;
  for (int k = 0; k < s->nn && s->rank == 0; k++) { /* the gas' point source: counted once */
    s->tot.energy_air += s->noz[k].air_rate * s->noz[k].air_h * dt;
    s->tot.energy_to_gas += s->noz[k].air_rate * s->noz[k].air_h * dt;
  }
  PetscCall(SB_EV_BEGIN(SB_EV_SPRAY));
  PetscCall(sb_spray_inject(s, t, dt));
  PetscCall(sb_spray_fly(s, Q, dt));
  PetscCall(SB_EV_END(SB_EV_SPRAY));
  PetscCall(SB_EV_BEGIN(SB_EV_FILMS));
  PetscCall(sb_spray_film_sources(s, Q, dt));
  PetscCall(SB_EV_END(SB_EV_FILMS));
  PetscFunctionReturn(0);
}

static PetscErrorCode sb_spray_dryout(SbSpray s, SbParticles *p, int i, double t) {
  const SbSprayFilm F = sb_spray_film(s, p);
  SbFilmState st = {
      .t_wet = F.time_wetted[i], .water = F.water_received[i], .impacts = F.impacts[i]};
  SbDryout out;
  PetscFunctionBegin;
  if (sb_track_film_update(&st, p->id[i], t, F.m_surface[i] / s->cg3, s->cfg.threshold, &out)) {
    s->tot.dryouts++;
    if (s->cfg.tracker) {
      PetscCall(SB_EV_BEGIN(SB_EV_TRACK));
      PetscCall(sb_tracker_dryout(s->cfg.tracker, &out));
      PetscCall(SB_EV_END(SB_EV_TRACK));
    }
  }
  F.time_wetted[i] = st.t_wet;
  F.water_received[i] = st.water;
  F.impacts[i] = st.impacts;
  F.wet[i] = sb_track_film_is_wet(&st);
  PetscFunctionReturn(0);
}

/* Film mass and particle energy with the new gas: exactly what the gas received. */
static PetscErrorCode sb_spray_film_update(SbSpray s, double t1) {
  SbParticles *p = sb_dem_particles(s->dem);
  const SbSprayFilm F = sb_spray_film(s, p);
  const double dt = s->dt_last, L = s->liq.latent_heat, cl = s->liq.heat_capacity;
  SbGasReader rd;
  PetscFunctionBegin;
  PetscCall(sb_gas_reader_open(s->gas, &rd));
  for (int k = 0; k < s->nf; k++) {
    const SbFilmStep *f = &s->film[k];
    int i = f->i;
    SbGasSample g;
    double xc[3];
    sb_grid_cell_center(s->grid, f->c[0], f->c[1], f->c[2], xc);
    PetscCheck(sb_gas_reader_sample(&rd, xc, PETSC_TRUE, &g) ||
                   sb_gas_cell_state(s->gas, f->c[0], f->c[1], f->c[2], &g),
               PETSC_COMM_SELF, PETSC_ERR_PLIB, "film cell lost");
    double m = f->A * (f->ys - g.y) * dt;
    double C = sb_spray_cp(s, p, i), E = C * (p->temperature[i] - SB_T_REF);
    E -= m * L + f->m_pred * f->hv;
    F.m_surface[i] -= m;
    p->temperature[i] = SB_T_REF + E / (C - m * cl);
    s->tot.water_evap_films += m;
    PetscCall(sb_spray_dryout(s, p, i, t1));
  }
  PetscCall(sb_gas_reader_close(&rd));
  s->nf = 0;
  PetscFunctionReturn(0);
}

/* Particles binned by the (ghosted, local) cell of their centre: the owned ones and the
 * halo copies (a parcel of another rank whose centre lies in a cell of this one). */
static PetscErrorCode sb_spray_bin(SbSpray s, const SbParticles *p) {
  SbGrid g = s->grid;
  const int n = p->n_owned + p->n_halo;
  PetscFunctionBegin;
  if (n > s->capl) {
    PetscCall(PetscFree(s->clist));
    s->capl = n + n / 4 + 64;
    PetscCall(PetscMalloc1(s->capl, &s->clist));
  }
  PetscCall(PetscArrayzero(s->cstart, s->ncell + 1));
  int *cell;
  PetscCall(PetscMalloc1(n + 1, &cell));
  for (int i = 0; i < n; i++) {
    PetscInt c[3];
    cell[i] = -1;
    if (!sb_grid_locate(g, &p->x[3 * i], c)) continue;
    if (c[0] < g->gxs[0] || c[1] < g->gxs[1] || c[2] < g->gxs[2] || c[0] >= g->gxs[0] + g->gxm[0] ||
        c[1] >= g->gxs[1] + g->gxm[1] || c[2] >= g->gxs[2] + g->gxm[2])
      continue;
    cell[i] = (int)sb_grid_gidx(g, c[0], c[1], c[2]);
    s->cstart[cell[i] + 1]++;
  }
  for (PetscInt q = 0; q < s->ncell; q++)
    s->cstart[q + 1] += s->cstart[q];
  int *fill;
  PetscCall(PetscMalloc1(s->ncell, &fill));
  PetscCall(PetscArraycpy(fill, s->cstart, s->ncell));
  for (int i = 0; i < n; i++)
    if (cell[i] >= 0) s->clist[fill[cell[i]]++] = i;
  PetscCall(PetscFree(fill));
  PetscCall(PetscFree(cell));
  PetscFunctionReturn(0);
}

/* (3), (4): the water, solids and energy of a deposited parcel join owned particle j; the
 * film state and the tracker's impact record. */
static PetscErrorCode sb_spray_apply_impact(SbSpray s, SbParticles *p, int j,
                                            const SbRemoteImpact *ri) {
  const SbSprayFilm F = sb_spray_film(s, p);
  PetscFunctionBegin;
  double C = sb_spray_cp(s, p, j), E = C * (p->temperature[j] - SB_T_REF);
  E += ri->energy;
  F.m_surface[j] += ri->water;
  F.m_solid[j] += ri->solids;
  p->temperature[j] = SB_T_REF + E / sb_spray_cp(s, p, j);
  SbFilmState st = {
      .t_wet = F.time_wetted[j], .water = F.water_received[j], .impacts = F.impacts[j]};
  int wetting = sb_track_film_deposit(&st, ri->t, ri->water);
  F.time_wetted[j] = st.t_wet;
  F.water_received[j] = st.water;
  F.impacts[j] = st.impacts;
  F.wet[j] = 1;
  SbImpact ev = {.t = ri->t,
                 .particle = p->id[j],
                 .x_s = ri->x_s,
                 .v = ri->v,
                 .mass = ri->mass,
                 .wetting = wetting};
  for (int e = 0; e < 3; e++)
    ev.x[e] = ri->x[e];
  if (s->cfg.tracker) {
    PetscCall(SB_EV_BEGIN(SB_EV_TRACK));
    PetscCall(sb_tracker_impact(s->cfg.tracker, &ev));
    PetscCall(SB_EV_END(SB_EV_TRACK));
  }
  s->tot.water_deposited += ri->water;
  s->tot.solids_deposited += ri->solids;
  s->tot.parcels_deposited++;
  PetscFunctionReturn(0);
}

/* Grid-based deposition at t1 (docs/model.md). */
static PetscErrorCode sb_spray_deposit(SbSpray s, double t1) {
  SbParticles *p = sb_dem_particles(s->dem);
  SbGrid g = s->grid;
  const double dt = s->dt_last, N = s->n_drop, dp = s->cfg.d_p;
  PetscFunctionBegin;
  if (!s->nd) PetscFunctionReturn(0); /* several ranks: sb_spray_deposit_remote follows */
  PetscCall(sb_spray_bin(s, p));
  for (int k = 0; k < s->nd;) {
    SbDroplet *d = &s->d[k];
    PetscInt c[3];
    if (!sb_grid_locate(g, d->x, c)) {
      k++;
      continue;
    }
    PetscInt q = sb_grid_gidx(g, c[0], c[1], c[2]);
    int a = s->cstart[q], b = s->cstart[q + 1];
    if (a == b) {
      k++;
      continue;
    }
    double dd = sb_droplet_diameter(d, &s->dp), sigma = M_PI * (dp + dd) * (dp + dd) / 4.0;
    double sum = 0;
    for (int m = a; m < b; m++) {
      int j = s->clist[m];
      double r2 = 0;
      for (int e = 0; e < 3; e++)
        r2 += (d->v[e] - p->v[3 * j + e]) * (d->v[e] - p->v[3 * j + e]);
      sum += s->cg3 * sigma * sqrt(r2);
    }
    double P = -expm1(-sum * dt / s->V);
    if (!(sb_rng_uniform(&s->rng) < P)) {
      k++;
      continue;
    }
    double pick = sb_rng_uniform(&s->rng) * sum, acc = 0, vimp = 0;
    int j = s->clist[b - 1];
    for (int m = a; m < b; m++) {
      int jj = s->clist[m];
      double r2 = 0;
      for (int e = 0; e < 3; e++)
        r2 += (d->v[e] - p->v[3 * jj + e]) * (d->v[e] - p->v[3 * jj + e]);
      acc += s->cg3 * sigma * sqrt(r2);
      if (pick < acc || m == b - 1) {
        j = jj;
        vimp = sqrt(r2);
        break;
      }
    }
    SbRemoteImpact ri = {.particle = p->id[j],
                         .t = t1,
                         .water = N * d->m_w,
                         .solids = N * d->m_s,
                         .energy = N * sb_droplet_energy(d, &s->dp),
                         .x_s = sb_droplet_solids_fraction(d),
                         .v = vimp,
                         .mass = d->m_w + d->m_s};
    for (int e = 0; e < 3; e++)
      ri.x[e] = d->x[e];
    if (j < p->n_owned)
      PetscCall(sb_spray_apply_impact(s, p, j, &ri));
    else { /* a halo copy: its owner applies it */
      if (s->nremote == s->capremote) {
        s->capremote = 2 * s->capremote + 64;
        PetscCall(PetscRealloc(sizeof(SbRemoteImpact) * s->capremote, &s->remote));
        PetscCall(PetscRealloc(sizeof(int) * s->capremote, &s->remote_rank));
      }
      s->remote_rank[s->nremote] = sb_dem_mpi_halo_rank(s->cfg.mpi, j - p->n_owned);
      s->remote[s->nremote++] = ri;
    }
    sb_spray_remove(s, k);
  }
  PetscFunctionReturn(0);
}

typedef struct {
  int64_t id;
  int i;
} SbIdIndex;

static int sb_id_cmp(const void *a, const void *b) {
  int64_t x = ((const SbIdIndex *)a)->id, y = ((const SbIdIndex *)b)->id;
  return (x > y) - (x < y);
}

/* The deposits on other ranks' parcels to their owners, applied there in the order of
 * arrival (by source rank).  Collective. */
static PetscErrorCode sb_spray_deposit_remote(SbSpray s) {
  SbParticles *p = sb_dem_particles(s->dem);
  int nin;
  SbRemoteImpact *in;
  PetscFunctionBegin;
  if (s->size == 1) PetscFunctionReturn(0);
  PetscCall(sb_spray_exchange(s, s->remote, s->remote_rank, s->nremote, sizeof *s->remote,
                              (void **)&in, &nin));
  s->nremote = 0;
  if (nin > 0) { /* owned index by id */
    SbIdIndex *map;
    PetscCall(PetscMalloc1(p->n_owned + 1, &map));
    for (int i = 0; i < p->n_owned; i++)
      map[i] = (SbIdIndex){p->id[i], i};
    qsort(map, (size_t)p->n_owned, sizeof *map, sb_id_cmp);
    for (int q = 0; q < nin; q++) {
      SbIdIndex key = {in[q].particle, 0};
      const SbIdIndex *hit = bsearch(&key, map, (size_t)p->n_owned, sizeof *map, sb_id_cmp);
      PetscCheck(hit, PETSC_COMM_SELF, PETSC_ERR_PLIB,
                 "a deposit for parcel %lld, which this rank does not own",
                 (long long)in[q].particle);
      PetscCall(sb_spray_apply_impact(s, p, hit->i, &in[q]));
    }
    PetscCall(PetscFree(map));
  }
  PetscCall(PetscFree(in));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_spray_after_step(SbSpray s, double t1) {
  PetscFunctionBegin;
  PetscCall(SB_EV_BEGIN(SB_EV_FILMS));
  PetscCall(sb_spray_film_update(s, t1));
  PetscCall(SB_EV_END(SB_EV_FILMS));
  PetscCall(SB_EV_BEGIN(SB_EV_SPRAY));
  PetscCall(sb_spray_deposit(s, t1));
  PetscCall(sb_spray_deposit_remote(s));
  PetscCall(SB_EV_END(SB_EV_SPRAY));
  PetscFunctionReturn(0);
}

/* The sums over ranks (SbSprayTotals holds doubles, then long longs). */
#define SB_TOT_ND ((int)(offsetof(SbSprayTotals, parcels_injected) / sizeof(double)))
#define SB_TOT_NL                                                                                  \
  ((int)((sizeof(SbSprayTotals) - offsetof(SbSprayTotals, parcels_injected)) / sizeof(long long)))
_Static_assert(offsetof(SbSprayTotals, parcels_injected) % sizeof(double) == 0 &&
                   (sizeof(SbSprayTotals) - offsetof(SbSprayTotals, parcels_injected)) %
                           sizeof(long long) ==
                       0,
               "SbSprayTotals: doubles first, then long longs");

PetscErrorCode sb_spray_totals(SbSpray s, SbSprayTotals *t) {
  PetscFunctionBegin;
  *t = s->tot;
  if (s->size > 1) {
    PetscCallMPI(
        MPI_Allreduce(MPI_IN_PLACE, (double *)t, SB_TOT_ND, MPI_DOUBLE, MPI_SUM, s->grid->comm));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &t->parcels_injected, SB_TOT_NL, MPI_LONG_LONG,
                               MPI_SUM, s->grid->comm));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode sb_spray_state(SbSpray s, SbSprayState *st) {
  SbParticles *p = sb_dem_particles(s->dem);
  const SbSprayFilm F = sb_spray_film(s, p);
  PetscFunctionBegin;
  *st = (SbSprayState){0};
  for (int i = 0; i < p->n_owned; i++) {
    st->water_films += F.m_surface[i];
    st->solids_particles += F.m_solid[i];
    st->energy_particles += sb_spray_cp(s, p, i) * (p->temperature[i] - SB_T_REF);
    st->wet_parcels += F.wet[i] != 0;
  }
  for (int k = 0; k < s->nd; k++) {
    st->water_droplets += s->n_drop * s->d[k].m_w;
    st->solids_droplets += s->n_drop * s->d[k].m_s;
    st->energy_droplets += s->n_drop * sb_droplet_energy(&s->d[k], &s->dp);
  }
  st->droplet_parcels = s->nd;
  long long np = p->n_owned;
  if (s->size > 1) {
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, st, 6, MPI_DOUBLE, MPI_SUM, s->grid->comm));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &st->droplet_parcels, 2, MPI_LONG_LONG, MPI_SUM,
                               s->grid->comm));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &np, 1, MPI_LONG_LONG, MPI_SUM, s->grid->comm));
  }
  st->M_s_mean = np ? st->water_films / np : 0;
  PetscFunctionReturn(0);
}

static double sb_spray_evaporated(const SbSprayTotals *t) {
  return t->water_evap_droplets + t->water_evap_films;
}

PetscErrorCode sb_spray_balance_reference(SbSpray s, double t) {
  SbSprayState st;
  PetscFunctionBegin;
  SbSprayTotals T;
  PetscCall(sb_gas_monitor(s->gas, &s->g0));
  PetscCall(sb_spray_state(s, &st));
  PetscCall(sb_spray_totals(s, &T));
  s->have_ref = 1;
  s->t0 = t;
  s->E0 = s->g0.energy + st.energy_particles + st.energy_droplets;
  s->air0 = T.energy_air;
  s->sprayed0 = T.energy_sprayed;
  s->lost0 = T.energy_lost;
  s->evap0 = sb_spray_evaporated(&T);
  PetscFunctionReturn(0);
}

static void sb_balance_close(SbBalance *b, double scale) {
  b->residual = b->in - b->held - b->evaporated - b->lost;
  b->relative_error = scale > 0 ? b->residual / scale : 0;
}

PetscErrorCode sb_spray_balances(SbSpray s, SbSprayBalances *b) {
  SbSprayState st;
  SbGasMonitor gm;
  SbSprayTotals T;
  const SbSprayTotals *t = &T;
  PetscFunctionBegin;
  PetscCall(sb_spray_totals(s, &T));
  PetscCall(sb_spray_state(s, &st));
  PetscCall(sb_gas_monitor(s->gas, &gm));
  *b = (SbSprayBalances){0};
  b->water.in = t->water_sprayed;
  b->water.held = st.water_films + st.water_droplets;
  b->water.evaporated = sb_spray_evaporated(t);
  b->water.lost = t->water_lost_wall + t->water_lost_outlet + t->water_fines;
  sb_balance_close(&b->water, b->water.in);
  b->solids.in = t->solids_sprayed;
  b->solids.held = st.solids_particles + st.solids_droplets;
  b->solids.lost = t->solids_lost_wall + t->solids_lost_outlet + t->solids_fines;
  sb_balance_close(&b->solids, b->solids.in);
  if (s->have_ref) {
    /* in: inlet gas, atomisation air, solution; out: outlet gas, lost parcels and fines,
       latent heat of what evaporated; held: the change of gas, particles and droplets */
    double ev = sb_spray_evaporated(t) - s->evap0;
    b->t0 = s->t0;
    b->energy.in = (gm.energy_in - s->g0.energy_in) + (t->energy_air - s->air0) +
                   (t->energy_sprayed - s->sprayed0);
    b->energy.held = gm.energy + st.energy_particles + st.energy_droplets - s->E0;
    b->energy.evaporated = s->liq.latent_heat * ev;
    b->energy.lost = (gm.energy_out - s->g0.energy_out) + (t->energy_lost - s->lost0);
    sb_balance_close(&b->energy,
                     fabs(b->energy.in) + fabs(b->energy.lost) + fabs(b->energy.evaporated));
    b->gas_vapour_gain = gm.vapour_source - s->g0.vapour_source;
    b->gas_vapour_error = ev != 0 ? (b->gas_vapour_gain - ev) / fabs(ev) : b->gas_vapour_gain;
  }
  PetscFunctionReturn(0);
}

static void sb_json_balance(SbJson j, const char *what, const SbBalance *b, const char *unit) {
  sb_json_begin_object(j, what);
  sb_json_string(j, "unit", unit);
  sb_json_number(j, "in", b->in);
  sb_json_number(j, "held", b->held);
  sb_json_number(j, "evaporated", b->evaporated);
  sb_json_number(j, "lost", b->lost);
  sb_json_number(j, "residual", b->residual);
  sb_json_number(j, "relative_error", b->relative_error);
  sb_json_end_object(j);
}

PetscErrorCode sb_spray_balance_json(SbSpray s, double t, char **text, size_t *len) {
  SbSprayBalances b;
  SbSprayState st;
  SbJson j;
  SbSprayTotals TT;
  const SbSprayTotals *T = &TT;
  PetscFunctionBegin;
  PetscCall(sb_spray_totals(s, &TT));
  PetscCall(sb_spray_balances(s, &b));
  PetscCall(sb_spray_state(s, &st));
  FILE *f = open_memstream(text, len);
  PetscCheck(f, PETSC_COMM_SELF, PETSC_ERR_MEM, "out of memory");
  PetscCall(sb_json_create(f, &j));
  sb_json_begin_object(j, NULL);
  sb_json_number(j, "time", t);
  sb_json_number(j, "water_sprayed", T->water_sprayed);
  sb_json_number(j, "water_in_films", st.water_films);
  sb_json_number(j, "water_in_droplets", st.water_droplets);
  sb_json_number(j, "water_evaporated", b.water.evaporated);
  sb_json_number(j, "water_evaporated_droplets", T->water_evap_droplets);
  sb_json_number(j, "water_evaporated_films", T->water_evap_films);
  sb_json_number(j, "water_lost", b.water.lost);
  sb_json_number(j, "water_deposited", T->water_deposited);
  sb_json_number(j, "water_lost_walls", T->water_lost_wall);
  sb_json_number(j, "water_lost_outlet", T->water_lost_outlet);
  sb_json_number(j, "water_in_fines", T->water_fines);
  sb_json_number(j, "relative_error", b.water.relative_error);
  sb_json_number(j, "solids_sprayed", T->solids_sprayed);
  sb_json_number(j, "solids_on_particles", st.solids_particles);
  sb_json_number(j, "solids_deposited", T->solids_deposited);
  sb_json_number(j, "solids_in_droplets", st.solids_droplets);
  sb_json_number(j, "solids_fines", T->solids_fines);
  sb_json_number(j, "solids_lost", T->solids_lost_wall + T->solids_lost_outlet);
  sb_json_number(j, "solids_relative_error", b.solids.relative_error);
  sb_json_number(j, "energy_in", b.energy.in);
  sb_json_number(j, "energy_held_change", b.energy.held);
  sb_json_number(j, "energy_latent", b.energy.evaporated);
  sb_json_number(j, "energy_out", b.energy.lost);
  sb_json_number(j, "energy_relative_error", b.energy.relative_error);
  sb_json_number(j, "energy_balance_from", b.t0);
  sb_json_number(j, "gas_vapour_gain", b.gas_vapour_gain);
  sb_json_number(j, "gas_vapour_relative_error", b.gas_vapour_error);
  sb_json_balance(j, "water", &b.water, "kg");
  sb_json_balance(j, "solids", &b.solids, "kg");
  sb_json_balance(j, "energy", &b.energy, "J");
  sb_json_begin_object(j, "parcels");
  sb_json_int(j, "injected", T->parcels_injected);
  sb_json_int(j, "deposited", T->parcels_deposited);
  sb_json_int(j, "lost_walls", T->parcels_wall);
  sb_json_int(j, "lost_outlet", T->parcels_outlet);
  sb_json_int(j, "dry_fines", T->fines);
  sb_json_int(j, "evaporated", T->gone);
  sb_json_int(j, "in_flight", st.droplet_parcels);
  sb_json_end_object(j);
  sb_json_int(j, "dryouts", T->dryouts);
  sb_json_int(j, "wet_parcels", st.wet_parcels);
  sb_json_end_object(j);
  PetscCall(sb_json_destroy(&j));
  fclose(f);
  PetscFunctionReturn(0);
}

void sb_spray_monitor_header(FILE *f) {
  fprintf(f, ",M_s_mean [kg],water_films [kg],water_droplets [kg],water_gas [kg],"
             "water_sprayed [kg],water_evap_droplets [kg],water_evap_films [kg],"
             "water_out_vapour [kg],water_lost [kg],solids_particles [kg],solids_fines [kg],"
             "droplet_parcels [-],wet_parcels [-],impacts [-],dryouts [-],"
             "water_balance_error [-],energy_balance_error [-]");
}

PetscErrorCode sb_spray_monitor_row(SbSpray s, FILE *f) {
  SbSprayState st;
  SbSprayBalances b;
  SbGasMonitor gm;
  SbSprayTotals T;
  const SbSprayTotals *t = &T;
  PetscFunctionBegin;
  PetscCall(sb_spray_totals(s, &T));
  PetscCall(sb_spray_state(s, &st));
  PetscCall(sb_spray_balances(s, &b));
  PetscCall(sb_gas_monitor(s->gas, &gm));
  if (!f) PetscFunctionReturn(0); /* several ranks: rank 0 writes */
  fprintf(f,
          ",%.8e,%.8e,%.8e,%.8e,%.8e,%.8e,%.8e,%.8e,%.8e,%.8e,%.8e,%lld,%lld,%lld,%lld,%.3e,%.3e",
          st.M_s_mean, st.water_films, st.water_droplets, gm.vapour, t->water_sprayed,
          t->water_evap_droplets, t->water_evap_films, gm.vapour_out, b.water.lost,
          st.solids_particles, t->solids_fines, st.droplet_parcels, st.wet_parcels,
          t->parcels_deposited, t->dryouts, b.water.relative_error, b.energy.relative_error);
  PetscFunctionReturn(0);
}

int sb_spray_droplets(SbSpray s, const SbDroplet **d) {
  *d = s->d;
  return s->nd;
}

long long sb_spray_open_films(SbSpray s) {
  SbParticles *p = sb_dem_particles(s->dem);
  const SbSprayFilm F = sb_spray_film(s, p);
  long long n = 0;
  for (int i = 0; i < p->n_owned; i++)
    n += F.wet[i] != 0;
  return n;
}

PetscErrorCode sb_spray_record_open_films(SbSpray s, SbTracker tr) {
  PetscFunctionBegin;
  SbParticles *p = sb_dem_particles(s->dem);
  const SbSprayFilm F = sb_spray_film(s, p);
  for (int i = 0; i < p->n_owned; i++) {
    if (!F.wet[i]) continue;
    SbOpenFilm f = {.particle = p->id[i],
                    .t_wet = F.time_wetted[i],
                    .water = F.water_received[i],
                    .impacts = F.impacts[i]};
    PetscCall(sb_tracker_open_film(tr, &f));
  }
  PetscFunctionReturn(0);
}

/* ---- checkpoints (sb_spray_checkpoint.h) ---- */

PetscErrorCode sb_spray_checkpoint_write(SbSpray s, SbCheckpoint ck) {
  double noz[2 * SB_MAX_NOZZLES], ref[11];
  PetscFunctionBegin;
  PetscCheck(s->nf == 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONGSTATE,
             "spray checkpoint with a film exchange pending");
  for (int k = 0; k < s->nn; k++)
    noz[2 * k] = s->noz[k].budget, noz[2 * k + 1] = s->noz[k].next_d;
  ref[0] = s->have_ref, ref[1] = s->t0, ref[2] = s->E0, ref[3] = s->air0, ref[4] = s->sprayed0;
  ref[5] = s->lost0, ref[6] = s->evap0, ref[7] = s->g0.energy_in, ref[8] = s->g0.energy_out;
  ref[9] = s->g0.vapour_source, ref[10] = s->dt_last;
  PetscCall(sb_checkpoint_write_long(ck, "spray/n", s->nd));
  PetscCall(sb_checkpoint_write_doubles(ck, "spray/droplets",
                                        (size_t)s->nd * sizeof(SbDroplet) / sizeof(double),
                                        (const double *)s->d));
  PetscCall(sb_checkpoint_write_doubles(ck, "spray/first", (size_t)s->nd, s->first));
  PetscCall(sb_checkpoint_write_doubles(ck, "spray/nozzles", 2 * (size_t)s->nn, noz));
  PetscCall(sb_checkpoint_write_bytes(ck, "spray/rng", sizeof s->rng, &s->rng));
  PetscCall(sb_checkpoint_write_bytes(ck, "spray/totals", sizeof s->tot, &s->tot));
  PetscCall(sb_checkpoint_write_doubles(ck, "spray/reference", 11, ref));
  PetscFunctionReturn(0);
}

PetscErrorCode sb_spray_checkpoint_read(SbSpray s, SbCheckpoint ck) {
  double noz[2 * SB_MAX_NOZZLES], ref[11];
  long long n;
  PetscFunctionBegin;
  PetscCall(sb_checkpoint_read_long(ck, "spray/n", &n));
  PetscCall(sb_spray_reserve(s, (int)n));
  s->nd = (int)n;
  PetscCall(sb_checkpoint_read_doubles(
      ck, "spray/droplets", (size_t)n * sizeof(SbDroplet) / sizeof(double), (double *)s->d));
  PetscCall(sb_checkpoint_read_doubles(ck, "spray/first", (size_t)n, s->first));
  PetscCall(sb_checkpoint_read_doubles(ck, "spray/nozzles", 2 * (size_t)s->nn, noz));
  for (int k = 0; k < s->nn; k++)
    s->noz[k].budget = noz[2 * k], s->noz[k].next_d = noz[2 * k + 1];
  PetscCall(sb_checkpoint_read_bytes(ck, "spray/rng", sizeof s->rng, &s->rng));
  PetscCall(sb_checkpoint_read_bytes(ck, "spray/totals", sizeof s->tot, &s->tot));
  PetscCall(sb_checkpoint_read_doubles(ck, "spray/reference", 11, ref));
  s->have_ref = ref[0] != 0, s->t0 = ref[1], s->E0 = ref[2], s->air0 = ref[3];
  s->sprayed0 = ref[4], s->lost0 = ref[5], s->evap0 = ref[6], s->g0.energy_in = ref[7];
  s->g0.energy_out = ref[8], s->g0.vapour_source = ref[9], s->dt_last = ref[10];
  s->nf = 0;
  PetscFunctionReturn(0);
}

/* A checkpoint of another rank count (sb_spray_checkpoint.h): the droplets in flight of
 * every writer whose cell this rank owns, the totals of all writers on rank 0 (they are
 * sums over ranks), the nozzles' budgets summed (only the rank owning the injection cell
 * sprays; the next diameter from the writer that held the largest budget), the writer's
 * random stream of the same rank (a rank beyond the writers keeps its own stream, 7 +
 * rank, which no writer drew from). */
PetscErrorCode sb_spray_checkpoint_read_parts(SbSpray s, SbCheckpoint ck0) {
  double noz[2 * SB_MAX_NOZZLES], budget[SB_MAX_NOZZLES] = {0}, best[SB_MAX_NOZZLES];
  double ref[11];
  SbSprayTotals sum, t;
  PetscFunctionBegin;
  const int nparts = sb_checkpoint_ranks(ck0);
  memset(&sum, 0, sizeof sum);
  for (int k = 0; k < s->nn; k++)
    best[k] = -1;
  s->nd = 0;
  for (int w = 0; w < nparts; w++) {
    SbCheckpoint ck = ck0;
    long long n;
    if (w > 0) PetscCall(sb_checkpoint_open_part(ck0, w, &ck));
    PetscCall(sb_checkpoint_read_long(ck, "spray/n", &n));
    SB_USER_CHECK(n >= 0 && n < 1000000000LL, "checkpoint %s: %lld droplet parcels",
                  sb_checkpoint_path(ck), n);
    SbDroplet *d;
    double *first;
    PetscCall(PetscMalloc2(n ? n : 1, &d, n ? n : 1, &first));
    PetscErrorCode ierr = sb_checkpoint_read_doubles(
        ck, "spray/droplets", (size_t)n * sizeof(SbDroplet) / sizeof(double), (double *)d);
    if (!ierr) ierr = sb_checkpoint_read_doubles(ck, "spray/first", (size_t)n, first);
    for (long long q = 0; !ierr && q < n; q++) {
      if (sb_spray_owner(s, d[q].x) != s->rank) continue;
      ierr = sb_spray_reserve(s, s->nd + 1);
      if (ierr) break;
      s->d[s->nd] = d[q];
      s->first[s->nd] = first[q];
      s->nd++;
    }
    PetscCall(PetscFree2(d, first));
    if (!ierr) ierr = sb_checkpoint_read_doubles(ck, "spray/nozzles", 2 * (size_t)s->nn, noz);
    for (int k = 0; !ierr && k < s->nn; k++) {
      budget[k] += noz[2 * k];
      if (noz[2 * k] > best[k]) best[k] = noz[2 * k], s->noz[k].next_d = noz[2 * k + 1];
    }
    if (!ierr) ierr = sb_checkpoint_read_bytes(ck, "spray/totals", sizeof t, &t);
    if (!ierr) {
      double *a = (double *)&sum;
      const double *b = (const double *)&t;
      for (int k = 0; k < SB_TOT_ND; k++)
        a[k] += b[k];
      long long *c = &sum.parcels_injected;
      const long long *e = &t.parcels_injected;
      for (int k = 0; k < SB_TOT_NL; k++)
        c[k] += e[k];
    }
    if (!ierr && w == s->rank)
      ierr = sb_checkpoint_read_bytes(ck, "spray/rng", sizeof s->rng, &s->rng);
    if (w > 0) PetscCall(sb_checkpoint_close(&ck));
    PetscCall(ierr);
  }
  for (int k = 0; k < s->nn; k++)
    s->noz[k].budget = s->noz[k].mine ? budget[k] : 0;
  if (s->rank == 0)
    s->tot = sum;
  else
    memset(&s->tot, 0, sizeof s->tot);
  PetscCall(sb_checkpoint_read_doubles(ck0, "spray/reference", 11, ref));
  s->have_ref = ref[0] != 0, s->t0 = ref[1], s->E0 = ref[2], s->air0 = ref[3];
  s->sprayed0 = ref[4], s->lost0 = ref[5], s->evap0 = ref[6], s->g0.energy_in = ref[7];
  s->g0.energy_out = ref[8], s->g0.vapour_source = ref[9], s->dt_last = ref[10];
  s->nf = 0;
  PetscFunctionReturn(0);
}
