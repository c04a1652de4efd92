#!/bin/bash
# spraybed stats / export on a run directory of hand-made events (written with the
# tracker by tests/unit/test_analysis_stats --write DIR; the values are worked out by
# hand at the top of that file), and the one-line errors of damaged inputs.
set -u
S="${SPRAYBED:?path of the spraybed program}"
GEN="$(dirname "$S")/test_analysis_stats"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail=0
bad() { echo "FAIL: $*"; fail=1; }

mkdir -p "$T/runA" && "$GEN" --write "$T/runA" >/dev/null || { echo "FAIL: cannot write the synthetic run"; exit 1; }

# column NAME of a CSV (header + rows) on stdin, row ROW (1 = first data row)
col() { awk -F, -v name="$1" -v row="${2:-1}" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == name) c = i }
                                               NR == row + 1 { print $c }'; }
# NAME GOT WANT: |got - want| <= 1e-12 (|want| + 1e-300)
near() { awk -v g="$2" -v w="$3" 'BEGIN { d = g - w; if (d < 0) d = -d; s = w < 0 ? -w : w;
                                         exit !(g != "" && d <= 1e-12 * s + 1e-300) }' ||
         bad "$1 = '$2', expected $3"; }

out=$("$S" stats "$T/runA" --csv --percentiles 10,50,90) || bad "stats --csv exit $?"
echo "$out"
for spec in n_t_evap=4 mu0_t_evap=1.625 mu1_t_evap=0.921875 mu2_t_evap=0.24609375 \
            p10_t_evap=0.65 p50_t_evap=1.5 p90_t_evap=2.7 \
            n_x_s_imp=4 mu0_x_s_imp=0.5 mu1_x_s_imp=0.035 mu2_x_s_imp=0.0045 \
            p10_x_s_imp=0.33 p50_x_s_imp=0.45 p90_x_s_imp=0.71 \
            n_v_imp=4 mu0_v_imp=5 mu1_v_imp=5 mu2_v_imp=0 p10_v_imp=2.6 p50_v_imp=5 p90_v_imp=7.4; do
  near "${spec%%=*}" "$(echo "$out" | col "${spec%%=*}")" "${spec#*=}"
done
[ "$(echo "$out" | col id)" = runA ] || bad "id is not runA"

# the summary path (no percentiles) gives the same moments
out=$("$S" stats "$T/runA" --csv) || bad "stats --csv (summary) exit $?"
near mu2_t_evap "$(echo "$out" | col mu2_t_evap)" 0.24609375
near mu1_x_s_imp "$(echo "$out" | col mu1_x_s_imp)" 0.035

# --window with units over every event: x_s {0.9 0.3 0.4 0.5 0.8 0.1}, mu2 0.018/6
out=$("$S" stats "$T/runA" --csv --window "0 s:10000 ms") || bad "stats --window exit $?"
near n_x_s_imp "$(echo "$out" | col n_x_s_imp)" 6
near mu2_x_s_imp "$(echo "$out" | col mu2_x_s_imp)" 0.003
out=$("$S" stats "$T/runA" --csv --window ":") || bad "stats --window : exit $?"
near n_t_evap "$(echo "$out" | col n_t_evap)" 5

# two runs: one CSV row each
cp -r "$T/runA" "$T/runB"
out=$("$S" stats "$T/runA" "$T/runB" --csv) || bad "two runs exit $?"
[ "$(echo "$out" | col id 2)" = runB ] || bad "second row is not runB"

# JSON keys
out=$("$S" stats "$T/runA" --json --percentiles 10,50 --hist 2) || bad "stats --json exit $?"
for key in '"t_evap": {' '"x_s_imp": {' '"v_imp": {' '"mu0": 1.625' '"skewness": 0' '"percentiles": {' \
           '"10": 2.6' '"50": 5' '"histogram": {' '"counts": ['; do
  grep -qF -- "$key" <<<"$out" || bad "JSON lacks $key"
done
out=$("$S" stats "$T/runA" --json --hist fixed --no-se) || bad "stats --hist fixed exit $?"
grep -q '"overflow": 0' <<<"$out" && grep -q '"source": "summary"' <<<"$out" || bad "--hist fixed: no summary histogram"
"$S" stats "$T/runA" "$T/runB" --json | grep -q '"runs": \[' || bad "several runs: no runs array"

# standard errors, standard names, units, censoring (values: test_analysis_stats.c)
out=$("$S" stats "$T/runA" --json) || bad "stats --json (SE) exit $?"
for key in '"variance": "population (1/N)"' '"name": "population variance"' '"unit": "s3"' \
           '"unit": "m2/s2"' '"se": 0.4838667007833' '"n_eff": 3.9375' '"censoring": {' \
           '"open_films": 0' '"censored_fraction": 0' '"km_restricted_mean": 1.16666666666666' \
           '"method": "blocking'; do
  grep -qF -- "$key" <<<"$out" || bad "JSON lacks $key"
