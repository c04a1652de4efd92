#!/usr/bin/env bash
# Run-directory and input defects found by probing (issue 20), one check each, all of
# which failed before the fix:
#  1 run --restart with a changed key that is not a time key is refused naming the key;
#  2 --force deletes only a directory whose run.json spraybed wrote (its marker);
#  3 a lock on the run directory refuses a second writer (-o --force, --restart) in one
#    line naming the process, and the first run goes on undisturbed;
#  4 under a file-size limit (no trap: SIGXFSZ's default would kill the process) one line
#    naming the file, exit 2, run.json "failed";
#  5 check and run refuse physically impossible cases (no parcel fits, fewer than 3 cells
#    across, temperatures outside the property correlations, an inlet below its dew
#    point) and warn when the gas cannot evaporate the spray;
#  6 (part) gas.cell_size = 10 um is refused in one line instead of an index overflow, a
#    bed at 1e6 K by the temperature range (it made the pressure solve diverge), a
#    damaged checkpoint by its checksums (tests/cli/restart_mpi.sh);
#  9 the Courant guard names the spray when a spray runs;
# 10 --restart of a finished run says so in one line naming time.end;
# and run --walltime stops with a checkpoint before the limit (run.json "interrupted").
source "$(dirname "$0")/lib/prelude.bash"
gf3="$SRC/cases/gf3/gf3-ref.cfg"
demo="$SRC/cases/demo/demo.cfg"
dem=(--set gas.enabled=false --set 'spray.rate=0 g/min' --set 'bed.mass=0.02 kg' --set 'dem.agitation=0.2 m/s'
     --set 'time.monitor_interval=0.01 s' --set 'time.checkpoint_interval=0.01 s')
"$SPRAYBED" run "$gf3" -o "$tmp/d" "${dem[@]}" --set 'time.end=0.01 s' 2>/dev/null; rc=$?
check "a short DEM run finishes with a checkpoint" "[ $rc -eq 0 ] && [ -s '$tmp/d/checkpoint_100.h5' ]"

# 1: changed keys on restart
"$SPRAYBED" run --restart "$tmp/d" --set 'time.end=0.02 s' --set 'gas.inlet_temperature=120 degC' 2>"$tmp/e1"; rc=$?
check "1: --restart --set gas.inlet_temperature refused naming the key" \
  "[ $rc -eq 2 ] && grep -q 'error: run --restart .* --set gas.inlet_temperature: only time.\* keys can change' '$tmp/e1'"
"$SPRAYBED" run --restart "$tmp/d" --set 'bed.mass=0.05 kg' 2>"$tmp/e1b"; rc=$?
check "1: --restart --set bed.mass refused, the restart.cfg unchanged" \
  "[ $rc -eq 2 ] && grep -q 'bed.mass: only time' '$tmp/e1b' && grep -q '0.02 kg' '$tmp/d/restart.cfg'"

# 10: restart of a finished run
"$SPRAYBED" run --restart "$tmp/d" 2>"$tmp/e10"; rc=$?
check "10: --restart of a finished run: one line naming time.end, no '0 Pa' summary" \
  "[ $rc -eq 2 ] && [ \$(grep -c 'error:' '$tmp/e10') -eq 1 ] && grep -q 'is finished: its checkpoint .*checkpoint_100.h5 is at t = 0.01 s, time.end = 0.01 s' '$tmp/e10' && ! grep -q 'finished 0' '$tmp/e10'"

# 2: --force and a foreign run.json
mkdir -p "$tmp/foreign"
echo '{"status": "finished"}' >"$tmp/foreign/run.json"
echo "precious" >"$tmp/foreign/thesis.tex"
"$SPRAYBED" run "$gf3" -o "$tmp/foreign" --force "${dem[@]}" --set 'time.end=0.001 s' 2>"$tmp/e2"; rc=$?
check "2: --force refuses a directory whose run.json spraybed did not write" \
  "[ $rc -eq 2 ] && grep -q 'not a spraybed run directory (its run.json was not written by spraybed)' '$tmp/e2' && [ -s '$tmp/foreign/thesis.tex' ]"
"$SPRAYBED" run "$gf3" -o "$tmp/d" --force "${dem[@]}" --set 'time.end=0.001 s' 2>/dev/null; rc=$?
check "2: --force replaces a spraybed run" "[ $rc -eq 0 ] && [ -s '$tmp/d/checkpoint_10.h5' ] && [ ! -e '$tmp/d/checkpoint_100.h5' ]"

# 3: the lock
"$SPRAYBED" run "$gf3" -o "$tmp/l" "${dem[@]}" --set 'time.end=2 s' 2>"$tmp/l.err" &
pid=$!
for _ in $(seq 1 600); do [ -s "$tmp/l/monitors.csv" ] && break; sleep 0.05; done
"$SPRAYBED" run "$gf3" -o "$tmp/l" --force "${dem[@]}" --set 'time.end=0.001 s' 2>"$tmp/e3"; rc=$?
check "3: -o --force of a directory another run writes: refused in one line naming the process" \
  "[ $rc -eq 2 ] && grep -q \"error: .*/l is in use by spraybed process $pid on\" '$tmp/e3' && [ -s '$tmp/l/monitors.csv' ]"
"$SPRAYBED" run --restart "$tmp/l" 2>"$tmp/e3b"; rc=$?
check "3: --restart of a directory another run writes: refused, its run.json still running" \
  "[ $rc -eq 2 ] && grep -q 'is in use by spraybed process' '$tmp/e3b' && grep -q '\"status\": \"running\"' '$tmp/l/run.json'"
