#!/usr/bin/env bash
# spraybed campaign --until-se X --model M --max-time T (issue 22): a finished run is
# extended from its checkpoint ('run --restart' with a later time.end) while the run's
# sampling SE of M's prediction is above X, to at most T; the line printed after each
# run has the SE that 'predict' gives for the run as it then is.  The demo case,
# shortened to hundredths of a second, with the track windows over the whole run.
source "$(dirname "$0")/lib/prelude.bash"
demo="$SRC/cases/demo/demo.cfg"
printf 'id,spray.rate\nr,2.4 g/min\n' >"$tmp/plan.csv"
# a mapping of impact moments only (the dry-outs of 0.03 s are too few for an SE)
cat >"$tmp/model.json" <<'EOF'
{"format": "spraybed-model", "version": 1, "method": "published", "target": "Sa",
 "target_unit": "um", "features": ["mu0_x_s_imp", "mu0_v_imp"], "intercept": 1.0,
 "coefficients": {"mu0_x_s_imp": 20.0, "mu0_v_imp": 1.0}, "range_note": "a test mapping"}
EOF
short=(--set 'time.end=0.03 s' --set 'track.t_evap_window=0 s' --set 'track.impact_window=0 s'
       --set 'time.checkpoint_interval=0.01 s' --set 'time.snapshot_interval=0.03 s')
until=(--model "$tmp/model.json" --until-se 0.0001)

# the SE that predict gives for a run directory (parts.run.sd)
se_of() {
  "$SPRAYBED" predict "$tmp/model.json" "$1" --json 2>/dev/null |
    python3 -c 'import json,sys; print(json.load(sys.stdin)["predictions"][0]["parts"]["run"]["sd"])'
}
end_of() { sed -n 's/^ *end = "\(.*\) s";/\1/p' "$1/restart.cfg"; }

# --- within one campaign: run to 0.03 s, SE above the target: extended to --max-time -----
"$SPRAYBED" campaign "$tmp/plan.csv" "$demo" -o "$tmp/a" "${short[@]}" "${until[@]}" \
  --max-time '0.05 s' >"$tmp/a.out" 2>"$tmp/a.err"
rc=$?
cat "$tmp/a.err"
check "in-loop: exit 0" "[ $rc = 0 ]"
check "in-loop: extension 1 to 0.05 s (capped at --max-time)" \
  "grep -q 'run-r at t = 0.03 s: SE(Sa) = .* > 0.0001 (needs about .* s, SE ~ 1/sqrt(T)): extension 1 to 0.05 s from its checkpoint' '$tmp/a.err'"
check "in-loop: stops at --max-time, not met" \
  "grep -q 'run-r at t = 0.05 s: SE(Sa) = .* > 0.0001 at --max-time; not met' '$tmp/a.err'"
check "in-loop: the run continued with run --restart" \
  "grep -q 'restart from .*checkpoint_' '$tmp/a/logs/run-r-extension-1.log' && [ \"\$(end_of '$tmp/a/run-r')\" = 0.05 ]"
check "in-loop: run.json finished" "grep -q '\"status\": \"finished\"' '$tmp/a/run-r/run.json'"
# the printed SE is predict's for the extended run (4 significant digits printed)
printed=$(sed -n 's/.*run-r at t = 0.05 s: SE(Sa) = \([^ ]*\) um.*/\1/p' "$tmp/a.err")
se=$(se_of "$tmp/a/run-r")
echo "  printed SE at 0.05 s: $printed um, predict's: $se um"
check "in-loop: the printed SE is predict's" \
  "python3 -c 'import sys; a, b = float(sys.argv[1]), float(sys.argv[2]); sys.exit(abs(a - b) > 5e-4 * b)' '$printed' '$se'"
