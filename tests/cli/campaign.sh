#!/usr/bin/env bash
# spraybed campaign: validation of every row, N at a time, resume, SIGTERM and restart.
# The runs are a fake 'spraybed run' (--program) that writes a synthetic run directory
# (run.json, stats.csv with numbers derived from the row's --set values).
set -u
SPRAYBED=${SPRAYBED:?path of the spraybed program}
SRC=${SB_SOURCE_DIR:-.}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
base="$SRC/cases/gf3/gf3-ref.cfg"
ok=0; fail=0
pass() { echo "ok   $1"; ok=$((ok + 1)); }
bad() { echo "FAIL $1"; fail=$((fail + 1)); }

cat >"$tmp/fake-run" <<'EOF'
#!/usr/bin/env bash
# fake 'spraybed run CASE -o DIR [--force] [--set K=V]...' and 'spraybed run --restart DIR':
# like the real one, SIGTERM leaves a checkpoint, restart.cfg (here: the --set values) and
# run.json "interrupted"; --restart continues from there
[ "$1" = run ] || { echo "fake: not run" >&2; exit 2; }
S=$FAKE_STATE
if [ "$2" = --restart ]; then
  dir=$3; [ $# = 3 ] || { echo "fake: --restart takes no more arguments" >&2; exit 2; }
  [ -e "$dir/restart.cfg" ] && ls "$dir"/checkpoint_*.h5 >/dev/null 2>&1 || { echo "fake: $dir cannot restart" >&2; exit 2; }
  mapfile -t sets <"$dir/restart.cfg"
  id=${dir##*/run-}
  echo "restart $id" >>"$S/log"
else
shift; base=$1; shift; dir=""; force=0; sets=()
while [ $# -gt 0 ]; do
  case $1 in
    -o) dir=$2; shift 2 ;;
    --force) force=1; shift ;;
    --set) sets+=("$2"); shift 2 ;;
    *) echo "fake: unknown $1" >&2; exit 2 ;;
  esac
done
id=${dir##*/run-}
if [ -e "$dir/run.json" ] && [ $force = 0 ]; then echo "fake: $dir exists" >&2; exit 2; fi
[ -e "$dir" ] && [ ! -e "$dir/run.json" ] && { echo "fake: $dir is no run directory" >&2; exit 2; }
rm -rf "$dir"; mkdir -p "$dir"
echo "start $id" >>"$S/log"
fi
echo $$ >>"$S/pids"
echo '{"status": "running"}' >"$dir/run.json"
[ -e "$dir/restart.cfg" ] || printf '%s\n' "${sets[@]}" >"$dir/restart.cfg"
trap 'rm -f "$S/running/$id"; touch "$dir/checkpoint_1.h5"; echo "{\"status\": \"interrupted\", \"reason\": \"SIGTERM\"}" >"$dir/run.json"; exit 2' TERM
touch "$S/running/$id"; ls "$S/running" | wc -l >>"$S/concurrency" # after the trap: a running job leaves a checkpoint
sleep "${FAKE_SLEEP:-0.2}" &
wait $!
rm -f "$S/running/$id"
if [ "$id" = "${FAKE_FAIL_ONCE:-}" ] && [ ! -e "$S/failed-$id" ]; then
  touch "$S/failed-$id"
  echo '{"status": "failed", "reason": "fake failure"}' >"$dir/run.json"; exit 1
fi
if [ "$id" = "${FAKE_NO_STATS:-}" ]; then echo '{"status": "finished"}' >"$dir/run.json"; echo "end $id" >>"$S/log"; exit 0; fi
h=$(printf '%s\n' "${sets[@]}" | cksum | cut -d' ' -f1)
{ echo "id,n_t_evap,mu0_t_evap,mu1_t_evap,mu2_t_evap,n_x_s_imp,mu0_x_s_imp,mu1_x_s_imp,mu2_x_s_imp,n_v_imp,mu0_v_imp,mu1_v_imp,mu2_v_imp"
  awk -v h="$h" -v id="run-$id" 'BEGIN { printf "%s,%d,%.6g,%.6g,%.6g,%d,%.6g,%.6g,%.6g,%d,%.6g,%.6g,%.6g\n", id,
    100 + h % 50, (h % 997) / 100, (h % 89) / 1000, (h % 13) / 1e4, 200 + h % 7, 0.3 + (h % 61) / 1000,
    (h % 17) / 1e4, (h % 5) / 1e6, 300 + h % 11, (h % 83) / 10, (h % 29) / 100, (h % 3) / 1000 }'
} >"$dir/stats.csv"
echo '{"status": "finished"}' >"$dir/run.json"
echo "end $id" >>"$S/log"
EOF
chmod +x "$tmp/fake-run"

