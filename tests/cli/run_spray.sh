#!/usr/bin/env bash
# spraybed run with the spray: the demo granulator for 0.1 s.  balance.json with the
# issue's keys and water and solids balances closed to 1e-9, energy to 1e-4; monitors.csv
# with the spray's columns (M_s_mean, the water inventory) and every row's water balance
# below 1e-9; the tracker's file and `stats` on it; a nozzle outside the apparatus and a
# spray without the gas are one-line user errors.
source "$(dirname "$0")/lib/prelude.bash"
case="$SRC/cases/demo/demo.cfg"
sets=(--set 'time.end=0.1 s' --set 'time.monitor_interval=0.01 s' --set 'time.snapshot_interval=0 s')
"$SPRAYBED" run "$case" -o "$tmp/r" "${sets[@]}" >"$tmp/out" 2>"$tmp/err"; rc=$?
check "run exits 0" "[ $rc -eq 0 ]"
check "tracked events account for the deposits" "grep -q 'they account for the deposited water and solids' '$tmp/err'"
check "balances printed" "grep -q 'water balance: sprayed' '$tmp/err' && grep -q 'energy balance since' '$tmp/err'"
j="$tmp/r/balance.json"
check "balance.json keys" "python3 -c \"import json,sys; b=json.load(open('$j')); [b[k] for k in ('water_sprayed','water_in_films','water_in_droplets','water_evaporated','water_lost','relative_error','solids_sprayed','solids_relative_error','energy_relative_error')]\""
check "water sprayed = 2.4 g/min x 0.7 x 0.1 s (one parcel's mass)" "python3 -c \"import json; b=json.load(open('$j')); w=b['water_sprayed']; exit(not (abs(w - 2.4e-3/60*0.7*0.1) < 2e-9))\""
check "water balance below 1e-9" "python3 -c \"import json; b=json.load(open('$j')); exit(not (abs(b['relative_error']) < 1e-9 and b['water_evaporated'] > 0 and b['water_in_films'] > 0))\""
check "solids balance below 1e-9" "python3 -c \"import json; b=json.load(open('$j')); exit(not abs(b['solids_relative_error']) < 1e-9)\""
check "energy balance below 1e-4" "python3 -c \"import json; b=json.load(open('$j')); exit(not abs(b['energy_relative_error']) < 1e-4)\""
check "gas gained the evaporated water as vapour (1e-9)" "python3 -c \"import json; b=json.load(open('$j')); exit(not abs(b['gas_vapour_relative_error']) < 1e-9)\""
m="$tmp/r/monitors.csv"
check "monitors: spray columns" "head -1 '$m' | grep -q 'M_s_mean \[kg\],water_films \[kg\],water_droplets \[kg\]'"
check "monitors: every water balance below 1e-9" "python3 -c \"
import csv
r = list(csv.reader(open('$m')))
c = r[0].index('water_balance_error [-]'); e = r[0].index('energy_balance_error [-]'); x = r[0].index('energy_error [-]')
exit(not all(abs(float(q[c])) < 1e-9 and abs(float(q[e])) < 1e-4 and abs(float(q[x])) < 1e-6 for q in r[1:]))\""
check "tracker file" "[ -s '$tmp/r/track_0000.h5' ]"
"$SPRAYBED" run "$case" -o "$tmp/off" "${sets[@]}" --set track.enabled=false 2>/dev/null; rc=$?
check "track.enabled = false: no track file, same balances" "[ $rc -eq 0 ] && [ ! -e '$tmp/off/track_0000.h5' ] && cmp -s <(grep -v time '$tmp/r/balance.json') <(grep -v time '$tmp/off/balance.json')"
"$SPRAYBED" stats "$tmp/r" >"$tmp/stats" 2>&1; rc=$?
check "stats of the run: impacts recorded" "[ $rc -eq 0 ] && grep -Eq '^run r: 1 track file, [1-9][0-9]* impacts' '$tmp/stats'"
"$SPRAYBED" run "$case" -o "$tmp/n" "${sets[@]}" --set 'spray.nozzles.[0].position=["0 m", "0.02 m", "0.5 m"]' 2>"$tmp/err2"; rc=$?
check "nozzle outside the apparatus: one-line user error" "[ $rc -eq 2 ] && [ \$(grep -c 'error' '$tmp/err2') -eq 1 ] && grep -q 'no gas cell along its direction' '$tmp/err2'"
"$SPRAYBED" run "$case" -o "$tmp/d" "${sets[@]}" --set gas.enabled=false 2>"$tmp/err3"; rc=$?
check "spray without gas: one-line user error" "[ $rc -eq 2 ] && [ \$(wc -l <'$tmp/err3') -eq 1 ] && grep -q 'needs the gas phase' '$tmp/err3'"
exit $fail
