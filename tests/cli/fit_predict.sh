#!/usr/bin/env bash
# fit and predict end to end: a synthetic calibration built from the paper's eq (32)
# (12 operating points x 3 replicate measurements, noise SD 0.15 um) is fitted with OLS and
# backward elimination, which must keep exactly eq (32)'s five features and drop the
# intercept; Lasso with CV; predictions from the fitted model and from
# models/paper-eq32.json with range warnings; bad tables give one line and exit 2; runs
# with track files: the run's sampling part, the seeds' part of runs of one case, the
# calibration runs' sampling recorded by fit --runs, --half-width.
source "$(dirname "$0")/lib/prelude.bash"
# this test's check takes the condition's exit status and a message instead
check() { # NAME CONDITION-STATUS MESSAGE
  if [ "$2" -eq 0 ]; then echo "ok   $1"; else echo "FAIL $1: $3"; fail=$((fail + 1)); fi
}

cat >"$tmp/calib.csv" <<'CSV'
id,Sa,mu0_t_evap,mu1_t_evap,mu0_x_s_imp,mu1_x_s_imp,mu2_x_s_imp,mu0_v_imp,mu1_v_imp,mu2_v_imp
op01,7.816,2.3571,1.8994,0.5773,0.01664,0.0031,2.1748,0.1739,0.6095
op01,7.804,2.3571,1.8994,0.5773,0.01664,0.0031,2.1748,0.1739,0.6095
op01,8.104,2.3571,1.8994,0.5773,0.01664,0.0031,2.1748,0.1739,0.6095
op02,8.399,1.272,2.5241,0.508,0.00605,0.1929,2.9295,0.3616,0.6925
op02,8.343,1.272,2.5241,0.508,0.00605,0.1929,2.9295,0.3616,0.6925
op02,8.350,1.272,2.5241,0.508,0.00605,0.1929,2.9295,0.3616,0.6925
op03,5.666,2.5851,0.6489,0.3571,0.01105,-0.188,1.9279,0.2762,0.8739
op03,5.853,2.5851,0.6489,0.3571,0.01105,-0.188,1.9279,0.2762,0.8739
op03,5.658,2.5851,0.6489,0.3571,0.01105,-0.188,1.9279,0.2762,0.8739
op04,6.801,2.372,1.1954,0.5993,0.02989,0.1361,2.4156,0.2261,0.3837
op04,6.787,2.372,1.1954,0.5993,0.02989,0.1361,2.4156,0.2261,0.3837
op04,6.857,2.372,1.1954,0.5993,0.02989,0.1361,2.4156,0.2261,0.3837
op05,6.111,3.2989,1.501,0.554,0.01466,0.1832,2.6946,0.1002,0.3678
op05,5.878,3.2989,1.501,0.554,0.01466,0.1832,2.6946,0.1002,0.3678
op05,6.118,3.2989,1.501,0.554,0.01466,0.1832,2.6946,0.1002,0.3678
op06,9.314,1.2191,2.0736,0.5336,0.01174,-0.1651,1.6652,0.4856,0.8064
op06,9.416,1.2191,2.0736,0.5336,0.01174,-0.1651,1.6652,0.4856,0.8064
op06,9.409,1.2191,2.0736,0.5336,0.01174,-0.1651,1.6652,0.4856,0.8064
op07,9.285,1.3031,0.6497,0.5391,0.00944,0.0237,1.8948,0.1763,0.7855
op07,9.297,1.3031,0.6497,0.5391,0.00944,0.0237,1.8948,0.1763,0.7855
op07,9.255,1.3031,0.6497,0.5391,0.00944,0.0237,1.8948,0.1763,0.7855
op08,8.298,1.6386,1.1745,0.5913,0.02509,-0.0783,2.7697,0.1843,0.5154
op08,8.325,1.6386,1.1745,0.5913,0.02509,-0.0783,2.7697,0.1843,0.5154
op08,8.023,1.6386,1.1745,0.5913,0.02509,-0.0783,2.7697,0.1843,0.5154
op09,4.765,1.301,2.9733,0.364,0.01146,0.1091,1.6579,0.2185,0.2587
op09,4.704,1.301,2.9733,0.364,0.01146,0.1091,1.6579,0.2185,0.2587
op09,4.606,1.301,2.9733,0.364,0.01146,0.1091,1.6579,0.2185,0.2587
op10,7.564,2.1151,1.633,0.5877,0.01709,0.0298,2.7331,0.1731,0.3233
op10,7.593,2.1151,1.633,0.5877,0.01709,0.0298,2.7331,0.1731,0.3233
op10,7.210,2.1151,1.633,0.5877,0.01709,0.0298,2.7331,0.1731,0.3233
op11,7.446,1.7485,0.9745,0.5218,0.02851,-0.1214,2.9003,0.4529,0.6828
op11,7.541,1.7485,0.9745,0.5218,0.02851,-0.1214,2.9003,0.4529,0.6828
op11,7.881,1.7485,0.9745,0.5218,0.02851,-0.1214,2.9003,0.4529,0.6828
op12,5.684,1.7152,2.2614,0.3771,0.02559,0.0386,1.5869,0.1702,0.7763
op12,5.690,1.7152,2.2614,0.3771,0.02559,0.0386,1.5869,0.1702,0.7763
op12,5.637,1.7152,2.2614,0.3771,0.02559,0.0386,1.5869,0.1702,0.7763
CSV

