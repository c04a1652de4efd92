#!/usr/bin/env bash
# Every shipped case under mpirun for two coupled steps (DEM-only cases: ten DEM steps) on
# N ranks (default 4, oversubscribed on a small machine): each must finish with exit 0 and
# a finished run.json (issue 10: `mpirun -np N spraybed run CASE` works on every case).
# The full GF25 cases insert 1.24 million parcels on every rank (minutes, about 1 GB per
# rank); SKIP_FULL=1 leaves them out, ONLY=PATTERN runs the cases whose path contains it.
#   scripts/smoke-mpi.sh [BUILD_DIR] [N]
set -u
src=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$src/build}
np=${2:-4}
export OMPI_ALLOW_RUN_AS_ROOT=${OMPI_ALLOW_RUN_AS_ROOT:-1} OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=${OMPI_ALLOW_RUN_AS_ROOT_CONFIRM:-1}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
fail=0
for c in $(cd "$src" && find cases -name '*.cfg' ! -name geometry.cfg | sort); do
  case "$c" in cases/gf25/gf25-*) [ "${SKIP_FULL:-0}" = 1 ] && continue ;; esac
  case "$c" in *"${ONLY:-}"*) ;; *) continue ;; esac
  name=$(echo "$c" | tr / _)
  end="0.001 s" # two CFD steps of Table 4's 5e-4 s; 10 or 20 DEM steps without the gas
  t0=$(date +%s)
  if timeout 1800 mpirun --oversubscribe -np "$np" "$build/spraybed" run "$src/$c" -o "$out/$name" \
      --set "time.end=$end" --set 'time.snapshot_interval=0 s' --set "time.monitor_interval=$end" \
      >/dev/null 2>"$out/$name.log" && grep -q '"status": "finished"' "$out/$name/run.json"; then
    echo "ok   $c ($np ranks, $(( $(date +%s) - t0 )) s)"
  else
    echo "FAIL $c ($np ranks): $(grep -m1 'error' "$out/$name.log")"
    fail=1
  fi
done
exit $fail