cat >"$tmp/plan.csv" <<'EOF'
# a small plan: comment lines are skipped
id,spray.rate,gas.inlet_temperature
a,10 g/min,85 degC
b,15 g/min,85 degC
c,20 g/min,85 degC
d,10 g/min,50 degC
e,15 g/min,50 degC
f,20 g/min,50 degC
EOF

newstate() { S="$tmp/state-$1"; rm -rf "$S"; mkdir -p "$S/running"; : >"$S/log"; : >"$S/pids"; echo "$S"; }
starts() { grep -c "^start $2\$" "$1/log"; }
table_ok() { # every row of DIR/stats.csv is a finished run; ids are plan ids
  python3 - "$1" <<'PY'
import csv, json, sys, os
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/stats.csv")))
for r in rows:
    assert json.load(open(f"{d}/run-{r['id']}/run.json"))["status"] == "finished", r["id"]
    assert r["id"] in "abcdef", r["id"]
print(f"     {len(rows)} rows: {' '.join(r['id'] for r in rows)}")
PY
}

# --- an uninterrupted campaign, 2 at a time
S=$(newstate ref)
FAKE_STATE=$S FAKE_SLEEP=0.4 "$SPRAYBED" campaign "$tmp/plan.csv" "$base" -o "$tmp/ref" --jobs 2 \
  --program "$tmp/fake-run" >"$tmp/ref.out" 2>"$tmp/ref.err" && pass "campaign of 6 rows ran" || { bad "campaign ran"; cat "$tmp/ref.err"; }
[ "$(grep -c '^start' "$S/log")" = 6 ] && pass "6 runs started" || bad "runs started: $(grep -c '^start' "$S/log")"
max=$(sort -n "$S/concurrency" | tail -1)
[ "$max" = 2 ] && pass "--jobs 2: at most 2 at a time (and 2 were)" || bad "--jobs 2: max concurrency $max"
[ "$(grep -c 'campaign: started' "$tmp/ref.err")" = 6 ] && [ "$(grep -c 'campaign: finished' "$tmp/ref.err")" = 6 ] \
  && pass "progress: one line per started and per finished run" || bad "progress lines"
[ "$(wc -l <"$tmp/ref/stats.csv")" = 7 ] && head -1 "$tmp/ref/stats.csv" | grep -q '^id,n_t_evap,mu0_t_evap' \
  && pass "stats.csv: header and 6 rows" || bad "stats.csv: $(cat "$tmp/ref/stats.csv")"
cut -d, -f1 "$tmp/ref/stats.csv" | tr '\n' ' ' | grep -q '^id a b c d e f $' && pass "table ids are the plan's, in plan order" || bad "ids: $(cut -d, -f1 "$tmp/ref/stats.csv" | tr '\n' ' ')"
[ -s "$tmp/ref/logs/run-a.log" ] || [ -e "$tmp/ref/logs/run-a.log" ] && pass "a log per run" || bad "logs"

# --- resume: nothing left to do
: >"$S/log"
FAKE_STATE=$S "$SPRAYBED" campaign "$tmp/plan.csv" "$base" -o "$tmp/ref" --jobs 2 --program "$tmp/fake-run" >/dev/null 2>"$tmp/again.err" \
  && [ ! -s "$S/log" ] && [ "$(grep -c 'skipped' "$tmp/again.err")" = 6 ] && pass "finished rows are skipped" || bad "re-run of a finished campaign"