# --- OLS with elimination ------------------------------------------------------------
"$SPRAYBED" fit "$tmp/calib.csv" --target Sa --eliminate --target-unit um -o "$tmp/m.json" \
  >"$tmp/out" 2>"$tmp/err"
check fit-ols-rc $? "rc != 0: $(cat "$tmp/err")"
sel=$(tr -d ' \n' <"$tmp/m.json" | sed -n 's/.*"selected":\[\([^]]*\)\].*/\1/p')
[ "$sel" = '"mu0_t_evap","mu0_x_s_imp","mu1_x_s_imp","mu2_x_s_imp","mu2_v_imp"' ]
check fit-ols-selected $? "selected = $sel"
grep -q '"fit_intercept": false' "$tmp/m.json"
check fit-ols-intercept-eliminated $? "$(grep fit_intercept "$tmp/m.json")"
for key in method intercept coefficients std_coefficients p_values residual \
  residual_irreducible n selected range standardisation covariance_std eliminated; do
  grep -q "\"$key\":" "$tmp/m.json"
  check "fit-json-key-$key" $? "missing"
done
! grep -qi 'nan\|null,' "$tmp/m.json"
check fit-no-nan $? "NaN or null in the model"
grep -q '"n": 12' "$tmp/m.json" && grep -q '"n_measurements": 36' "$tmp/m.json"
check fit-counts $? "n / n_measurements"
# coefficients near the generating ones (eq (32)): -0.796 15.0 -45.8 -1.31 3.25
tr -d ' \n' <"$tmp/m.json" | sed -n 's/.*"coefficients":{\([^}]*\)}.*/\1/p' | tr ',' '\n' |
  awk -F: 'BEGIN{t["\"mu0_t_evap\""]=-0.796; t["\"mu0_x_s_imp\""]=15.0; t["\"mu1_x_s_imp\""]=-45.8;
    t["\"mu2_x_s_imp\""]=-1.31; t["\"mu2_v_imp\""]=3.25; s["\"mu0_t_evap\""]=0.2;
    s["\"mu0_x_s_imp\""]=1.0; s["\"mu1_x_s_imp\""]=12; s["\"mu2_x_s_imp\""]=0.8; s["\"mu2_v_imp\""]=0.5}
    {d=$2-t[$1]; if (d<0) d=-d; printf "  %s = %s (generated %s)\n", $1, $2, t[$1]; if (d>s[$1]) bad=1}
    END{exit bad}'
check fit-coefficients-near-truth $? "too far from eq (32)"

