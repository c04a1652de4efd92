#!/usr/bin/env bash
# spraybed report: runs with and without monitors and tracked events, a parity plot of the
# paper's model (32); figures valid (PNG signature and IHDR, SVG as XML, series per figure
# against figures.json and the input), missing figures listed, user errors one line.
set -u
SPRAYBED=${SPRAYBED:?path of the spraybed program}
SRC=${SB_SOURCE_DIR:-.}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
ok=0; fail=0
pass() { echo "ok   $1"; ok=$((ok + 1)); }
bad() { echo "FAIL $1"; fail=$((fail + 1)); }

for r in lab pilot empty; do mkdir -p "$tmp/$r"; echo '{"status": "finished"}' >"$tmp/$r/run.json"; done
python3 - "$tmp" <<'PY'
import math, sys
d = sys.argv[1]
# lab: descriptive names; pilot: those of the coupled run and its spray (T_p, M_s_mean)
heads = {"lab": "time [s],mean particle temperature [K],mean surface water per parcel [kg],bed height [m]",
         "pilot": "t [s],T_p [K],M_s_mean [kg],bed_height [m]"}
for name, T, M in (("lab", 347.0, 1.3e-9), ("pilot", 345.0, 2.5e-9)):
    with open(f"{d}/{name}/monitors.csv", "w") as f:
        f.write(f"# synthetic monitors\n{heads[name]}\n")
        for i in range(121):
            t = 0.25 * i
            f.write(f"{t},{293.15 + (T - 293.15) * (1 - math.exp(-t / 4))},{M * (1 - math.exp(-t / 3))},0.1\n")
with open(f"{d}/sa.csv", "w") as f:
    f.write("id,Sa,mu0_t_evap,mu0_x_s_imp,mu1_x_s_imp,mu2_x_s_imp,mu2_v_imp\n")
    for i in range(6):
        f.write(f"{i // 2},{3 + 0.3 * i},{0.5 + 0.1 * i},0.35,0.01,0.0001,{0.05 * i}\n")
PY

"$SPRAYBED" report "$tmp/lab" "$tmp/pilot" "$tmp/empty" --fit "$SRC/models/paper-eq32.json" --table "$tmp/sa.csv" \
  -o "$tmp/out" >"$tmp/out.txt" 2>&1 && pass "report ran" || { bad "report ran"; cat "$tmp/out.txt"; }
python3 - "$tmp/out" <<'PY' && pass "figures valid (PNG, SVG), series as the input, missing ones listed" || bad "figure checks"
import json, re, struct, sys, xml.etree.ElementTree as ET
out = sys.argv[1]
doc = json.load(open(f"{out}/figures.json"))
figs = {f["name"]: f for f in doc["figures"]}
want = {"temperature": ["lab", "pilot"], "surface-water": ["lab", "pilot"],
        "parity-1": ["measurements", "median of each id"]}
assert set(figs) == set(want), sorted(figs)
for name, series in want.items():
    f = figs[name]
    assert f["series"] == series, (name, f["series"])
    png = open(f"{out}/{f['png']}", "rb").read()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and png[12:16] == b"IHDR", name
    w, h = struct.unpack(">II", png[16:24])
    assert 600 <= w <= 2000 and 300 <= h <= 2000, (name, w, h)
    root = ET.parse(f"{out}/{f['svg']}").getroot()
    assert root.tag.endswith("svg"), name
    cols = {e.get(a, "").upper() for e in root.iter() for a in ("stroke", "fill")}
    cols = {c for c in cols if re.fullmatch("#[0-9A-F]{6}", c)} - {"#000000", "#FFFFFF"}
    assert len(cols) == len(series), (name, cols)
    texts = " ".join("".join(e.itertext()) for e in root.iter() if e.tag.endswith("text"))
    for s in series:
        assert s in texts, (name, s, "legend")
    print(f"     {name}: {w}x{h} PNG, SVG with {len(cols)} series colours, legend {series}")
miss = {(m["figure"], m["run"]) for m in doc["missing"]}
for fig in ("temperature", "surface-water"):
    assert (fig, "empty") in miss, fig
