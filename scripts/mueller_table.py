#!/usr/bin/python3
"""The table of the Mueller sensitivity study (scripts/mueller-sensitivity.sh): one row per
analysed factor in OUT (FACTOR.cmp/summary.json, its changes in FACTOR.factor), with the
RMS difference at both heights, the mean difference, the walls' and the peak's values at
31.2 mm and the standard error of the simulated time mean; a markdown table on stdout.
Extra rows: --row NAME=SUMMARY_JSON (an analysis made elsewhere, e.g. another averaging).

usage: mueller_table.py OUT [--row NAME=SUMMARY_JSON]...
"""
import argparse, glob, json, os, sys


def row(name, changes, s):
    a, b = s["heights"]["16.4 mm"], s["heights"]["31.2 mm"]

    def se(r):
        return "-" if r["se_of_time_mean"] is None else f"{r['se_of_time_mean']:.3f}"

    def rms(r):
        e = r.get("rms_se")
        return f"{r['rms']:.3f}" + ("" if e is None else f" ± {e:.3f}")

    return (f"| {name} | {changes or '(the case)'} | {rms(a)} | {a['mean_difference']:+.3f} | "
            f"{se(a)} | {rms(b)} | {b['mean_difference']:+.3f} | "
            f"{b['wall_left'][0]:.3f} / {b['wall_right'][0]:.3f} | {b['peak'][0]:.3f} at "
            f"{b['peak_x_m'][0] * 1e3:.1f} mm | {se(b)} |")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--row", action="append", default=[])
    o = ap.parse_args()
    rows = []
    for f in sorted(glob.glob(os.path.join(o.out, "*.cmp", "summary.json"))):
        name = os.path.basename(os.path.dirname(f))[:-4]
        fac = os.path.join(o.out, name + ".factor")
        changes = ", ".join(l.strip() for l in open(fac) if l.strip()) if os.path.exists(fac) else ""
        rows.append(row(name, changes, json.load(open(f))))
    for r in o.row:
        name, _, path = r.partition("=")
        s = json.load(open(path))
        rows.append(row(name, s.get("time_mean", ""), s))
    if not rows:
        sys.exit(f"mueller_table: no FACTOR.cmp/summary.json in {o.out}")
    print("| factor | changes | RMS 16.4 mm | mean diff. | SE | RMS 31.2 mm | mean diff. | "
          "walls 31.2 mm (MRI 0.402 / 0.446) | peak 31.2 mm (MRI 0.678 at 23.4 mm) | SE |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    print("\n".join(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
