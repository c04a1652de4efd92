#!/usr/bin/env bash
# Spray validation behind `make validate` (about 10 minutes on one core); docs/validation.md
# ("Spray") records the results.
#   cases/validation/spray_steady.cfg: the demo granulator for 12 s from a bed at 74 degC.
#   Over the last 4 s: the drop of the outlet gas temperature below the inlet against the
#   shortcut (29) of `spraybed estimate` (issue: within 15 %; (29) ignores the atomisation
#   air, the heating of the solution and the solids), the mean particle temperature (the
#   paper's steady GF25 value: 74 degC), the evaporation rate against the water spray
#   rate; water and solids balances below 1e-9 and the energy balance below 1e-4.
# Output: $OUT (default BUILD/validate-spray): the run, summary.txt.
#   scripts/validate-spray.sh [BUILD_DIR]
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$src/build}
[ "${build#/}" = "$build" ] && build=$src/$build
out=${OUT:-$build/validate-spray}
mkdir -p "$out"
[ -x "$build/spraybed" ] || { echo "validate-spray: build spraybed first" >&2; exit 2; }
case=$src/cases/validation/spray_steady.cfg
if [ "${SB_VALIDATE_REUSE:-0}" != 1 ] || [ ! -s "$out/run/balance.json" ]; then
  "$build/spraybed" run "$case" -o "$out/run" --force
fi
dT=$("$build/spraybed" estimate "$case" --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["delta_T_evaporation"])')
python3 - "$out/run" "$dT" <<'PY' | tee "$out/summary.txt"
import csv, json, sys
run, dT29 = sys.argv[1], float(sys.argv[2])
rows = list(csv.reader(open(run + "/monitors.csv")))
h = rows[0]
col = lambda name: h.index(name)
data = [[float(v) for v in r] for r in rows[1:]]
t_end = data[-1][0]
last = [r for r in data if r[0] >= t_end - 4.0 - 1e-9]
mean = lambda c: sum(r[c] for r in last) / len(last)
T_in = 358.15
T_out = mean(col("T_out [K]"))
T_p = mean(col("T_p [K]"))
t0, t1 = last[0][0], last[-1][0]
w0, w1 = last[0], last[-1]
ev = lambda r: r[col("water_evap_droplets [kg]")] + r[col("water_evap_films [kg]")]
sp = lambda r: r[col("water_sprayed [kg]")]
rate_ev = (ev(w1) - ev(w0)) / (t1 - t0)
rate_sp = (sp(w1) - sp(w0)) / (t1 - t0)
b = json.load(open(run + "/balance.json"))
print(f"outlet gas temperature, mean over {t0:.2f}-{t1:.2f} s: {T_out - 273.15:.3f} degC")
print(f"drop below the inlet: {T_out - T_in:.3f} K; shortcut (29): {dT29:.3f} K; ratio {(T_out - T_in) / dT29:.3f}")
print(f"mean particle temperature: {T_p - 273.15:.3f} degC (paper, GF25 steady: 74 degC)")
print(f"evaporation rate {rate_ev * 6e4:.4f} g/min of water vs sprayed {rate_sp * 6e4:.4f} g/min ({rate_ev / rate_sp:.3f})")
print(f"water in films at the end: {b['water_in_films'] * 1e3:.4f} g; balances: water {b['relative_error']:.2e}, solids {b['solids_relative_error']:.2e}, energy {b['energy_relative_error']:.2e}")
ok = abs(b["relative_error"]) < 1e-9 and abs(b["solids_relative_error"]) < 1e-9 and abs(b["energy_relative_error"]) < 1e-4
ok_dT = abs((T_out - T_in) / dT29 - 1) < 0.15
print("balances:", "passed" if ok else "FAILED")
print("outlet temperature drop within 15 % of (29):", "passed" if ok_dT else "FAILED")
sys.exit(0 if ok and ok_dT else 1)
PY
