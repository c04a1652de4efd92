/* The gas phase: volume-averaged low-Mach flow of N2 + water vapour (DESIGN 3, the
 * paper's (11)-(20)) on the staggered grid of grid/sb_grid.h.
 *
 * Unknowns: face velocities u (interstitial), the dynamic pressure p (relative to the
 * thermodynamic pressure p0), temperature T, vapour mass fraction y; m = alpha_g rho_g is
 * the gas mass per cell volume, phi = m_f u the superficial mass flux through a face.
 *   continuity (16)-(17)  d m/dt + div phi = S_m
 *   momentum    m Du/Dt = -alpha grad p + div(alpha mu_eff grad u) + m g + f - K u - S_m u
 *               (f, K from the particle side: the drag F = K (u_p - u) is split as
 *               f = K u_p + other explicit forces, -K u implicit; Laplacian form of the
 *               viscous stress, the transpose part is neglected)
 *   vapour (11) d(m y)/dt + div(phi y) = div(alpha (rho D + mu_t/Sc_t) grad y)
 *                                        + S_y,ex - S_y,im y      (18)-(20)
 *   energy      d(m h)/dt + div(phi h) = div(alpha (k + cp mu_t/Pr_t) grad T)
 *                                        + S_h,ex - S_h,im T
 *   inert       y_N2 = 1 - y (13);  rho = p0 M(y)/(R T) (ideal gas, constant p0)
 * with h = sb_thermo_enthalpy(T, y) the sensible mixture enthalpy; pressure work,
 * viscous heating and the enthalpy carried by vapour diffusion are neglected (low Mach).
 * Time step n -> n+1 (all explicit terms from step n):
 *   1. momentum predictor u* with first-order upwind convection, explicit viscosity,
 *      implicit K and S_m: a_f = m_f/dt + K_f + S_m,f; cell fields K and f reach the
 *      faces as alpha_f^2 mean(K/alpha^2) (a packed layer then has exactly Ergun's
 *      pressure drop over its thickness);
 *   2. projection: u = u* - (alpha_f/a_f) grad p with div phi = S_m - (alpha^{n+1}
 *      rho_EOS(T^n, y^n) - m^n)/dt, an SPD system solved by KSP (prefix "gas_",
 *      default CG + BoomerAMG, -gas_pc_type pfmg HYPRE's PFMG); since the correction uses the full
 * diagonal a_f, u solves the semi-implicit momentum equation exactly (no splitting error);
 *   3. m^{n+1} = m^n + dt (S_m - div phi): mass is conserved to round-off whatever the
 *      solver tolerance, and m tracks alpha rho_EOS with one step of lag;
 *   4. y then T: conservative, first-order upwind, explicit diffusion, implicit sinks.
 *      The energy equation is solved per cell for T (Newton).  With an outflow Courant
 *      number <= 1 the update of y is a convex combination of the old values and of
 *      S_y,ex/S_y,im = y*: y never exceeds y* (the point of (18)-(20)).
 * Boundaries: inlet faces at y = 0 carry a uniform mass flux phi_in (mass flow / discrete
 * inlet area) at the inlet T and y (no diffusion through the inlet), or, with a porous-plate
 * distributor (distributor_dp > 0), phi_in (1 + (pbar - p_c)/dp_d) with the step's new
 * pressure p_c of the cell above and pbar its mean over the inlet (implicit, in the
 * pressure equation; backflow clipped); walls no-slip,
 * adiabatic, impermeable; the outlet at the top is p = 0 with zero-gradient u, T, y
 * (backflow takes the values of the cell below).
 * Stability and bounds: explicit convection and diffusion need an outflow Courant number
 * (mass leaving a cell in one step over the mass it holds) <= 1 and dt nu/h^2 < 1/6
 * (checked every step, warned once); beyond, T and y can leave their bounds.
 * Nothing here knows particles or nozzles: the particle side fills alpha and the source
 * fields; nozzle air enters through point sources.  Units SI.
 */
#pragma once
#include "gas/sb_gas_options.h"
#include "grid/sb_grid.h"
#include "io/sb_checkpoint.h"

