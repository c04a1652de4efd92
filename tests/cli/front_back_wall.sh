#!/usr/bin/env bash
# dem.front_back_wall.* (issue 25): the contact material of a box's front and back walls
# (normal to z).  `check --explain` lists the five keys; a cylinder or frustum case that sets
# one is a one-line user error (exit 2, FILE:LINE or --set KEY); a short DEM-only run of
# the Mueller box writes them to resolved.cfg: the particle_wall values when left out, the
# given one when set.
source "$(dirname "$0")/lib/prelude.bash"
"$SPRAYBED" check "$SRC/cases/demo/demo.cfg" --explain >"$tmp/explain"
for k in youngs_modulus poisson_ratio restitution friction rolling_friction; do
  check "--explain lists dem.front_back_wall.$k" \
    "grep -Eq '^dem\.front_back_wall\.$k .*default: dem\.particle_wall\.$k' '$tmp/explain'"
done
check "--explain: its Young's modulus in Pa" \
  "grep -Eq '^dem\.front_back_wall\.youngs_modulus +real +Pa ' '$tmp/explain'"

# refusals: the frustum of GF3 (set in the file), the demo's cylinder (--set)
gf3="$SRC/cases/gf3/gf3-ref.cfg"
sed -e 's/particle_wall     = {/front_back_wall = { friction = 0.1; };\n  particle_wall     = {/' "$gf3" >"$tmp/frustum.cfg"
"$SPRAYBED" check "$tmp/frustum.cfg" >/dev/null 2>"$tmp/err1"; rc=$?
check "frustum: exit 2, one line FILE:LINE naming the key and box" \
  "[ $rc -eq 2 ] && [ \$(wc -l <'$tmp/err1') -eq 1 ] && grep -Eq '^spraybed: error: $tmp/frustum.cfg:[0-9]+: dem.front_back_wall.friction: applies only to apparatus.shape = \"box\".*frustum.*; remove it' '$tmp/err1'"
cat "$tmp/err1"
"$SPRAYBED" check "$SRC/cases/demo/demo.cfg" --set 'dem.front_back_wall.youngs_modulus=1 GPa' >/dev/null 2>"$tmp/err2"; rc=$?
check "cylinder: exit 2, one line --set KEY" \
  "[ $rc -eq 2 ] && [ \$(wc -l <'$tmp/err2') -eq 1 ] && grep -Eq '^spraybed: error: --set dem.front_back_wall.youngs_modulus: dem.front_back_wall.youngs_modulus: applies only .*cylinder' '$tmp/err2'"
cat "$tmp/err2"
"$SPRAYBED" check "$SRC/cases/demo/demo.cfg" >/dev/null 2>&1; rc=$?
check "cylinder without the keys: valid" "[ $rc -eq 0 ]"

# the box: accepted, resolved.cfg shows the keys
mu="$SRC/cases/validation/mueller.cfg"
sets=(--set gas.enabled=false --set 'bed.mass=0.0005 kg' --set 'time.end=0.0005 s'
      --set 'time.monitor_interval=0.0005 s' --set 'time.snapshot_interval=1 s')
"$SPRAYBED" run "$mu" -o "$tmp/a" "${sets[@]}" >/dev/null 2>"$tmp/err3"; rc=$?
check "box run, keys left out: exit 0" "[ $rc -eq 0 ]"
for k in youngs_modulus poisson_ratio restitution friction rolling_friction; do
  pw=$(sed -n "s/^# dem\.particle_wall\.$k *= //p" "$tmp/a/resolved.cfg")
  fb=$(sed -n "s/^# dem\.front_back_wall\.$k *= //p" "$tmp/a/resolved.cfg")
  check "resolved.cfg: front_back_wall.$k = particle_wall's ($pw)" "[ -n '$pw' ] && [ '$fb' = '$pw' ]"
done
"$SPRAYBED" run "$mu" -o "$tmp/b" "${sets[@]}" --set dem.front_back_wall.friction=0.05 >/dev/null 2>"$tmp/err4"; rc=$?
check "box run, friction set: exit 0" "[ $rc -eq 0 ]"
check "resolved.cfg: the given friction" \
  "grep -Eq '^# dem\.front_back_wall\.friction +=  ?0\.05$' '$tmp/b/resolved.cfg'"
exit $fail
