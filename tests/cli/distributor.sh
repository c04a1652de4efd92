#!/usr/bin/env bash
# The porous-plate distributor (gas.distributor_pressure_drop, docs/gas.md "Boundaries"):
# the key's unit required and its range, `check` shows the choice (uniform, or the plate's
# drop against the bed's weight over the distributor area), and a coupled run with a plate
# restarts to the uninterrupted run byte for byte (final checkpoint, monitors.csv,
# balance.json) with its balances closed.
source "$(dirname "$0")/lib/prelude.bash"
demo="$SRC/cases/demo/demo.cfg"
same() { cmp -s "$1" "$2"; }

"$SPRAYBED" check "$demo" >"$tmp/c0" 2>/dev/null
check "check: the default is uniform inflow" "grep -q '^  distributor       uniform inflow' '$tmp/c0'"
"$SPRAYBED" check "$demo" --set 'gas.distributor_pressure_drop=50 Pa' >"$tmp/c1" 2>/dev/null; rc=$?
# the demo: 0.08 kg on 0.0050265 m2 at 9.81 m/s2 = 156.1 Pa; 50 Pa = 0.32 of it
check "check: a plate of 50 Pa, 0.32 of the bed's 156.1 Pa" \
  "[ $rc -eq 0 ] && grep -q '^  distributor       porous plate, 50 Pa at the mean flux = 0.32 of the bed.s weight over the distributor area (156.1 Pa' '$tmp/c1'"
"$SPRAYBED" check "$demo" --set 'gas.distributor_pressure_drop=100' >/dev/null 2>"$tmp/e1"; rc=$?
check "a value without its unit is refused (one line, exit 2)" \
  "[ $rc -eq 2 ] && [ \$(wc -l <'$tmp/e1') -eq 1 ] && grep -q 'gas.distributor_pressure_drop: 100 has no unit' '$tmp/e1'"
"$SPRAYBED" check "$demo" --set 'gas.distributor_pressure_drop=-5 Pa' >/dev/null 2>"$tmp/e2"; rc=$?
check "a negative drop is refused (one line, exit 2)" \
  "[ $rc -eq 2 ] && [ \$(wc -l <'$tmp/e2') -eq 1 ] && grep -q 'gas.distributor_pressure_drop: -5 Pa is out of range' '$tmp/e2'"
"$SPRAYBED" check "$demo" --set 'gas.distributor_pressure_drop=2 kg' >/dev/null 2>"$tmp/e3"; rc=$?
check "a wrong unit is refused" "[ $rc -eq 2 ] && grep -q 'does not convert to Pa' '$tmp/e3'"
"$SPRAYBED" check --explain >"$tmp/x" 2>/dev/null
check "--explain lists the key with its unit and default" \
  "grep -Eq '^gas.distributor_pressure_drop +real +Pa +0 Pa' '$tmp/x'"

# --- restart with a plate: 100 steps versus 50 + restart + 50 (the demo, spraying; the
# averages' window fixed: its default moves with time.end)
cpl=(--set 'gas.distributor_pressure_drop=50 Pa' --set 'time.monitor_interval=0.005 s'
     --set 'time.checkpoint_interval=0.025 s' --set 'time.snapshot_interval=0.025 s' --set 'time.average_from=0.01 s')
"$SPRAYBED" run "$demo" -o "$tmp/c2n" "${cpl[@]}" --set 'time.end=0.05 s' 2>/dev/null
"$SPRAYBED" run "$demo" -o "$tmp/cn" "${cpl[@]}" --set 'time.end=0.025 s' 2>/dev/null
"$SPRAYBED" run --restart "$tmp/cn" --set 'time.end=0.05 s' 2>/dev/null; rc=$?
check "restart with a plate exits 0" "[ $rc -eq 0 ]"
check "restart: final checkpoints equal byte for byte" "same '$tmp/c2n/checkpoint_100.h5' '$tmp/cn/checkpoint_100.h5'"
check "restart: monitors.csv and balance.json equal" \
  "same '$tmp/c2n/monitors.csv' '$tmp/cn/monitors.csv' && same '$tmp/c2n/balance.json' '$tmp/cn/balance.json'"
"$SPRAYBED" run "$demo" -o "$tmp/u" --set 'time.monitor_interval=0.005 s' --set 'time.snapshot_interval=0 s' \
  --set 'time.checkpoint_interval=0 s' --set 'time.end=0.05 s' 2>/dev/null
check "the plate changes the run (monitors differ from uniform inflow)" "! same '$tmp/u/monitors.csv' '$tmp/c2n/monitors.csv'"
# balances: water, solids, energy and the gas's vapour close to round-off with the plate
check "balances closed with a plate (|relative errors| < 1e-10)" "python3 - '$tmp/c2n/balance.json' <<'EOF'
import json, sys
b = json.load(open(sys.argv[1]))
keys = ['relative_error', 'solids_relative_error', 'energy_relative_error', 'gas_vapour_relative_error']
sys.exit(0 if all(abs(b[k]) < 1e-10 for k in keys) else 1)
EOF"
exit $fail
