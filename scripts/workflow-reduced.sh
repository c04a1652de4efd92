#!/usr/bin/env bash
# The paper's workflow on the reduced-cost cases (docs/workflow.md, "Reduced-cost
# variants"), end to end and timed: the GF3 calibration campaign (9 rows, 2 at a time),
# the mapping, the GF25 nozzle campaign (1, 2, 4 nozzles), the predictions and the
# reports (Fig. 8, 12, 13, 15-17, 19 and Fig. 10).
#
# The paper publishes no per-run roughness, so unless SA=FILE gives measured Sa
# (`id,Sa` rows, ids run-<plan id> as the run directories), a stand-in is written: the
# paper's (32) evaluated on each calibration run's own statistics, times a fixed factor
# 1 + 0.05 sin(k) per row (so that the fit has residuals).  It exercises and times the
# pipeline; it is not a calibration.
# SETS='KEY=VALUE;KEY=VALUE' applies --set to every run (e.g. SETS='time.end=1 s' for a
# quick check of the pipeline).
#   scripts/workflow-reduced.sh [BUILD_DIR] [OUT_DIR]      (OUT_DIR must not exist, or RESUME=1)
set -eu
src=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$src/build}
out=${2:-workflow-reduced}
S="$build/spraybed"
[ -x "$S" ] || { echo "workflow-reduced: build spraybed first" >&2; exit 2; }
# RESUME=1 goes on in an existing OUT_DIR (the campaigns skip their finished runs)
[ -e "$out" ] && [ "${RESUME:-0}" != 1 ] && { echo "workflow-reduced: $out exists; give another OUT_DIR (or RESUME=1)" >&2; exit 2; }
mkdir -p "$out"
export OMPI_ALLOW_RUN_AS_ROOT=${OMPI_ALLOW_RUN_AS_ROOT:-1} OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=${OMPI_ALLOW_RUN_AS_ROOT_CONFIRM:-1}
t_all=$(date +%s)
step() { # NAME COMMAND...: run, time, log
  local name=$1 t0; shift
  t0=$(date +%s)
  echo "== $name: $*" | tee -a "$out/timing.txt"
  "$@"
  echo "   $name: $(($(date +%s) - t0)) s" | tee -a "$out/timing.txt"
}
r3="$src/cases/gf3/reduced" r25="$src/cases/gf25/reduced"
sets=()
IFS=';' read -r -a kv <<<"${SETS:-}"
for a in "${kv[@]}"; do [ -n "$a" ] && sets+=(--set "$a"); done
step "GF3 campaign" "$S" campaign "$r3/plan.csv" "$r3/gf3-reduced.cfg" -o "$out/red-gf3" --jobs 2 "${sets[@]}"
if [ -n "${SA:-}" ]; then
  cp "$SA" "$out/sa.csv"
else
  "$S" predict "$src/models/paper-eq32.json" --table "$out/red-gf3/stats.csv" --json >"$out/sa-standin.json"
  python3 - "$out/sa-standin.json" "$out/sa.csv" <<'PY'
import json, math, sys
p = json.load(open(sys.argv[1]))["predictions"]
with open(sys.argv[2], "w") as f:
    f.write("id,Sa\n")
    for k, r in enumerate(p):
        f.write(f"run-{r['id']},{r['value'] * (1 + 0.05 * math.sin(k + 1)):.6g}\n")
PY
fi
step "fit" "$S" fit --runs "$out"/red-gf3/run-* --measured "$out/sa.csv" --target Sa --no-intercept \
  --features mu0_t_evap,mu0_x_s_imp,mu1_x_s_imp,mu2_x_s_imp,mu2_v_imp \
  --eliminate 0.15 -o "$out/red.json"
step "GF25 campaign" "$S" campaign "$r25/plan.csv" "$r25/gf25-reduced-120gmin-n1.cfg" -o "$out/red-gf25" --jobs 2 "${sets[@]}"
step "predict" "$S" predict "$out/red.json" "$out"/red-gf25/run-*
step "report" "$S" report "$out/red-gf3/run-4" "$out"/red-gf25/run-* -o "$out/red-report"
step "report Fig. 10" "$S" report "$out"/red-gf25/run-* -o "$out/red-fig10" --window 4:8
echo "workflow-reduced: $(($(date +%s) - t_all)) s in all on $(nproc) cores" | tee -a "$out/timing.txt"
