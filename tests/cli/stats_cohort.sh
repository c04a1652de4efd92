#!/usr/bin/env bash
# The Kaplan-Meier cohort of `spraybed stats` (films wetted in the t_evap window) does not
# depend on what the track files record of the impacts: a short demo run (0.1 s, t_evap
# window 0.08 s, impact window 0.02 s, dry threshold 1 droplet so that films dry and stay
# open) recorded with track.record = all, = windows (the default) and windows with
# track.impact_stride = 3 gives the same cohort, dried and censored counts and KM
# restricted mean, exactly.  Before the open_films table, the open films were found from
# the recorded wetting impacts and the windows-only runs missed those wetted before the
# impact window.  The censored count is the table's films with t_wet in the window plus
# the dry-outs with t_wet in the window and t_dry after its end (export --events).
source "$(dirname "$0")/lib/prelude.bash"
case="$SRC/cases/demo/demo.cfg"
sets=(--set 'time.end=0.1 s' --set 'time.monitor_interval=0.01 s' --set 'time.snapshot_interval=0 s'
      --set 'track.t_evap_window=0.08 s' --set 'track.impact_window=0.02 s' --set 'track.dry_threshold=1')
# KEY of the censoring object of stats --json on stdin
key() { sed -n '/"censoring": {/,/}/p' | sed -n "s/^ *\"$1\": \\(.*\\),\$/\\1/p"; }
for r in all windows stride; do
  extra=()
  [ $r = all ] && extra=(--set track.record=all)
  [ $r = stride ] && extra=(--set track.impact_stride=3)
  "$SPRAYBED" run "$case" -o "$tmp/$r" "${sets[@]}" "${extra[@]}" 2>"$tmp/$r.err"; rc=$?
  check "$r: demo run exits 0" "[ $rc -eq 0 ]"
  "$SPRAYBED" stats "$tmp/$r" --json >"$tmp/$r.json" 2>/dev/null
  check "$r: stats --json exits 0" "[ $? -eq 0 ]"
  for k in films dried censored km_restricted_mean open_from; do
    eval "${r}_$k=\$(key $k <'$tmp/$r.json')"
  done
  echo "  $r: films $(eval echo \$${r}_films), dried $(eval echo \$${r}_dried), censored $(eval echo \$${r}_censored), KM restricted mean $(eval echo \$${r}_km_restricted_mean) s"
done
check "the runs record differently (impacts: all > windows > stride)" \
  "[ \$(\"$SPRAYBED\" export '$tmp/all' | wc -l) -gt \$(\"$SPRAYBED\" export '$tmp/windows' | wc -l) ] &&
   [ \$(\"$SPRAYBED\" export '$tmp/windows' | wc -l) -gt \$(\"$SPRAYBED\" export '$tmp/stride' | wc -l) ]"
check "the cohort has dried and censored films" "[ '${all_dried:-0}' -gt 0 ] && [ '${all_censored:-0}' -gt 0 ]"
check "open films from the open_films table" "[ '$all_open_from' = '\"open_films\"' ] && [ '$windows_open_from' = '\"open_films\"' ]"
for r in windows stride; do
  for k in films dried censored km_restricted_mean; do
    a=$(eval echo "\$all_$k") b=$(eval echo "\$${r}_$k")
    check "$r: $k $b equals that of record = all ($a)" "[ -n '$a' ] && [ '$a' = '$b' ]"
  done
done
# censored = open films wetted in [t0, t1] + dry-outs wetted in it, dried after t1
w=$(sed -n '/"t_evap": {/,/]/p' "$tmp/windows.json" | tr -d ' \n' | sed 's/.*"window":\[\([^]]*\)\].*/\1/')
t0=${w%,*} t1=${w#*,}
for r in all windows; do
  "$SPRAYBED" export "$tmp/$r" --events open_films >"$tmp/$r.open.csv" 2>/dev/null
  check "$r: export --events open_films exits 0" "[ $? -eq 0 ]"
  "$SPRAYBED" export "$tmp/$r" --events dryouts >"$tmp/$r.dry.csv" 2>/dev/null
  n_open=$(awk -F, -v a="$t0" -v b="$t1" 'NR > 1 && $2 >= a && $2 <= b' "$tmp/$r.open.csv" | wc -l)
  n_late=$(awk -F, -v a="$t0" -v b="$t1" 'NR > 1 && $2 >= a && $2 <= b && $3 > b' "$tmp/$r.dry.csv" | wc -l)
  rows=$(($(wc -l <"$tmp/$r.open.csv") - 1))
  c=$(eval echo "\$${r}_censored")
  echo "  $r: window [$t0, $t1] s: $n_open open films wetted in it (of $rows), $n_late dried after it"
  check "$r: censored $c = $n_open open + $n_late dried after t1" "[ '$c' = $((n_open + n_late)) ]"
  check "$r: the table's rows = the open_films attribute" \
    "[ $rows = \$(sed -n 's/^ *\"open_films\": \\([0-9]*\\),\$/\\1/p' '$tmp/$r.json' | head -1) ]"
done
# a window ending before the run's end (record = all: the files hold every event), at the
# time a film was wetted that dried later: that film is censored, not observed
t1=$(awk -F, 'NR > 1 && $2 > 0.04 { print $2; exit }' "$tmp/all.dry.csv")
"$SPRAYBED" stats "$tmp/all" --json --window "0.02 s:$t1 s" >"$tmp/w.json" 2>/dev/null
check "stats --window 0.02:$t1 s exits 0" "[ $? -eq 0 ]"
c=$(key censored <"$tmp/w.json")
n_open=$(awk -F, -v b="$t1" 'NR > 1 && $2 >= 0.02 && $2 <= b' "$tmp/all.open.csv" | wc -l)
n_late=$(awk -F, -v b="$t1" 'NR > 1 && $2 >= 0.02 && $2 <= b && $3 > b' "$tmp/all.dry.csv" | wc -l)
echo "  window [0.02, $t1] s: censored $c: $n_open open films wetted in it, $n_late dried after it"
check "window [0.02, $t1] s: censored $c = $n_open open + $n_late dried after t1 (some)" \
  "[ '$c' = $((n_open + n_late)) ] && [ $n_late -gt 0 ]"
exit $fail
