/* Declarations of the subcommands and their usage texts. */
#pragma once
#include "couple/sb_setup.h"
#include <petscsys.h>

PetscErrorCode sb_cmd_check(int argc, char **argv);
#define SB_CHECK_USAGE                                                                             \
  "usage: spraybed check CASE [--set KEY=VALUE]... [--explain] [--json]\n\n"                       \
  "Parse and validate CASE, then print derived figures (parcels, velocities, u_mf,\n"              \
  "time-step limits, grid) and warnings.  --explain lists every case-file key with its\n"          \
  "type, SI unit, default, range and help (no CASE needed).\n"

PetscErrorCode sb_cmd_estimate(int argc, char **argv);
#define SB_ESTIMATE_USAGE                                                                          \
  "usage: spraybed estimate CASE [--set KEY=VALUE]... [--json]\n\n"                                \
  "Engineering estimates of a case (SI units in --json):\n"                                        \
  "  n_parcels            bed mass / parcel mass\n"                                                \
  "  u_superficial        inlet mass flow / (inlet density x distributor area), m/s\n"             \
  "  u_mf, u_terminal     Wen-Yu minimum fluidisation and single-particle terminal velocity\n"     \
  "  dt_rayleigh          Rayleigh time step of a parcel, s\n"                                     \
  "  delta_T_evaporation  shortcut (29) of the paper with the case's inlet flow and c_p, K\n"

PetscErrorCode sb_cmd_props(int argc, char **argv);
#define SB_PROPS_USAGE                                                                             \
  "usage: spraybed props --T VALUE [--y VALUE] [--p VALUE] [--json]\n\n"                           \
  "Properties of the gas (N2 + water vapour, ideal gas) at one state.  Values with units\n"        \
  "or SI: --T temperature (\"85 degC\", 358.15), --y vapour mass fraction (default 0),\n"          \
  "--p pressure (default 101325 Pa).  JSON keys (SI): T, p, y, rho, mu, k, cp, D_vap,\n"           \
  "p_sat (Antoine (21) at T), y_sat (at T_s = T), pr, sc.\n"

PetscErrorCode sb_cmd_closure(int argc, char **argv);
#define SB_CLOSURE_USAGE                                                                           \
  "usage: spraybed closure NAME [--key value ...] [--json]\n\n"                                    \
  "Evaluate one closure by hand (values with units or SI; inputs echoed in --json):\n"             \
  "  beetstra|gidaspow|difelice|kochhill|schiller-naumann\n"                                       \
  "      --eps EPS_G --slip U_G-U_P --d D_ORIGINAL --rho RHO_G --mu MU_G [--cg DELTA_CG]\n"        \
  "      drag without the pressure-gradient part (CFDEMcoupling-PFM forms), keys re\n"             \
  "      (eps rho |slip| d/mu), beta (N s/m, parcel of cg^3 particles), force (N)\n"               \
  "  gunn     --eps EPS_G --re RE --pr PR          Nusselt number (5), key nu\n"                   \
  "  wetting  --ms M_S --dd D_DROP --dp D_P --rho-l RHO_L\n"                                       \
  "      keys n_impacts (10) and phi_wet (9)\n"

PetscErrorCode sb_cmd_roughness(int argc, char **argv);
#define SB_ROUGHNESS_USAGE                                                                         \
  "usage: spraybed roughness FILE... [--lowpass 8um] [--highpass 80um] [--form plane]\n"           \
  "         [--ends discard|keep] [--xy-unit U] [--z-unit U] [--dx L] [--dy L]\n"                  \
  "         [--id ID | --id-from stem|prefix|dir] [--json | --csv [--median]]\n\n"                 \
  "Roughness of measured line profiles (CSV with columns x,z), height maps (CSV grid\n"            \
  "without header, spacing from '# dx = 0.5 um' or --dx) and X3P files (ISO 25178-72):\n"          \
  "least-squares form removal (--form none|mean|plane|line|poly2|sphere|circle|cylinder),\n"       \
  "the ISO 16610-21/-61 Gaussian low-pass lambda_s (--lowpass, default 8 um) and high-pass\n"      \
  "lambda_c (--highpass, default 80 um; 'none' switches a filter off), half a cut-off\n"           \
  "discarded at each end (--ends keep evaluates everything).  Units of x and z: --xy-unit\n"       \
  "and --z-unit, or the file's '# xy_unit = um', '# z_unit = um' (default m); X3P files are\n"     \
  "in metres.  Profiles give Ra Rq Rsk Rku Rz Rt, maps Sa Sq Ssk Sku Sz, in metres in\n"           \
  "--json and --csv; one row per file and the median per id.  The id: --id, else '# id =\n"        \
  "...' in the file, else from the path (--id-from stem: file name without extension,\n"           \
  "prefix: stem before its last '_', dir: parent directory).  --csv prints\n"                      \
  "id,file,<parameters> rows (--median: id,n,<medians>) to join a fit table.\n"                    \
  "See docs/roughness.md.\n"