kill -TERM "$pid"
wait "$pid"; rc=$?
check "3: the first run goes on and stops cleanly on SIGTERM, the lock released" \
  "[ $rc -eq 2 ] && grep -q '\"status\": \"interrupted\"' '$tmp/l/run.json' && [ ! -e '$tmp/l/.spraybed.lock' ]"

# 4: a file-size limit without a trap
(ulimit -f 300; exec "$SPRAYBED" run "$demo" -o "$tmp/fs" --set 'time.end=0.0005 s' --set 'time.snapshot_interval=0.0005 s') 2>"$tmp/e4"; rc=$?
check "4: file-size limit: exit 2, one line naming the file, run.json failed" \
  "[ $rc -eq 2 ] && [ \$(grep -c 'error:' '$tmp/e4') -eq 1 ] && grep -q 'error: cannot write .*particles_00000.h5' '$tmp/e4' && grep -q '\"status\": \"failed\"' '$tmp/fs/run.json'"

# 9: the Courant guard names the spray
"$SPRAYBED" run "$demo" -o "$tmp/c" --set 'time.end=0.001 s' --set 'time.max_cfl=1e-6' 2>"$tmp/e9"; rc=$?
check "9: the Courant guard names spray.rate when a spray runs" \
  "[ $rc -eq 2 ] && grep -q 'error: step 1 .*Courant number.*spray.rate = 2.4 g/min' '$tmp/e9'"

# --walltime: a DEM run of far more steps than fit stops before the limit with a checkpoint
SECONDS=0
"$SPRAYBED" run "$gf3" -o "$tmp/w" "${dem[@]}" --set 'time.end=100 s' --walltime 00:00:06 2>"$tmp/ew"; rc=$?
took=$SECONDS
check "--walltime: stops before the limit, exit 2, a checkpoint, run.json interrupted" \
  "[ $rc -eq 2 ] && [ $took -le 6 ] && grep -q 'error: interrupted by the wall-time limit at t = .*checkpoint_[0-9]*.h5 written' '$tmp/ew' && grep -q '\"status\": \"interrupted\"' '$tmp/w/run.json' && ls '$tmp/w' | grep -q '^checkpoint_[0-9]*.h5\$'"
"$SPRAYBED" run --restart "$tmp/w" --walltime 00:05 2>"$tmp/ew3"; rc=$?
check "--walltime: the next job of a chain continues from that checkpoint and stops again" \
  "[ $rc -eq 2 ] && grep -q 'restart from .*checkpoint_' '$tmp/ew3' && grep -q 'interrupted by the wall-time limit' '$tmp/ew3'"
"$SPRAYBED" run "$gf3" -o "$tmp/w2" "${dem[@]}" --walltime 1h 2>"$tmp/ew2"; rc=$?
check "--walltime with a bad value: one line" "[ $rc -eq 2 ] && grep -q 'walltime 1h: give the wall-clock limit as HH:MM:SS' '$tmp/ew2'"

# 5: physically impossible cases are refused by check and run; a spray that cannot dry warns
ck() { "$SPRAYBED" check "$demo" "$@" 2>&1 >/dev/null; }
check "5: bed.particle_diameter = 1 m: no parcel, refused" "ck --set 'bed.particle_diameter=1 m' | grep -q 'error: .*give no parcel'"
check "5: gas.cell_size = 1 m: fewer than 3 cells across, refused" "ck --set 'gas.cell_size=1 m' | grep -q 'error: .*fewer than 3 across'"
check "6: gas.cell_size = 10 um: too many cells, refused in one line (was an index overflow)" "ck --set 'gas.cell_size=10 um' | grep -q 'error: .*cells, more than 1e8'"
check "6: bed.initial_temperature = 1e6 K refused" "ck --set 'bed.initial_temperature=1e6 K' | grep -q 'error: .*bed.initial_temperature = .*outside the range'"
check "5: gas.inlet_temperature = 1 K: outside the correlations, refused" "ck --set 'gas.inlet_temperature=1 K' | grep -q 'error: .*gas.inlet_temperature = 1.* K .*outside the range'"
check "5: inlet_humidity 0.5 at 20 degC: below the dew point, refused" \
  "ck --set 'gas.inlet_humidity=0.5' --set 'gas.inlet_temperature=20 degC' --set 'gas.initial_temperature=20 degC' | grep -q 'error: .*above saturation.*dew point'"
check "5: a spray the gas cannot evaporate: a warning, the case stays valid" \
  "ck --set 'spray.rate=2400 g/min' | grep -q 'warning: .*cannot evaporate the spray'"
"$SPRAYBED" run "$demo" -o "$tmp/imp" --set 'bed.particle_diameter=1 m' 2>"$tmp/e5"; rc=$?
check "5: run refuses it too, in one line" "[ $rc -eq 2 ] && [ \$(grep -c 'error:' '$tmp/e5') -eq 1 ]"

# campaign --walltime passes what is left of the limit on to each run
printf 'id,spray.rate\na,10 g/min\nb,15 g/min\n' >"$tmp/plan.csv"
"$SPRAYBED" campaign "$tmp/plan.csv" "$SRC/cases/demo/demo.cfg" -o "$tmp/camp" --np 2 --walltime 02:00:00 --dry-run >"$tmp/camp.out" 2>&1; rc=$?
check "campaign --np 2 --walltime: each run under mpirun -np 2 with --walltime of what is left" \
  "[ $rc -eq 0 ] && [ \$(grep -cE 'mpirun -np 2 .*spraybed run --walltime (1:59:5[0-9]|2:00:00) ' '$tmp/camp.out') -eq 2 ]"

exit $fail
