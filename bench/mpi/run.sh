#!/usr/bin/env bash
# Strong scaling of the coupled run (run on purpose, not a test): CASE (default the GF3
# reference case, Table 2 ID 4, with its spray: 155,233 parcels, 115,044 gas cells) for T
# simulated seconds (default 0.01 s: 20 coupled steps) on 1, 2 and 4 ranks (4 oversubscribed
# on a 2-core machine); wall seconds per coupled step (rank 0's timings.json: DEM, coupling,
# gas; set-up excluded), speedup S = t1/tN and efficiency S/N against the 1-rank run of the
# same command.  The machine's load goes into the output: figures from a shared machine
# are lower bounds of the efficiency.
#   bench/mpi/run.sh [BUILD_DIR] [T] [CASE] [RANKS...]
set -eu
src=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$src/build}
T=${2:-0.01}
case=${3:-$src/cases/gf3/gf3-ref.cfg}
shift $(( $# > 3 ? 3 : $# ))
ranks=${*:-1 2 4}
export OMPI_ALLOW_RUN_AS_ROOT=${OMPI_ALLOW_RUN_AS_ROOT:-1} OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=${OMPI_ALLOW_RUN_AS_ROOT_CONFIRM:-1}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for np in $ranks; do
  mpirun --oversubscribe -np "$np" "$build/spraybed" run "$case" -o "$out/np$np" --set "time.end=$T s" \
    --set 'time.snapshot_interval=0 s' --set "time.monitor_interval=$T s" >/dev/null 2>"$out/np$np.log" ||
    { tail -3 "$out/np$np.log" >&2; exit 1; }
done
python3 - "$out" "$(nproc)" $ranks <<'PY'
import json, os, sys
out, cores, ranks = sys.argv[1], int(sys.argv[2]), [int(r) for r in sys.argv[3:]]
t = {n: json.load(open(f"{out}/np{n}/timings.json")) for n in ranks}
print("machine: %s, %d cores, load %.1f (1 min) at the end" % (os.uname().nodename, cores, os.getloadavg()[0]))
r0 = t[ranks[0]]
print("case: %d parcels, %d gas cells, %d coupled steps of %d DEM sub-steps" % (r0["parcels"], r0["gas_cells"], r0["steps"], r0["dem_substeps"]))
print("ranks  s/step   DEM     coupling  gas      speedup  efficiency")
base = sum(t[ranks[0]]["per_step_s"].values()) * ranks[0]
for n in ranks:
    p = t[n]["per_step_s"]
    s = sum(p.values())
    note = " (oversubscribed)" if n > cores else ""
    print("%5d  %.4f  %.4f  %.4f    %.4f   %.2f     %.0f %%%s" % (n, s, p["dem"], p["coupling"], p["gas"], base / s, 100 * base / s / n, note))
PY