PetscErrorCode sb_cmd_scaleup(int argc, char **argv);
#define SB_SCALEUP_USAGE                                                                           \
  "usage: spraybed scaleup LAB_CASE --to PILOT_GEOMETRY --nozzles SET [--nozzles SET]...\n"        \
  "                        -o DIR [--factor F] [--set KEY=VALUE]... [--force]\n\n"                 \
  "Write one pilot-scale case per nozzle set (paper 2.8): gas.flow_rate, spray.rate and\n"         \
  "bed.mass are multiplied by F = pilot / lab distributor area (or --factor F), so that\n"         \
  "gas velocity, net spray rate per area and bed mass per area stay constant; temperatures\n"      \
  "and nozzle settings are kept; the net spray is split evenly over the active nozzles.\n"         \
  "PILOT_GEOMETRY holds `apparatus` and `spray.nozzles` (cases/gf25/geometry.cfg).\n"              \
  "SET: nozzle numbers counting from 1, e.g. 1 or 1,4 or 1,2,3,4.  Each case gets a header\n"      \
  "comment that states what was scaled and by how much.\n"

PetscErrorCode sb_cmd_fit(int argc, char **argv);
#define SB_FIT_USAGE                                                                               \
  "usage: spraybed fit TABLE.csv [--target Sa] [--id id] [--features a,b,...] [options]\n"         \
  "       spraybed fit --runs DIR... --measured FILE.csv [--target Sa] [options]\n\n"              \
  "Linear mapping from tracked-quantity statistics to a measured product property (paper\n"        \
  "2.3, 3.3).  One row per measurement; rows sharing an id are replicates of one operating\n"      \
  "point (same features) and are fitted through their median.  Features are standardised\n"        \
  "to mean 0 and population SD 1.  --runs reads <DIR>/stats.csv (id: its column 'id' or\n"         \
  "the directory name; features: its mu0_*, mu1_*, mu2_* columns) and joins --measured.\n"         \
  "  --method ols|lasso   OLS through QR with t-test p-values (default), or Lasso\n"               \
  "  --eliminate [P]      backward elimination while the largest p-value exceeds P\n"              \
  "                       (default 0.05); the intercept is a candidate\n"                          \
  "  --no-intercept       no intercept (in raw units)\n"                                           \
  "  --folds K            Lasso: K-fold CV, contiguous folds in row order (default 5)\n"           \
  "  --shuffle SEED       Lasso: shuffle rows (splitmix64 SEED) before making the folds\n"         \
  "  --select min|1se     Lasso: lambda of minimum CV error (default) or 1-SE lambda\n"            \
  "  --lambda L           Lasso at one lambda, no cross-validation\n"                              \
  "  --refit              OLS on the features the Lasso selected (then --eliminate)\n"             \
  "  --bootstrap N        Lasso: N pairs resamples of the whole fit (lambda chosen again;\n"       \
  "                       default 1000, 0: none): their covariance is predict's model part\n"      \
  "  --bootstrap-seed S   Lasso: the bootstrap's splitmix64 seed (default 1)\n"                    \
  "  --target-unit U      unit of the target, recorded in the model (e.g. um)\n"                   \
  "  -o, --output FILE    write the model file (JSON, docs/mapping.md)\n"                          \
  "  --json               print the model object on stdout (keys: method, intercept,\n"            \
  "                       coefficients, std_coefficients, p_values, lambda, cv_error,\n"           \
  "                       residual (33), residual_irreducible (34), n, selected, range)\n"

