#!/usr/bin/env bash
# CFD-DEM coupling validation behind `make validate` (tens of minutes on 2 cores);
# docs/validation.md ("Coupling") records the results.
#   1. defluidisation curves of the paper's particles (650 um, 1400 kg/m3) in N2 at
#      85 degC (bench_couple curve): Beetstra and Gidaspow at delta_CG = 4 in a 5.46 cm
#      square duct with a 3 cm bed (3.9 cells tall); Beetstra at delta_CG = 4 with the GF3
#      bed height, 7.6 cm (9.7 cells); Beetstra at delta_CG = 4 and 2 with a 4 cm bed in a
#      7.8 cm duct (the coarse-graining pair) and with a 2 cm bed in a 3.9 cm duct (the
#      same pair where walls and floor are a larger share of the bed: reported).  u_mf is
#      read off as experimenters do: the fixed-bed points below 0.6 of the plateau fitted
#      by dp = a U + b U^2, cut with the plateau (mean of the points at U >= 1.5 u_mf,WY).
#      Checks: the plateau (distributor pressure and fluid force on the parcels) within 3 %
#      of the buoyant weight / area; u_mf within 5 % of the drag law's own prediction, the
#      same reading of the law summed over the bed's measured rows (dp_rows: the packing
#      and the grid as they are); u_mf of the GF3-height bed within 15 % of Wen-Yu (the
#      shallow beds' figures are reported: their floor and surface rows are half the bed,
#      docs/validation.md); delta_CG 2 and 4 give u_mf and plateau within 5 % of each
#      other in the 4 cm bed.
#   2. the demo bed without spray for 2 s (cases/validation/couple_demo_heat.cfg) and a
#      reduced-cost GF3 reference case (Table 2, ID 4) without spray for 3 s
#      (cases/validation/couple_gf3_reduced.cfg: delta_CG 8, 15.6 mm cells): the mean
#      particle temperature against the lumped bed balance
#      M c_p dT/dt = c_g (m_g (T_in - T) + m_a (T_a - T)) (nozzle air m_a at T_a; gas leaving
#      at bed temperature): the heating rate after 0.5 s (the start differs: the gas filling
#      the bed at t = 0 is at the initial gas temperature), the whole rise reported,
#      the exchange's energy balance (monitors' energy_error) below 1e-6, the bed pressure
#      drop fluctuating (bubbling) about weight / inlet area.
#   3. with SB_VALIDATE_LONG=1 only: the GF3 reference case at the paper's resolution,
#      cases/validation/couple_gf3.cfg, for SB_GF3_END (default the case's 10 s; hours
#      here), with the checks of 2.
# SB_VALIDATE_NP=N runs the curves and the coupled runs on N ranks (mpirun); the delta_CG 2
# curve of the 4 cm bed (126,932 parcels) takes about an hour on 2 ranks.
# Figures: SVG into $OUT and docs/validation/ (written by the Python below, no libraries).
# SB_VALIDATE_REUSE=1 keeps curves and runs already in $OUT.
#   scripts/validate-couple.sh [BUILD_DIR]
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$src/build}
[ "${build#/}" = "$build" ] && build=$src/$build
out=${OUT:-$build/validate-couple}
mkdir -p "$out" "$src/docs/validation"
[ -x "$build/bench_couple" ] || { echo "validate-couple: build bench_couple first" >&2; exit 2; }
[ -x "$build/spraybed" ] || { echo "validate-couple: build spraybed first" >&2; exit 2; }
launch=()
[ "${SB_VALIDATE_NP:-1}" -gt 1 ] && launch=(mpirun -np "$SB_VALIDATE_NP")
# tag, then bench_couple curve options.  The single curves run the DEM at 5e-5 s, 0.19 of
# the 2.6 mm parcels' Rayleigh step: at Table 4's 1e-4 s (0.38) a defluidised bed jitters
# and compacts (u_mf from the curve 14 % lower) and the 7.6 cm bed blew up in three of four
# runs (docs/dem.md).  Each delta_CG pair shares its duct and bed and the same DEM step
# relative to the Rayleigh time, 0.38: 1e-4 s for 2.6 mm, 5e-5 s for 1.3 mm (the pair's gap
# does not depend on it: -13.7 % at 0.38, -13.1 % at 0.19 in the 4 cm, 3.9 cm bed).  u_mf
# is not converged in the step at 5e-5 s: the GF3-height bed runs at 2.5e-5 s too, and
# the check against Wen-Yu uses that one.
while read -r tag opts; do
  f="$out/curve_$tag.csv"
  # (</dev/null: mpirun would read the list below as its standard input)
  # (written to $f.part and renamed when complete: a stopped curve is not reused half done)
  [ -s "$f" ] && [ "${SB_VALIDATE_REUSE:-0}" = 1 ] ||
    { "${launch[@]}" "$build/bench_couple" curve $opts >"$f.part" </dev/null && mv "$f.part" "$f"; }
