#!/usr/bin/env bash
# A DEM-only checkpoint written on 2 ranks continued on 1 and on 3 ranks (issue 20,
# docs/checkpoint.md "Another rank count"): 100 DEM steps of a 1,552-parcel bed on 2
# ranks, then 100 more on 1 and on 3, against the uninterrupted 200 on 2.  The parcels
# move to their new owners with their contact history by id and the lists are rebuilt,
# so the runs agree to round-off growing with the bed's chaos, not bit for bit: the last
# row of monitors.csv (kinetic and elastic energy, contacts, overlaps) within 1e-3
# relative of the uninterrupted run's, the parcel count equal.
source "$(dirname "$0")/lib/prelude.bash"
mpi() { timeout 300 mpirun --oversubscribe -np "$1" "$SPRAYBED" "${@:2}"; }
gf3="$SRC/cases/gf3/gf3-ref.cfg"
dem=(--set gas.enabled=false --set 'spray.rate=0 g/min' --set 'bed.mass=0.02 kg' --set 'dem.agitation=0.2 m/s'
     --set 'time.monitor_interval=0.005 s' --set 'time.snapshot_interval=0.01 s' --set 'time.checkpoint_interval=0.01 s')
mpi 2 run "$gf3" -o "$tmp/a" "${dem[@]}" --set 'time.end=0.02 s' 2>/dev/null
mpi 2 run "$gf3" -o "$tmp/b" "${dem[@]}" --set 'time.end=0.01 s' 2>/dev/null
cp -r "$tmp/b" "$tmp/b3"
"$SPRAYBED" run --restart "$tmp/b" --set 'time.end=0.02 s' 2>"$tmp/b.err"; rc1=$?
mpi 3 run --restart "$tmp/b3" --set 'time.end=0.02 s' 2>"$tmp/b3.err"; rc3=$?
check "continued on 1 and on 3 ranks: exit 0, the redistribution said" \
  "[ $rc1 -eq 0 ] && [ $rc3 -eq 0 ] && grep -q 'this run has 1' '$tmp/b.err' && grep -q 'this run has 3' '$tmp/b3.err'"
close() { python3 -c "
import csv, sys
rows = [list(csv.reader(open(p)))[-1] for p in sys.argv[1:3]]
a, b = ([float(x) for x in r[:8]] for r in rows)
ok = a[0] == b[0] == 0.02 and all(abs(x - y) <= 1e-3 * max(abs(x), 1e-300) for x, y in zip(a[1:], b[1:]))
print(a, b); sys.exit(not ok)" "$1" "$2"; }
check "on 1 rank: the last monitors within 1e-3 of the uninterrupted run's" "close '$tmp/a/monitors.csv' '$tmp/b/monitors.csv'"
check "on 3 ranks: the last monitors within 1e-3 of the uninterrupted run's" "close '$tmp/a/monitors.csv' '$tmp/b3/monitors.csv'"
check "every parcel is there: particles_final.csv has as many rows" \
  "[ \$(wc -l <'$tmp/a/particles_final.csv') -eq \$(wc -l <'$tmp/b/particles_final.csv') ] && [ \$(wc -l <'$tmp/a/particles_final.csv') -eq \$(wc -l <'$tmp/b3/particles_final.csv') ]"
exit $fail