# --- a failed row is re-run the next time, the others are not
S=$(newstate fail)
FAKE_STATE=$S FAKE_FAIL_ONCE=c "$SPRAYBED" campaign "$tmp/plan.csv" "$base" -o "$tmp/fail" --jobs 3 --program "$tmp/fake-run" >/dev/null 2>"$tmp/fail.err"
rc=$?
[ $rc = 2 ] && grep -q "1 of 6 runs failed (run-c)" "$tmp/fail.err" && pass "a failed run: exit 2, named" || bad "failed run: rc $rc $(tail -1 "$tmp/fail.err")"
[ "$(wc -l <"$tmp/fail/stats.csv")" = 6 ] && pass "table without the failed row" || bad "table after failure"
: >"$S/log"
FAKE_STATE=$S FAKE_FAIL_ONCE=c "$SPRAYBED" campaign "$tmp/plan.csv" "$base" -o "$tmp/fail" --jobs 3 --program "$tmp/fake-run" >/dev/null 2>"$tmp/fail2.err" \
  && [ "$(grep -c '^start' "$S/log")" = 1 ] && [ "$(starts "$S" c)" = 1 ] && pass "the failed row alone runs again (--force)" || bad "retry of the failed row: $(cat "$S/log")"
cmp -s "$tmp/fail/stats.csv" "$tmp/ref/stats.csv" && pass "then the table equals the uninterrupted one" || bad "table after retry differs"

# --- SIGTERM in the middle, then start again (the issue's acceptance test)
S=$(newstate term)
FAKE_STATE=$S FAKE_SLEEP=0.6 "$SPRAYBED" campaign "$tmp/plan.csv" "$base" -o "$tmp/term" --jobs 2 --program "$tmp/fake-run" >/dev/null 2>"$tmp/term.err" &
cpid=$!
for _ in $(seq 1 200); do [ "$(grep -c '^end' "$S/log")" -ge 2 ] && [ "$(ls "$S/running" | wc -l)" -ge 1 ] && break; sleep 0.05; done
kill -TERM $cpid
wait $cpid
rc=$?
[ $rc = 2 ] && grep -q "stopped by a signal" "$tmp/term.err" && pass "SIGTERM: campaign stops, exit 2, says how to go on" || bad "SIGTERM: rc $rc $(tail -2 "$tmp/term.err")"
alive=0; while read -r p; do kill -0 "$p" 2>/dev/null && alive=$((alive + 1)); done <"$S/pids"
[ $alive = 0 ] && pass "no run left behind after SIGTERM" || bad "$alive runs still alive"
done1=$(grep '^end' "$S/log" | cut -d' ' -f2 | sort | tr '\n' ' ')
n1=$(grep -c '^end' "$S/log")
table_ok "$tmp/term" && [ "$(($(wc -l <"$tmp/term/stats.csv") - 1))" = "$n1" ] && pass "table after SIGTERM: the $n1 finished runs ($done1)" || bad "table after SIGTERM"
nfin=$(grep -l '"finished"' "$tmp"/term/run-*/run.json 2>/dev/null | wc -l)
[ "$nfin" = "$n1" ] && pass "no interrupted run counts as finished ($nfin finished)" || bad "finished run.json: $nfin, ends: $n1"
intids=$(grep -l '"interrupted"' "$tmp"/term/run-*/run.json 2>/dev/null | sed 's|.*/run-||; s|/run.json||' | tr '\n' ' ')
nint=$(echo $intids | wc -w)
[ "$nint" -ge 1 ] && pass "$nint runs interrupted with a checkpoint" || bad "no run.json says interrupted"
FAKE_STATE=$S FAKE_SLEEP=0.1 "$SPRAYBED" campaign "$tmp/plan.csv" "$base" -o "$tmp/term" --jobs 2 --program "$tmp/fake-run" >/dev/null 2>"$tmp/term2.err" \
  && pass "restart finished" || { bad "restart"; cat "$tmp/term2.err"; }