done <<'LIST'
beetstra_cg4 -drag beetstra -cg 4 -dt_dem 5e-5
gidaspow_cg4 -drag gidaspow -cg 4 -dt_dem 5e-5
beetstra_cg4_tall -drag beetstra -cg 4 -bed 0.076 -dt_dem 5e-5
beetstra_cg4_tall_dt25 -drag beetstra -cg 4 -bed 0.076 -dt_dem 2.5e-5
beetstra_cg4_small -drag beetstra -cg 4 -ax 0.039 -bed 0.02
beetstra_cg2_small -drag beetstra -cg 2 -ax 0.039 -bed 0.02 -dt_dem 5e-5
beetstra_cg4_deep -drag beetstra -cg 4 -ax 0.078 -bed 0.04
beetstra_cg2_deep -drag beetstra -cg 2 -ax 0.078 -bed 0.04 -dt_dem 5e-5
LIST
[ -s "$out/demo_heat/timings.json" ] && [ "${SB_VALIDATE_REUSE:-0}" = 1 ] ||
  "${launch[@]}" "$build/spraybed" run "$src/cases/validation/couple_demo_heat.cfg" -o "$out/demo_heat" --force
[ -s "$out/gf3_reduced/timings.json" ] && [ "${SB_VALIDATE_REUSE:-0}" = 1 ] ||
  "${launch[@]}" "$build/spraybed" run "$src/cases/validation/couple_gf3_reduced.cfg" -o "$out/gf3_reduced" --force
if [ "${SB_VALIDATE_LONG:-0}" = 1 ]; then
  [ -s "$out/gf3/timings.json" ] && [ "${SB_VALIDATE_REUSE:-0}" = 1 ] ||
    "${launch[@]}" "$build/spraybed" run "$src/cases/validation/couple_gf3.cfg" -o "$out/gf3" --force \
      ${SB_GF3_END:+--set "time.end=$SB_GF3_END s"}
  "$build/bench_couple" cells "$src/cases/validation/couple_gf3.cfg" >"$out/gf3_cells.json"
fi
"$build/bench_couple" cells "$src/cases/validation/couple_demo_heat.cfg" >"$out/demo_cells.json"
"$build/bench_couple" cells "$src/cases/validation/couple_gf3_reduced.cfg" >"$out/gf3_reduced_cells.json"
rc=0
python3 - "$out" "$src/docs/validation" <<'PY' | tee "$out/summary.txt" || rc=$?
import csv, json, math, os, sys
out, figdir = sys.argv[1], sys.argv[2]
fail = []
def check(name, ok, text):
    print(("ok   " if ok else "FAIL ") + name + ": " + text)
    if not ok: fail.append(name)

def read_curve(path):
    lines = [r for r in csv.reader(open(path)) if r and not r[0].startswith(("#", "spraybed:"))]
    keys = [h.split(" ")[0] for h in lines[0]]
    data = [dict(zip(keys, map(float, r))) for r in lines[1:]]
    head = open(path).readline()
    return data, float(head.split("u_mf(Wen-Yu)")[1].split()[0])

def fit_cut(fixed, key, P):
    # least squares key = a U + b U^2 over the fixed-bed points, cut with the level P
    s11 = sum(r["U"] ** 2 for r in fixed); s12 = sum(r["U"] ** 3 for r in fixed); s22 = sum(r["U"] ** 4 for r in fixed)
    t1 = sum(r["U"] * r[key] for r in fixed); t2 = sum(r["U"] ** 2 * r[key] for r in fixed)
    det = s11 * s22 - s12 * s12
    a, b = (t1 * s22 - t2 * s12) / det, (s11 * t2 - s12 * t1) / det
    if b < 0:  # Ergun's inertial term cannot be negative: noise; fit the line through 0
        a, b = t1 / s11, 0.0
    return P / a if b == 0 else (-a + math.sqrt(a * a + 4 * b * P)) / (2 * b)

