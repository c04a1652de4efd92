#!/usr/bin/env bash
# Coupled-step timings (run on purpose, not a test): the demo bed (6,209 parcels of
# delta_CG = 4, 3,560 gas cells of 7.8 mm, the GF3 gas velocity) for T simulated seconds
# (default 0.1 s), wall time per coupled step split into DEM, coupling and gas
# (timings.json), then extrapolated by counts to the GF3 lab case (Table 2, ID 4) and the
# GF25 pilot case at delta_CG = 4: DEM and coupling scale with parcels, gas with cells
# (PFMG-preconditioned CG: about linear), hours for the paper's 60 s.  The machine and its
# load go into the output: numbers from a shared machine are upper bounds.
# With FULL_T=S (e.g. 0.01) the GF3 case (cases/validation/couple_gf3.cfg) and the GF25
# 4-nozzle case without spray are then run themselves for S simulated seconds on NP ranks
# (default 1; mpirun): their measured split per step (the first steps after insertion,
# the bed settling: not a bubbling steady state) and the hours for 60 s at that rate.
#   bench/couple/run.sh [BUILD_DIR] [T]
set -eu
src=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$src/build}
T=${2:-0.1}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
/usr/bin/time -f "%U %S %e" -o "$out/cpu" "$build/spraybed" run "$src/cases/validation/couple_demo_heat.cfg" \
  -o "$out/r" --set "time.end=$T s" --set 'time.monitor_interval=0.05 s' 2>/dev/null
gf3=$("$build/bench_couple" cells "$src/cases/gf3/gf3-ref.cfg")
gf25=$("$build/bench_couple" cells "$src/cases/gf25/gf25-120gmin-n4.cfg")
python3 - "$out/r/timings.json" "$out/cpu" "$gf3" "$gf25" <<'PY'
import json, os, sys
t = json.load(open(sys.argv[1]))
u, s_, e = (float(v) for v in open(sys.argv[2]).read().split())
f = min(1.0, (u + s_) / e)  # CPU share the run got: scales wall-clock splits to CPU time
ps = {k: v * f for k, v in t["per_step_s"].items()}
print("machine: %s, %d cores, load %.1f; the run got %.0f %% of a core: per-step times below are"
      " its wall-clock split scaled by that share" % (os.uname().nodename, os.cpu_count(), os.getloadavg()[0], 100 * f))
print("demo: %d parcels, %d cells, %d steps: %.2f ms per coupled step = DEM %.2f + coupling %.2f + gas %.2f"
      % (t["parcels"], t["gas_cells"], t["steps"], 1e3 * sum(ps.values()), 1e3 * ps["dem"], 1e3 * ps["coupling"], 1e3 * ps["gas"]))
for js in sys.argv[3:]:
    c = json.loads(js)
    fp, fc = c["parcels"] / t["parcels"], c["gas_cells"] / t["gas_cells"]
    dem, cpl, gas = ps["dem"] * fp, ps["coupling"] * fp, ps["gas"] * fc
    step = dem + cpl + gas
    print("%s: %d parcels, %d cells: %.3f s per step (DEM %.3f, coupling %.3f, gas %.3f); 60 s = 120000 steps: %.0f h"
          % (os.path.basename(c["case"]), c["parcels"], c["gas_cells"], step, dem, cpl, gas, step * 120000 / 3600))
PY

[ -n "${FULL_T:-}" ] || exit 0
np=${NP:-1}
launch=()
[ "$np" -gt 1 ] && launch=(mpirun -np "$np")
for c in validation/couple_gf3.cfg gf25/gf25-120gmin-n4.cfg; do
  name=$(basename "$c" .cfg)
  "${launch[@]}" "$build/spraybed" run "$src/cases/$c" -o "$out/$name" --set "time.end=$FULL_T s" \
    --set 'spray.rate=0 g/min' --set 'time.snapshot_interval=0 s' \
    --set "time.monitor_interval=$FULL_T s" >"$out/$name.log" 2>&1 </dev/null ||
    { echo "bench/couple/run.sh: the $name run failed:" >&2; tail -3 "$out/$name.log" >&2; exit 1; }
  python3 - "$out/$name/timings.json" "$name" "$np" <<'PY'
import json, os, sys
t, name, np_ = json.load(open(sys.argv[1])), sys.argv[2], int(sys.argv[3])
ps = t["per_step_s"]
step = sum(ps.values())
print("%s measured on %d rank(s), load %.1f: %d parcels, %d cells, %d steps in %.1f s of wall time"
      " (set-up included): %.3f s per step (DEM %.3f, coupling %.3f, gas %.3f); 60 s: %.1f h"
      % (name, np_, os.getloadavg()[0], t["parcels"], t["gas_cells"], t["steps"], t["wall_s"], step,
         ps["dem"], ps["coupling"], ps["gas"], step * 120000 / 3600))
PY
done
