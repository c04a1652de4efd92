#!/usr/bin/env bash
# Time-averaged fields of a coupled run (issue 25; docs/snapshots.md "Time averages"): the
# demo (spraying) for 30 steps of 0.5 ms, gas and particle snapshots at every step, the
# averages over time.average_from = 5 ms to 15 ms (steps 11-30).
# - average.h5 equals the mean of the 20 snapshots of the window (every step: the same
#   step-end states, so the exact time integral of the step-wise constant solution and
#   the snapshots' mean differ by round-off only), field by field, NaN outside the gas;
# - against every 5th snapshot only (equally spaced, 4 of them) the difference is the
#   sampling difference: nonzero, and in every cell within the bound the steps between
#   the snapshots give (per block of 5 steps the block mean differs from its last value
#   by at most the total variation inside the block; the bound is their mean);
# - the particles: solid_fraction + void_fraction = 1 (the same kernel, no clipping in
#   this window), the solid volume and momentum summed over the cells equal the means of
#   sum V_p and sum V_p v_p over the particle snapshots;
# - restarts from checkpoints at steps 5 (before the window), 10 (it opens) and 20 (inside)
#   write the same average.h5 as the uninterrupted run, bit for bit (the sums are in the
#   checkpoint);
# - check (and run) refuse time.average_from >= time.end in one line; check prints the window;
# - ParaView (pvpython; that part skipped when absent) opens average.xmf with the arrays,
#   cell_type and NaN outside the gas, as the snapshots;
# - scripts/mueller_compare.py --average (average.h5) gives the profiles that --window
#   gives from the snapshots of the same window.
source "$(dirname "$0")/lib/prelude.bash"
PY=/usr/bin/python3
demo="$SRC/cases/demo/demo.cfg"
common=(--set 'time.snapshot_interval=5e-4 s' --set 'time.monitor_interval=5e-4 s'
        --set 'time.average_from=5 ms' --set 'time.checkpoint_interval=2.5 ms' --set 'time.checkpoint_keep=8')
"$SPRAYBED" run "$demo" -o "$tmp/a" "${common[@]}" --set 'time.end=15 ms' >/dev/null 2>"$tmp/err"
rc=$?
check "the demo runs 30 steps with snapshots at every step" "[ $rc = 0 ] && [ -s '$tmp/a/gas_000030.h5' ]"
[ $rc = 0 ] || { cat "$tmp/err"; exit 1; }
check "average.h5 and average.xmf beside the snapshots, no .tmp left" \
  "[ -s '$tmp/a/average.h5' ] && [ -s '$tmp/a/average.xmf' ] && ! ls '$tmp/a'/*.tmp 2>/dev/null"

cat >"$tmp/cmp.py" <<'PY'
import glob, math, sys
import h5py, numpy as np
d = sys.argv[1]
fails = []
def check(name, cond):
    print(("ok   " if cond else "FAIL ") + name)
    if not cond: fails.append(name)
t = lambda h: float(np.ravel(h.attrs["time"])[0])
A = h5py.File(d + "/average.h5", "r")
t0, t1 = float(np.ravel(A.attrs["average_from"])[0]), float(np.ravel(A.attrs["average_to"])[0])
check(f"window {t0}-{t1} s in the root attributes, time {t(A)} s", t0 == 0.005 and t1 == 0.015 == t(A))
gas = [h5py.File(f, "r") for f in sorted(glob.glob(d + "/gas_[0-9]*.h5"))]
win = [h for h in gas if t(h) > t0 + 1e-12]
check(f"{len(win)} gas snapshots in the window (steps 11-30)", len(win) == 20)
names = ["void_fraction", "temperature", "vapour_mass_fraction", "pressure_rel_outlet", "density", "velocity"]
ct = np.array(A["cell_type"]); isgas = (ct == 1) | (ct == 4)
check("cell_type as the snapshots'", np.array_equal(ct, np.array(win[0]["cell_type"])))
worst = 0.0
for k in names:
    a = np.array(A[k]); s = np.array([np.array(h[k]) for h in win])
    m = s.mean(axis=0)
    g = isgas if a.ndim == 3 else isgas[..., None].repeat(3, axis=-1)
    ok_nan = bool(np.all(np.isfinite(a[g])) and np.all(np.isnan(a[~g])))
    scale = float(np.max(np.abs(m[g])))
    diff = float(np.max(np.abs(a[g] - m[g])))
    worst = max(worst, diff / scale)
    units = A[k].attrs["units"].decode()
    check(f"{k} [{units}]: average - mean of the {len(win)} snapshots {diff:.2e} ({diff/scale:.1e} of its "
          f"largest value), finite in the gas, NaN elsewhere", diff <= 1e-12 * scale and ok_nan
          and units == h5py.File(d + "/gas_000001.h5", "r")[k].attrs["units"].decode())
    # every 5th step only: steps 15, 20, 25, 30
    sub = s[4::5]
    blocks = s.reshape((4, 5) + s.shape[1:])
    tv = np.abs(np.diff(blocks, axis=1)).sum(axis=1).mean(axis=0)
    dsub = np.abs(a - sub.mean(axis=0))
    check(f"{k}: against 4 snapshots (every 5th step) the sampling difference {float(np.max(dsub[g])):.3g} "
          f"{units}, within the bound {float(np.max(tv[g])):.3g} in every cell, nonzero",
          bool(np.all(dsub[g] <= tv[g] + 1e-12 * scale)) and float(np.max(dsub[g])) > 1e3 * diff)