PetscErrorCode sb_cmd_predict(int argc, char **argv);
#define SB_PREDICT_USAGE                                                                           \
  "usage: spraybed predict MODEL (RUNDIR... | --table CSV [--id id]) [--level 0.95]\n"             \
  "                        [--half-width H] [--json]\n\n"                                          \
  "Predict the product property of MODEL (from 'spraybed fit', or models/paper-eq32.json)\n"       \
  "for runs (<RUNDIR>/stats.csv, one row; written first from the run's tracks when\n"              \
  "absent) or for the rows of a CSV table holding the model's feature columns.  Every\n"           \
  "feature outside the model's calibrated range is named in a warning (paper 2.5; exit\n"          \
  "status still 0).  The interval's parts, shown separately and combined: the model's (OLS\n"      \
  "fit and residual), the run's sampling (from its track files, through the model), the\n"         \
  "seeds' spread (runs of one case, pooled); published models: the run's part alone.\n"            \
  "--half-width H: how much longer each run's windows must be for a sampling half-width H\n"       \
  "(the factor and the window's length in s now and needed).\n"                                    \
  "JSON keys: model, target, target_unit, range_known, level, predictions[] {id, source,\n"        \
  "value, interval {lower, upper, dof} | null, parts {model, run, seeds}, features,\n"             \
  "out_of_range[]}.  See docs/mapping.md.\n"

PetscErrorCode sb_cmd_stats(int argc, char **argv);
#define SB_STATS_USAGE                                                                             \
  "usage: spraybed stats DIR... [--window t0:t1] [--percentiles 10,50,90] [--hist N]\n"            \
  "                      [--events] [--no-se] [--json|--csv]\n\n"                                  \
  "Statistics of the tracked quantities t_evap (s), x_s_imp (-) and v_imp (m/s) of runs:\n"        \
  "N, mu0 (mean), mu1 (population variance), mu2 (third central moment), all 1/N as the\n"         \
  "paper's (22)-(24), and the standardised skewness mu2/mu1^1.5; per moment its standard\n"        \
  "error and effective sample size (blocking of the event series in time); the films\n"            \
  "still wet at the end, the censored fraction and Kaplan-Meier's restricted mean and\n"           \
  "median of t_evap with them right-censored (docs/tracking.md).  Events are those in each\n"      \
  "quantity's window recorded by the run (track.t_evap_window, track.impact_window: the\n"         \
  "last seconds of the run), else all of them.\n"                                                  \
  "  --window t0:t1       simulated time for every quantity, units allowed (\"50 s:1 min\");\n"    \
  "                       an empty side is open (\"50:\")\n"                                       \
  "  --percentiles P,...  percentiles (0..100), linear between order statistics\n"                 \
  "  --hist N             histogram of N equal bins from the minimum to the maximum\n"             \
  "  --hist fixed         the run's own fixed-bin histograms of its windows (no event read)\n"     \
  "  --events             compute from the events even where the run's summaries would do\n"       \
  "  --no-se              no standard errors or censoring (the summaries do then)\n"               \
  "  --csv                id,n_<q>,mu0_<q>,mu1_<q>,mu2_<q>[,p<P>_<q>] per run: a fit table\n"      \
  "  --json               {id, files, complete, impacts, dryouts, t_evap: {unit, window, n,\n"     \
  "                       mu0, mu1, mu2, skewness, min, max, source, percentiles, histogram\n"     \
  "                       {edges, counts}}, x_s_imp: {...}, v_imp: {...}}; several runs:\n"        \
  "                       {\"runs\": [...]}.  See docs/tracking.md.\n"

PetscErrorCode sb_cmd_export(int argc, char **argv);
#define SB_EXPORT_USAGE                                                                            \
  "usage: spraybed export DIR [--csv] [--events impacts|dryouts|open_films] [--particle ID]\n"     \
  "                           [-o FILE]\n\n"                                                       \
  "A run's raw tracked events as CSV (SI units), file by file in rank order:\n"                    \
  "  impacts (default): t,particle,x_s,v,mass,x,y,z,wetting\n"                                     \
  "  dryouts:           particle,t_wet,t_dry,t_evap,water,impacts\n"                               \
  "  open_films:        particle,t_wet,water,impacts (films still wet at the run's end)\n"         \
  "  --particle ID      one particle's wetting and drying in time order:\n"                        \
  "                     "                                                                          \
  "t,event(wetting|impact|dryout),x_s,v,mass,x,y,z,t_wet,t_evap,water,impacts\n"                   \
  "  -o FILE            write to FILE instead of standard output\n"

