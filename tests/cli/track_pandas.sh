#!/usr/bin/env bash
# The track files load into pandas the way docs/tracking.md says (issue 24):
#   pd.DataFrame(h5py.File(f)["impacts"][:])
# on a short demo run, read with Debian's /usr/bin/python3 + python3-pandas + python3-h5py;
# columns, dtypes and units; the rows agree with `spraybed export` (the first and last
# impact) and the moments pandas computes over the recorded windows with `spraybed stats`
# (the summaries, 1e-12).  A second run records the windows only and every 3rd impact:
# the file says so (recorded, stride), pandas reads it the same way and stats refuses a
# window reaching before what the files hold.  Skips (exit 77, ctest: "Skipped") when the
# python (SB_PYTHON, default /usr/bin/python3) lacks pandas or h5py.
source "$(dirname "$0")/lib/prelude.bash"
PY=${SB_PYTHON:-/usr/bin/python3} # Debian's, where python3-pandas and python3-h5py install
if ! "$PY" -c "import pandas, h5py" 2>/dev/null; then
  echo "SKIP: $PY cannot import pandas and h5py (apt-get install python3-pandas python3-h5py, or scripts/install-deps.sh)"
  exit 77
fi
case="$SRC/cases/demo/demo.cfg"
sets=(--set 'time.end=0.06 s' --set 'time.monitor_interval=0.01 s' --set 'time.snapshot_interval=0 s')
"$SPRAYBED" run "$case" -o "$tmp/r" "${sets[@]}" 2>"$tmp/err"; rc=$?
check "demo run exits 0" "[ $rc -eq 0 ]"
"$SPRAYBED" stats "$tmp/r" --json >"$tmp/stats.json" 2>/dev/null
check "stats --json exits 0" "[ $? -eq 0 ]"
"$SPRAYBED" export "$tmp/r" >"$tmp/imp.csv" 2>/dev/null
check "export exits 0" "[ $? -eq 0 ]"
"$SPRAYBED" export "$tmp/r" --events dryouts >"$tmp/dry.csv" 2>/dev/null
cat >"$tmp/load.py" <<'PY'
import csv, json, math, sys
import h5py, numpy as np, pandas as pd

run, stats_json, imp_csv, dry_csv = sys.argv[1:5]
fail = 0
def check(name, cond):
    global fail
    print(("ok   " if cond else "FAIL ") + name)
    fail |= not cond

f = h5py.File(run + "/track_0000.h5", "r")
df = pd.DataFrame(f["impacts"][:])                       # the documented one-liner
units = dict(zip(df.columns, f["impacts"].attrs["units"]))
dry = pd.DataFrame(f["dryouts"][:])
dry_units = dict(zip(dry.columns, f["dryouts"].attrs["units"]))
print(df.head(3).to_string())
check("impact columns", list(df.columns) == ["t", "particle", "x_s", "v", "mass", "x", "y", "z", "wetting"])
check("dry-out columns", list(dry.columns) == ["particle", "t_wet", "t_dry", "water", "impacts"])
check("integer columns stay integer", all(pd.api.types.is_integer_dtype(df[c]) for c in ("particle", "wetting"))
      and all(pd.api.types.is_integer_dtype(dry[c]) for c in ("particle", "impacts")))
check("units of the columns", units == {"t": "s", "particle": "", "x_s": "1", "v": "m/s", "mass": "kg",
                                        "x": "m", "y": "m", "z": "m", "wetting": ""}
      and dry_units == {"particle": "", "t_wet": "s", "t_dry": "s", "water": "kg", "impacts": ""})
op = pd.DataFrame(f["open_films"][:])                    # the films still wet at the end
check("open-film columns, units, rows = the open_films attribute",
      list(op.columns) == ["particle", "t_wet", "water", "impacts"]
      and dict(zip(op.columns, f["open_films"].attrs["units"])) == {"particle": "", "t_wet": "s",
                                                                   "water": "kg", "impacts": ""}
      and len(op) == f.attrs["open_films"] and len(op) > 0 and (op.water > 0).all())