# --- predictions from the fitted model ---------------------------------------------
cat >"$tmp/new.csv" <<'CSV'
id,mu0_t_evap,mu0_x_s_imp,mu1_x_s_imp,mu2_x_s_imp,mu2_v_imp,other
inside,2.5,0.45,0.015,0.01,0.6,x
outside,9.0,0.45,0.015,0.01,2.0,y
CSV
"$SPRAYBED" predict "$tmp/m.json" --table "$tmp/new.csv" >"$tmp/out" 2>"$tmp/err"
check predict-rc $? "rc != 0: $(cat "$tmp/err")"
cat "$tmp/out" "$tmp/err"
[ "$(grep -c 'outside the calibrated range' "$tmp/err")" -eq 1 ] &&
  grep 'outside the calibrated range' "$tmp/err" | grep -q 'mu0_t_evap = 9' &&
  grep 'outside the calibrated range' "$tmp/err" | grep -q 'mu2_v_imp = 2' &&
  ! grep 'outside the calibrated range' "$tmp/err" | grep -q 'mu0_x_s_imp'
check predict-range-warning $? "$(cat "$tmp/err")"
grep -q 'prediction interval' "$tmp/out" && grep -Eq '^inside .*\[' "$tmp/out"
check predict-interval $? "no interval"
"$SPRAYBED" predict "$tmp/m.json" --table "$tmp/new.csv" --json >"$tmp/pj" 2>/dev/null
check predict-json-rc $? "rc"
grep -q '"out_of_range": \[\]' "$tmp/pj" && grep -q '"lower":' "$tmp/pj" &&
  grep -q '"range_known": true' "$tmp/pj"
check predict-json-keys $? "$(head -c 600 "$tmp/pj")"

# --- the paper's eq (32): hand value, range unknown ---------------------------------
"$SPRAYBED" predict "$SRC/models/paper-eq32.json" --table "$tmp/new.csv" --json >"$tmp/pj" 2>"$tmp/err"
check paper-rc $? "$(cat "$tmp/err")"
v=$(tr -d ' \n' <"$tmp/pj" | sed -n 's/.*"id":"inside"[^}]*"value":\([^,]*\),.*/\1/p')
awk -v v="$v" 'BEGIN{e=-0.796*2.5+15.0*0.45-45.8*0.015-1.31*0.01+3.25*0.6; d=v-e; if(d<0)d=-d;
  printf "  eq (32) at the inside point: %s, by hand %.12g\n", v, e; exit !(d<1e-12)}'
check paper-eq32-value $? "value $v"
grep -q 'calibrated range unknown' "$tmp/err" && ! grep -q 'outside the calibrated' "$tmp/err" &&
  grep -q '"range_known": false' "$tmp/pj" && grep -q '"interval": null' "$tmp/pj"
check paper-range-unknown $? "$(cat "$tmp/err")"

# --- Lasso ----------------------------------------------------------------------------
"$SPRAYBED" fit "$tmp/calib.csv" --method lasso --folds 4 --bootstrap 0 --json >"$tmp/lj" 2>"$tmp/err"
check lasso-rc $? "$(cat "$tmp/err")"
for key in lambda cv_error lambda_min lambda_1se cv_path; do
  grep -q "\"$key\":" "$tmp/lj"
  check "lasso-json-key-$key" $? "missing"
done
"$SPRAYBED" fit "$tmp/calib.csv" --method lasso --shuffle 3 --select 1se --refit --bootstrap 100 -o "$tmp/l.json" >"$tmp/out" 2>"$tmp/err"
check lasso-refit-rc $? "$(cat "$tmp/err")"
grep -q '"method": "lasso+ols"' "$tmp/l.json" && grep -q '"p_values":' "$tmp/l.json" && grep -q '"resamples": 100' "$tmp/l.json"
check lasso-refit-model $? "method"

# --- Lasso: the pairs bootstrap of the whole fit, its covariance the model's part ---------
"$SPRAYBED" fit "$tmp/calib.csv" --method lasso --folds 4 --bootstrap 200 --bootstrap-seed 3 \
  -o "$tmp/lb.json" >"$tmp/out" 2>"$tmp/err"
check lasso-boot-rc $? "$(cat "$tmp/err")"
grep -q 'bootstrap: 200 pairs resamples (seed 3)' "$tmp/out"
check lasso-boot-text $? "$(cat "$tmp/out")"
"$SPRAYBED" fit "$tmp/calib.csv" --method lasso --folds 4 --bootstrap 200 --bootstrap-seed 3 \
  -o "$tmp/lb2.json" >/dev/null 2>&1
