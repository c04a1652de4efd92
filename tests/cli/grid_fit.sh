#!/usr/bin/env bash
# The gas grid fits the apparatus (issue 25): a box base that is no whole number of cells
# would get gas cells beyond the particle walls (a 44 x 10 mm bed in 2.75 mm cells had a
# gas section of 4.84e-4 m2 for 4.4e-4 m2, 10 % of the gas bypassing the bed), so check
# and run refuse it in one line naming the nearest size that fits; check and estimate
# print the gas section the grid really has (the demo's 8 cm cylinder in 7.8 mm cells:
# 89 cells whose centres lie in the circle, counted here by hand, +7.7 %); scaleup moves
# the lab's 7.8 mm to 7.8125 mm on the GF25's 1 m x 0.25 m base and says so.  check warns
# about the sampling windows only where events are recorded.
source "$(dirname "$0")/lib/prelude.bash"
demo="$SRC/cases/demo/demo.cfg"
box=(--set 'apparatus.shape="box"' --set 'apparatus.base_length=44 mm'
     --set 'apparatus.base_width=10 mm' --set 'apparatus.top_length=44 mm'
     --set 'apparatus.top_width=10 mm' --set 'bed.mass=5 g' --set 'bed.coarse_graining=1')
"$SPRAYBED" check "$demo" "${box[@]}" --set 'gas.cell_size=2.75 mm' >"$tmp/out" 2>"$tmp/err"; rc=$?
check "box base of 44 x 10 mm in 2.75 mm cells: refused (exit 2, one line)" \
  "[ $rc -eq 2 ] && [ \$(wc -l <'$tmp/err') -eq 1 ]"
check "the refusal names the key, both sections and the nearest size that fits (2 mm)" \
  "grep -q 'gas.cell_size: 2.75 mm cells do not fit' '$tmp/err' && grep -q '0.000484 m2 against the apparatus. 0.00044 m2' '$tmp/err' && grep -q 'use 2 mm' '$tmp/err'"
"$SPRAYBED" run "$demo" "${box[@]}" --set 'gas.cell_size=2.75 mm' -o "$tmp/r" >/dev/null 2>"$tmp/err2"; rc=$?
check "run refuses it too, before making the run directory" "[ $rc -eq 2 ] && [ ! -e '$tmp/r/run.json' ]"
"$SPRAYBED" check "$demo" "${box[@]}" --set 'gas.cell_size=2 mm' >"$tmp/out3" 2>&1; rc=$?
check "2 mm cells fit: valid, gas section equals the distributor" \
  "[ $rc -eq 0 ] && grep -q 'gas section       0.00044 m2 in the grid (+0.00 %' '$tmp/out3'"
"$SPRAYBED" check "$demo" >"$tmp/out4" 2>"$tmp/err4"
cells=$(python3 -c 'h=7.8;r=40.0;print(sum(1 for i in range(-6,7) for k in range(-6,7) if (i*h)**2+(k*h)**2<=r*r))')
area=$(python3 -c "print('%.5g' % ($cells*7.8e-3**2))")
check "demo: the grid's gas section is the hand count ($cells cells, $area m2)" \
  "grep -q 'gas section       $area m2 in the grid (+7.72 %' '$tmp/out4'"
check "demo: a warning says the gas flows slower than its nominal velocity" \
  "grep -q 'gas section 0.005415 m2 is +7.7 % of the distributor area' '$tmp/err4'"
"$SPRAYBED" estimate --json "$demo" >"$tmp/e.json" 2>/dev/null
check "estimate --json: grid_gas_section and u_superficial_grid = u_superficial A / A_grid" \
  "python3 -c \"import json,sys; e=json.load(open('$tmp/e.json')); sys.exit(not (abs(e['grid_gas_section']/$area-1)<1e-4 and abs(e['u_superficial_grid']*e['grid_gas_section']/(e['u_superficial']*e['distributor_area'])-1)<1e-12))\""
"$SPRAYBED" scaleup "$SRC/cases/gf3/gf3-ref.cfg" --to "$SRC/cases/gf25/geometry.cfg" --factor 8 \
  --nozzles 1,2,3,4 -o "$tmp/pilot" >/dev/null 2>&1; rc=$?
f=$(ls "$tmp"/pilot/*.cfg 2>/dev/null | head -1)
check "scaleup to the GF25: 7.8 mm -> 7.8125 mm, said in the file, the case valid" \
  "[ $rc -eq 0 ] && grep -q 'cell_size = \"7.8125 mm\"' '$f' && grep -q 'gas.cell_size 7.8 mm -> 7.8125 mm' '$f' && '$SPRAYBED' check '$f' >/dev/null 2>&1"
for c in "$SRC"/cases/gf25/gf25-*.cfg "$SRC"/cases/gf25/reduced/*.cfg; do
  "$SPRAYBED" check "$c" >"$tmp/o" 2>&1
  check "$(basename "$c"): valid, gas section = distributor" "grep -q '(+0.00 % of the distributor)' '$tmp/o'"
done
# check's warnings concern what the case does: the sampling windows only with tracking on
# and a spray (an isothermal bed without spray warned about them)
"$SPRAYBED" check "$demo" --set 'spray.rate=0 g/min' --set 'time.end=1 s' >/dev/null 2>"$tmp/w0"
"$SPRAYBED" check "$demo" --set 'time.end=1 s' >/dev/null 2>"$tmp/w1"
check "no window warning without a spray; one with it" \
  "! grep -q 'sampling window' '$tmp/w0' && grep -q 'sampling window' '$tmp/w1'"
exit $fail
