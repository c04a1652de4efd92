#!/usr/bin/env bash
# ParaView opens the snapshots (docs/snapshots.md): a short coupled run of the demo (gas,
# spray, snapshots at 0, 10 and 20 ms) read with ParaView's Python (pvpython, Debian's
# paraview + python3-paraview; the test is skipped, status 77, when it is absent):
# the Xdmf3 reader gives the particles as cells, one vertex per parcel, at every time (so
# the default Surface view draws them); the gas has cell_type with the five types, its
# fields are finite in the gas cells and NaN elsewhere (colour ranges are the gas'); both
# series have the same times, those of the files' time attributes; the legacy XDMF reader
# draws the particles too.
source "$(dirname "$0")/lib/prelude.bash"
PV=${PVPYTHON:-$(command -v pvpython || true)}
if [ -z "$PV" ]; then
  echo "skip: pvpython not found (install Debian's paraview and python3-paraview)"
  exit 77
fi
"$SPRAYBED" run "$SRC/cases/demo/demo.cfg" -o "$tmp/r" --set 'time.end=0.02 s' \
  --set 'time.snapshot_interval=0.01 s' >/dev/null 2>"$tmp/err"
rc=$?
check "the demo runs 20 ms" "[ $rc = 0 ]"
[ $rc = 0 ] || { cat "$tmp/err"; exit 1; }
cat >"$tmp/pv.py" <<'PY'
import math, re, sys
from paraview.simple import *
from paraview import servermanager
from vtk.numpy_interface import dataset_adapter as dsa
import numpy as np
d = sys.argv[1]
fails = []
def check(name, cond):
    print(("ok   " if cond else "FAIL ") + name)
    if not cond: fails.append(name)
n_parcels = int(re.search(r'NumberOfElements="(\d+)"', open(d + "/particles.xmf").read()).group(1))
p = Xdmf3ReaderS(FileName=[d + "/particles.xmf"])
g = Xdmf3ReaderS(FileName=[d + "/gas.xmf"])
tp, tg = list(p.TimestepValues), list(g.TimestepValues)
check(f"gas and particle times agree: {tg} s", tp == tg and len(tp) == 3)
try:
    import h5py
    ta = [h5py.File(f"{d}/{s}_{k:0{w}d}.h5", "r").attrs["time"] for s, w in (("gas", 6), ("particles", 5))
          for k in range(3)]
    check("and the files' time attributes", [float(x) for x in ta] == tg + tp)
except ImportError:
    print("skip the time attributes: no h5py in pvpython's Python")
cells = []
for t in tp:
    p.UpdatePipeline(t)
    i = p.GetDataInformation()
    cells.append((i.GetNumberOfCells(), i.GetNumberOfPoints()))
check(f"Xdmf3 reader: the particles are cells at every time ({cells[-1][0]} cells, "
      f"{cells[-1][1]} points, {n_parcels} parcels)", all(c == n_parcels and q == n_parcels for c, q in cells))
p.UpdatePipeline(tp[-1])
check("particle arrays with self-explanatory names",
      {"diameter", "velocity", "temperature", "m_surface", "id"} <= set(p.PointData.keys()))
legacy = XDMFReader(FileNames=[d + "/particles.xmf"])
legacy.UpdatePipeline(tp[-1])
check("legacy XDMF reader: the particles are cells too",
      legacy.GetDataInformation().GetNumberOfCells() == n_parcels)
g.UpdatePipeline(tg[-1])
check("gas arrays: cell_type, temperature, vapour_mass_fraction, pressure_rel_outlet",
      {"cell_type", "temperature", "vapour_mass_fraction", "pressure_rel_outlet"} <= set(g.CellData.keys()))
data = dsa.WrapDataObject(servermanager.Fetch(g))
ct = np.asarray(data.CellData["cell_type"])
T = np.asarray(data.CellData["temperature"])
gas = (ct == 1) | (ct == 4)
types = sorted(set(ct.astype(int).tolist()))
check(f"cell types {types} (solid, fluid, outlet, wall, inlet): {int(gas.sum())} gas cells of {ct.size}",
      types == [0, 1, 2, 3, 4])
check("temperature finite in the gas, NaN elsewhere",
      bool(np.all(np.isfinite(T[gas])) and np.all(np.isnan(T[~gas]))))
lo, hi = g.CellData["temperature"].GetRange()
check(f"temperature colour range {lo:.2f}-{hi:.2f} K is the gas' (a 60 degC bed in 85 degC gas)",
      lo == float(np.min(T[gas])) and hi == float(np.max(T[gas])) and 333 < lo < hi <= 358.15 + 1e-9)
sys.exit(1 if fails else 0)
PY
timeout 120 "$PV" "$tmp/pv.py" "$tmp/r" 2>"$tmp/pverr"
rc=$?
check "pvpython checks" "[ $rc = 0 ]"
[ $rc = 0 ] || tail -20 "$tmp/pverr"
exit $fail