cmp -s "$tmp/lb.json" "$tmp/lb2.json"
check lasso-boot-same-seed $? "two fits with seed 3 differ"
"$SPRAYBED" fit "$tmp/calib.csv" --method lasso --folds 4 --bootstrap 200 --bootstrap-seed 4 \
  -o "$tmp/lb4.json" >/dev/null 2>&1
! cmp -s "$tmp/lb.json" "$tmp/lb4.json"
check lasso-boot-other-seed $? "seeds 3 and 4 give the same file"
"$SPRAYBED" predict "$tmp/lb.json" --table "$tmp/calib.csv" --json >"$tmp/lbp" 2>"$tmp/err"
check lasso-boot-predict-rc $? "$(cat "$tmp/err")"
# the model's part from the file by hand: t(0.975, dof) sqrt(g' C g + sigma2), g over the
# intercept and every candidate (covariance_terms), standardised with the file's mean/std
python3 - "$tmp/lb.json" "$tmp/lbp" "$tmp/calib.csv" <<'PY'
import csv, json, math, sys
m = json.load(open(sys.argv[1])); pj = json.load(open(sys.argv[2]))
rows = {r["id"]: r for r in csv.DictReader(open(sys.argv[3]))}
b = m["bootstrap"]; terms = m["covariance_terms"]; C = m["covariance_std"]
assert b["resamples"] == 200 and b["seed"] == 3, b
assert terms == m["candidates"] and len(C) == len(terms) + 1, terms
assert m["dof"] == m["n"] - len(m["features"]) - 1, (m["dof"], m["n"])
import statistics
# Student's t quantile by bisection on the regularised incomplete beta (no scipy needed)
def tcdf(t, nu):
    x = nu / (nu + t * t)
    # continued fraction for I_x(a, b)
    def betacf(a, b, x):
        qab, qap, qam = a + b, a + 1, a - 1; c, d = 1.0, 1 - qab * x / qap; d = 1 / d; h = d
        for k in range(1, 300):
            m2 = 2 * k; aa = k * (b - k) * x / ((qam + m2) * (a + m2))
            d = 1 + aa * d; c = 1 + aa / c; d = 1 / d; h *= d * c
            aa = -(a + k) * (qab + k) * x / ((a + m2) * (qap + m2))
            d = 1 + aa * d; c = 1 + aa / c; d = 1 / d; h *= d * c
        return h
    a, bb = nu / 2, 0.5
    lbt = math.lgamma(a + bb) - math.lgamma(a) - math.lgamma(bb) + a * math.log(x) + bb * math.log(1 - x)
    I = math.exp(lbt) * betacf(a, bb, x) / a if x < (a + 1) / (a + bb + 2) else 1 - math.exp(lbt) * betacf(bb, a, 1 - x) / bb
    return 1 - 0.5 * I if t > 0 else 0.5 * I
lo, hi = 0.0, 50.0
for _ in range(200):
    mid = 0.5 * (lo + hi)
    lo, hi = (mid, hi) if tcdf(mid, m["dof"]) < 0.975 else (lo, mid)
tq = 0.5 * (lo + hi)
worst, n = 0, 0
for p in pj["predictions"]:
    r = rows[p["id"]]
    g = [1] + [(float(r[t]) - m["standardisation"]["mean"][t]) / m["standardisation"]["std"][t] for t in terms]
    v = sum(g[i] * C[i][j] * g[j] for i in range(len(g)) for j in range(len(g))) + m["sigma2"]
    h = tq * math.sqrt(v); got = p["parts"]["model"]["half_width"]
    worst = max(worst, abs(got - h) / h); n += 1
print("  Lasso bootstrap: model half-widths of %d rows from the file by hand, worst rel. difference %.2e" % (n, worst))
sys.exit(0 if worst < 1e-9 else 1)
PY
check lasso-boot-model-part $? "the model's part differs from g' C g + sigma2"
"$SPRAYBED" predict "$tmp/lb.json" --table "$tmp/new.csv" >"$tmp/out" 2>"$tmp/err"
grep -q "no column 'mu0_v_imp' (a candidate of the fit" "$tmp/err"
check lasso-boot-missing-candidate $? "$(cat "$tmp/err")"
"$SPRAYBED" fit "$tmp/calib.csv" --method lasso --folds 4 --bootstrap 0 -o "$tmp/lb0.json" >/dev/null 2>&1 &&
  "$SPRAYBED" predict "$tmp/lb0.json" --table "$tmp/calib.csv" --json >"$tmp/lbp0" 2>/dev/null
