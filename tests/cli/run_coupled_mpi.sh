#!/usr/bin/env bash
# spraybed run, coupled CFD-DEM without nozzles, under mpirun (docs/parallel.md): the demo
# bed on 1, 2 and 4 ranks (the gas grid's decomposition, the particles with it) for 40 CFD
# steps.  Each run finishes and writes one monitors.csv (as many rows as the serial run), one
# particle data set per snapshot with every parcel (sorted by id) and one gas data set; the
# monitors start equal (the same bed) and end equal to the serial run within the round-off
# that 40 steps of a bubbling bed grow (mean particle temperature and heat to 1e-6, bed
# pressure drop to 1e-3; the trajectories are tests/physics/couple_parallel.c); the exchange's
# energy balance holds on every rank count (1e-10).  The spray on 2 ranks (0.1 s of the demo):
# the run's own check that the tracked impacts account for the deposited water and solids,
# one track file per rank read by `stats`, the balances closed.  -dem_processors is refused
# with one line (the coupled run decomposes the parcels with the gas grid).
source "$(dirname "$0")/lib/prelude.bash"
case="$SRC/cases/demo/demo.cfg"
sets=(--set 'spray.rate=0 g/min' --set 'spray.active_nozzles=[]' --set 'time.end=0.02 s'
      --set 'time.monitor_interval=0.01 s' --set 'time.snapshot_interval=0.02 s')
"$SPRAYBED" run "$case" -o "$tmp/r1" "${sets[@]}" 2>"$tmp/err1"; rc=$?
check "1 rank exits 0" "[ $rc -eq 0 ]"
n=$(grep -o 'Dimensions="[0-9]* 3"' "$tmp/r1/particles.xmf" | head -1 | grep -o '[0-9][0-9]*' | head -1)
check "serial run has parcels" "[ \"\${n:-0}\" -gt 1000 ]"
for np in 2 4; do
  r=r$np
  timeout 300 mpirun --oversubscribe -np $np "$SPRAYBED" run "$case" -o "$tmp/$r" "${sets[@]}" 2>"$tmp/err$np"; rc=$?
  check "$np ranks exit 0" "[ $rc -eq 0 ] && grep -q '\"ranks\": $np' '$tmp/$r/run.json' && grep -q 'finished' '$tmp/$r/run.json'"
  check "$np ranks: every rank holds parcels" "grep -q 'decomposed with the gas grid over $np ranks: [1-9]' '$tmp/err$np'"
  check "$np ranks: one particle data set per snapshot with every parcel" \
    "[ \$(grep -c 'Dimensions=\"$n 3\"' '$tmp/$r/particles.xmf') -eq \$(grep -c 'Dimensions=\"$n 3\"' '$tmp/r1/particles.xmf') ] && [ -s '$tmp/$r/particles_00001.h5' ]"
  check "$np ranks: gas snapshots as in serial" "[ -s '$tmp/$r/gas.xmf' ] && [ \$(ls '$tmp/$r' | grep -c '^gas_.*h5\$') -eq \$(ls '$tmp/r1' | grep -c '^gas_.*h5\$') ]"
  check "$np ranks: monitor rows as in serial" "[ \$(wc -l <'$tmp/$r/monitors.csv') -eq \$(wc -l <'$tmp/r1/monitors.csv') ]"
  check "$np ranks: t = 0 monitors equal to serial" "[ \"\$(sed -n 2p '$tmp/$r/monitors.csv' | cut -d, -f1-9)\" = \"\$(sed -n 2p '$tmp/r1/monitors.csv' | cut -d, -f1-9)\" ]"
  # columns: 2 dp_bed, 5 T_p, 10 heat_to_particles, 11 energy_error
  check "$np ranks: final T_p and heat to 1e-6, dp_bed to 1e-3 of serial; energy balance 1e-10" \
    "paste -d, <(tail -1 '$tmp/r1/monitors.csv') <(tail -1 '$tmp/$r/monitors.csv') | awk -F, '{m = NF / 2; d = \$2 - \$(m + 2); t = \$5 - \$(m + 5); q = \$10 - \$(m + 10); e = \$(m + 11);
      exit !(d * d < 1e-6 * \$2 * \$2 && t * t < 1e-12 * \$5 * \$5 && q * q < 1e-12 * \$10 * \$10 && e * e < 1e-20)}'"
done
# the spray on 2 ranks: droplets migrate, deposits on other ranks' parcels go to their owners
spr=(--set 'time.end=0.1 s' --set 'time.monitor_interval=0.05 s' --set 'time.snapshot_interval=0 s')
timeout 300 mpirun --oversubscribe -np 2 "$SPRAYBED" run "$case" -o "$tmp/s2" "${spr[@]}" 2>"$tmp/errs"; rc=$?
check "2 ranks with the spray: exit 0, the tracked events account for the deposits" \
  "[ $rc -eq 0 ] && grep -q 'they account for the deposited water and solids' '$tmp/errs'"
check "2 ranks with the spray: one track file per rank, stats reads both" \
  "[ -s '$tmp/s2/track_0000.h5' ] && [ -s '$tmp/s2/track_0001.h5' ] && '$SPRAYBED' stats '$tmp/s2' >'$tmp/stats2' 2>&1"
check "2 ranks with the spray: water, solids and energy balances close (1e-9, 1e-9, 1e-6)" \
  "python3 -c \"import json,sys; b=json.load(open('$tmp/s2/balance.json')); sys.exit(not (b['parcels']['deposited'] > 1000 and abs(b['water']['relative_error']) < 1e-9 and abs(b['solids']['relative_error']) < 1e-9 and abs(b['energy']['relative_error']) < 1e-6))\""
timeout 120 mpirun --oversubscribe -np 2 "$SPRAYBED" run "$case" -o "$tmp/d2" "${sets[@]}" --petsc "-dem_processors 2,1,1" 2>"$tmp/errd"; rc=$?
check "2 ranks with -dem_processors: refused with one line" \
  "[ $rc -eq 2 ] && [ \$(grep -c 'error:' '$tmp/errd') -eq 1 ] && grep -q 'dem_processors is for DEM-only runs' '$tmp/errd'"
exit $fail
