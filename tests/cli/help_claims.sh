#!/usr/bin/env bash
# The help text tells the truth (issue 23): every command listed by `spraybed --help` has
# a usage text, the same from `help CMD` and `CMD --help`, exit 0; and the statements of
# the top-level help that a short run can check: `run` runs a spraying case ("CFD-DEM
# with the spray") and writes its tracked events; a closed standard output ends a command
# quietly with status 0; a user error is one line with exit 2.
source "$(dirname "$0")/lib/prelude.bash"
"$SPRAYBED" --help >"$tmp/top" 2>&1; rc=$?
check "spraybed --help exits 0" "[ $rc -eq 0 ]"
cmds=$(awk '/^commands:/{on=1; next} on && /^  [a-z]/{print $1} on && /^$/{exit}' "$tmp/top")
check "the command list is not empty" "[ -n '$cmds' ]"
for c in $cmds; do
  [ "$c" = help ] && continue
  "$SPRAYBED" "$c" --help >"$tmp/a" 2>&1; r1=$?
  "$SPRAYBED" help "$c" >"$tmp/b" 2>&1; r2=$?
  check "$c: --help and help $c exit 0 with the same usage text" \
    "[ $r1 -eq 0 ] && [ $r2 -eq 0 ] && grep -q '^usage: spraybed $c' '$tmp/a' && cmp -s '$tmp/a' '$tmp/b'"
done
check "the help says run simulates with the spray" "grep -q 'run .*CFD-DEM with the spray' '$tmp/top'"
"$SPRAYBED" run "$SRC/cases/demo/demo.cfg" -o "$tmp/r" --set 'time.end=0.01 s' >/dev/null 2>"$tmp/err"; rc=$?
check "'run ... with the spray': a spraying case runs and records impacts" \
  "[ $rc -eq 0 ] && grep -q '\"status\": \"finished\"' '$tmp/r/run.json' && ls '$tmp/r'/track_*.h5 >/dev/null 2>&1"
"$SPRAYBED" --help | head -1 >"$tmp/h1" 2>"$tmp/h1e"; rc=${PIPESTATUS[0]}
check "'a closed standard output ends a command quietly with status 0'" \
  "[ $rc -eq 0 ] && [ \$(wc -l <'$tmp/h1') -eq 1 ] && [ ! -s '$tmp/h1e' ]"
"$SPRAYBED" check "$tmp/does-not-exist.cfg" >/dev/null 2>"$tmp/e2"; rc=$?
check "'2 user error (one line)'" "[ $rc -eq 2 ] && [ \$(wc -l <'$tmp/e2') -eq 1 ]"
exit $fail
