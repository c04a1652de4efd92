/* The spray: nozzles, droplet parcels in flight, deposition on particles and the surface
 * liquid films (DESIGN 3 "Spray", "Surface liquid"; docs/model.md "Spray").
 *
 * Nozzles.  Each active nozzle sprays spray.rate / n_active of solution (x_s,0 solute)
 * from its injection point (the tip, moved along the axis to the first gas cell) into a
 * cone of half-angle theta (directions uniform in solid angle) at injection_speed; its
 * atomisation air enters the gas there as a point source of that speed.  Droplet
 * diameters are drawn from the number distribution of the Rosin-Rammler mass
 * distribution Q3 (median d50, spread n) truncated to [Q3^-1(0.005), Q3^-1(0.995)], so
 * the sprayed MASS follows Q3; a parcel is N_droplet droplets of one diameter.  Parcels
 * leave when the nozzle's mass budget (rate x time) covers their mass, each at a uniformly
 * random instant of the step.
 * Flight: sb_droplet_step() with the gas of the droplet's cell at the start of the step;
 * what it exchanged goes to that cell explicitly (mass and vapour S_m = S_y,ex, enthalpy
 * h_v - heat, momentum -impulse).  A parcel whose new position lies outside the gas (a
 * wall, the distributor, a nozzle shaft) is lost to the walls, above the outlet plane it
 * leaves with the gas; both are counted with their water, solids and energy.  A dry fine
 * (x_s >= x_dry) is removed and counted; so is a droplet whose pure water is gone.
 * Deposition (grid based): a parcel in cell c with particles j (centres in c) deposits
 * during the step with probability P = 1 - exp(-sum_j n_j sigma_j |u_d - u_j| dt / V_c),
 * n_j = cg^3 original particles of diameter d_p, sigma_j = pi (d_p + d_d)^2/4; the parcel
 * hit is drawn in proportion to its term; v_imp = |u_d - u_j|.  On deposition the
 * particle's M_s += N m_w, M_solid += N m_s, its energy takes the droplets' (3), and
 * the impact goes to the tracker.
 * Films.  Per original particle M_i = M_s / cg^3 evaporates by (8) with Gunn's Sh (Sc
 * for Pr) at the particle's Re and alpha_g, phi_wet of (9)-(10) with the median droplet
 * diameter, y* at the particle temperature; the parcel's rate is cg^3 times that:
 * A (y* - y) with A = cg^3 beta pi d_p^2 phi_wet rho_g, limited to A <= M_s/(dt y*) so a
 * film never evaporates more than it holds.  The gas sees it implicitly in the parcel's
 * cell, S_y,ex = A y* / V, S_y,im = A / V, with S_m and the vapour enthalpy from y^n; after
 * the gas step the film loses exactly what the gas gained, A (y* - y^{n+1}) dt, and the
 * particle the latent heat L of it plus the vapour's enthalpy h_v(T_p) given to the gas.
 * A film dries (tracker dry-out) when M_i falls below the dry threshold.
 * Particle energy: E_p = (m_p c_p + M_solid c_s + M_s c_l)(T_p - T_ref), the same heat
 * capacity the coupling uses for the gas-particle heat.
 * Order within a CFD step: sb_spray_sources() inside the coupling's source hook (after
 * the DEM sub-steps, before the gas step), sb_spray_after_step() after the coupling step
 * (film mass and energy with the new gas, dry-outs, then deposition at the new time).
 * Several ranks (with the DEM decomposed by the gas grid, dem/sb_dem_mpi.h): a droplet
 * parcel lives on the rank owning its cell and migrates after its flight; a nozzle sprays
 * from the rank owning its injection cell; each rank draws from its own random stream
 * (rank 0's is the serial run's), so runs on different rank counts are different samples
 * of the same process.  Deposition sees the owned parcels and the halo copies in the
 * droplet's cell; a deposit on a halo copy is sent to the parcel's owner and applied (and
 * recorded by the owner's tracker) there, once.  Films use the cell-centred gas state of
 * the particle's cell, which may be a ghost cell (sources to ghosts go to their owners).
 * Totals, state, balances and monitors are sums over the ranks.
 */
#pragma once
#include "dem/sb_dem.h"
#include "dem/sb_dem_mpi.h"
#include "gas/sb_gas.h"
#include "spray/sb_droplet.h"
#include "spray/sb_spray_options.h"
#include "track/sb_tracker.h"

typedef struct SbSpray_ *SbSpray;

typedef struct {
  const SbSprayOptions *spray;
  const SbLiquid *liquid;
  double d_p;        /* m, original particle diameter */
  double cg;         /* coarse-graining factor */
  double cp_p;       /* J/(kg K), particle */
  double gravity[3]; /* m/s2 */
  double threshold;  /* kg per ORIGINAL particle: a film below it is dry */
  uint64_t seed;
  SbTracker tracker; /* may be NULL; on several ranks each rank's own */
  SbDemMpi mpi;      /* the DEM's decomposition (the gas grid's); NULL on one rank */
} SbSprayConfig;

