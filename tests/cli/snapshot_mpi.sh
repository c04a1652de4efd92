#!/usr/bin/env bash
# Particle snapshots on several ranks (docs/snapshots.md, docs/parallel.md): every rank
# writes its own parcels into the one file (parallel HDF5), no rank gathers them all.  A
# small agitated GF3 bed, DEM only, 50 steps with snapshots at 0, 25 and 50 steps, on 1 and
# 2 ranks, and on 2 ranks cut across the height above the thin bed (one rank holds no
# parcel: it writes an empty selection).  In every snapshot of the 2-rank runs:
# - the datasets, their shapes and types, their units and descriptions, the root's
#   attributes (time, time_units, particles) are those of the 1-rank run's snapshot;
# - /id holds every parcel once: sorted, the 1-rank snapshot's ids; /vertices is 0 ... n-1;
# - sorted by id, the step-0 snapshot (the same inserted bed, no step yet) equals the
#   1-rank one in every dataset, bit for bit; later ones agree in diameter exactly and in
#   position to 1e-9 m (round-off between rank counts);
# - particles.xmf describes each snapshot with n parcels, as the 1-rank one;
# - particles_final.csv (written by every rank too): the 1-rank run's header, every
#   parcel once (its ids, sorted, are the 1-rank run's).
source "$(dirname "$0")/lib/prelude.bash"
PY=/usr/bin/python3
$PY -c "import h5py, numpy" 2>/dev/null || { echo "skip: h5py and numpy needed"; exit 77; }
case="$SRC/cases/gf3/gf3-ref.cfg"
sets=(--set gas.enabled=false --set 'spray.rate=0 g/min' --set 'bed.mass=0.02 kg' --set 'time.end=0.005 s'
      --set 'time.monitor_interval=0.0025 s' --set 'time.snapshot_interval=0.0025 s' --set 'dem.agitation=0.5 m/s')
"$SPRAYBED" run "$case" -o "$tmp/r1" "${sets[@]}" 2>"$tmp/err1"; rc=$?
check "1 rank exits 0" "[ $rc -eq 0 ]"
mpirun --oversubscribe -np 2 "$SPRAYBED" run "$case" -o "$tmp/r2" "${sets[@]}" 2>"$tmp/err2"; rc=$?
check "2 ranks exit 0, both hold parcels" "[ $rc -eq 0 ] && grep -q 'decomposed over 2 ranks: [1-9]' '$tmp/err2'"
mpirun --oversubscribe -np 2 "$SPRAYBED" run "$case" -o "$tmp/y2" "${sets[@]}" \
  --petsc "-da_processors_x 1 -da_processors_y 2 -da_processors_z 1" 2>"$tmp/erry"; rc=$?
check "2 ranks cutting the height exit 0, one rank without parcels" "[ $rc -eq 0 ] && grep -q 'decomposed over 2 ranks: 0 to' '$tmp/erry'"
for r in r2 y2; do
  $PY - "$tmp/r1" "$tmp/$r" <<'PY'
import glob, os, re, sys
import h5py, numpy as np
a, b = sys.argv[1], sys.argv[2]
fails = 0
def check(what, ok):
    global fails
    print(("ok   " if ok else "FAIL ") + os.path.basename(b) + ": " + what)
    fails += not ok
fa = sorted(glob.glob(a + "/particles_[0-9]*.h5"))
fb = sorted(glob.glob(b + "/particles_[0-9]*.h5"))
check(f"{len(fb)} snapshots, as on 1 rank", len(fa) == 3 and [os.path.basename(f) for f in fa] == [os.path.basename(f) for f in fb])
def attrs(o):
    return {k: (v.decode() if isinstance(v, bytes) else np.ravel(v).tolist()) for k, v in o.attrs.items()}
for k, (x, y) in enumerate(zip(fa, fb)):
    A, B = h5py.File(x, "r"), h5py.File(y, "r")
    s = os.path.basename(x)
    check(f"{s}: the datasets {sorted(A)}, shapes, types and attributes as on 1 rank",
          sorted(A) == sorted(B) and attrs(A) == attrs(B) and
          all(A[d].shape == B[d].shape and A[d].dtype == B[d].dtype and attrs(A[d]) == attrs(B[d]) for d in A))
    ia, ib = np.array(A["id"]), np.array(B["id"])
    n = len(ia)
    check(f"{s}: every one of the {n} parcels once (ids sorted = the 1-rank ids), particles = {n}",
          n > 100 and len(ib) == n and np.array_equal(np.sort(ia), np.sort(ib)) and len(np.unique(ib)) == n
          and int(np.ravel(B.attrs["particles"])[0]) == n)
    check(f"{s}: vertices 0 ... n-1", np.array_equal(np.array(B["vertices"]), np.arange(n)))
    pa, pb = np.argsort(ia), np.argsort(ib)
    if k == 0:
        same = [d for d in A if d != "vertices" and np.array_equal(np.array(A[d])[pa], np.array(B[d])[pb])]
        check(f"{s} (t = 0): sorted by id, every dataset bit for bit as on 1 rank", sorted(same) == sorted(set(A) - {"vertices"}))
    else:
        dx = float(np.max(np.abs(np.array(A["position"])[pa] - np.array(B["position"])[pb])))
        check(f"{s}: sorted by id, diameters equal, positions within {dx:.1e} m (1e-9)",
              np.array_equal(np.array(A["diameter"])[pa], np.array(B["diameter"])[pb]) and dx < 1e-9)
xa, xb = open(a + "/particles.xmf").read(), open(b + "/particles.xmf").read()
check("particles.xmf: the same collection (parcel counts, datasets, times)", xa == xb)
sys.exit(1 if fails else 0)
PY
  check "$r: the snapshots hold the 1-rank run's parcels" "[ $? -eq 0 ]"
  ids() { tail -n +2 "$1/particles_final.csv" | cut -d, -f1 | sort -n; }
  check "$r: particles_final.csv: the header and every parcel once, as on 1 rank" \
    "[ \"\$(head -1 '$tmp/$r/particles_final.csv')\" = \"\$(head -1 '$tmp/r1/particles_final.csv')\" ] && [ \"\$(ids '$tmp/$r')\" = \"\$(ids '$tmp/r1')\" ] && [ \$(ids '$tmp/$r' | uniq | wc -l) -gt 1000 ] && [ \$(ids '$tmp/$r' | uniq | wc -l) -eq \$(ids '$tmp/$r' | wc -l) ]"
done
exit $fail
