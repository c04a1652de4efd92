#!/usr/bin/env bash
# spraybed run, DEM only: a small GF3 bed settles; run directory, monitors.csv with its
# header of names and units, particle snapshots (HDF5 + XDMF); refusals: a spray without
# the gas (DEM only, spray.rate > 0), an existing run directory without --force.
source "$(dirname "$0")/lib/prelude.bash"
case="$SRC/cases/gf3/gf3-ref.cfg"
sets=(--set gas.enabled=false --set 'spray.rate=0 g/min' --set 'bed.mass=0.02 kg' --set 'time.end=0.1 s'
      --set 'time.monitor_interval=0.01 s' --set 'time.snapshot_interval=0.05 s')
"$SPRAYBED" run "$case" -o "$tmp/r" "${sets[@]}" 2>"$tmp/err"; rc=$?
check "run exits 0" "[ $rc -eq 0 ]"
check "run.json finished" "grep -q '\"status\": \"finished\"' '$tmp/r/run.json'"
check "monitors header" "head -1 '$tmp/r/monitors.csv' | grep -q '^time \[s\],kinetic_energy \[J\],contacts \[-\],wall_contacts \[-\],max_overlap \[m\]'"
check "monitors rows (t = 0 and 10 more)" "[ \$(tail -n +2 '$tmp/r/monitors.csv' | wc -l) -eq 11 ]"
check "snapshots 0, 0.05, 0.1 s" "[ -s '$tmp/r/particles_00000.h5' ] && [ -s '$tmp/r/particles_00002.h5' ] && [ ! -e '$tmp/r/particles_00003.h5' ]"
check "xdmf collection" "[ \$(grep -c 'particles_0000[0-9].h5:/position' '$tmp/r/particles.xmf') -eq 3 ]"
check "parcels settle: no overlap above 1 % of d" "awk -F, 'NR>1 {m=\$6} END {exit !(m < 0.01)}' '$tmp/r/monitors.csv'"
"$SPRAYBED" run "$case" -o "$tmp/r" "${sets[@]}" 2>"$tmp/err2"; rc=$?
check "existing run directory refused (exit 2)" "[ $rc -eq 2 ] && grep -q 'spraybed: error:' '$tmp/err2'"
"$SPRAYBED" run "$case" -o "$tmp/r" --force "${sets[@]}" 2>/dev/null; rc=$?
check "--force replaces it" "[ $rc -eq 0 ]"
"$SPRAYBED" run "$case" -o "$tmp/ds" --set gas.enabled=false 2>"$tmp/err5"; rc=$?
check "DEM only with spray: one-line user error, never ignored" "[ $rc -eq 2 ] && [ \$(wc -l <'$tmp/err5') -eq 1 ] && grep -q 'needs the gas phase' '$tmp/err5'"
exit $fail