typedef struct SbGas_ *SbGas;

typedef struct {
  double pressure;   /* p0, Pa */
  double gravity[3]; /* m/s2 */
  double mass_flow;  /* kg/s through the distributor */
  double inlet_T, inlet_y;
  double initial_T, initial_y;
  double alpha_min; /* alpha_g is clipped below at this value */
  PetscBool smagorinsky;
  double cs;             /* Smagorinsky constant */
  double sc_t, pr_t;     /* turbulent Schmidt and Prandtl numbers */
  double ksp_rtol;       /* pressure solve; 0: the default 1e-9 */
  double distributor_dp; /* Pa: plate pressure drop at the mean inlet flux; 0: uniform */
} SbGasConfig;

/* Config from the case's gas options, gravity m/s2 along -y (the case's dem.gravity: one
 * gravity for particles and gas), Sc_t = Pr_t = 0.7. */
void sb_gas_config_from_options(const SbGasOptions *o, double gravity, SbGasConfig *c);

/* Per-cell source fields, all per unit cell volume (the coupling deposits these). */
typedef struct {
  PetscScalar mass; /* S_m, kg/(m3 s) (16)-(17) */
  PetscScalar y_ex; /* S_y,ex, kg/(m3 s) (20) */
  PetscScalar y_im; /* S_y,im >= 0, kg/(m3 s): the sink is -y_im y (19) */
  PetscScalar h_ex; /* W/m3 */
  PetscScalar h_im; /* >= 0, W/(m3 K): the sink is -h_im T */
  PetscScalar K;    /* >= 0, kg/(m3 s): implicit momentum exchange -K u */
  PetscScalar f[3]; /* N/m3: explicit momentum source (drag part K u_p, ...) */
} SbGasSource;

/* A point or patch source of gas (nozzle atomisation air): mass, momentum
 * mass_rate*velocity and enthalpy mass_rate*h(T, y) enter the cell holding x, or, with
 * radius > 0, are spread evenly over the gas cells whose centres lie within radius of x
 * (the cell holding x when no centre does: a radius below the cell size)
 * (a jet of 4 kg/h through one 7.8 mm cell moves at 17 m/s: CFL > 1 at 5e-4 s). */
typedef struct {
  double x[3];
  double radius;      /* m; 0: the one cell holding x */
  double mass_rate;   /* kg/s */
  double velocity[3]; /* m/s */
  double T, y;
} SbGasPointSource;

/* What the particle side reads at a point (cell values, face-interpolated velocity). */
typedef struct {
  double u[3]; /* trilinear from the staggered faces */
  double p, grad_p[3];
  double T, y, rho, alpha, mu, k, cp, D;
} SbGasSample;

/* Running totals, all cumulative from the start (kg, J) except the stored amounts. */
typedef struct {
  double time;
  double mass_in, mass_out, mass_source, mass;
  double vapour_in, vapour_out, vapour_source, vapour;
  double energy_in, energy_out, energy_source, energy; /* sensible enthalpy */
  double T_out, y_out;             /* outlet mass-flux-weighted means over the last step */
  double dp;                       /* area-mean p of the bottom row minus the outlet (0), Pa */
  double cfl, diffusion_number;    /* outflow Courant number, dt nu/h^2 of the last step */
  PetscInt ksp_its;                /* of the last pressure solve */
  double wall_step, wall_pressure; /* cumulative wall seconds in sb_gas_step and in the
                                      pressure assembly + solve (this rank) */
} SbGasMonitor;

/* Cell-centred fields for output (global vectors on grid->da, or dof 3 for U). */
typedef enum {
  SB_GAS_FIELD_P,
  SB_GAS_FIELD_T,
  SB_GAS_FIELD_Y,
  SB_GAS_FIELD_RHO,
  SB_GAS_FIELD_ALPHA,
  SB_GAS_FIELD_UX,
  SB_GAS_FIELD_UY,
  SB_GAS_FIELD_UZ,
  SB_GAS_FIELD_FLAG,
  SB_GAS_NFIELDS
} SbGasField;