done
"$S" stats "$T/runA" --json --no-se | grep -q '"censoring"\|"se":' && bad "--no-se still gives standard errors"
# two runs of one case (resolved.cfg equal but for the seed): pooled; runB is runA's copy
printf 'a = 1;\nseed = 1;\n' >"$T/runA/resolved.cfg"
printf 'a = 1;\n  seed = 7;\n' >"$T/runB/resolved.cfg"
txt=$("$S" stats "$T/runA" "$T/runB")
grep -q '^2 runs of one case (runA, runB), pooled over their seeds:' <<<"$txt" &&
  grep -Eq '^  mu0_t_evap +1.625 +0 +0.48' <<<"$txt" || bad "pooled seeds: $txt"
printf 'a = 2;\nseed = 7;\n' >"$T/runB/resolved.cfg"
"$S" stats "$T/runA" "$T/runB" | grep -q 'pooled' && bad "two cases pooled"
rm -f "$T/runA/resolved.cfg" "$T/runB/resolved.cfg"
txt=$("$S" stats "$T/runA")
grep -q '^  mu1_t_evap   population variance .* s2$' <<<"$txt" && grep -q 'censored fraction 0.000' <<<"$txt" &&
  grep -q 'population (1/N)' <<<"$txt" || bad "text output: names, units, censoring: $txt"
"$S" stats "$T/runA" | grep -q "^  v_imp " || bad "text output lacks v_imp"

# export
[ "$("$S" export "$T/runA" --csv | wc -l)" = 7 ] || bad "export: not header + 6 impacts"
[ "$("$S" export "$T/runA" --events dryouts | wc -l)" = 6 ] || bad "export dryouts: not header + 5"
seq=$("$S" export "$T/runA" --particle 1 | cut -d, -f1,2 | tr '\n' ' ')
[ "$seq" = "t [s],event 1,wetting 2,dryout 7,dryout 9,impact " ] || bad "particle 1 sequence: $seq"
"$S" export "$T/runA" --events dryouts -o "$T/d.csv" && [ "$(wc -l < "$T/d.csv")" = 6 ] || bad "export -o"

# three ranks, three files, one set of moments (tests/unit/test_track_mpi.c)
if command -v mpirun >/dev/null; then
  mpirun -np 3 "$(dirname "$S")/test_track_mpi" > "$T/mpi.out" 2>&1 || { bad "mpirun -np 3 test_track_mpi"; cat "$T/mpi.out"; }
fi

# user errors: exit 2 and one line "spraybed: error: ..." on stderr, no HDF5 stack
expect_error() { # what, args...
  local what=$1; shift
  "$S" "$@" >"$T/out" 2>"$T/err"; local rc=$?
  [ $rc = 2 ] || bad "$what: exit $rc, expected 2"
  [ "$(wc -l < "$T/err")" = 1 ] || { bad "$what: stderr is not one line"; cat "$T/err"; }
  grep -q "^spraybed: error: " "$T/err" || bad "$what: no error line"
  echo "  $what: $(cat "$T/err")"
}
expect_error "missing dir" stats "$T/none"
mkdir "$T/empty"
expect_error "no track files" stats "$T/empty"
expect_error "bad window" stats "$T/runA" --window 5
expect_error "reversed window" stats "$T/runA" --window 5:1
expect_error "bad unit" stats "$T/runA" --window "1 kg:2 s"
expect_error "bad percentile" stats "$T/runA" --percentiles 10,200
expect_error "bad hist" stats "$T/runA" --hist 0
expect_error "json and csv" stats "$T/runA" --json --csv
expect_error "unknown option" stats "$T/runA" --frobnicate
expect_error "bad particle" export "$T/runA" --particle abc
expect_error "bad table" export "$T/runA" --events drops
mkdir "$T/garbage" && echo "hello" > "$T/garbage/track_0000.h5"
expect_error "garbage file" stats "$T/garbage"
mkdir "$T/stale" && cp "$T/runA"/track_000[01].h5 "$T/stale/" && cp "$T/runA/track_0000.h5" "$T/stale/track_0002.h5"
expect_error "stale rank file" stats "$T/stale"
size=$(stat -c %s "$T/runA/track_0001.h5")
for frac in 50; do
  mkdir -p "$T/cut$frac" && cp "$T/runA/track_0000.h5" "$T/cut$frac/"
  head -c $((size * frac / 100)) "$T/runA/track_0001.h5" > "$T/cut$frac/track_0001.h5"
  expect_error "truncated at $frac %" stats "$T/cut$frac" --percentiles 50
done

[ $fail = 0 ] && echo "stats.sh: all passed"
exit $fail
