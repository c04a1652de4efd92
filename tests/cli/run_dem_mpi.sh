#!/usr/bin/env bash
# spraybed run, DEM only, under mpirun (docs/parallel.md): a small agitated GF3 bed on 1, 2
# (the gas grid's decomposition: the cross-section cut, so no load-balance warning; with
# -da_processors_y 2 PETSc cuts the height above this thin bed and the warning appears) and 4 ranks (-dem_processors 2,1,2: x and z through the bed).  Each
# run finishes, writes one monitors.csv, one data set per snapshot (the XDMF names every
# parcel) and one particles_final.csv with every parcel once (in rank order: its ids,
# sorted, are 0 ... n-1); the monitors
# start equal (t = 0: the same bed) and the runs end in the same state to round-off grown by
# 500 steps of chaos (kinetic energy within 5 %, bed height within 1 %; the trajectories to
# round-off are tests/physics/dem_parallel.c); checkpoints are serial: none on 2 ranks (a
# warning where asked for), a 1-rank checkpoint continued on 2 ranks; the guards and a blow-up stop
# every rank with one line.
source "$(dirname "$0")/lib/prelude.bash"
case="$SRC/cases/gf3/gf3-ref.cfg"
sets=(--set gas.enabled=false --set 'spray.rate=0 g/min' --set 'bed.mass=0.02 kg' --set 'time.end=0.05 s'
      --set 'time.monitor_interval=0.01 s' --set 'time.snapshot_interval=0.025 s' --set 'dem.agitation=0.5 m/s')
"$SPRAYBED" run "$case" -o "$tmp/r1" "${sets[@]}" 2>"$tmp/err1"; rc=$?
check "1 rank exits 0" "[ $rc -eq 0 ]"
mpirun --oversubscribe -np 2 "$SPRAYBED" run "$case" -o "$tmp/r2" "${sets[@]}" 2>"$tmp/err2"; rc=$?
check "2 ranks exit 0" "[ $rc -eq 0 ] && grep -q 'finished' '$tmp/r2/run.json'"
check "2 ranks: decomposition reported, every rank holds parcels, no warning" "grep -q 'decomposed over 2 ranks: [1-9]' '$tmp/err2' && ! grep -q 'dem_processors' '$tmp/err2'"
mpirun --oversubscribe -np 2 "$SPRAYBED" run "$case" -o "$tmp/y2" "${sets[@]}" --set 'time.end=0.002 s' --petsc "-da_processors_x 1 -da_processors_y 2 -da_processors_z 1" 2>"$tmp/erry"; rc=$?
check "2 ranks cutting the height: exit 0 and the load-balance warning" "[ $rc -eq 0 ] && grep -q 'decomposed over 2 ranks: 0 to' '$tmp/erry' && grep -q 'dem_processors' '$tmp/erry'"
mpirun --oversubscribe -np 4 "$SPRAYBED" run "$case" -o "$tmp/r4" "${sets[@]}" --petsc "-dem_processors 2,1,2" 2>"$tmp/err4"; rc=$?
check "4 ranks (-dem_processors 2,1,2) exit 0" "[ $rc -eq 0 ] && grep -q '\"ranks\": 4' '$tmp/r4/run.json'"
check "4 ranks: every rank holds parcels, no warning" "grep -q 'decomposed over 4 ranks: [1-9]' '$tmp/err4' && ! grep -q 'dem_processors' '$tmp/err4'"
# checkpoints on 2 ranks (docs/checkpoint.md): one part per rank; a 1-rank checkpoint is
# continued on 2 ranks (another rank count: redistributed)
check "2 ranks: a checkpoint at the end, one file per rank" "ls '$tmp/r2' | grep -q '^checkpoint_[0-9]*.h5\$' && ls '$tmp/r2' | grep -q '^checkpoint_[0-9]*.rank1.h5\$'"
mpirun --oversubscribe -np 2 "$SPRAYBED" run "$case" -o "$tmp/c2" "${sets[@]}" --set 'time.end=0.005 s' \
  --set 'time.checkpoint_interval=0.002 s' 2>"$tmp/errc"; rc=$?