grep -q '"model_interval": false' "$tmp/lbp0" && ! grep -q '"bootstrap"' "$tmp/lb0.json"
check lasso-boot-none $? "--bootstrap 0 still has a model interval"

# --- run directories ------------------------------------------------------------------
mkdir -p "$tmp/runA" "$tmp/runB" "$tmp/runC"
hdr='id,n_t_evap,mu0_t_evap,mu1_t_evap,mu2_t_evap,mu0_x_s_imp,mu1_x_s_imp,mu2_x_s_imp,mu0_v_imp,mu1_v_imp,mu2_v_imp'
printf '%s\n%s\n' "$hdr" 'A,100,2.5,1,0,0.45,0.015,0.01,2,0.3,0.6' >"$tmp/runA/stats.csv"
printf '%s\n%s\n' "$hdr" 'B,100,1.5,1.2,0,0.35,0.025,0.03,2,0.2,0.4' >"$tmp/runB/stats.csv"
printf '%s\n%s\n' "$hdr" 'C,100,3.5,0.8,0,0.55,0.010,-0.02,1,0.4,0.9' >"$tmp/runC/stats.csv"
"$SPRAYBED" predict "$SRC/models/paper-eq32.json" "$tmp/runA" "$tmp/runB" >"$tmp/out" 2>"$tmp/err"
check predict-runs-rc $? "$(cat "$tmp/err")"
grep -Eq '^A +6\.0099' "$tmp/out" && grep -q '^B ' "$tmp/out"
check predict-runs-rows $? "$(cat "$tmp/out")"
printf 'id,Sa\nA,3.1\nA,3.3\nB,2.0\nB,2.2\nC,5.5\nC,5.1\n' >"$tmp/meas.csv"
"$SPRAYBED" fit --runs "$tmp/runA" "$tmp/runB" "$tmp/runC" --measured "$tmp/meas.csv" \
  --features mu0_t_evap --json >"$tmp/rj" 2>"$tmp/err"
check fit-runs-rc $? "$(cat "$tmp/err")"
grep -q '"n": 3' "$tmp/rj" && grep -q '"n_measurements": 6' "$tmp/rj"
check fit-runs-join $? "$(head -c 400 "$tmp/rj")"

# --- run directories with track files: the run's sampling, seeds, calibration ------
# synthetic runs (tests/unit/test_analysis_coverage.c --write DIR N T M S SEED): 8000
# impacts over 4 s, AR(1)-correlated x_s (mean M) and v (variance S), films that dry
GEN="$(dirname "$SPRAYBED")/test_analysis_coverage"
i=0
for spec in "T1 0.40 2 1 1" "T2 0.40 2 2 2" "T3 0.50 3 3 1" "T4 0.55 1.5 4 1"; do
  set -- $spec
  mkdir -p "$tmp/$1"
  "$GEN" --write "$tmp/$1" 8000 4 "$2" "$3" "$4" >/dev/null
  # T1 and T2: one case, seeds 1 and 2
  printf 'case = %s;\nseed = %s;\n' "$([ "$1" = T2 ] && echo T1 || echo "$1")" "$5" >"$tmp/$1/resolved.cfg"
done
"$SPRAYBED" predict "$SRC/models/paper-eq32.json" "$tmp/T1" "$tmp/T2" "$tmp/T3" --json >"$tmp/tj" 2>"$tmp/err"
check predict-tracks-rc $? "$(cat "$tmp/err")"
python3 - "$tmp/tj" <<'PY'
import json, sys, math
d = json.load(open(sys.argv[1]))
p = {r["id"]: r for r in d["predictions"]}
assert d["model_interval"] is False
for k in ("T1", "T2", "T3"):
    r = p[k]
    assert r["parts"]["model"] is None and r["parts"]["seeds"] is None, r["parts"]
    run = r["parts"]["run"]
    assert run["sd"] > 0 and run["dof"] >= 15, run
    # the published model's interval is the run's part alone
    assert abs((r["interval"]["upper"] - r["interval"]["lower"]) / 2 - run["half_width"]) < 1e-9 * run["half_width"]
