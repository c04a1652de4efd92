#!/usr/bin/env bash
# The schedule of a run's periodic actions means the same in the DEM-only and the coupled
# run (couple/sb_run.h, docs/architecture.md "The run"): an interval below the step means
# every step (the DEM-only run once wrote only the first and the last row then), the
# rows and snapshots start at t = 0, and an end that is no multiple of the interval still
# closes the series.
source "$(dirname "$0")/lib/prelude.bash"
gf3="$SRC/cases/gf3/gf3-ref.cfg"
demo="$SRC/cases/demo/demo.cfg"
dem=(--set gas.enabled=false --set 'spray.rate=0 g/min' --set 'bed.mass=0.01 kg' --set 'time.end=0.002 s')
rows() { tail -n +2 "$1/monitors.csv" | wc -l; }
snaps() { ls "$1" | grep -c '^particles_[0-9]*\.h5$'; }

# monitor and snapshot intervals below the step (DEM: 20 steps of 1e-4 s; coupled: 4 of 5e-4 s)
"$SPRAYBED" run "$gf3" -o "$tmp/d" "${dem[@]}" --set 'time.monitor_interval=1e-5 s' --set 'time.snapshot_interval=1e-5 s' 2>/dev/null; rc=$?
check "DEM-only, intervals below the step: a row and a snapshot at t = 0 and after each of the 20 steps" \
  "[ $rc -eq 0 ] && [ \$(rows '$tmp/d') -eq 21 ] && [ \$(snaps '$tmp/d') -eq 21 ]"
"$SPRAYBED" run "$demo" -o "$tmp/c" --set 'bed.mass=0.01 kg' --set 'time.end=0.002 s' --set 'time.monitor_interval=1e-4 s' --set 'time.snapshot_interval=1e-4 s' 2>/dev/null; rc=$?
check "coupled, intervals below the step: a row and a snapshot at t = 0 and after each of the 4 steps" \
  "[ $rc -eq 0 ] && [ \$(rows '$tmp/c') -eq 5 ] && [ \$(snaps '$tmp/c') -eq 5 ]"

# an end that is no multiple of the interval: rows at 0, 0.0007, 0.0014 and the end 0.002 s
"$SPRAYBED" run "$gf3" -o "$tmp/e" "${dem[@]}" --set 'time.monitor_interval=0.0007 s' --set 'time.snapshot_interval=0 s' 2>/dev/null; rc=$?
check "DEM-only: rows every 7 steps and at the end; snapshot_interval 0: the final state only" \
  "[ $rc -eq 0 ] && [ \"\$(tail -n +2 '$tmp/e/monitors.csv' | cut -d, -f1 | tr '\n' ' ')\" = '0 0.0007 0.0014 0.002 ' ] && [ \$(snaps '$tmp/e') -eq 1 ]"
exit $fail