check "2 ranks with time.checkpoint_interval: finishes, no warning, checkpoints of both ranks" \
  "[ $rc -eq 0 ] && ! grep -q 'warning: checkpoints' '$tmp/errc' && [ \$(ls '$tmp/c2' | grep -c '^checkpoint_[0-9]*.rank1.h5\$') -eq 2 ]"
cp -r "$tmp/r1" "$tmp/r1c"
mpirun --oversubscribe -np 2 "$SPRAYBED" run --restart "$tmp/r1c" --set 'time.end=0.052 s' 2>"$tmp/errr"; rc=$?
check "--restart of a 1-rank checkpoint on 2 ranks continues it, redistributed (restart_ranks_dem.sh)" \
  "[ $rc -eq 0 ] && ! grep -q 'error:' '$tmp/errr' && grep -q 'was written on 1 rank, this run has 2' '$tmp/errr' && grep -q '\"status\": \"finished\"' '$tmp/r1c/run.json'"
# guards on several ranks stop every rank with one line (timeout: a rank left waiting hangs)
timeout 300 mpirun --oversubscribe -np 2 "$SPRAYBED" run "$case" -o "$tmp/g1" "${sets[@]}" --set 'time.max_overlap=1e-4' \
  --set 'time.end=0.01 s' --set 'time.monitor_interval=0.002 s' 2>"$tmp/errg1" >/dev/null; rc=$?
check "2 ranks: overlap guard, exit 2, one line naming the step" \
  "[ $rc -eq 2 ] && [ \$(grep -c 'error:' '$tmp/errg1') -eq 1 ] && grep -q 'error: step [0-9]* (t = .*overlap.*time.max_overlap' '$tmp/errg1' && grep -q '\"status\": \"failed\"' '$tmp/g1/run.json'"
timeout 300 mpirun --oversubscribe -np 2 "$SPRAYBED" run "$case" -o "$tmp/g2" "${sets[@]}" --set 'dem.timestep=1e-3 s' \
  --set 'dem.agitation=2 m/s' --set 'time.end=0.2 s' 2>"$tmp/errg2" >/dev/null; rc=$?
check "2 ranks: a blow-up on one rank stops both (exit 2, one line)" \
  "[ $rc -eq 2 ] && [ \$(grep -c 'error:' '$tmp/errg2') -eq 1 ] && grep -q 'dem.timestep' '$tmp/errg2'"
n=$(tail -n +2 "$tmp/r1/particles_final.csv" | wc -l)
check "serial run has parcels" "[ $n -gt 1000 ]"
for r in r2 r4; do
  check "$r: final CSV holds every parcel once (the ids, sorted, are 0 ... n-1), after the header" \
    "[ \"\$(tail -n +2 '$tmp/$r/particles_final.csv' | cut -d, -f1 | sort -n)\" = \"\$(seq 0 $((n - 1)))\" ] && [ \"\$(head -1 '$tmp/$r/particles_final.csv')\" = \"\$(head -1 '$tmp/r1/particles_final.csv')\" ]"
  check "$r: one data set per snapshot with every parcel" "[ \$(grep -c 'Dimensions=\"$n 3\"' '$tmp/$r/particles.xmf') -eq 9 ] && [ -s '$tmp/$r/particles_00002.h5' ] && [ ! -e '$tmp/$r/particles_00003.h5' ]"
  check "$r: monitors rows as in serial" "[ \$(wc -l <'$tmp/$r/monitors.csv') -eq \$(wc -l <'$tmp/r1/monitors.csv') ]"
  check "$r: t = 0 monitors equal to serial" "[ \"\$(sed -n 2p '$tmp/$r/monitors.csv' | cut -d, -f1-7)\" = \"\$(sed -n 2p '$tmp/r1/monitors.csv' | cut -d, -f1-7)\" ]"
  check "$r: final kinetic energy within 5 %, bed height within 1 % of serial" \
    "paste -d, <(tail -1 '$tmp/r1/monitors.csv') <(tail -1 '$tmp/$r/monitors.csv') | awk -F, '{e = \$2 - \$11; h = \$8 - \$17; exit !(e * e < 0.0025 * \$2 * \$2 && h * h < 1e-4 * \$8 * \$8)}'"
done
exit $fail
