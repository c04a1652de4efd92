#!/usr/bin/env bash
# Parallel runs behind `make validate` (docs/validation.md "Parallel runs"): the demo with
# its spray for 1 s on 1 and on 2 ranks, SEEDS seeds each (default 4).  Runs on different
# rank counts draw different random numbers (one stream per rank), so they are compared as
# samples: for each tracked quantity (x_s_imp, v_imp, t_evap) the mean over the seeds of
# each run's mean mu0, on 1 and 2 ranks, and their difference against the spread of the
# seeds (|m1 - m2| <= 3 sqrt(s1^2/n + s2^2/n), s the standard deviation over the seeds);
# every run's water, solids and energy balances close (1e-9, 1e-9, 1e-6) and its tracked
# impacts account for the deposits (the run checks it itself).  Several minutes on 2 cores.
#   scripts/validate-mpi.sh [BUILD_DIR]     OUT=dir (default BUILD_DIR/validate-mpi)
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$src/build}
[ "${build#/}" = "$build" ] && build=$src/$build
out=${OUT:-$build/validate-mpi}
seeds=${SEEDS:-4}
export OMPI_ALLOW_RUN_AS_ROOT=${OMPI_ALLOW_RUN_AS_ROOT:-1} OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=${OMPI_ALLOW_RUN_AS_ROOT_CONFIRM:-1}
mkdir -p "$out"
sets=(--set 'time.end=1 s' --set 'time.monitor_interval=0.1 s' --set 'time.snapshot_interval=0 s'
      --set 'track.impact_window=1 s' --set 'track.t_evap_window=1 s')
for np in 1 2; do
  for s in $(seq 1 "$seeds"); do
    d="$out/np${np}_seed$s"
    [ -s "$d/balance.json" ] && [ "${SB_VALIDATE_REUSE:-0}" = 1 ] && continue
    echo "validate-mpi: $np rank(s), seed $s" >&2
    mpirun --oversubscribe -np "$np" "$build/spraybed" run "$src/cases/demo/demo.cfg" -o "$d" --force \
      "${sets[@]}" --set "seed=$s" 2>"$d.log" >/dev/null || { tail -3 "$d.log" >&2; exit 1; }
    "$build/spraybed" stats "$d" --json >"$d.stats.json"
  done
done
python3 - "$out" "$seeds" <<'PY' | tee "$out/summary.txt"
import json, math, sys
out, n = sys.argv[1], int(sys.argv[2])
ok = True
runs = {}
for np in (1, 2):
    for s in range(1, n + 1):
        d = f"{out}/np{np}_seed{s}"
        b = json.load(open(d + "/balance.json"))
        st = json.load(open(d + ".stats.json"))
        good = (abs(b["water"]["relative_error"]) < 1e-9 and abs(b["solids"]["relative_error"]) < 1e-9
                and abs(b["energy"]["relative_error"]) < 1e-6)
        ok &= good
        runs.setdefault(np, []).append((b, st))
        print(f"{np} rank(s) seed {s}: impacts {st['impacts']}, dry-outs {st['dryouts']}, "
              f"balances water {b['water']['relative_error']:.1e} solids {b['solids']['relative_error']:.1e} "
              f"energy {b['energy']['relative_error']:.1e}{'' if good else '  FAIL'}")
print()
print("quantity    1 rank: mean of mu0 (sd over seeds)   2 ranks: mean of mu0 (sd)   |diff| / 3 sigma")
for q in ("x_s_imp", "v_imp", "t_evap"):
    m, sd = {}, {}
    for np in (1, 2):
        v = [st[q]["mu0"] for _, st in runs[np] if st[q]["n"] > 0]
        m[np] = sum(v) / len(v)
        sd[np] = math.sqrt(sum((x - m[np]) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else float("nan")
    lim = 3 * math.sqrt(sd[1] ** 2 / n + sd[2] ** 2 / n)
    r = abs(m[1] - m[2]) / lim if lim > 0 else float("inf")
    ok &= r <= 1
    print(f"{q:10s}  {m[1]:.6g} ({sd[1]:.2g})                    {m[2]:.6g} ({sd[2]:.2g})          {r:.2f}{'' if r <= 1 else '  FAIL'}")
print("validate-mpi:", "passed" if ok else "FAILED")
sys.exit(0 if ok else 1)
PY
