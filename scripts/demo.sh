#!/usr/bin/env bash
# make demo: the bundled demo case end to end.
#   1. check the case (derived figures, warnings);
#   2. run it: a small spray granulator, 5 s simulated (CFD-DEM with droplets and films),
#      which prints its water, solids and energy balances at the end (balance.json);
#   3. the run's last monitor row, the statistics of its tracked quantities (with their
#      standard errors and the censoring of t_evap), the surface roughness Sa the paper's
#      model (32) predicts from them with the interval of the run's own sampling, and a
#      report;
#   4. the engineering estimates of the shipped GF3/GF25 cases.
set -euo pipefail
SPRAYBED=${1:-build/spraybed}
cd "$(dirname "$0")/.."
RUN=runs/demo
echo "== spraybed check cases/demo/demo.cfg"
"$SPRAYBED" check cases/demo/demo.cfg
echo "== spraybed run cases/demo/demo.cfg -o $RUN --force"
"$SPRAYBED" run cases/demo/demo.cfg -o "$RUN" --force
echo "== last row of $RUN/monitors.csv"
python3 - "$RUN/monitors.csv" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
for name, value in zip(rows[0], rows[-1]):
    print(f"  {name:28s} {value}")
PY
echo "== spraybed stats $RUN"
"$SPRAYBED" stats "$RUN"
echo "== spraybed predict models/paper-eq32.json $RUN"
"$SPRAYBED" predict models/paper-eq32.json "$RUN"
"$SPRAYBED" predict models/paper-eq32.json "$RUN" --json 2>/dev/null >"$RUN/predict.json"
"$SPRAYBED" stats "$RUN" --json >"$RUN/stats.json"
python3 - "$RUN/predict.json" "$RUN/stats.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))["predictions"][0]
c = json.load(open(sys.argv[2]))["censoring"]
run = p["parts"]["run"]
if run and p["interval"]:
    print("  Sa (eq. 32) = %.3f um, 95 %% interval of the run's own sampling [%.3f, %.3f] um "
          "(+-%.3f; the published model has no covariance of its own)"
          % (p["value"], p["interval"]["lower"], p["interval"]["upper"], run["half_width"]))
else:
    print("  Sa (eq. 32) = %.3f um; the run's sampling is not known" % p["value"])
print("  t_evap: %s of %s films wetted in the window still wet at its end (censored fraction "
      "%.3f), %s films wet at the end of the run; Kaplan-Meier restricted mean %.4g s, median %s"
      % (c["films"] - c["dried"], c["films"], c["censored_fraction"], c["open_films"],
         c["km_restricted_mean"],
         "%.4g s" % c["km_median"] if c["km_median"] is not None else "not reached"))
PY
echo "== spraybed report $RUN -o $RUN/report"
"$SPRAYBED" report "$RUN" -o "$RUN/report"
for c in cases/gf3/gf3-ref.cfg cases/gf25/gf25-120gmin-n4.cfg; do
  echo "== spraybed estimate $c"
  "$SPRAYBED" estimate "$c" 2>/dev/null
done
echo "== demo done: $RUN (open $RUN/report/index.html)"