mean = lambda rs, k: sum(r[k] for r in rs) / len(rs)

def umf_from_curve(data, wy):
    # the experimenters' reading: the fixed-bed branch (points below 0.6 of the plateau:
    # clearly fixed, the transition is wall-supported) fitted by a U + b U^2 and cut with the
    # plateau (points at U >= 1.5 u_mf,WY).  The same reading of the drag law summed over the
    # bed's measured rows (dp_rows) is the grid's own prediction; umf_law / umf_ergun are a
    # uniform bed at the measured core voidage (bench_couple.c).
    W = data[0]["W/A"]
    plat = [r for r in data if r["U/u_mf_wenyu"] >= 1.5]
    p, pf = mean(plat, "dp"), mean(plat, "fluid_force")
    fixed = [r for r in data if r["dp"] < 0.6 * p]
    u = fit_cut(fixed, "dp", p)
    # the bed at minimum fluidisation: the measured columns interpolated to U = u_mf (the
    # soft Table 4 contacts let the fixed bed compact as the gas carries less of it)
    pts = sorted(data, key=lambda r: r["U"])
    k = max(i for i in range(len(pts) - 1) if pts[i]["U"] <= u or i == 0)
    lo, hi = pts[k], pts[k + 1]
    at = lambda key: lo[key] + (hi[key] - lo[key]) * (u - lo["U"]) / (hi["U"] - lo["U"])
    # who carries the rest of the weight at the plateau (contacts), and the parcels' momentum
    # balance (fluid + walls - gravity = momentum change) at every point (bench_couple.c)
    walls = "floor" in data[0]
    floor = mean(plat, "floor") if walls else float("nan")
    side = mean(plat, "side_walls") if walls else float("nan")
    unbal = max(abs(r["unbalanced"]) for r in data) if walls else float("nan")
    return dict(u=u, u_force=fit_cut(fixed, "dp", pf), u_rows=fit_cut(fixed, "dp_rows", p), p=p, pf=pf, W=W,
                floor=floor, side=side, unbal=unbal, walls=walls,
                wy=wy, eps_core=at("eps_core"), eps_bulk=at("eps_bulk"), eps_inner=at("eps_inner"),
                eps_wall=at("eps_wall"), u_law=at("umf_law"), u_ergun=at("umf_ergun"),
                eps_fixed=mean(fixed, "eps_core"), H=at("bed_height"))

def svg_plot(path, title, xlabel, ylabel, series, hlines=()):
    Wd, Ht, L, R, T, B = 640, 420, 70, 20, 30, 50
    xs = [x for s in series for x in s[1]]; ys = [y for s in series for y in s[2]] + [h[0] for h in hlines]
    x0, x1, y0, y1 = 0, max(xs) * 1.05, 0, max(ys) * 1.1
    X = lambda x: L + (x - x0) / (x1 - x0) * (Wd - L - R)
    Y = lambda y: Ht - B - (y - y0) / (y1 - y0) * (Ht - T - B)
    col = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e"]
    o = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif" font-size="12">' % (Wd, Ht),
         '<rect width="100%" height="100%" fill="white"/>',
         '<text x="%d" y="18" font-size="14">%s</text>' % (L, title),
         '<line x1="%d" y1="%d" x2="%d" y2="%d" stroke="black"/>' % (L, Ht - B, Wd - R, Ht - B),
         '<line x1="%d" y1="%d" x2="%d" y2="%d" stroke="black"/>' % (L, Ht - B, L, T)]
    for k in range(6):
        xv, yv = x0 + k * (x1 - x0) / 5, y0 + k * (y1 - y0) / 5
        o.append('<text x="%.1f" y="%d" text-anchor="middle">%.3g</text>' % (X(xv), Ht - B + 16, xv))
        o.append('<text x="%d" y="%.1f" text-anchor="end">%.3g</text>' % (L - 4, Y(yv) + 4, yv))
    o.append('<text x="%d" y="%d" text-anchor="middle">%s</text>' % ((L + Wd - R) / 2, Ht - 12, xlabel))
    o.append('<text x="16" y="%d" transform="rotate(-90 16 %d)" text-anchor="middle">%s</text>' % ((T + Ht - B) / 2, (T + Ht - B) / 2, ylabel))
    for h, name in hlines:
        o.append('<line x1="%d" y1="%.1f" x2="%d" y2="%.1f" stroke="black" stroke-dasharray="5,4"/>' % (L, Y(h), Wd - R, Y(h)))
        o.append('<text x="%d" y="%.1f" text-anchor="end">%s</text>' % (Wd - R - 4, Y(h) - 4, name))
    for i, (name, x, y, kind) in enumerate(series):
        c = col[i % len(col)]
        if kind == "line":
            o.append('<polyline fill="none" stroke="%s" stroke-width="2" points="%s"/>' % (c, " ".join("%.1f,%.1f" % (X(a), Y(b)) for a, b in zip(x, y))))
        else:
            o += ['<circle cx="%.1f" cy="%.1f" r="4" fill="%s"/>' % (X(a), Y(b), c) for a, b in zip(x, y)]
        o.append('<text x="%d" y="%d" fill="%s">%s</text>' % (L + 10, T + 16 + 16 * i, c, name))
    o.append("</svg>")
    for d in (out, figdir):
        open(os.path.join(d, path), "w").write("\n".join(o) + "\n")