for r in ("lab", "pilot", "empty"):
    assert ("dist-*, moments", r) in miss and ("profiles", r) in miss and ("gas-midplane", r) in miss, r
for q in ("dist-t_evap", "dist-x_s_imp", "dist-v_imp", "moments"):
    assert (q, None) in miss, q
html = open(f"{out}/index.html").read()
assert html.count('class="missing"') == len(doc["missing"]), "index.html lists every missing figure"
for f in figs.values():
    assert f'src="{f["png"]}"' in html and f'href="{f["svg"]}"' in html
print(f"     {len(doc['missing'])} missing entries, all in index.html")
PY
python3 - "$tmp/out" <<'PY' && pass "axis labels with units" || bad "axis labels"
import sys, xml.etree.ElementTree as ET
def texts(f):
    return ["".join(e.itertext()) for e in ET.parse(f).getroot().iter() if e.tag.endswith("text")]
t = texts(sys.argv[1] + "/temperature.svg")
assert "time [s]" in t and "mean particle temperature [oC]" in t, t
w = texts(sys.argv[1] + "/surface-water.svg")
assert "mean surface water per parcel [\u03bcg]" in w or "mean surface water per parcel [μg]" in w, w
p = texts(sys.argv[1] + "/parity-1.svg")
assert any(x.startswith("measured Sa [") for x in p) and any(x.startswith("predicted Sa [") for x in p), p
PY

# a real (DEM-only) run: profiles from its particle snapshots, chosen by --window
if "$SPRAYBED" run "$SRC/cases/demo/demo.cfg" -o "$tmp/demo" --set gas.enabled=false --set spray.rate="0 g/min" --set time.end="0.05 s" \
     --set time.snapshot_interval="0.02 s" >/dev/null 2>&1; then
  "$SPRAYBED" report "$tmp/demo" -o "$tmp/od" --window 0.01:1 >/dev/null 2>&1
  "$SPRAYBED" report "$tmp/demo" -o "$tmp/ow" --window "5 s:6 s" >/dev/null 2>&1
  python3 - "$tmp" <<'PY' && pass "a DEM-only run: Fig. 13 profiles from its snapshots; --window selects them" || bad "profiles of a real run"
import json, struct, sys
d = sys.argv[1]
a = json.load(open(d + "/od/figures.json")); b = json.load(open(d + "/ow/figures.json"))
f = {x["name"]: x for x in a["figures"]}
assert f["profiles"]["series"] == ["demo"], f
png = open(d + "/od/profiles.png", "rb").read()
assert png[:8] == b"\x89PNG\r\n\x1a\n" and struct.unpack(">II", png[16:24]) == (1200, 700)
assert "profiles" not in {x["name"] for x in b["figures"]}
assert any(m["figure"] == "profiles" and "window 5:6 s" in m["reason"] for m in b["missing"]), b["missing"]
PY
else bad "a DEM-only run of the demo failed"; fi

# Fig. 10 from the gas snapshots of a short coupled run of the demo (the real writer): humid
# inlet gas (10 g/kg) into dry 85 degC gas over a 60 degC bed, snapshots at 0, 5, ..., 20 ms;
# a narrower container (an even number of cells across: z = 0 is a face) for two layers.
gas=(--set 'spray.rate=0 g/min' --set 'bed.mass=0.01 kg' --set 'time.end=0.02 s' --set 'apparatus.height=0.156 m'
     --set 'gas.inlet_humidity=0.01 kg/kg' --set 'time.snapshot_interval=0.005 s')
if "$SPRAYBED" run "$SRC/cases/demo/demo.cfg" -o "$tmp/gas" "${gas[@]}" >/dev/null 2>&1 &&
   "$SPRAYBED" run "$SRC/cases/demo/demo.cfg" -o "$tmp/even" "${gas[@]}" --set 'apparatus.base_diameter=0.062 m' \
     --set 'time.end=0.01 s' --set 'time.snapshot_interval=0 s' >/dev/null 2>&1; then
  for w in all 0.004:0.006 0.009:0.011 0.004:0.011 0.0175:0.02; do
    opt=(); [ $w = all ] || opt=(--window $w)
    "$SPRAYBED" report "$tmp/gas" "$tmp/even" "$tmp/lab" -o "$tmp/g-$w" "${opt[@]}" >/dev/null 2>&1 || bad "report of gas snapshots ($w)"
  done
  python3 - "$tmp" <<'PY' && pass "gas-midplane (Fig. 10): PNG, SVG, colour maps of the gas cells, means over the window" || bad "gas-midplane"