pool = p["pooled(T1,T2)"]
s = pool["parts"]["seeds"]
assert s["dof"] == 1 and abs(pool["value"] - (p["T1"]["value"] + p["T2"]["value"]) / 2) < 1e-9
# between-seed variance of the mean of two: (a - b)^2 / 4
assert abs(s["sd"] - abs(p["T1"]["value"] - p["T2"]["value"]) / 2) < 1e-9 * s["sd"]
assert abs(pool["parts"]["run"]["sd"] - math.hypot(p["T1"]["parts"]["run"]["sd"], p["T2"]["parts"]["run"]["sd"]) / 2) < 1e-9
print("  eq (32) on T1: %.4g +- %.3g (run's sampling); pooled T1,T2 seeds SD %.3g" %
      (p["T1"]["value"], p["T1"]["parts"]["run"]["half_width"], s["sd"]))
PY
check predict-tracks-parts $? "$(head -c 800 "$tmp/tj")"
"$SPRAYBED" predict "$SRC/models/paper-eq32.json" "$tmp/T3" --half-width 0.01 >"$tmp/out" 2>"$tmp/err"
grep -q "the interval is the run's sampling alone" "$tmp/out" && grep -q 'needs the sampling windows .* times as long' "$tmp/out"
check predict-half-width $? "$(cat "$tmp/out")"
printf 'id,Sa\nT1,5.0\nT2,5.1\nT3,6.2\nT4,6.4\n' >"$tmp/tmeas.csv"
"$SPRAYBED" fit --runs "$tmp/T1" "$tmp/T2" "$tmp/T3" "$tmp/T4" --measured "$tmp/tmeas.csv" \
  --features mu0_x_s_imp -o "$tmp/tm.json" >"$tmp/out" 2>"$tmp/err"
check fit-tracks-rc $? "$(cat "$tmp/err")"
grep -q '"sampling_var_calibration": [0-9]' "$tmp/tm.json"
check fit-tracks-calibration-sampling $? "$(grep sampling "$tmp/tm.json")"
"$SPRAYBED" predict "$tmp/tm.json" "$tmp/T3" --json >"$tmp/tj" 2>"$tmp/err"
"$SPRAYBED" predict "$tmp/tm.json" --table "$tmp/T3/stats.csv" --json >"$tmp/tt" 2>"$tmp/err"
python3 - "$tmp/tj" "$tmp/tm.json" "$tmp/tt" <<'PY'
import json, sys, math
r = json.load(open(sys.argv[1]))["predictions"][0]
m = json.load(open(sys.argv[2]))
t = json.load(open(sys.argv[3]))["predictions"][0]
model, run = r["parts"]["model"], r["parts"]["run"]
assert model and run and t["parts"]["run"] is None, (r["parts"], t["parts"])
# a table row keeps sigma2 whole; the run directory replaces the calibration runs'
# sampling in it by its own: the two model parts differ by min(sigma2, that sampling)
d = t["parts"]["model"]["sd"] ** 2 - model["sd"] ** 2
want = min(m["sigma2"], m["sampling_var_calibration"])
assert abs(d - want) <= 1e-9 * m["sigma2"], (d, want)
V = model["sd"] ** 2 + run["sd"] ** 2
half = (r["interval"]["upper"] - r["interval"]["lower"]) / 2
assert half > math.sqrt(V) * 1.95, (half, V)
PY
check predict-tracks-combined $? "$(head -c 600 "$tmp/tj")"