rep=0; for id in $done1; do [ "$(starts "$S" "$id")" = 1 ] || rep=$((rep + 1)); done
[ $rep = 0 ] && pass "no finished row repeated" || bad "$rep finished rows repeated"
[ "$(grep -c '^end' "$S/log")" = 6 ] && pass "every row finished exactly once" || bad "ends: $(grep -c '^end' "$S/log")"
cont=0; for id in $intids; do [ "$(starts "$S" "$id")" = 1 ] && [ "$(grep -c "^restart $id\$" "$S/log")" = 1 ] && cont=$((cont + 1)); done
[ "$cont" = "$nint" ] && grep -q "interrupted before: continues from its checkpoint" "$tmp/term2.err" \
  && pass "the $nint interrupted runs ($intids) continued from their checkpoints (run --restart), not from the start" || bad "continued: $cont of $nint; $(cat "$S/log")"
cmp -s "$tmp/term/stats.csv" "$tmp/ref/stats.csv" && pass "the table equals the uninterrupted campaign's" || { bad "tables differ"; diff "$tmp/term/stats.csv" "$tmp/ref/stats.csv"; }

# --- SIGINT (Ctrl-C) stops it the same way
S=$(newstate int)
FAKE_STATE=$S FAKE_SLEEP=0.6 "$SPRAYBED" campaign "$tmp/plan.csv" "$base" -o "$tmp/int" --jobs 3 --program "$tmp/fake-run" >/dev/null 2>"$tmp/int.err" &
cpid=$!
for _ in $(seq 1 200); do [ "$(ls "$S/running" | wc -l)" -ge 3 ] && break; sleep 0.05; done
kill -INT $cpid
wait $cpid
rc=$?
alive=0; while read -r p; do kill -0 "$p" 2>/dev/null && alive=$((alive + 1)); done <"$S/pids"
[ $rc = 2 ] && grep -q "interrupt: stopping 3 runs" "$tmp/int.err" && [ $alive = 0 ] && pass "SIGINT: the 3 runs stopped, none left" || bad "SIGINT: rc $rc alive $alive $(tail -2 "$tmp/int.err")"
FAKE_STATE=$S FAKE_SLEEP=0.05 "$SPRAYBED" campaign "$tmp/plan.csv" "$base" -o "$tmp/int" --jobs 3 --program "$tmp/fake-run" >/dev/null 2>"$tmp/int2.err" \
  && cmp -s "$tmp/int/stats.csv" "$tmp/ref/stats.csv" && pass "after SIGINT, a restart gives the uninterrupted table" || { bad "restart after SIGINT"; cat "$tmp/int2.err"; }

# --- a run that finishes without statistics: left out, named, the others joined
S=$(newstate nostats)
FAKE_STATE=$S FAKE_NO_STATS=b "$SPRAYBED" campaign "$tmp/plan.csv" "$base" -o "$tmp/nostats" --jobs 3 --program "$tmp/fake-run" >/dev/null 2>"$tmp/nostats.err"
rc=$?
[ $rc = 2 ] && [ "$(grep -c '^end' "$S/log")" = 6 ] && grep -q "1 finished run without statistics.*run 'b': .*no track files" "$tmp/nostats.err" \
  && [ "$(cut -d, -f1 "$tmp/nostats/stats.csv" | tr '\n' ' ')" = "id a c d e f " ] && pass "a finished run without statistics: named, the 5 others joined" \
  || bad "no statistics: rc $rc $(tail -2 "$tmp/nostats.err")"

# --- one campaign per directory at a time
S=$(newstate lock)
FAKE_STATE=$S FAKE_SLEEP=0.5 "$SPRAYBED" campaign "$tmp/plan.csv" "$base" -o "$tmp/lock" --jobs 1 --program "$tmp/fake-run" >/dev/null 2>&1 &
lpid=$!
for _ in $(seq 1 200); do [ -s "$S/log" ] && break; sleep 0.05; done
"$SPRAYBED" campaign "$tmp/plan.csv" "$base" -o "$tmp/lock" --program "$tmp/fake-run" >/dev/null 2>"$tmp/lock.err"
rc=$?
kill -TERM $lpid; wait $lpid
[ $rc = 2 ] && grep -q "another campaign is running in this directory" "$tmp/lock.err" && pass "a second campaign in the same directory is refused" || bad "lock: rc $rc $(cat "$tmp/lock.err")"