res, series, small = {}, [], []
for tag in ("beetstra_cg4", "gidaspow_cg4", "beetstra_cg4_tall", "beetstra_cg4_tall_dt25", "beetstra_cg4_small",
            "beetstra_cg2_small", "beetstra_cg4_deep", "beetstra_cg2_deep"):
    data, wy = read_curve(os.path.join(out, "curve_%s.csv" % tag))
    r = res[tag] = umf_from_curve(data, wy)
    u, p, pf, W = r["u"], r["p"], r["pf"], r["W"]
    print("%s: u_mf %.4f m/s (%.4f with the fluid-force plateau); Wen-Yu %.4f (%+.1f %%); the drag law over the"
          " measured rows %.4f (%+.1f %%); a uniform bed at the core voidage %.4f: law %.4f (%+.1f %%), Ergun %.4f;"
          " voidage at u_mf: core %.4f (inner cells %.4f, wall cells %.4f), bulk %.4f, bed %.4f m;"
          " plateau dp %.2f Pa, fluid force %.2f Pa, W/A %.2f Pa (%+.2f %%, %+.2f %%)"
          % (tag, u, r["u_force"], wy, 100 * (u - wy) / wy, r["u_rows"], 100 * (u - r["u_rows"]) / r["u_rows"],
             r["eps_core"], r["u_law"], 100 * (u - r["u_law"]) / r["u_law"], r["u_ergun"], r["eps_core"],
             r["eps_inner"], r["eps_wall"], r["eps_bulk"], r["H"], p, pf, W, 100 * (p - W) / W, 100 * (pf - W) / W))
    check(tag + " plateau = W/A (3 %)", abs(p - W) <= 0.03 * W and abs(pf - W) <= 0.03 * W, "%.2f / %.2f Pa of %.2f" % (p, pf, W))
    if r["walls"]:
        print("info %s plateau: the floor carries %.2f Pa (%.2f %% of W/A), the side walls %.2f Pa"
              % (tag, r["floor"], 100 * r["floor"] / W, r["side"]))
        check(tag + " the parcels' momentum balance (1e-4 of W/A)", r["unbal"] <= 1e-4 * W,
              "largest residual %.3g Pa" % r["unbal"])
    check(tag + " u_mf vs the drag law over the bed's rows (5 %)", abs(u - r["u_rows"]) <= 0.05 * r["u_rows"],
          "%.4f vs %.4f m/s" % (u, r["u_rows"]))
    if tag == "beetstra_cg4_tall_dt25":  # the shortest DEM step: the GF3-height bed's u_mf
        check(tag + " u_mf vs Wen-Yu (15 %)", abs(u - wy) <= 0.15 * wy, "%.4f vs %.4f m/s (%+.1f %%)" % (u, wy, 100 * (u - wy) / wy))
    else:
        print("info %s u_mf vs Wen-Yu: %.4f vs %.4f m/s (%+.1f %%; a bed %.1f cells tall)" % (tag, u, wy, 100 * (u - wy) / wy, r["H"] / 0.0078))
    pts = (tag.replace("_", " "), [x["U"] for x in data], [x["dp"] for x in data], "points")
    (small if tag.endswith(("small", "deep")) else series).append(pts)
