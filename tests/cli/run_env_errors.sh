#!/usr/bin/env bash
# Conditions of the machine or the case, not bugs, are one line and exit 2 (issue 20,
# defect 6): out of memory (a 180 MB address-space limit, `ulimit -v 180000`, under the
# demo with seven times its bed, 42,689 parcels: the particle store's allocation fails;
# the demo itself runs in 200 MB, and a limit that low that MPI's own start-up fails
# first is no test of ours) says so and what to
# reduce, run.json "failed" with the same line; a pressure solve that does not converge
# (forced here with one CG iteration allowed, -gas_ksp_max_it 1, as a diverging solve of
# an unphysical gas state would end) names the solve, the reason and what to check.
# Before: "internal error: ... MatDuplicateNoCreate_SeqAIJ ... please report it" and
# "internal error: ... gas pressure solve diverged", exit 1.
source "$(dirname "$0")/lib/prelude.bash"
demo="$SRC/cases/demo/demo.cfg"
errors() { grep -e 'error' "$1"; }
(ulimit -v 180000; exec "$SPRAYBED" run "$demo" -o "$tmp/m" --set 'time.end=0.002 s' --set 'bed.mass=0.55 kg') >/dev/null 2>"$tmp/m.err"; rc=$?
check "out of memory: exit 2, one line saying so and what to reduce" \
  "[ $rc -eq 2 ] && [ \$(errors '$tmp/m.err' | wc -l) -eq 1 ] && grep -q '^spraybed: error: out of memory (an allocation in .* failed): .*bed.mass, a coarser gas.cell_size' '$tmp/m.err'"
check "out of memory: run.json failed with that reason" \
  "grep -q '\"status\": \"failed\"' '$tmp/m/run.json' && grep -q 'out of memory' '$tmp/m/run.json'"
"$SPRAYBED" run "$demo" -o "$tmp/d" --set 'time.end=0.002 s' --petsc "-gas_ksp_max_it 1" >/dev/null 2>"$tmp/d.err"; rc=$?
check "pressure solve not converged: exit 2, one line naming the solve, its reason and gas.timestep" \
  "[ $rc -eq 2 ] && [ \$(errors '$tmp/d.err' | wc -l) -eq 1 ] && grep -q '^spraybed: error: t = .*: the gas pressure solve did not converge (DIVERGED_ITS after 1 iterations): .*reduce gas.timestep' '$tmp/d.err'"
check "pressure solve: run.json failed" "grep -q '\"status\": \"failed\"' '$tmp/d/run.json'"
exit $fail
