/* The table of subcommands.  Each lives in its own cmd_<name>.c. */
#include "cli/sb_cli.h"
#include "cli/sb_commands.h"

const SbCommand sb_commands[] = {
    {"check", "validate a case file and print derived figures", SB_CHECK_USAGE, sb_cmd_check},
    {"run", "simulate a case into a run directory (CFD-DEM with the spray, or DEM only)",
     SB_RUN_USAGE, sb_cmd_run},
    {"estimate", "engineering estimates: u_mf, u_t, Rayleigh step, evaporative dT",
     SB_ESTIMATE_USAGE, sb_cmd_estimate},
    {"scaleup",
     "lab case -> pilot cases for nozzle sets (constant velocity, spray and bed per area)",
     SB_SCALEUP_USAGE, sb_cmd_scaleup},
    {"props", "gas properties (N2 + H2O) at a temperature, pressure and humidity", SB_PROPS_USAGE,
     sb_cmd_props},
    {"closure", "evaluate one closure: drag laws, Gunn (5), wetting (9)-(10)", SB_CLOSURE_USAGE,
     sb_cmd_closure},
    {"roughness", "Ra, Sa and friends of measured profiles and height maps (ISO filters)",
     SB_ROUGHNESS_USAGE, sb_cmd_roughness},
    {"fit", "fit the product-property mapping: OLS with elimination, Lasso with k-fold CV",
     SB_FIT_USAGE, sb_cmd_fit},
    {"predict", "predict a product property from a model and run statistics, range-checked",
     SB_PREDICT_USAGE, sb_cmd_predict},
    {"stats", "tracked-quantity statistics of runs: moments (22)-(24), percentiles, histograms",
     SB_STATS_USAGE, sb_cmd_stats},
    {"export", "a run's raw impact and dry-out events as CSV", SB_EXPORT_USAGE, sb_cmd_export},
    {"campaign", "one run per row of a calibration plan, N at a time, resumable; joined stats",
     SB_CAMPAIGN_USAGE, sb_cmd_campaign},
    {"report", "figures (SVG, PNG) and an HTML index of runs, distributions, moments, parity",
     SB_REPORT_USAGE, sb_cmd_report},
};
const int sb_ncommands = (int)(sizeof sb_commands / sizeof sb_commands[0]);