for bed, checked in (("deep", True), ("small", False)):
    a, b = res["beetstra_cg4_" + bed], res["beetstra_cg2_" + bed]
    du, dp_ = (b["u"] - a["u"]) / a["u"], (b["p"] - a["p"]) / a["p"]
    if checked:  # the 4 cm bed in the 7.8 cm duct: the coarse-graining criterion
        check("cg 2 vs 4, %s bed: u_mf (5 %%)" % bed, abs(du) <= 0.05, "%.4f vs %.4f m/s (%+.1f %%)" % (b["u"], a["u"], 100 * du))
        check("cg 2 vs 4, %s bed: plateau (5 %%)" % bed, abs(dp_) <= 0.05, "%.2f vs %.2f Pa (%+.1f %%)" % (b["p"], a["p"], 100 * dp_))
    else:  # walls and floor layers a parcel thick are a larger share here: reported
        print("info cg 2 vs 4, %s bed: u_mf %.4f vs %.4f m/s (%+.1f %%), plateau %.2f vs %.2f Pa (%+.1f %%)"
              % (bed, b["u"], a["u"], 100 * du, b["p"], a["p"], 100 * dp_))
    print("info cg 2 vs 4, %s bed: the drag law over the measured rows predicts %.4f vs %.4f m/s (%+.1f %%); voidage at u_mf:"
          " core %.4f vs %.4f, inner cells %.4f vs %.4f, wall cells %.4f vs %.4f, bulk %.4f vs %.4f"
          % (bed, b["u_rows"], a["u_rows"], 100 * (b["u_rows"] - a["u_rows"]) / a["u_rows"], b["eps_core"], a["eps_core"],
             b["eps_inner"], a["eps_inner"], b["eps_wall"], a["eps_wall"], b["eps_bulk"], a["eps_bulk"]))
svg_plot("couple_fluidisation.svg", "Defluidisation curves, 650 um in N2 at 85 degC, 5.46 cm duct", "U [m/s]", "dp / (W/A) [-]",
         [(n, x, [v / res[t]["W"] for v in y], k) for (n, x, y, k), t in zip(series, ("beetstra_cg4", "gidaspow_cg4", "beetstra_cg4_tall", "beetstra_cg4_tall_dt25"))],
         hlines=((1.0, "W/A"),))
svg_plot("couple_cg.svg", "Coarse graining: delta_CG 4 and 2 (2 cm bed, 3.9 cm duct; 4 cm, 7.8 cm)", "U [m/s]",
         "dp / (W/A) [-]", [(n, x, [v / res[t]["W"] for v in y], k) for (n, x, y, k), t in
                            zip(small, ("beetstra_cg4_small", "beetstra_cg2_small", "beetstra_cg4_deep", "beetstra_cg2_deep"))],
         hlines=((1.0, "W/A"),))

