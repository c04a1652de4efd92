#!/usr/bin/env bash
# Checkpoints and restart (issue 11): 2N steps versus N steps + restart + N steps, DEM only
# and coupled (the demo, spraying): the final checkpoints (every state array: particles
# with contact history, the neighbour list, gas fields, the preconditioner's matrix,
# totals, droplets in flight, the spray's generator and totals, the tracker's state) are
# equal byte for byte, and so are monitors.csv, balance.json, the tracked events
# (`export --csv`) and the snapshot collections;
# kill -TERM during a coupled run leaves a checkpoint and run.json "interrupted", and the
# restart finishes identical to the uninterrupted run; guards stop a run with a one-line
# error naming the step; refusals.
source "$(dirname "$0")/lib/prelude.bash"
same() { cmp -s "$1" "$2"; }

# --- DEM only: 1000 steps versus 500 + restart + 500
dem=(--set gas.enabled=false --set 'spray.rate=0 g/min' --set 'bed.mass=0.02 kg' --set 'dem.agitation=0.2 m/s'
     --set 'time.monitor_interval=0.01 s' --set 'time.snapshot_interval=0.05 s' --set 'time.checkpoint_interval=0.05 s')
gf3="$SRC/cases/gf3/gf3-ref.cfg"
"$SPRAYBED" run "$gf3" -o "$tmp/d2n" "${dem[@]}" --set 'time.end=0.1 s' 2>/dev/null
"$SPRAYBED" run "$gf3" -o "$tmp/dn" "${dem[@]}" --set 'time.end=0.05 s' 2>/dev/null
check "DEM: N steps leave checkpoint_500.h5" "[ -s '$tmp/dn/checkpoint_500.h5' ] && [ ! -e '$tmp/dn/checkpoint_500.h5.tmp' ]"
echo "not a checkpoint" >"$tmp/dn/checkpoint_99999.h5" # a damaged newer file is passed over
"$SPRAYBED" run --restart "$tmp/dn" --set 'time.end=0.1 s' 2>"$tmp/err"; rc=$?
check "DEM: restart exits 0, names the checkpoint" "[ $rc -eq 0 ] && grep -q 'restart from .*checkpoint_500.h5 (step 500' '$tmp/err'"
check "DEM: final checkpoints equal byte for byte" "same '$tmp/d2n/checkpoint_1000.h5' '$tmp/dn/checkpoint_1000.h5'"
check "DEM: monitors.csv equal (rows after the checkpoint appended once)" "same '$tmp/d2n/monitors.csv' '$tmp/dn/monitors.csv'"
check "DEM: particles_final.csv equal" "same '$tmp/d2n/particles_final.csv' '$tmp/dn/particles_final.csv'"
check "DEM: snapshot collection continued (3 entries)" "same '$tmp/d2n/particles.xmf' '$tmp/dn/particles.xmf' && [ -s '$tmp/dn/particles_00002.h5' ]"
check "DEM: run.json finished after the restart" "grep -q '\"status\": \"finished\"' '$tmp/dn/run.json'"
check "DEM: the damaged file removed, checkpoints 500 and 1000 kept" "[ ! -e '$tmp/dn/checkpoint_99999.h5' ] && [ -s '$tmp/dn/checkpoint_500.h5' ]"
check "DEM: the newest 2 checkpoints kept" "[ \$(ls '$tmp/d2n' | grep -c '^checkpoint_') -eq 2 ]"

# --- checkpoints on the wall clock, at whatever steps they fall, change nothing
"$SPRAYBED" run "$gf3" -o "$tmp/w0" "${dem[@]}" --set 'time.checkpoint_interval=0 s' --set 'time.end=0.03 s' 2>/dev/null
"$SPRAYBED" run "$gf3" -o "$tmp/w1" "${dem[@]}" --set 'time.checkpoint_interval=0 s' --set 'time.checkpoint_wall=0.005 s' \
  --set 'time.checkpoint_keep=3' --set 'time.end=0.03 s' 2>/dev/null
check "wall clock: 3 checkpoints kept, the last at the end" "[ \$(ls '$tmp/w1' | grep -c '^checkpoint_') -eq 3 ] && [ -s '$tmp/w1/checkpoint_300.h5' ]"
check "wall clock: the end state equals a run without them" "same '$tmp/w0/checkpoint_300.h5' '$tmp/w1/checkpoint_300.h5'"

# --- coupled (the demo with its spray): 100 steps versus 50 + restart + 50
# the time averages' window set (its default, a quarter of time.end, moves with the end)
cpl=(--set 'time.monitor_interval=0.005 s' --set 'time.snapshot_interval=0.025 s' --set 'time.checkpoint_interval=0.025 s'
     --set 'time.average_from=0.01 s')