import csv, json, math, re, struct, sys, xml.etree.ElementTree as ET
d = sys.argv[1]
def load(w):
    doc = json.load(open(f"{d}/g-{w}/figures.json"))
    f = {x["name"]: x for x in doc["figures"]}["gas-midplane"]
    assert f["data"] == "gas-midplane.csv", f
    assert any(m["figure"] == "gas-midplane" and m["run"] == "lab" and "no gas snapshots" in m["reason"]
               for m in doc["missing"]), doc["missing"]
    rows = list(csv.reader(l for l in open(f"{d}/g-{w}/gas-midplane.csv") if not l.startswith("#")))
    assert rows[0] == ["run", "x [m]", "y [m]", "z [m]", "snapshots", "t0 [s]", "t1 [s]", "T [K]",
                       "vapour mass fraction [kg/kg]"], rows[0]
    cells = {}
    for r in rows[1:]:
        cells[(r[0], round(float(r[1]), 6), round(float(r[2]), 6))] = [float(v) for v in r[3:]]
    texts = ["".join(e.itertext()) for e in ET.parse(f"{d}/g-{w}/gas-midplane.svg").getroot().iter()
             if e.tag.endswith("text")]
    return f, cells, texts, doc
f, cells, texts, doc = load("all")
assert f["series"] == ["gas", "even"], f
assert not any(m["figure"] == "gas-midplane" and m["run"] in ("gas", "even") for m in doc["missing"])
png = open(f"{d}/g-all/gas-midplane.png", "rb").read()
assert png[:8] == b"\x89PNG\r\n\x1a\n" and png[12:16] == b"IHDR", "PNG"
assert struct.unpack(">II", png[16:24]) == (1200, 900), struct.unpack(">II", png[16:24])
svg = open(f"{d}/g-all/gas-midplane.svg").read()
fills = re.findall(r'fill="(#[0-9A-Fa-f]{6})"', svg)
assert len(fills) > 2 * (220 + 160) and len(set(fills)) > 40, (len(fills), len(set(fills)))
dflt = "(default window t > 0)"
for t in ("gas: gas temperature, z = 0 m", "gas: vapour mass fraction, z = 0 m", "mean of 4 snapshots 0.005-0.02 s " + dflt,
          "even: gas temperature, z = 0 m (mean of 2 layers)", "instantaneous, t = 0.01 s " + dflt, "x [m]", "y (height) [m]"):
    assert t in texts, (t, texts)
assert any(t.startswith("T") and "C]" in t for t in texts) and "vapour y [g/kg]" in texts, texts
# the gas cells of the mid-plane and only those: centres inside the container (R = 0.04 m at z = 0;
# R = 0.031 m at z = +-h/2 for the narrow one), below the outlet at 0.156 m (20 rows of h = 7.8 mm)
h = 0.0078
for run, n, R, z in (("gas", 13, 0.04, 0.0), ("even", 10, 0.031, h / 2)):
    want = {(run, round(-n * h / 2 + (i + 0.5) * h, 6), round((j + 0.5) * h, 6)) for i in range(n) for j in range(20)
            if (-n * h / 2 + (i + 0.5) * h) ** 2 + z * z < R * R}
    got = {k for k in cells if k[0] == run}
    assert got == want, (run, sorted(got ^ want)[:5], len(got), len(want))
for k, (zc, ns, t0, t1, T, Y) in cells.items():
    assert zc == 0 and 333.15 - 1e-9 <= T <= 358.15 + 1e-9 and -1e-12 <= Y <= 0.01 + 1e-12, (k, T, Y)
    assert (ns, t0, t1) == ((4, 0.005, 0.02) if k[0] == "gas" else (1, 0.01, 0.01)), (k, ns, t0, t1)
