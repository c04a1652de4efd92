#!/usr/bin/env bash
# A run checkpointed with the default pressure preconditioner (BoomerAMG, lagged: the
# checkpoint stores its matrix) continues under -gas_pc_type pfmg (HYPRE's struct matrix,
# set up at every solve): the stored matrix is left unused with one warning, instead of the
# internal error "No method setvalues for Mat of type hyprestruct" it gave before
# (bench/couple/run restarts cached states, docs/gas.md "Pressure solver").
source "$(dirname "$0")/lib/prelude.bash"
demo="$SRC/cases/demo/demo.cfg"
"$SPRAYBED" run "$demo" -o "$tmp/a" --set 'time.end=0.005 s' --set 'time.snapshot_interval=0 s' >/dev/null 2>&1; rc=$?
check "the BoomerAMG run to 0.005 s finishes with its checkpoint" "[ $rc -eq 0 ] && ls '$tmp/a'/checkpoint_*.h5 >/dev/null"
PETSC_OPTIONS="-gas_pc_type pfmg" "$SPRAYBED" run --restart "$tmp/a" --set 'time.end=0.01 s' >"$tmp/out" 2>&1; rc=$?
check "its continuation under -gas_pc_type pfmg finishes (exit 0)" "[ $rc -eq 0 ]"
check "with one warning that the stored preconditioner is not used" \
  "[ \$(grep -c 'is not used by this run' '$tmp/out') -eq 1 ]"
check "and no internal error" "! grep -q 'internal error' '$tmp/out'"
check "to 0.01 s" "grep -q '\"finished\"' '$tmp/a/run.json'"
exit $fail