print(f"largest relative difference average vs the per-step snapshots: {worst:.1e}")
eps = np.array(A["solid_fraction"]); alpha = np.array(A["void_fraction"])
import csv
rows = list(csv.reader(open(d + "/monitors.csv")))
amin = min(float(r[rows[0].index("alpha_min [-]")]) for r in rows[12:])  # steps 11-30
e1 = float(np.max(np.abs(eps[isgas] + alpha[isgas] - 1)))
check(f"solid_fraction + void_fraction = 1 to {e1:.1e} (smallest alpha_g before the clip {amin:.3f} > 0.3)",
      amin > 0.3 and e1 <= 1e-12 and bool(np.all(np.isnan(eps[~isgas]))))
parts = [h5py.File(f, "r") for f in sorted(glob.glob(d + "/particles_[0-9]*.h5"))]
pw = [h for h in parts if t(h) > t0 + 1e-12]
V = [math.pi / 6 * np.array(h["diameter"]) ** 3 for h in pw]
vol = np.mean([v.sum() for v in V]); mom = np.mean([(v[:, None] * np.array(h["velocity"])).sum(axis=0) for v, h in zip(V, pw)], axis=0)
h = float(np.ravel(A.attrs["grid_cell_size"])[0])
vol_a = float(np.nansum(eps)) * h ** 3
pv = np.array(A["particle_velocity"])
mom_a = np.nansum(pv * eps[..., None], axis=(0, 1, 2)) * h ** 3
ev, em = abs(vol_a / vol - 1), float(np.max(np.abs(mom_a - mom)) / np.max(np.abs(mom)))
check(f"{len(pw)} particle snapshots: solid volume {vol_a:.6e} m3 against {vol:.6e} (rel. {ev:.1e}), "
      f"solid momentum per rho_p {mom_a} against {mom} m4/s (rel. {em:.1e})", len(pw) == 20 and ev < 1e-12 and em < 1e-10)
g3 = np.isfinite(pv)
check(f"particle_velocity finite where parcels came ({int(g3[..., 0].sum())} cells), NaN elsewhere",
      bool(np.all(g3[..., 0] == (np.nan_to_num(eps) > 0))) and np.array_equal(g3[..., 0], g3[..., 2]))
sys.exit(1 if fails else 0)
PY
$PY "$tmp/cmp.py" "$tmp/a"
check "average.h5 against the snapshots" "[ $? = 0 ]"
data="$SRC/../shared/validation/mueller2008"
if [ -s "$data/U0.6_y16.4mm.csv" ]; then # the script's two paths (the profiles, not the bed)
  $PY "$SRC/scripts/mueller_compare.py" "$tmp/a" "$data" --average -o "$tmp/ma" >/dev/null
  $PY "$SRC/scripts/mueller_compare.py" "$tmp/a" "$data" --window 0.0055:0.015 -o "$tmp/mw" >/dev/null
  check "mueller_compare.py --average gives the profiles of --window's snapshot mean (every step)" \
    "[ -s '$tmp/ma/profiles.csv' ] && cmp -s '$tmp/ma/profiles.csv' '$tmp/mw/profiles.csv'"
else
  echo "skip mueller_compare.py: no $data"
fi