assert max(v[5] for v in cells.values()) > 0.005 and min(v[4] for v in cells.values()) < 350, "the fields vary"
# one snapshot: instantaneous; two: their mean, cell by cell
_, c1, t1x, _ = load("0.004:0.006"); _, c2, _, _ = load("0.009:0.011"); _, c12, t12, _ = load("0.004:0.011")
assert "instantaneous, t = 0.005 s (window 0.004:0.006 s)" in t1x, t1x
assert "mean of 2 snapshots 0.005-0.01 s (window 0.004:0.011 s)" in t12, t12
for k in c12:
    if k[0] != "gas": continue
    for q in (4, 5):
        assert math.isclose(c12[k][q], 0.5 * (c1[k][q] + c2[k][q]), rel_tol=1e-12, abs_tol=1e-15), (k, q)
print(f"     {len(cells)} gas cells in 2 runs, {len(set(fills))} colours; window means = means of the snapshots")
# a window ending on the last snapshot (0.02 s = 40 steps) finds it, gas and particles alike
_, _, tl, docl = load("0.0175:0.02")
assert "instantaneous, t = 0.02 s (window 0.0175:0.02 s)" in tl, tl
pt = ["".join(e.itertext()) for e in ET.parse(f"{d}/g-0.0175:0.02/profiles.svg").getroot().iter() if e.tag.endswith("text")]
assert any("gas: t = 0.02 s" in t for t in pt), pt
assert not any(m["figure"] == "profiles" and m["run"] == "gas" for m in docl["missing"]), docl["missing"]
PY
  # what a run cannot give is listed with the reason: a snapshot without its grid attributes,
  # a window without a gas snapshot; the figure's CSV is linked from index.html
  # (an HDF5 file without them: a particle snapshot in the place of gas_000002.h5)
  cp -r "$tmp/gas" "$tmp/nogrid" && cp "$tmp/gas/particles_00000.h5" "$tmp/nogrid/gas_000002.h5"
  "$SPRAYBED" report "$tmp/nogrid" -o "$tmp/g-nogrid" >/dev/null 2>&1
  "$SPRAYBED" report "$tmp/gas" -o "$tmp/g-late" --window "5 s:6 s" >/dev/null 2>&1
  python3 - "$tmp" <<'PY' && pass "gas-midplane: missing grid file and empty window named; CSV linked" || bad "gas-midplane reasons"
import json, sys
d = sys.argv[1]
def why(o, run):
    doc = json.load(open(f"{d}/{o}/figures.json"))
    assert "gas-midplane" not in {f["name"] for f in doc["figures"]}, o
    return [m["reason"] for m in doc["missing"] if m["figure"] == "gas-midplane" and m["run"] == run]
r = why("g-nogrid", "nogrid")
assert len(r) == 1 and "gas_000002.h5" in r[0] and "grid_cells" in r[0], r
r = why("g-late", "gas")
assert r == ["no gas snapshot in the window 5:6 s"], r
assert '<a href="gas-midplane.csv">CSV</a>' in open(f"{d}/g-all/index.html").read()
PY
else bad "a coupled run of the demo failed"; fi

"$SPRAYBED" report "$tmp/lab" --fit "$SRC/models/paper-eq32.json" -o "$tmp/o2" >/dev/null 2>"$tmp/e1"
[ $? = 2 ] && [ "$(wc -l <"$tmp/e1")" = 1 ] && grep -q "has no --table" "$tmp/e1" && pass "--fit without --table: one-line error" || bad "--fit alone: $(cat "$tmp/e1")"
cut -d, -f1,3- "$tmp/sa.csv" >"$tmp/nosa.csv"
"$SPRAYBED" report --fit "$SRC/models/paper-eq32.json" --table "$tmp/nosa.csv" -o "$tmp/o3" >/dev/null 2>"$tmp/e2"
[ $? = 2 ] && grep -q "no column 'Sa'" "$tmp/e2" && pass "table without the target: named" || bad "no target: $(cat "$tmp/e2")"
"$SPRAYBED" report -o "$tmp/o4" >/dev/null 2>"$tmp/e3"
[ $? = 2 ] && grep -q "needs run directories" "$tmp/e3" && pass "nothing to report: user error" || bad "no input: $(cat "$tmp/e3")"
echo "$ok passed, $fail failed"
[ $fail = 0 ]
