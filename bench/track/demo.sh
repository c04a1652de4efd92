#!/bin/bash
# The cost of event logging in a real run: the demo case (cases/demo/demo.cfg) for
# SIM seconds (default 1 s) with and without the tracker (track.enabled), the same command
# otherwise, REPEAT times each, alternating; CPU seconds of the process (user + system)
# and wall seconds; the last line reads
#   track-bench overhead_cpu=R1 overhead_wall=R2
# (median with / median without - 1).  Issue 6's acceptance: below 5 %.
# usage: bench/track/demo.sh [BUILD_DIR] [SIM] [REPEAT]   (from the repository root)
set -eu
B=${1:-build}
SIM=${2:-1 s}
REPEAT=${3:-3}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
echo "machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg); demo for $SIM, $REPEAT runs each"
for i in $(seq "$REPEAT"); do
  for mode in true false; do
    /usr/bin/time -f "%U %S %e" -o "$T/time" "$B/spraybed" run cases/demo/demo.cfg -o "$T/r-$mode" --force \
      --set "time.end=$SIM" --set "track.enabled=$mode" >/dev/null 2>"$T/log"
    read -r u s e <"$T/time"
    imp=$(grep -o 'tracked: [0-9]* impacts' "$T/log" | grep -o '[0-9]*' || echo 0)
    echo "$mode $(awk "BEGIN{print $u + $s}") $e $imp" | tee -a "$T/all"
  done
done
python3 - "$T/all" <<'PY'
import sys, statistics as st
rows = [l.split() for l in open(sys.argv[1])]
on = [r for r in rows if r[0] == "true"]; off = [r for r in rows if r[0] == "false"]
med = lambda rs, k: st.median(float(r[k]) for r in rs)
print(f"tracking on : median cpu {med(on,1):.2f} s, wall {med(on,2):.2f} s, {on[0][3]} impacts recorded")
print(f"tracking off: median cpu {med(off,1):.2f} s, wall {med(off,2):.2f} s")
print(f"track-bench overhead_cpu={med(on,1)/med(off,1)-1:.4f} overhead_wall={med(on,2)/med(off,2)-1:.4f}")
PY