PetscErrorCode sb_gas_create(SbGrid grid, const SbGasConfig *cfg, SbGas *g);
PetscErrorCode sb_gas_destroy(SbGas *g);
/* Advance by dt with the current alpha, sources and point sources. */
PetscErrorCode sb_gas_step(SbGas g, double dt);
/* Change the inlet (mass flow, T, y) from the next step on. */
PetscErrorCode sb_gas_set_inlet(SbGas g, double mass_flow, double T, double y);

/* alpha_g: a global vector on grid->da; write owned cells before sb_gas_step (default 1). */
Vec sb_gas_alpha(SbGas g);
/* Sources: zero them, get a ghosted array indexed [k][j][i] (global indices, owned and
 * ghost cells; contributions to ghost cells are added to their owners), restore. */
PetscErrorCode sb_gas_sources_zero(SbGas g);
PetscErrorCode sb_gas_sources_get(SbGas g, SbGasSource ****s);
PetscErrorCode sb_gas_sources_restore(SbGas g, SbGasSource ****s);
/* Point sources: add (collective, same call on every rank), then update by id. */
PetscErrorCode sb_gas_point_source_add(SbGas g, const SbGasPointSource *s, PetscInt *id);
PetscErrorCode sb_gas_point_source_set(SbGas g, PetscInt id, const SbGasPointSource *s);

/* Sample the gas at x; returns 1 when x lies in a cell owned by this rank (or its
 * ghost layer with `ghost_ok`), 0 otherwise (s untouched). */
int sb_gas_sample(SbGas g, const double x[3], PetscBool ghost_ok, SbGasSample *s);
/* Many samples between two changes of the gas state (the particle side's loops): the
 * local arrays are held from open to close instead of per call.  A reader's sample has
 * sb_gas_sample's values and return, without p and grad_p (set to 0).  No gas step, ghost
 * update or other access to the gas may come between open and close. */
typedef struct {
  SbGas gas;
  const PetscScalar *cells, *faces;
} SbGasReader;
PetscErrorCode sb_gas_reader_open(SbGas g, SbGasReader *r);
int sb_gas_reader_sample(const SbGasReader *r, const double x[3], PetscBool ghost_ok,
                         SbGasSample *s);
PetscErrorCode sb_gas_reader_close(SbGasReader *r);
/* The cell-centred values of cell (i,j,k) of this rank's ghosted range (T, y, rho, alpha,
 * mu, k, cp, D, p; u and grad_p are set to 0: the faces of a ghost cell's far side are not
 * local); returns 0 outside the range.  For the particle side near a rank boundary. */
int sb_gas_cell_state(SbGas g, PetscInt i, PetscInt j, PetscInt k, SbGasSample *s);
SbGrid sb_gas_grid(SbGas g);

/* Monitors (collective). */
PetscErrorCode sb_gas_monitor(SbGas g, SbGasMonitor *m);
/* Fill a global vector on grid->da with a cell-centred field (collective). */
PetscErrorCode sb_gas_get_field(SbGas g, SbGasField f, Vec out);
const char *sb_gas_field_name(SbGasField f);
/* Cell-centred velocity (mean of the two faces per component) into a global vector of a
 * dof-3 DMDA made by sb_grid_create_dm(grid, 3, ...). */
PetscErrorCode sb_gas_get_velocity(SbGas g, Vec out);
/* The pressure gradient of sb_gas_sample at the owned cells' centres (0 in solid cells)
 * into three global vectors on grid->da, in one sweep (collective). */
