#!/usr/bin/env bash
# spraybed run, coupled CFD-DEM (gas.enabled = true, no spray): a shallow demo bed for
# 0.02 s; run directory, monitors.csv with its header of names and units and one row per
# monitor interval, a finite bed pressure drop, timings.json (the nozzle's atomisation air
# blows, the spray is off: tests/cli/run_spray.sh has the spray); refusal: a CFD step that
# is not a whole number of DEM steps; a
# height that is no multiple of the cell size runs (the top row keeps the outlet); the
# monitors' weight and gas column follow dem.gravity.
source "$(dirname "$0")/lib/prelude.bash"
case="$SRC/cases/demo/demo.cfg"
sets=(--set 'spray.rate=0 g/min' --set 'bed.mass=0.01 kg' --set 'time.end=0.02 s'
      --set 'time.monitor_interval=0.005 s' --set 'apparatus.height=0.156 m')
"$SPRAYBED" run "$case" -o "$tmp/r" "${sets[@]}" 2>"$tmp/err"; rc=$?
check "run exits 0" "[ $rc -eq 0 ]"
check "run.json finished" "grep -q '\"status\": \"finished\"' '$tmp/r/run.json'"
check "monitors header" "head -1 '$tmp/r/monitors.csv' | grep -q '^t \[s\],dp_bed \[Pa\],dp_gas \[Pa\],bed_height \[m\],T_p \[K\],T_p_min \[K\],T_p_max \[K\],T_out \[K\]'"
check "monitors rows (t = 0 and 4 more)" "[ \$(tail -n +2 '$tmp/r/monitors.csv' | wc -l) -eq 5 ]"
check "bed pressure drop positive and finite" "awk -F, 'NR>2 {if (!(\$2 > 0 && \$2 < 1e4)) bad=1} END {exit bad}' '$tmp/r/monitors.csv'"
check "exchange conserves energy (1e-6)" "awk -F, 'NR>2 {e=\$11; if (e<0) e=-e; if (e > 1e-6) bad=1} END {exit bad}' '$tmp/r/monitors.csv'"
check "timings.json split" "grep -q '\"per_step_s\": {\"dem\"' '$tmp/r/timings.json'"
check "final particle snapshot" "[ -s '$tmp/r/particles_00000.h5' ]"
check "final gas snapshot (HDF5 + XDMF series)" "[ -s '$tmp/r/gas_000000.h5' ] && grep -q 'gas_000000.h5:/temperature' '$tmp/r/gas.xmf' && grep -q 'gas_000000.h5:/velocity' '$tmp/r/gas.xmf'"
"$SPRAYBED" run "$case" -o "$tmp/d" "${sets[@]}" --set 'dem.timestep=1.5e-4 s' 2>"$tmp/err3"; rc=$?
check "CFD step not a multiple of the DEM step: user error" "[ $rc -eq 2 ] && grep -q 'whole multiple of dem.timestep' '$tmp/err3'"
"$SPRAYBED" run "$case" -o "$tmp/h" "${sets[@]}" --set 'apparatus.height=0.23 m' 2>"$tmp/err4"; rc=$?
check "a height that is no multiple of the cell (top row reaches above it) still has an outlet" "[ $rc -eq 0 ]"
# The monitors take g from dem.gravity (not a literal 9.81): at t = 0 (the same inserted
# bed, the same gas) half the gravity gives half the weight over the area and half the gas
# column's pressure.
"$SPRAYBED" run "$case" -o "$tmp/g" "${sets[@]}" --set 'time.end=0.005 s' \
  --set 'dem.gravity=4.905 m/s2' 2>"$tmp/err5"; rc=$?
check "run with dem.gravity = 4.905 m/s2 exits 0" "[ $rc -eq 0 ]"
ratio() { paste -d, <(sed -n 2p "$tmp/r/monitors.csv") <(sed -n 2p "$tmp/g/monitors.csv") |
  awk -F, -v c="$1" '{n = NF / 2; r = $(n + c) / $c; d = r - 0.5; if (d < 0) d = -d; exit !(d < 1e-5)}'; }
check "dp_weight at t = 0 scales with dem.gravity" "ratio 15"
check "dp_gas at t = 0 scales with dem.gravity" "ratio 3"
exit $fail