# --- restart: from a checkpoint inside the window (10 ms) and from one before it (2.5 ms)
cat >"$tmp/same.py" <<'PY'
import sys, h5py, numpy as np
a, b = (h5py.File(f, "r") for f in sys.argv[1:3])
bad = [k for k in a if not np.array_equal(np.array(a[k]), np.array(b[k]), equal_nan=True)]
bad += [k for k in a.attrs if not np.array_equal(a.attrs[k], b.attrs[k])]
print("differ:", bad) if bad else None
sys.exit(1 if bad or set(a) != set(b) else 0)
PY
# the uninterrupted run's checkpoints at steps 5 (before the window), 10 (where it opens) and
# 20 (inside): a copy of the run directory without the later checkpoints restarts from it
for step in 5 10 20; do
  cp -r "$tmp/a" "$tmp/b$step"
  rm -f "$tmp/b$step/average.h5"
  for f in "$tmp/b$step"/checkpoint_*.h5; do
    k=${f##*_}; k=${k%.h5}
    [ "$k" -gt "$step" ] && rm -f "$f"
  done
  "$SPRAYBED" run --restart "$tmp/b$step" >/dev/null 2>"$tmp/err"
  rc=$?
  check "restart from step $step to 30: exits 0, average.h5 equal to the uninterrupted run's bit for bit" \
    "[ $rc = 0 ] && grep -q 'checkpoint_$step.h5' '$tmp/err' && $PY '$tmp/same.py' '$tmp/a/average.h5' '$tmp/b$step/average.h5'"
done
"$SPRAYBED" run "$demo" -o "$tmp/c" --set 'time.end=2.5 ms' --set 'time.average_from=2.5 ms' >/dev/null 2>"$tmp/err"
check "run refuses a window that holds no step too (exit 2)" "[ \$? = 2 ] && grep -q 'time.average_from' '$tmp/err'"

# --- check
"$SPRAYBED" check "$demo" --set 'time.end=1 s' --set 'time.average_from=1 s' >"$tmp/out" 2>"$tmp/err"
rc=$?
check "check refuses time.average_from = time.end, in one line naming the key" \
  "[ $rc = 2 ] && [ \$(wc -l <'$tmp/err') = 1 ] && grep -Eq '^spraybed: error: --set time.average_from: .*1 s is not before time.end = 1 s' '$tmp/err'"
"$SPRAYBED" check "$demo" >"$tmp/out" 2>&1
check "check prints the default window (the last three quarters of 5 s)" \
  "grep -q 'time averages     1.25 to 5 s (average.h5)' '$tmp/out'"

# --- ParaView
PV=${PVPYTHON:-$(command -v pvpython || true)}
if [ -z "$PV" ]; then
  echo "skip the ParaView part: pvpython not found"
  exit $fail
fi
cat >"$tmp/pv.py" <<'PY'
import sys
from paraview.simple import *
from paraview import servermanager
from vtk.numpy_interface import dataset_adapter as dsa
import numpy as np
r = Xdmf3ReaderS(FileName=[sys.argv[1] + "/average.xmf"])
r.UpdatePipeline()
tv = r.TimestepValues
tv = list(tv) if hasattr(tv, "__len__") else [tv]
keys = set(r.CellData.keys())
need = {"void_fraction", "velocity", "temperature", "vapour_mass_fraction", "solid_fraction",
        "particle_velocity", "cell_type"}
d = dsa.WrapDataObject(servermanager.Fetch(r))
ct = np.asarray(d.CellData["cell_type"]); a = np.asarray(d.CellData["void_fraction"])
gas = (ct == 1) | (ct == 4)
lo, hi = r.CellData["void_fraction"].GetRange()
ok = need <= keys and sorted(set(ct.astype(int).tolist())) == [0, 1, 2, 3, 4] and \
    bool(np.all(np.isfinite(a[gas])) and np.all(np.isnan(a[~gas]))) and 0.4 < lo < hi <= 1 and \
    tv in ([0.015], [])
print(f"arrays {sorted(keys)}; void_fraction range {lo:.3f}-{hi:.3f} over {int(gas.sum())} gas cells")
sys.exit(0 if ok else 1)
PY
timeout 120 "$PV" "$tmp/pv.py" "$tmp/a" 2>"$tmp/pverr"
rc=$?
check "ParaView's Xdmf3 reader opens average.xmf: the arrays, cell_type's five types, NaN outside the gas" "[ $rc = 0 ]"
[ $rc = 0 ] || tail -20 "$tmp/pverr"
exit $fail