/* Cumulative amounts since the start (kg, J, counts). */
typedef struct {
  double water_sprayed, solids_sprayed, energy_sprayed;
  double water_evap_droplets, water_evap_films;
  double water_lost_wall, water_lost_outlet, water_fines;
  double solids_lost_wall, solids_lost_outlet, solids_fines, solids_deposited;
  double water_deposited;
  double energy_lost;   /* J carried away by lost droplets and fines */
  double energy_air;    /* J of atomisation air enthalpy into the gas */
  double energy_to_gas; /* J the gas received from air, droplets and films (its sources) */
  long long parcels_injected, parcels_deposited, parcels_wall, parcels_outlet, fines, gone;
  long long dryouts;
} SbSprayTotals;

/* The current contents (kg, J). */
typedef struct {
  double water_films, water_droplets, solids_particles, solids_droplets;
  double energy_particles, energy_droplets;
  long long droplet_parcels, wet_parcels;
  double M_s_mean; /* kg, mean surface water per parcel */
} SbSprayState;

/* One balance: in = held + out parts; relative_error = residual / in. */
typedef struct {
  double in, held, evaporated, lost, residual, relative_error;
} SbBalance;

typedef struct {
  SbBalance water, solids, energy;
  double gas_vapour_gain;  /* kg the gas gained as vapour from the spray, from its monitor */
  double gas_vapour_error; /* relative difference to what the spray evaporated */
  double t0;               /* s, start of the energy balance */
} SbSprayBalances;

PetscErrorCode sb_spray_create(SbGas gas, SbDem dem, const SbSprayConfig *cfg, SbSpray *s);
PetscErrorCode sb_spray_destroy(SbSpray *s);
/* Inject, move and evaporate droplets over [t, t + dt]; film sources from the state at t. */
PetscErrorCode sb_spray_sources(SbSpray s, SbGasSource ***Q, double t, double dt);
/* After the gas step to t1: film evaporation and energy, dry-outs, deposition. */
PetscErrorCode sb_spray_after_step(SbSpray s, double t1);
/* Start the energy balance here (the coupling's reference: after the first step). */
PetscErrorCode sb_spray_balance_reference(SbSpray s, double t);
/* Sums over the ranks (collective). */
PetscErrorCode sb_spray_totals(SbSpray s, SbSprayTotals *t);
PetscErrorCode sb_spray_state(SbSpray s, SbSprayState *st);
/* Collective: the three balances (the energy balance includes the gas). */
PetscErrorCode sb_spray_balances(SbSpray s, SbSprayBalances *b);
/* The text of balance.json at time t (malloc'ed; the caller writes it atomically and
 * frees it): the keys of docs/model.md "Balances".  Collective: sums over the ranks. */
PetscErrorCode sb_spray_balance_json(SbSpray s, double t, char **text, size_t *len);
/* This rank's parcels whose film is wet now (censored lifetimes at the end of a run, for
 * this rank's tracker). */
long long sb_spray_open_films(SbSpray s);
/* Hands each of this rank's wet parcels to the tracker as a film open at the end of the
 * run (sb_tracker_open_film: id, time wetted, water and deposits received so far). */
PetscErrorCode sb_spray_record_open_films(SbSpray s, SbTracker tr);
/* Monitor columns (appended to the coupling's row; each starts with a comma). */
void sb_spray_monitor_header(FILE *f);
/* Collective; f NULL: the values are computed (every rank must) but not written. */
PetscErrorCode sb_spray_monitor_row(SbSpray s, FILE *f);
/* This rank's droplets in flight (for tests and snapshots). */
int sb_spray_droplets(SbSpray s, const SbDroplet **d);
/* The spray's per-parcel fields in the particle store (dem/sb_particles.h): the film
 * (m_surface, m_solid: snapshots and checkpoints) and its tracking state (time_wetted,
 * wet, water_received, impacts: checkpoints).  sb_spray_create registers them; a run
 * builds its bed with them too (sb_run_dem_build), so that a run without a spray writes
 * the same snapshots and checkpoints with dry parcels (zero water and solids). */
PetscErrorCode sb_spray_fields_register(SbParticles *p);
/* Heat capacity of a parcel (J/K): m c_p + M_solid c_s + M_s c_l, of its mass, deposited
 * solids and surface water (the fields "m_solid" and "m_surface" the spray registers). */
double sb_spray_heat_capacity(double mass, double m_solid, double m_surface, double cp_p,
                              double c_s, double c_l);