s = json.load(open(stats_json))
check("as many impacts as stats counts", len(df) == s["impacts"] and len(df) > 100)
check("as many dry-outs as stats counts", len(dry) == s["dryouts"])
# the moments of the recorded windows: pandas against the run's summaries
for q, col, frame, tcol in (("x_s_imp", "x_s", df, "t"), ("v_imp", "v", df, "t"),
                            ("t_evap", None, dry, "t_dry")):
    st = s[q]
    w0, w1 = st["window"]
    x = (frame.t_dry - frame.t_wet) if col is None else frame[col]
    x = x[(frame[tcol] >= w0) & (frame[tcol] <= w1)]
    if st["n"] == 0:
        check(f"{q}: no event, none in the file either", len(x) == 0)
        continue
    rel = lambda a, b: abs(a - b) <= 1e-12 * max(abs(b), 1e-300)
    mu1 = x.var(ddof=0)                                   # population variance, the paper's mu1
    mu2 = ((x - x.mean()) ** 3).mean()
    ok = len(x) == st["n"] and rel(x.mean(), st["mu0"]) and rel(mu1, st["mu1"]) \
         and abs(mu2 - st["mu2"]) <= 1e-9 * mu1 ** 1.5
    print(f"  {q}: n {len(x)} mean {x.mean():.17g} (stats {st['mu0']:.17g}) var {mu1:.6g} (stats {st['mu1']:.6g})")
    check(f"{q}: pandas' n, mean, variance, third moment equal stats' ({st['source']})", ok)
# rows against export (17 digits): t, x_s, v exact; the single-precision columns as float32
# export's headers carry units ("t [s]"): the column names without them
def plain(path):
    return [{k.split(" [")[0]: v for k, v in r.items()} for r in csv.DictReader(open(path))]
rows = plain(imp_csv)
check("export has the same rows", len(rows) == len(df))
for i in (0, len(df) - 1):
    r, d = rows[i], df.iloc[i]
    same = float(r["t"]) == d.t and int(r["particle"]) == d.particle and float(r["x_s"]) == d.x_s \
        and float(r["v"]) == d.v and int(r["wetting"]) == d.wetting \
        and all(np.float32(float(r[c])) == np.float32(d[c]) for c in ("mass", "x", "y", "z"))
    check(f"impact {i}: pandas row equals export's", same)
drows = plain(dry_csv)
if len(dry):
    r, d = drows[0], dry.iloc[0]
    check("dry-out 0: t_evap = t_dry - t_wet as export writes it",
          float(r["t_evap"]) == d.t_dry - d.t_wet and int(r["particle"]) == d.particle)
check("recorded times and stride attributes", list(f["impacts"].attrs["recorded"]) == list(f.attrs["time"])
      and f["impacts"].attrs["stride"] == 1)
check("every impact written: events = rows", f["impacts"].attrs["events"] == len(df))
sys.exit(fail)
PY
"$PY" "$tmp/load.py" "$tmp/r" "$tmp/stats.json" "$tmp/imp.csv" "$tmp/dry.csv"
check "pandas loads the track file as documented" "[ $? -eq 0 ]"

# windows only, every 3rd impact
"$SPRAYBED" run "$case" -o "$tmp/w" "${sets[@]}" --set 'track.impact_window=0.02 s' \
  --set 'track.impact_stride=3' --set track.record=windows 2>"$tmp/err2"; rc=$?
check "windowed, thinned run exits 0 and passes the track checks" "[ $rc -eq 0 ] && grep -q 'they account for the deposited water and solids' '$tmp/err2'"
"$PY" - "$tmp/w/track_0000.h5" <<'PY'
import sys, h5py, pandas as pd
f = h5py.File(sys.argv[1], "r")
df = pd.DataFrame(f["impacts"][:])
a = f["impacts"].attrs
t0, t1 = a["recorded"]
ok = abs(t0 - 0.04) < 1e-12 and a["stride"] == 3 and len(df) > 10 and df.t.min() >= t0 \
     and a["events"] > 3 * len(df) - 3
print(f"  recorded [{t0}, {t1}] s, stride {a['stride']}: {len(df)} rows of {a['events']} impacts")
sys.exit(0 if ok else 1)
PY
check "windowed file: impacts from the window's start on, every 3rd, events counted" "[ $? -eq 0 ]"
"$SPRAYBED" stats "$tmp/w" --window ':' 2>"$tmp/err3" >/dev/null; rc=$?
check "stats --window before the recorded impacts: one-line user error" "[ $rc -eq 2 ] && [ \$(wc -l <'$tmp/err3') -eq 1 ] && grep -q 'track.record = all' '$tmp/err3'"
"$SPRAYBED" stats "$tmp/w" --window '0.045 s:' >/dev/null 2>&1
check "stats --window inside the recorded impacts" "[ $? -eq 0 ]"
exit $fail