# the table was computed again after the extension: it equals stats --csv of the run now
"$SPRAYBED" stats "$tmp/a/run-r" --csv 2>/dev/null | tail -1 | cut -d, -f2- >"$tmp/a.now"
tail -1 "$tmp/a/stats.csv" | cut -d, -f2- >"$tmp/a.table"
check "in-loop: the joined table holds the extended run's statistics" "cmp -s '$tmp/a.now' '$tmp/a.table'"

# --- again with the same arguments: at --max-time, nothing more to run --------------
"$SPRAYBED" campaign "$tmp/plan.csv" "$demo" -o "$tmp/a" "${short[@]}" "${until[@]}" \
  --max-time '0.05 s' >/dev/null 2>"$tmp/a2.err"
check "again: exit 0, skipped, not extended" \
  "grep -q 'skipped  run-r' '$tmp/a2.err' && ! grep -q 'extension' '$tmp/a2.err' && [ \"\$(end_of '$tmp/a/run-r')\" = 0.05 ]"
# a target the run meets: skipped, 'target met'
"$SPRAYBED" campaign "$tmp/plan.csv" "$demo" -o "$tmp/a" "${short[@]}" --model "$tmp/model.json" \
  --until-se 100 --max-time '1 s' >/dev/null 2>"$tmp/a3.err"
check "a met target: skipped, target met" \
  "grep -q 'SE(Sa) = .* <= 100: target met' '$tmp/a3.err' && grep -q 'skipped  run-r' '$tmp/a3.err'"

# --- a finished campaign asked later for a smaller SE: extended from where it ended ----
"$SPRAYBED" campaign "$tmp/plan.csv" "$demo" -o "$tmp/b" "${short[@]}" >/dev/null 2>&1
"$SPRAYBED" campaign "$tmp/plan.csv" "$demo" -o "$tmp/b" "${short[@]}" "${until[@]}" \
  --max-time '0.04 s' >/dev/null 2>"$tmp/b.err"
rc=$?
check "resumed: exit 0, extended to 0.04 s" \
  "[ $rc = 0 ] && grep -q 'finished before: extended (--until-se)' '$tmp/b.err' && [ \"\$(end_of '$tmp/b/run-r')\" = 0.04 ]"

# --- user errors --------------------------------------------------------------------
"$SPRAYBED" campaign "$tmp/plan.csv" "$demo" -o "$tmp/c" --set 'time.end=0.03 s' "${until[@]}" \
  --max-time '5 s' >/dev/null 2>"$tmp/c.err"
rc=$?
check "a fixed-length window is refused before anything runs" \
  "[ $rc = 2 ] && grep -q 'track.t_evap_window = 3.* s is shorter than --max-time 5.* s' '$tmp/c.err' && [ ! -d '$tmp/c/run-r' ]"
"$SPRAYBED" campaign "$tmp/plan.csv" "$demo" -o "$tmp/c" --until-se 0.1 >/dev/null 2>"$tmp/c.err"
check "--until-se without --model: one line" \
  "[ \$? = 2 ] && grep -q 'needs --model MODEL.json' '$tmp/c.err' && [ \$(wc -l <'$tmp/c.err') = 1 ]"
"$SPRAYBED" campaign "$tmp/plan.csv" "$demo" -o "$tmp/c" --max-time '1 s' >/dev/null 2>"$tmp/c.err"
check "--max-time without --until-se" "grep -q 'go with --until-se' '$tmp/c.err'"
sed 's/mu0_v_imp/p50_v_imp/g' "$tmp/model.json" >"$tmp/pct.json"
"$SPRAYBED" campaign "$tmp/plan.csv" "$demo" -o "$tmp/c" --model "$tmp/pct.json" \
  --until-se 0.1 --max-time '1 s' "${short[@]}" >/dev/null 2>"$tmp/c.err"
check "a model with a feature that is not a moment is refused before anything runs" \
  "grep -q \"feature 'p50_v_imp' of .* is not a moment\" '$tmp/c.err' && [ ! -d '$tmp/c/run-r' ]"
exit $fail
