#!/usr/bin/env bash
# A checkpoint written on 2 ranks continued on 1 and on 4 ranks (issue 20,
# docs/checkpoint.md "Another rank count"): the demo with its spray, 20 CFD steps on 2
# ranks, then 20 more on 1 rank and on 4 (oversubscribed), against the uninterrupted
# 40 steps on 2 ranks.  Not bit for bit (the parcels, gas cells and droplets are
# redistributed, the pressure preconditioner is set up afresh), so the assertions are:
# the water, solids and energy balances close at the tolerances of the 2-rank spray test
# (run_coupled_mpi.sh: 1e-9, 1e-9, 1e-6), the tracked impacts continue: their count, and
# the mean impact velocity, differ from the uninterrupted run's by no more than two seeds'
# runs differ (seed 1 against seed 2, both uninterrupted), or by 2 sqrt(n) when the seeds
# happen to differ by less (a Poisson floor: the comparison can fail when the
# continuation lost or doubled droplets or deposits; a true continuation can exceed the
# seeds' difference only when the two seeds happen to agree to better than the floor);
# `stats` and `export` read the 4 track files, and every rank's file names the 4.
source "$(dirname "$0")/lib/prelude.bash"
mpi() { timeout 300 mpirun --oversubscribe -np "$1" "$SPRAYBED" "${@:2}"; }
demo="$SRC/cases/demo/demo.cfg"
cpl=(--set 'time.monitor_interval=0.005 s' --set 'time.snapshot_interval=0.01 s'
     --set 'time.checkpoint_interval=0.01 s')

mpi 2 run "$demo" -o "$tmp/a" "${cpl[@]}" --set 'time.end=0.02 s' 2>/dev/null
"$SPRAYBED" run "$demo" -o "$tmp/s2" "${cpl[@]}" --set 'time.end=0.02 s' --set seed=2 2>/dev/null
mpi 2 run "$demo" -o "$tmp/b" "${cpl[@]}" --set 'time.end=0.01 s' 2>/dev/null
cp -r "$tmp/b" "$tmp/b4"

"$SPRAYBED" run --restart "$tmp/b" --set 'time.end=0.02 s' 2>"$tmp/b.err"; rc1=$?
check "2 ranks continued on 1: exit 0, the log says the state is redistributed" \
  "[ $rc1 -eq 0 ] && grep -q 'was written on 2 ranks, this run has 1: .*redistributed' '$tmp/b.err'"
mpi 4 run --restart "$tmp/b4" --set 'time.end=0.02 s' 2>"$tmp/b4.err"; rc4=$?
check "2 ranks continued on 4: exit 0, a checkpoint of 4 parts" \
  "[ $rc4 -eq 0 ] && [ -s '$tmp/b4/checkpoint_40.rank3.h5' ] && grep -q 'this run has 4' '$tmp/b4.err'"

balances() { python3 -c "
import json, sys
b = json.load(open(sys.argv[1]))
ok = abs(b['relative_error']) < 1e-9 and abs(b['solids_relative_error']) < 1e-9 \
  and abs(b['energy_relative_error']) < 1e-6 and abs(b['gas_vapour_relative_error']) < 1e-9 \
  and b['water_sprayed'] > 0 and b['time'] == 0.02
sys.exit(not ok)" "$1"; }
check "on 1 rank: water, solids and energy balances close (1e-9, 1e-9, 1e-6)" "balances '$tmp/b/balance.json'"
check "on 4 ranks: water, solids and energy balances close (1e-9, 1e-9, 1e-6)" "balances '$tmp/b4/balance.json'"
# the sprayed water over the whole run: rank 0 carries the writers' totals on
check "sprayed water equal to the uninterrupted run's to 1e-6 on 1 and 4 ranks" "python3 -c \"
import json, sys
a, b, c = (json.load(open(p))['water_sprayed'] for p in ('$tmp/a/balance.json', '$tmp/b/balance.json', '$tmp/b4/balance.json'))
sys.exit(not (abs(b / a - 1) < 1e-6 and abs(c / a - 1) < 1e-6))\""

# the tracked impacts (stats reads every track file)
for d in a s2 b b4; do "$SPRAYBED" stats "$tmp/$d" >"$tmp/$d.stats" 2>/dev/null || echo "stats $d failed"; done
imp() { sed -n 's/.* track files\{0,1\}, \([0-9]*\) impacts.*/\1/p' "$1"; }
vmean() { awk '$1 == "mu0_v_imp" { print $3 }' "$1"; }
check "stats reads the 4 track files of the continuation on 4 ranks" "grep -q '4 track files' '$tmp/b4.stats'"
check "impact counts and mean impact speed within the spread of two seeds" "python3 -c \"
import math, sys
n = {d: int(x) for d, x in zip(('a', 's2', 'b', 'b4'), sys.argv[1:5])}
v = {d: float(x) for d, x in zip(('a', 's2', 'b', 'b4'), sys.argv[5:9])}
tn = max(abs(n['s2'] - n['a']), 2 * math.sqrt(n['a']))
tv = max(abs(v['s2'] - v['a']), 2 * v['a'] / math.sqrt(n['a']))
ok = n['a'] > 1000 and all(abs(n[d] - n['a']) <= tn and abs(v[d] - v['a']) <= tv for d in ('b', 'b4'))
print(n, v, tn, tv)
sys.exit(not ok)\" $(imp "$tmp/a.stats") $(imp "$tmp/s2.stats") $(imp "$tmp/b.stats") $(imp "$tmp/b4.stats") \
  $(vmean "$tmp/a.stats") $(vmean "$tmp/s2.stats") $(vmean "$tmp/b.stats") $(vmean "$tmp/b4.stats")"
"$SPRAYBED" export "$tmp/b4" --csv >"$tmp/e4.csv" 2>/dev/null
check "export reads every file of the continuation (as many rows as stats counts)" \
  "[ \$((\$(wc -l <'$tmp/e4.csv') - 1)) -eq $(imp "$tmp/b4.stats") ]"

exit $fail