def heated_bed(tag, title, cells, mg, M, T0, t_from, fig, ma=0.0, Ta=343.15):
    # Lumped bed balance: m_g of N2 (normal density 1.2504 kg/m3) at T_in and m_a of nozzle
    # air at T_a (one dry gas in the model: the same c_g), bed mass M at 1250 J/(kg K) from
    # T0: M c_p dT/dt = c_g (m_g (T_in - T) + m_a (T_a - T)), the gas leaving at bed
    # temperature; c_g of N2 1040.6 J/(kg K) (345 K; within 0.3 % over 293-358 K).
    mon = list(csv.reader(open(os.path.join(out, tag, "monitors.csv"))))
    col = {h.split(" ")[0]: i for i, h in enumerate(mon[0])}
    rows = [[float(v) for v in r] for r in mon[1:]]
    cg_, cp, Tin = 1040.6, 1250.0, 358.15
    k, Teq = (mg + ma) * cg_ / (M * cp), (mg * Tin + ma * Ta) / (mg + ma)
    t = [r[col["t"]] for r in rows]; Tp = [r[col["T_p"]] for r in rows]
    lump = [Teq + (T0 - Teq) * math.exp(-k * x) for x in t]
    rise, rise_l = Tp[-1] - T0, lump[-1] - T0
    # The lumped balance describes the rate; its start differs: the gas that fills the bed
    # at t = 0 is at the initial gas temperature and heats the parcels within the first
    # steps.  Checked: the heating rate after t_from (a least-squares line through T_p)
    # against k (T_eq - T) at the window's mean T_p; reported: the whole rise.
    w = [(a, b) for a, b in zip(t, Tp) if a >= t_from]
    mt, mT = sum(a for a, _ in w) / len(w), sum(b for _, b in w) / len(w)
    slope = sum((a - mt) * (b - mT) for a, b in w) / sum((a - mt) ** 2 for a, _ in w)
    rate_l = k * (Teq - mT)
    check(tag + " heating rate after %.1f s vs lumped balance (5 %%)" % t_from, abs(slope - rate_l) <= 0.05 * rate_l,
          "dT_p/dt %.4f K/s, lumped %.4f K/s at T_p %.3f K (%+.1f %%)" % (slope, rate_l, mT, 100 * (slope - rate_l) / rate_l))
    print("info %s rise: T_p(%.2f s) - T_0 = %.3f K, lumped %.3f K (%+.1f %%); T_in - T_p %.2f K%s"
          % (tag, t[-1], rise, rise_l, 100 * (rise - rise_l) / rise_l, Tin - Tp[-1],
             "; nozzle air %.3g kg/s at %.2f K in the balance" % (ma, Ta) if ma else ""))
    ee = max(abs(r[col["energy_error"]]) for r in rows[2:])
    check(tag + " exchange energy balance (1e-6)", ee < 1e-6, "largest |gas lost - particles gained| / gained %.1e" % ee)
    late = [r for r in rows if r[col["t"]] >= t_from]
    dp = [r[col["dp_bed"]] - r[col["dp_gas"]] for r in late]
    Ag = json.load(open(os.path.join(out, cells)))["inlet_area"]
    W_A = M * 9.81 * (1 - 0.99 / 1400) / Ag
    # the reference: the monitors' dp_weight (each parcel's weight over the gas area of its
    # row: W / A in a duct or cylinder, less in the GF3 frustum that widens upwards)
    W = sum(r[col["dp_weight"]] for r in late) / len(late) if "dp_weight" in col else W_A
    dpm = sum(dp) / len(dp)
    sd = math.sqrt(sum((x - dpm) ** 2 for x in dp) / len(dp))
    check(tag + " dp fluctuates about weight / area (time means after %.1f s, 5 %%)" % t_from, abs(dpm - W) <= 0.05 * W,
          "mean %.1f Pa (%+.1f %%; min %.1f, max %.1f, std %.1f), weight over the rows' gas area %.1f Pa, W / A_inlet %.1f Pa (A_inlet %.5f m2: the staircase inlet)"
          % (dpm, 100 * (dpm - W) / W, min(dp), max(dp), sd, W, W_A, Ag))
    check(tag + " bubbles (std of dp > 10 % of the mean)", sd > 0.1 * dpm, "std / mean %.2f" % (sd / dpm))
    svg_plot(fig + "_heat.svg", title + " heated by N2 at 85 degC (no spray)", "t [s]", "T_p - T_0 [K]",
             [("simulated", t, [x - T0 for x in Tp], "line"), ("lumped bed balance", t, [x - T0 for x in lump], "line")])
    svg_plot(fig + "_dp.svg", title + " pressure drop (bubbling)", "t [s]", "dp [Pa]",
             [("dp_bed - dp_gas", t, [r[col["dp_bed"]] - r[col["dp_gas"]] for r in rows], "line")], hlines=((W, "W/A"),))

# the demo: 16.8 Nm3/h, 80 g from 60 degC; GF3 (Table 2, ID 4): 105 Nm3/h, 2 kg from 20 degC
heated_bed("demo_heat", "Demo bed", "demo_cells.json", 16.8 * 1.2504 / 3600, 0.08, 333.15, 0.5, "couple_demo")
heated_bed("gf3_reduced", "GF3 bed (reduced: delta_CG 8)", "gf3_reduced_cells.json", 105 * 1.2504 / 3600, 2.0, 293.15, 0.5,
           "couple_gf3_reduced", ma=4 / 3600)
if os.path.exists(os.path.join(out, "gf3", "monitors.csv")):
    heated_bed("gf3", "GF3 bed (delta_CG 4, 7.8 mm cells)", "gf3_cells.json", 105 * 1.2504 / 3600, 2.0, 293.15, 0.5,
               "couple_gf3", ma=4 / 3600)
sys.exit(1 if fail else 0)
PY
echo "(see $out/summary.txt)"
exit "$rc"
