#!/usr/bin/env bash
# The sensitivity study of the Mueller bed (issue 25; docs/validation.md "Bubbling bed
# against measurement"): cases/validation/mueller.cfg with one factor changed at a time,
# each run for the case's 6.5 s (about 40 minutes of one quiet core) and compared with the
# MRI profiles exactly as scripts/validate-mueller.sh does (average.h5 over 1.5-6.5 s, the
# standard error from the gas snapshots' blocks).
#   scripts/mueller-sensitivity.sh BUILD_DIR FACTOR...     (FACTOR: one of --list)
#   scripts/mueller-sensitivity.sh --list
# Each factor's run goes to $OUT/FACTOR (default BUILD_DIR/mueller-sensitivity), its
# comparison to $OUT/FACTOR.cmp (summary.json, profiles.csv, summary.txt).  A run that
# was stopped is continued from its last checkpoint (--restart); a finished one is only
# analysed again.  SB_VALIDATE_NP=N runs on N ranks.  scripts/mueller_table.py OUT prints
# the table of every analysed factor.
set -euo pipefail
FACTORS="reference seed_2 gidaspow difelice wall_friction_0.3 wall_friction_0
front_back_friction_0.3 front_back_friction_0 wall_restitution_0.8 restitution_pp_0.9
restitution_pp_0.8 distributor_60Pa distributor_20Pa rolling_0.01 friction_pp_0.3 cell_1mm
long_20s"
# sets FACTOR: the factor's changes of the case, one --set each
sets() {
  case $1 in
    reference) ;;
    seed_2) echo "seed=2" ;; # a replicate: the same bed from another random insertion
    gidaspow) echo "gas.drag=gidaspow" ;;
    difelice) echo "gas.drag=difelice" ;;
    wall_friction_0.3) echo "dem.particle_wall.friction=0.3" ;;
    wall_friction_0) echo "dem.particle_wall.friction=0" ;;
    front_back_friction_0.3) echo "dem.front_back_wall.friction=0.3" ;;
    front_back_friction_0) echo "dem.front_back_wall.friction=0" ;;
    wall_restitution_0.8) echo "dem.particle_wall.restitution=0.8" ;;
    restitution_pp_0.9) echo "dem.particle_particle.restitution=0.9" ;;
    restitution_pp_0.8) echo "dem.particle_particle.restitution=0.8" ;;
    # a porous plate of 0.32 / 0.11 of the bed's weight over its area (186 Pa)
    distributor_60Pa) echo "gas.distributor_pressure_drop=60 Pa" ;;
    distributor_20Pa) echo "gas.distributor_pressure_drop=20 Pa" ;;
    rolling_0.01) printf '%s\n' "dem.particle_particle.rolling_friction=0.01" \
      "dem.particle_wall.rolling_friction=0.01" ;;
    friction_pp_0.3) echo "dem.particle_particle.friction=0.3" ;;
    cell_1mm) echo "gas.cell_size=1 mm" ;;
    # the reference averaged over 19 s instead of 5 (the noise floor of 5 s windows)
    long_20s) echo "time.end=20.5 s" ;;
    *) return 1 ;;
  esac
}
# window FACTOR: the averaging window compared (the run's average.h5 starts at 1.5 s)
window() { case $1 in long_20s) echo 1.5:20.5 ;; *) echo 1.5:6.5 ;; esac }
if [ "${1:-}" = --list ]; then
  for f in $FACTORS; do printf '%-22s %s\n' "$f" "$(sets "$f" | paste -sd' ')"; done
  exit 0
fi
src=$(cd "$(dirname "$0")/.." && pwd)
build=${1:?usage: mueller-sensitivity.sh BUILD_DIR FACTOR... (or --list)}
shift
[ "${build#/}" = "$build" ] && build=$src/$build
[ -x "$build/spraybed" ] || { echo "mueller-sensitivity: build spraybed first" >&2; exit 2; }
out=${OUT:-$build/mueller-sensitivity}
mkdir -p "$out"
for f in "$@"; do
  sets "$f" >/dev/null || { echo "mueller-sensitivity: unknown factor '$f' (--list shows them)" >&2; exit 2; }
done
rc=0
for f in "$@"; do
  args=()
  while IFS= read -r kv; do [ -n "$kv" ] && args+=(--set "$kv"); done < <(sets "$f")
  sets "$f" >"$out/$f.factor"
  OUT=$out/$f.cmp SB_MUELLER_RUN=$out/$f SB_VALIDATE_REUSE=1 SB_MUELLER_WINDOW=$(window "$f") \
    bash "$src/scripts/validate-mueller.sh" "$build" "${args[@]}" || rc=$?
done
exit "$rc"