# --- each run under mpirun -np N (a stand-in launcher that records and runs the rest)
cat >"$tmp/fake-mpirun" <<'EOF'
#!/usr/bin/env bash
echo "$*" >>"$FAKE_STATE/mpirun"
[ "$1" = -np ] || exit 3
shift 2; exec "$@"
EOF
chmod +x "$tmp/fake-mpirun"
S=$(newstate np)
FAKE_STATE=$S "$SPRAYBED" campaign "$tmp/plan.csv" "$base" -o "$tmp/np" --np 3 --mpiexec "$tmp/fake-mpirun" \
  --program "$tmp/fake-run" --jobs 6 >/dev/null 2>&1 && [ "$(grep -c '^-np 3 .*fake-run run ' "$S/mpirun")" = 6 ] \
  && cmp -s "$tmp/np/stats.csv" "$tmp/ref/stats.csv" && pass "--np 3: every run under the launcher, same table" || bad "--np"

# --- --dry-run: validates, prints command lines, runs nothing
"$SPRAYBED" campaign "$tmp/plan.csv" "$base" -o "$tmp/dry" --dry-run --program "$tmp/fake-run" >"$tmp/dry.out" 2>&1
[ $? = 0 ] && [ ! -e "$tmp/dry" ] && [ "$(grep -c "fake-run run .*--set 'spray.rate=10 g/min'" "$tmp/dry.out")" = 2 ] \
  && pass "--dry-run prints 6 command lines and runs nothing" || { bad "--dry-run"; cat "$tmp/dry.out"; }

# --- a bad row: one line naming the plan file and line, nothing runs
sed 's/^e,15 g\/min/e,15 kg/' "$tmp/plan.csv" >"$tmp/bad.csv"
S=$(newstate bad)
FAKE_STATE=$S "$SPRAYBED" campaign "$tmp/bad.csv" "$base" -o "$tmp/bad" --program "$tmp/fake-run" >/dev/null 2>"$tmp/bad.err"
rc=$?
[ $rc = 2 ] && [ "$(wc -l <"$tmp/bad.err")" = 1 ] && grep -q "^spraybed: error: $tmp/bad.csv:7: row 'e': " "$tmp/bad.err" \
  && [ ! -s "$S/log" ] && pass "bad unit in row e: one line naming bad.csv:7, nothing ran" || bad "bad row: rc $rc $(cat "$tmp/bad.err")"
printf 'id,spray.rate\nx,10 g/min\nx,12 g/min\n' >"$tmp/dup.csv"
"$SPRAYBED" campaign "$tmp/dup.csv" "$base" -o "$tmp/dup" --program "$tmp/fake-run" 2>"$tmp/dup.err" >/dev/null
[ $? = 2 ] && grep -q "dup.csv:3: id 'x' is used already on line 2" "$tmp/dup.err" && pass "duplicate id named" || bad "duplicate id: $(cat "$tmp/dup.err")"
printf 'id,spray.no_such_key\nx,1\n' >"$tmp/key.csv"
"$SPRAYBED" campaign "$tmp/key.csv" "$base" -o "$tmp/key" --program "$tmp/fake-run" 2>"$tmp/key.err" >/dev/null
[ $? = 2 ] && grep -q "key.csv:2: row 'x': .*no_such_key" "$tmp/key.err" && pass "unknown key named with plan line" || bad "unknown key: $(cat "$tmp/key.err")"
printf 'id,spray.rate\n../x,10 g/min\n' >"$tmp/id.csv"
"$SPRAYBED" campaign "$tmp/id.csv" "$base" -o "$tmp/id" --program "$tmp/fake-run" 2>"$tmp/id.err" >/dev/null
[ $? = 2 ] && grep -q "id.csv:2: id '../x' cannot name a run directory" "$tmp/id.err" && pass "unsafe id refused" || bad "unsafe id: $(cat "$tmp/id.err")"
"$SPRAYBED" campaign "$SRC/cases/gf3/plan.csv" "$base" -o "$tmp/t2" --dry-run >"$tmp/t2.out" 2>&1 \
  && grep -q "^# 29 of 29 rows to run" "$tmp/t2.out" && pass "the shipped Table 2 plan: every row valid" || bad "Table 2 plan: $(tail -1 "$tmp/t2.out")"