PetscErrorCode sb_cmd_campaign(int argc, char **argv);
#define SB_CAMPAIGN_USAGE                                                                          \
  "usage: spraybed campaign PLAN.csv BASE_CASE -o DIR [--jobs N] [--np N] [--set KEY=VALUE]...\n"  \
  "                         [--walltime HH:MM:SS] [--dry-run] [--program PATH] [--mpiexec "        \
  "CMD]\n"                                                                                         \
  "                         [--until-se X --model MODEL.json --max-time T]\n\n"                    \
  "One 'spraybed run' per row of PLAN (a CSV like Table 2, cases/gf3/plan.csv): column 'id'\n"     \
  "names the run DIR/run-<id>, every other column is a case key whose values (with units)\n"       \
  "are applied to BASE_CASE like --set, after the command line's --set.  Every row's full\n"       \
  "case is validated before anything runs.  Resumable: rows whose run.json says\n"                 \
  "\"finished\" are skipped; interrupted ones with a checkpoint continue from it ('run\n"          \
  "--restart'); failed ones, or ones stopped before their first checkpoint, run again\n"           \
  "(--force).  DIR/stats.csv joins the finished runs' stats.csv, one\n"                            \
  "row per plan row with the plan's id (the input of 'fit'); DIR/logs/run-<id>.log holds\n"        \
  "each run's output.  SIGINT/SIGTERM stop the runs and keep the table consistent.\n"              \
  "  --jobs N       N runs at a time (default 1)\n"                                                \
  "  --np N         each run under 'mpirun -np N' ($MPIEXEC or --mpiexec CMD)\n"                   \
  "  --walltime T   the campaign's wall-clock limit HH:MM:SS: each run gets what is left\n"        \
  "                 (run --walltime: it stops with a checkpoint before it); no run starts\n"       \
  "                 in the last minute, the next campaign continues them\n"                        \
  "  --dry-run      validate and print what would run\n"                                           \
  "  --program P    the program to launch instead of this spraybed (for tests, wrappers)\n"        \
  "  --until-se X   extend each finished run from its checkpoint ('run --restart' with a\n"        \
  "                 later time.end) until the run's sampling SE of MODEL's prediction is\n"        \
  "                 below X (the model's unit), to at most --max-time T (e.g. '20 s');\n"          \
  "                 prints the time and the SE after each run; track windows must be 0\n"          \
  "                 (the whole run) or >= T.  See docs/mapping.md.\n"                              \
  "See docs/workflow.md.\n"

PetscErrorCode sb_cmd_report(int argc, char **argv);
#define SB_REPORT_USAGE                                                                            \
  "usage: spraybed report [DIR...] [--fit MODEL --table CSV]... -o OUT [--bins N] [--id id]\n"     \
  "                       [--window t0:t1] [--model MODEL]\n\n"                                    \
  "Figures (SVG and PNG, PLplot) and OUT/index.html of run directories and fits:\n"                \
  "  temperature, surface-water  means over time from monitors.csv (paper Fig. 8, 12)\n"           \
  "  dist-t_evap, dist-x_s_imp, dist-v_imp  densities of the tracked quantities, one line\n"       \
  "                      per run, --bins N equal bins (default 40) (Fig. 15-17)\n"                 \
  "  moments             mu0, mu1, mu2 (22)-(24) of each quantity, a bar per run (Fig. 15)\n"      \
  "  profiles            time-averaged surface water and temperature along x, from\n"              \
  "                      particles_*.h5 snapshots (Fig. 13)\n"                                     \
  "  gas-midplane        time-averaged gas T and vapour fraction of the cell layer at z = 0\n"     \
  "                      from gas_*.h5 snapshots (Fig. 10)\n"                                      \
  "  parity-K            MODEL's prediction against the measured target of CSV's rows (the\n"      \
  "                      model's feature columns, its target and an id column --id) (Fig.\n"       \
  "                      18, 19), error bars: the model's 95 % interval at each id\n"              \
  "  t_evap-survival     Kaplan-Meier (open films censored) beside the dry-outs' own\n"            \
  "  interval-RUN        with --model MODEL: the half-widths of the 95 % interval's parts\n"       \
  "                      (model, sampling, seeds, combined) of each run, as predict gives\n"       \
  "Each plain figure's points are in OUT/FIGURE.csv (panel,series,x,y,ylo,yhi).\n"                 \
  "--window t0:t1 (simulated time, units allowed) restricts the tracked events and the\n"          \
  "snapshots (default: the windows each run recorded, every snapshot after t = 0).\n"              \
  "Every figure a run cannot give is listed under 'Missing figures' with the reason;\n"            \
  "OUT/figures.json lists figures, their series and what is missing.  See docs/report.md.\n"