# --- bad input: exit 2, one line, no NaN ---------------------------------------------
expect() { # NAME PATTERN ARGS...
  local name=$1 pat=$2; shift 2
  "$SPRAYBED" "$@" >"$tmp/out" 2>"$tmp/err"
  local rc=$? lines
  lines=$(wc -l <"$tmp/err")
  if [ $rc -ne 2 ] || [ "$lines" -ne 1 ] || ! LC_ALL=C grep -aEq "^spraybed: error: .*$pat" "$tmp/err" ||
    grep -qi nan "$tmp/out"; then
    echo "FAIL $name: rc=$rc lines=$lines: $(cat "$tmp/err")"
    fail=$((fail + 1))
  else
    echo "ok   $name: $(cat "$tmp/err")"
  fi
}
t() { printf "$2" >"$tmp/$1.csv"; echo "$tmp/$1.csv"; }
expect missing-target   "no column 'Sa'"          fit "$(t nt 'id,a,b\nx,1,2\ny,2,1\nz,3,5\n')"
expect non-numeric      "nn.csv:3: column 'a': 'abc' is not a finite number" \
                                                 fit "$(t nn 'id,Sa,a\nx,1,2\ny,2,abc\nz,3,5\n')"
expect single-row       "1 operating point"       fit "$(t one 'id,Sa,a\nx,1,2\n')"
expect single-point     "1 operating point"       fit "$(t onep 'id,Sa,a\nx,1,2\nx,2,2\n')"
expect constant-feature "'b' is constant"         fit "$(t cst 'id,Sa,a,b\nx,1,2,7\ny,2,1,7\nz,3,5,7\n')"
expect constant-target  "target is 2. at all"    fit "$(t ctg 'id,Sa,a\nx,2,2\ny,2,1\nz,2,5\n')"
expect too-many-features "OLS needs more points than terms" \
                                                 fit "$(t many 'id,Sa,a,b,c\nx,1,2,1,0\ny,2,1,3,1\nz,3,5,4,4\nw,5,2,2,9\n')"
expect duplicated-column "appears twice"          fit "$(t dup 'id,Sa,a,a\nx,1,2,2\ny,2,1,1\nz,3,5,5\n')"
expect same-column      "are the same column"     fit "$(t same 'id,Sa,a,b\nx,1,2,4\ny,2,1,2\nz,3,5,10\nw,3,6,12\n')"
expect collinear        "linear combination"      fit "$(t col 'id,Sa,a,b,c\nx,1,2,4,6\ny,2,1,2,3\nz,3,5,1,6\nw,3,6,2,8\nv,4,1,1,2\nu,7,3,9,12\n')"
expect replicate-features "share its features"    fit "$(t rep 'id,Sa,a\nx,1,2\nx,2,3\nz,3,5\n')"
expect unknown-feature  "no column 'zz'"          fit "$(t uf 'id,Sa,a\nx,1,2\ny,2,3\nz,3,5\n')" --features a,zz
expect bad-method       "give ols or lasso"       fit "$tmp/calib.csv" --method ridge
expect lambda-option    "go with --method lasso"  fit "$tmp/calib.csv" --lambda 0.1
expect folds-too-many   "--folds 40 with 12"      fit "$tmp/calib.csv" --method lasso --folds 40
expect boot-few         "--bootstrap 5: give the number of resamples, >= 100" \
                                                 fit "$tmp/calib.csv" --method lasso --bootstrap 5
expect boot-ols         "--bootstrap go with --method lasso" fit "$tmp/calib.csv" --bootstrap 1000
expect predict-missing  "no column 'mu0_x_s_imp'"   predict "$SRC/models/paper-eq32.json" --table "$(t pm 'id,mu0_t_evap\nx,1\n')"
expect predict-no-stats "not a run directory"     predict "$SRC/models/paper-eq32.json" "$tmp/nosuchdir"
expect predict-bad-model "JSON syntax"            predict "$(t badm '{"target": "Sa",,}')" --table "$tmp/new.csv"
mkdir -p "$tmp/runN"
printf '%s\n%s\n' "$hdr" 'N,0,nan,nan,nan,0.45,0.015,0.01,2,0.3,0.6' >"$tmp/runN/stats.csv"
expect predict-nan-stats "mu0_t_evap is not defined"  predict "$SRC/models/paper-eq32.json" "$tmp/runN"
expect predict-no-input "nothing to predict"      predict "$SRC/models/paper-eq32.json"

[ $fail -eq 0 ] && echo "all fit/predict checks passed"
exit $((fail > 0))