PetscErrorCode sb_gas_get_pressure_gradient(SbGas g, Vec grad[3]);
/* The adjoint of the momentum predictor's face weighting of the sources K and f: per gas
 * cell c and direction d (dof 3, global vectors of a DMDA made by sb_grid_create_dm(grid,
 * 3, ...)), over the two faces of c along d that carry a momentum equation (interior
 * faces and the outlet; not walls or the inlet),
 *   s_cd = sum_f w_cf (a_f/alpha_c)^2,   u_cd = sum_f w_cf (a_f/alpha_c)^2 u_f,
 * with a_f = w_l alpha_l + w_h alpha_h and w_cf the cell's weight in the face means
 * (1/2; the outlet face takes all of its low cell over its half-cell volume: 1/2), alpha
 * the void fraction now in sb_gas_alpha() as the next step will clip it, u_f the current
 * face velocities.  A step with sources K_c, f_c then takes from the gas
 *   sum_faces V (K_f u_f - f_f) = sum_c V (K_c u_cd - f_cd s_cd)
 * (u_f of the step's end), so that a particle side that deposits K, f with kernel weights
 * and feels beta (sum_c w u_cd - v sum_c w s_cd) receives what the gas loses (with the
 * one-step lag of the semi-implicit exchange).  s_cd = 1, u_cd = the cell-centred mean
 * where alpha is uniform between interior faces. */
PetscErrorCode sb_gas_get_exchange_view(SbGas g, Vec s, Vec u);
/* The momentum the sources K, f took from the gas in the last step, N per direction: the
 * face sum of V_f (K_f u_f - f_f) with the step's face exchange terms and end velocities
 * (V_f = h^3, half of it at the outlet; collective). */
PetscErrorCode sb_gas_exchange_force(SbGas g, double F[3]);
/* Time averages of P, T, Y, RHO, ALPHA, UX, UY, UZ: start (reset) a window; every
 * later step adds its end state with weight dt (the exact time integral of the step-wise
 * constant solution); get the mean so far into out.  The running sums are in the
 * checkpoint, so that a restarted run continues the window exactly. */
PetscErrorCode sb_gas_average_start(SbGas g);
PetscErrorCode sb_gas_get_average(SbGas g, SbGasField f, Vec out);
double sb_gas_average_time(SbGas g);
PetscBool sb_gas_averaging(SbGas g);
/* SB_GAS_AVG_EXTRA cell fields from outside the gas averaged in the same window and kept
 * in the same sums (and checkpoint): the coupling's particle moments (couple/sb_average.h).
 * After each step of the window, add x (a global vector of a DMDA made by
 * sb_grid_create_dm(grid, SB_GAS_AVG_EXTRA, ...)) with that step's dt (nothing outside a
 * window); get the mean of component `comp` so far into a global vector on grid->da. */
#define SB_GAS_AVG_EXTRA 4
PetscErrorCode sb_gas_average_add_extra(SbGas g, Vec x);
PetscErrorCode sb_gas_get_average_extra(SbGas g, PetscInt comp, Vec out);

/* Checkpoints (gas/sb_gas_checkpoint.c, io/sb_checkpoint.h): the whole state under
 * "gas/"; read into a gas created from the same case and grid (the sizes are checked).
 * Serial for now. */
PetscErrorCode sb_gas_checkpoint_write(SbGas g, SbCheckpoint ck);
PetscErrorCode sb_gas_checkpoint_read(SbGas g, SbCheckpoint ck);
/* The same from a checkpoint written on another rank count (ck0: its rank-0 file, the
 * parts opened from it): each rank reads the cells of its ghosted box from the writers
 * that owned them (their boxes are stored: gas/box), the running totals of the monitor
 * go to rank 0, the preconditioner is set up afresh at the next solve. */
PetscErrorCode sb_gas_checkpoint_read_parts(SbGas g, SbCheckpoint ck0);
/* A monitor as SB_GAS_MONITOR_N doubles and back (checkpoints of the coupling's totals). */
#define SB_GAS_MONITOR_N 21
void sb_gas_monitor_pack(const SbGasMonitor *m, double v[SB_GAS_MONITOR_N]);
void sb_gas_monitor_unpack(const double v[SB_GAS_MONITOR_N], SbGasMonitor *m);
/* Guard: the first owned fluid cell (in k, j, i order) with a non-finite T, y, gas mass
 * or pressure. */
typedef struct {
  int bad;
  PetscInt cell[3];
  const char *field;
} SbGasBadCell;
PetscErrorCode sb_gas_check_finite(SbGas g, SbGasBadCell *bad);
/* The outflow Courant number of the last step (this rank; cheap, for the guards). */
double sb_gas_last_cfl(SbGas g);