PetscErrorCode sb_cmd_run(int argc, char **argv);
/* A user error when the case is physically impossible (no parcel fits, fewer than 3 gas
 * cells across, temperatures outside the property correlations, an inlet below its dew
 * point); a warning when the estimate says the spray cannot dry (check and run). */
PetscErrorCode sb_cli_case_physical(const char *path, const SbSetup *s);
/* A wall-clock limit HH:MM:SS (or D-HH:MM:SS, MM:SS) in seconds (run and campaign
 * --walltime). */
PetscErrorCode sb_cmd_parse_walltime(const char *v, double *sec);
#define SB_RUN_USAGE                                                                               \
  "usage: spraybed run CASE [-o DIR] [--set KEY=VALUE]... [--force] [--walltime HH:MM:SS]\n"       \
  "       spraybed run --restart DIR [--set time.KEY=...]... [--walltime HH:MM:SS]\n\n"            \
  "Simulate CASE into the run directory DIR (default run-<name>; an existing non-empty\n"          \
  "directory is refused unless --force and its run.json was written by spraybed; a\n"              \
  "directory another run writes is locked).  With gas.enabled = false\n"                           \
  "the DEM runs alone: the bed is inserted, then settles (or starts agitated with\n"               \
  "dem.agitation) until time.end.  DIR gets run.json, case.cfg, resolved.cfg, monitors.csv\n"      \
  "(time, kinetic energy, contacts, maximum overlap, bed height) every\n"                          \
  "time.monitor_interval and particle snapshots particles_<k>.h5 with particles.xmf for\n"         \
  "ParaView every time.snapshot_interval (always the final state).  With gas.enabled =\n"          \
  "true (the default) the bed is fluidised by the gas (CFD-DEM, docs/coupling.md): monitors\n"     \
  "are the bed pressure drop, bed height, particle and outlet temperatures and the energy\n"       \
  "balance; gas snapshots gas_<k>.h5 + gas.xmf (pressure_rel_outlet, temperature,\n"               \
  "vapour_mass_fraction, density, void_fraction, velocity, cell_type; docs/snapshots.md)\n"        \
  "come with the particle ones; timings.json splits the time per step into DEM, coupling\n"        \
  "and gas, and into the phases of the PETSc log events (phases_per_step_s).\n"                    \
  "Under mpirun -np N the run decomposes the domain (docs/parallel.md, docs/cluster.md).\n\n"      \
  "Checkpoints checkpoint_<step>.h5 (the complete state; on N ranks one file per rank,\n"          \
  "checkpoint_<step>.rank<r>.h5, rank 0's written last) are written every\n"                       \
  "time.checkpoint_interval simulated and time.checkpoint_wall wall seconds, at the end and\n"     \
  "on SIGINT/SIGTERM/SIGUSR1 or before the --walltime limit (time.walltime; then the run\n"        \
  "stops: run.json says \"interrupted\", exit status 2); the newest time.checkpoint_keep\n"        \
  "stay.  --restart DIR continues DIR's run from its latest checkpoint with DIR/restart.cfg\n"     \
  "on as many ranks as wrote it (only time.* keys may change: --set time.end extends it):\n"       \
  "the result is bit for bit the uninterrupted run's.  Guards stop a run with a one-line\n"        \
  "error naming the step and the particle or cell: non-finite particles or gas, overlaps\n"        \
  "above time.max_overlap of the diameter, a gas Courant number above time.max_cfl.  See\n"        \
  "docs/checkpoint.md.\n"