# --- the reduced-cost cases and plans of docs/workflow.md
for c in "$SRC"/cases/gf3/reduced/*.cfg "$SRC"/cases/gf25/reduced/*.cfg; do
  "$SPRAYBED" check "$c" >/dev/null 2>&1 && pass "reduced case $(basename "$c") passes check" || bad "check $c"
done
"$SPRAYBED" campaign "$SRC/cases/gf3/reduced/plan.csv" "$SRC/cases/gf3/reduced/gf3-reduced.cfg" -o "$tmp/r3" --dry-run 2>&1 | grep -q "^# 9 of 9 rows" \
  && pass "reduced GF3 plan: 9 valid rows" || bad "reduced GF3 plan"
"$SPRAYBED" campaign "$SRC/cases/gf25/reduced/plan.csv" "$SRC/cases/gf25/reduced/gf25-reduced-120gmin-n1.cfg" -o "$tmp/r25" --dry-run 2>&1 | grep -q "^# 3 of 3 rows" \
  && pass "reduced GF25 nozzle plan: 3 valid rows" || bad "reduced GF25 plan"

# --- the real program: a spraying demo run interrupted by SIGTERM after its first checkpoint
# continues from it when the campaign is started again; the table equals an uninterrupted one
printf 'id,spray.rate\nr,2.4 g/min\n' >"$tmp/real.csv"
real=(--set 'time.end=0.1 s' --set 'time.checkpoint_interval=0.02 s' --set 'time.snapshot_interval=0.1 s')
"$SPRAYBED" campaign "$tmp/real.csv" "$SRC/cases/demo/demo.cfg" -o "$tmp/real0" "${real[@]}" >/dev/null 2>&1
"$SPRAYBED" campaign "$tmp/real.csv" "$SRC/cases/demo/demo.cfg" -o "$tmp/real1" "${real[@]}" >/dev/null 2>"$tmp/real1.err" &
cpid=$!
for _ in $(seq 1 600); do ls "$tmp"/real1/run-r/checkpoint_*.h5 >/dev/null 2>&1 && break; sleep 0.05; done
kill -TERM $cpid; wait $cpid; rc=$?
st=$(grep -o '"status": "[a-z]*"' "$tmp/real1/run-r/run.json" 2>/dev/null)
[ $rc = 2 ] && [ "$st" = '"status": "interrupted"' ] && pass "real run: SIGTERM leaves run.json interrupted" || bad "real run: rc $rc, $st"
"$SPRAYBED" campaign "$tmp/real.csv" "$SRC/cases/demo/demo.cfg" -o "$tmp/real1" "${real[@]}" >/dev/null 2>"$tmp/real2.err"; rc=$?
[ $rc = 0 ] && grep -q "run-r, interrupted before: continues from its checkpoint" "$tmp/real2.err" \
  && grep -q "restart from .*checkpoint_" "$tmp/real1/logs/run-r.log" && pass "real run: continued with run --restart" || bad "real run continued: rc $rc $(cat "$tmp/real2.err")"
[ -s "$tmp/real0/stats.csv" ] && cmp -s "$tmp/real0/stats.csv" "$tmp/real1/stats.csv" \
  && pass "real run: the table equals the uninterrupted campaign's" || bad "real run: tables differ"

echo "$ok passed, $fail failed"
[ $fail = 0 ]
