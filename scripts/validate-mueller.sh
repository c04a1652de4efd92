#!/usr/bin/env bash
# The bubbling bed against measurement behind `make validate` (issue 25; docs/validation.md
# "Bubbling bed: Mueller et al. 2008"): cases/validation/mueller.cfg, the pseudo-2D bed of
# Mueller et al. (2008) at U = 0.6 m/s for 6.5 s (about 40 minutes of one core, 22 minutes
# on 2 ranks), its gas volume fraction averaged over the depth and over 1.5-6.5 s (the
# run's average.h5 of every step; runs without one: the gas snapshots, every 0.05 s) at
# 16.4 and 31.2 mm, against the
# MRI profiles of ../shared/validation/mueller2008 (scripts/mueller_compare.py: RMS, mean
# difference, wall values, peak, width mean, the standard error of the simulated mean
# from 10 blocks).  Criteria (issue 25): RMS at most 0.04 at 16.4 mm, 0.05 at 31.2 mm.
# Output: $OUT (default BUILD/validate-mueller): the run, profiles.csv, summary.json,
# summary.txt.  SB_VALIDATE_NP=N runs on N ranks; SB_MUELLER_RUN=DIR takes the run
# directory DIR instead of $OUT/run; SB_VALIDATE_REUSE=1 analyses a finished run again and
# continues an unfinished one from its checkpoint (--restart, on the ranks that wrote it)
# instead of starting over; SB_MUELLER_WINDOW=T0:T1 (default 1.5:6.5) is the window compared.
# Arguments after BUILD_DIR go to `spraybed run` of a new run (the sensitivity study's
# --set KEY=VALUE, scripts/mueller-sensitivity.sh).
#   scripts/validate-mueller.sh [BUILD_DIR [--set KEY=VALUE]...]
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$src/build}
shift || true
[ "${build#/}" = "$build" ] && build=$src/$build
out=${OUT:-$build/validate-mueller}
data=${SB_MUELLER_DATA:-$src/../shared/validation/mueller2008}
np=${SB_VALIDATE_NP:-1}
mkdir -p "$out"
[ -x "$build/spraybed" ] || { echo "validate-mueller: build spraybed first" >&2; exit 2; }
[ -s "$data/U0.6_y16.4mm.csv" ] || { echo "validate-mueller: no measured profiles in $data" >&2; exit 2; }
case=$src/cases/validation/mueller.cfg
run=${SB_MUELLER_RUN:-$out/run}
launch() { if [ "$np" -gt 1 ]; then mpirun --oversubscribe -np "$np" "$build/spraybed" "$@" </dev/null; else "$build/spraybed" "$@"; fi; }
if [ "${SB_VALIDATE_REUSE:-0}" = 1 ] && grep -q '"finished"' "$run/run.json" 2>/dev/null; then
  echo "validate-mueller: analysing the finished run $run"
elif [ "${SB_VALIDATE_REUSE:-0}" = 1 ] && ls "$run"/checkpoint_*.h5 >/dev/null 2>&1; then
  launch run --restart "$run"
else
  launch run "$case" -o "$run" --force --set 'time.checkpoint_interval=0.25 s' "$@"
fi
# The time mean: the run's average.h5 (every step of 1.5-6.5 s, the case's
# time.average_from) where the run wrote one, else the snapshots' mean (runs of an older
# spraybed); the standard error from the snapshots' blocks either way.
avg=()
[ -s "$run/average.h5" ] && avg=(--average)
/usr/bin/python3 "$src/scripts/mueller_compare.py" "$run" "$data" "${avg[@]}" --window "${SB_MUELLER_WINDOW:-1.5:6.5}" -o "$out" |
  tee "$out/summary.txt"
exit "${PIPESTATUS[0]}"