demo="$SRC/cases/demo/demo.cfg"
"$SPRAYBED" run "$demo" -o "$tmp/c2n" "${cpl[@]}" --set 'time.end=0.05 s' 2>/dev/null
"$SPRAYBED" run "$demo" -o "$tmp/cn" "${cpl[@]}" --set 'time.end=0.025 s' 2>/dev/null
"$SPRAYBED" export "$tmp/cn" --events open_films >"$tmp/on1.csv" 2>/dev/null
"$SPRAYBED" run --restart "$tmp/cn" --set 'time.end=0.05 s' 2>/dev/null; rc=$?
check "coupled: restart exits 0" "[ $rc -eq 0 ]"
check "coupled: final checkpoints equal byte for byte" "same '$tmp/c2n/checkpoint_100.h5' '$tmp/cn/checkpoint_100.h5'"
check "coupled: monitors.csv equal" "same '$tmp/c2n/monitors.csv' '$tmp/cn/monitors.csv'"
check "coupled: particle and gas collections continued" "same '$tmp/c2n/particles.xmf' '$tmp/cn/particles.xmf' && same '$tmp/c2n/gas.xmf' '$tmp/cn/gas.xmf'"
check "coupled: balance.json equal" "same '$tmp/c2n/balance.json' '$tmp/cn/balance.json'"
"$SPRAYBED" export "$tmp/c2n" --csv >"$tmp/e2n.csv" 2>/dev/null
"$SPRAYBED" export "$tmp/cn" --csv >"$tmp/en.csv" 2>/dev/null
check "coupled: tracked events equal (export --csv), impacts recorded" "same '$tmp/e2n.csv' '$tmp/en.csv' && [ \$(wc -l <'$tmp/en.csv') -gt 100 ]"
"$SPRAYBED" export "$tmp/c2n" --events open_films >"$tmp/o2n.csv" 2>/dev/null
"$SPRAYBED" export "$tmp/cn" --events open_films >"$tmp/on.csv" 2>/dev/null
check "coupled: the films open at the end equal (export --events open_films), not those at N" \
  "same '$tmp/o2n.csv' '$tmp/on.csv' && [ \$(wc -l <'$tmp/on.csv') -gt 1 ] && ! same '$tmp/on1.csv' '$tmp/on.csv'"

# --- kill -TERM during the coupled run, restart, compare with the uninterrupted run
"$SPRAYBED" run "$demo" -o "$tmp/k" "${cpl[@]}" --set 'time.end=0.05 s' 2>"$tmp/kerr" &
pid=$!
for _ in $(seq 1 600); do
  [ -s "$tmp/k/monitors.csv" ] && [ "$(wc -l <"$tmp/k/monitors.csv")" -ge 4 ] && break
  sleep 0.05
done
kill -TERM "$pid"
wait "$pid"; rc=$?
check "SIGTERM: exit 2 with one line naming the checkpoint" "[ $rc -eq 2 ] && grep -q 'interrupted by SIGTERM at t = .*checkpoint_[0-9]*.h5 written; continue with spraybed run --restart' '$tmp/kerr'"
check "SIGTERM: run.json interrupted with the reason" "grep -q '\"status\": \"interrupted\"' '$tmp/k/run.json' && grep -q '\"reason\": \"interrupted by SIGTERM' '$tmp/k/run.json'"
check "SIGTERM: a complete checkpoint, no temporary left" "ls '$tmp/k' | grep -q '^checkpoint_[0-9]*.h5$' && ! ls '$tmp/k' | grep -q '.tmp$'"
"$SPRAYBED" run --restart "$tmp/k" 2>/dev/null; rc=$?
check "SIGTERM: restart finishes" "[ $rc -eq 0 ] && grep -q '\"status\": \"finished\"' '$tmp/k/run.json'"
check "SIGTERM: restart identical to the uninterrupted run" "same '$tmp/c2n/checkpoint_100.h5' '$tmp/k/checkpoint_100.h5' && same '$tmp/c2n/monitors.csv' '$tmp/k/monitors.csv'"
"$SPRAYBED" export "$tmp/k" --events open_films >"$tmp/ok.csv" 2>/dev/null
check "SIGTERM: the films open at the end equal the uninterrupted run's" "same '$tmp/o2n.csv' '$tmp/ok.csv'"

# --- guards
"$SPRAYBED" run "$gf3" -o "$tmp/g1" "${dem[@]}" --set 'dem.timestep=1e-3 s' --set 'dem.agitation=2 m/s' \
  --set 'time.end=0.2 s' 2>"$tmp/gerr"; rc=$?
check "guard: overlap beyond time.max_overlap, one line naming the step and dem.timestep" \
  "[ $rc -eq 2 ] && [ \$(grep -c 'error:' '$tmp/gerr') -eq 1 ] && grep -q 'error: step [0-9]* (t = .*overlap.*time.max_overlap.*dem.timestep' '$tmp/gerr'"
check "guard: run.json failed with the reason" "grep -q '\"status\": \"failed\"' '$tmp/g1/run.json' && grep -q '\"reason\": \"step [0-9]*' '$tmp/g1/run.json'"
"$SPRAYBED" run "$demo" -o "$tmp/g2" --set 'time.end=0.01 s' --set 'time.max_cfl=1e-6' 2>"$tmp/gerr2"; rc=$?
check "guard: gas Courant number beyond time.max_cfl" "[ $rc -eq 2 ] && grep -q 'error: step 1 (t = 0.0005 s): the gas.*Courant number.*gas.timestep' '$tmp/gerr2'"

# --- refusals
"$SPRAYBED" run --restart "$tmp/dn" "$gf3" 2>"$tmp/r1"; rc=$?
check "refused: --restart with a case file" "[ $rc -eq 2 ] && grep -q 'give no case file' '$tmp/r1'"
mkdir -p "$tmp/empty"
"$SPRAYBED" run --restart "$tmp/empty" 2>"$tmp/r2"; rc=$?
check "refused: --restart of a directory that is not a run" "[ $rc -eq 2 ] && grep -q 'no restart.cfg' '$tmp/r2'"
rm "$tmp/d2n"/checkpoint_*.h5
"$SPRAYBED" run --restart "$tmp/d2n" 2>"$tmp/r3"; rc=$?
check "refused: --restart without a checkpoint" "[ $rc -eq 2 ] && grep -q 'holds no usable checkpoint' '$tmp/r3'"
exit $fail
