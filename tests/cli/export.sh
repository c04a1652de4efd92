#!/usr/bin/env bash
# spraybed export on a short coupled run of the demo (20 ms, about 7000 impacts, 1 MB of
# CSV): into a pipe closed after one line (`| head -1`) it prints that line and nothing
# else and exits 0 (no PETSc "Broken Pipe" abort); a full disk (/dev/full) stays an
# error; headers carry units; the integer columns hold integers on every row (and pandas
# reads them as int64 where pandas is installed).
source "$(dirname "$0")/lib/prelude.bash"
"$SPRAYBED" run "$SRC/cases/demo/demo.cfg" -o "$tmp/r" --set 'time.end=0.02 s' \
  --set 'time.snapshot_interval=0 s' >/dev/null 2>"$tmp/err"
rc=$?
check "the demo runs 20 ms" "[ $rc = 0 ]"
[ $rc = 0 ] || { cat "$tmp/err"; exit 1; }
"$SPRAYBED" export "$tmp/r" >"$tmp/all.csv"
check "the whole export is larger than a pipe's buffer ($(wc -c <"$tmp/all.csv") bytes)" \
  "[ \$(wc -c <'$tmp/all.csv') -gt 200000 ]"
"$SPRAYBED" export "$tmp/r" 2>"$tmp/pipe.err" | head -1 >"$tmp/one.txt"
rc=${PIPESTATUS[0]}
check "export | head -1: one line, the header" "[ \$(wc -l <'$tmp/one.txt') = 1 ] && cmp -s '$tmp/one.txt' <(head -1 '$tmp/all.csv')"
check "export | head -1: nothing on stderr, status 0 (was: 59 and a PETSc abort)" "[ ! -s '$tmp/pipe.err' ] && [ $rc = 0 ]"
"$SPRAYBED" export "$tmp/r" --particle 3 2>"$tmp/pipe2.err" | head -c 10 >/dev/null
"$SPRAYBED" export "$tmp/r" >/dev/full 2>"$tmp/full.err"
rc=$?
check "export >/dev/full: exit 2, one line naming the standard output" \
  "[ $rc = 2 ] && [ \$(wc -l <'$tmp/full.err') = 1 ] && grep -q 'standard output' '$tmp/full.err'"
"$SPRAYBED" export "$tmp/r" --events dryouts >"$tmp/dry.csv"
pid=$(awk -F, 'NR == 2 {print $2}' "$tmp/all.csv")
"$SPRAYBED" export "$tmp/r" --particle "$pid" >"$tmp/one_particle.csv"
python3 - "$tmp" <<'PY'
import csv, re, sys
d = sys.argv[1]
want = {"all.csv": ["t [s]", "particle [-]", "x_s [kg/kg]", "v [m/s]", "mass [kg]", "x [m]", "y [m]",
                    "z [m]", "wetting [-]"],
        "dry.csv": ["particle [-]", "t_wet [s]", "t_dry [s]", "t_evap [s]", "water [kg]", "impacts [-]"],
        "one_particle.csv": ["t [s]", "event", "x_s [kg/kg]", "v [m/s]", "mass [kg]", "x [m]", "y [m]",
                             "z [m]", "t_wet [s]", "t_evap [s]", "water [kg]", "impacts [-]"]}
ints = {"particle [-]", "wetting [-]", "impacts [-]"}
for name, head in want.items():
    rows = list(csv.reader(open(f"{d}/{name}")))
    assert rows[0] == head, (name, rows[0])
    cols = [i for i, h in enumerate(head) if h in ints]
    for r in rows[1:]:
        for i in cols:
            assert re.fullmatch(r"-?\d+", r[i]), (name, head[i], r)
    print(f"     {name}: {len(rows) - 1} rows, integer columns {[head[i] for i in cols]} integer on every row")
assert len(list(open(f"{d}/one_particle.csv"))) > 1, "the particle has events"
PY
check "headers with units; integer columns integer on every row" "[ $? = 0 ]"
# pandas where it is installed (Debian's python3-pandas): the integer columns read as int64
py=""
for p in python3 /usr/bin/python3; do "$p" -c 'import pandas' 2>/dev/null && { py=$p; break; }; done
if [ -n "$py" ]; then
  "$py" - "$tmp" <<'PY'
import sys, pandas as pd
d = sys.argv[1]
a = pd.read_csv(f"{d}/all.csv"); p = pd.read_csv(f"{d}/one_particle.csv")
assert str(a["particle [-]"].dtype) == "int64" and str(a["wetting [-]"].dtype) == "int64", a.dtypes
assert str(p["impacts [-]"].dtype) == "int64", p.dtypes
assert str(a["t [s]"].dtype) == "float64"
PY
  check "pandas: particle, wetting, impacts read as int64" "[ $? = 0 ]"
else
  echo "skip pandas: not installed (python3-pandas)"
fi
exit $fail
