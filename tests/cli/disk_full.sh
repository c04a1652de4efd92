#!/usr/bin/env bash
# A full disk during a run (issue 11): the file size limit (ulimit -f, SIGXFSZ ignored, so
# that a write fails with EFBIG like ENOSPC) stops each writer in turn: a particle
# snapshot, a gas snapshot, a checkpoint, the track file.  Each time: exit 2 and one error line naming the
# file, run.json "failed" with that reason, no checkpoint_*.h5.tmp or partial snapshot
# left, every checkpoint_*.h5 left complete (a restart reads it), no crash.
source "$(dirname "$0")/lib/prelude.bash"
demo="$SRC/cases/demo/demo.cfg"
# run LIMIT_KB DIR SETS...: the demo for 0.05 s under a file size limit
run() {
  local lim=$1 dir=$2; shift 2
  (trap '' XFSZ; ulimit -f "$lim"; exec "$SPRAYBED" run "$demo" -o "$dir" --set 'time.end=0.05 s' "$@") \
    2>"$dir.err" >/dev/null
}
errors() { grep -v -e '^spraybed: ' -e '^\s*$' "$1"; grep -e '^spraybed: error' -e '^spraybed: internal' "$1"; } # all but progress and info
clean() { ! ls "$1" | grep -q '\.tmp$'; }

# the first particle snapshot (0.7 MB) does not fit
run 300 "$tmp/snap" --set 'time.snapshot_interval=0.01 s' --set 'time.checkpoint_interval=0.025 s'; rc=$?
check "snapshot: exit 2, one line naming the file" "[ $rc -eq 2 ] && [ \$(errors '$tmp/snap.err' | wc -l) -eq 1 ] && errors '$tmp/snap.err' | grep -q '^spraybed: error: cannot write .*snap/particles_00000.h5 (disk full?)'"
check "snapshot: run.json failed with the reason" "grep -q '\"status\": \"failed\"' '$tmp/snap/run.json' && grep -q 'particles_00000.h5 (disk full' '$tmp/snap/run.json'"
check "snapshot: the partial snapshot removed" "[ ! -e '$tmp/snap/particles_00000.h5' ] && clean '$tmp/snap'"

# a small bed (776 parcels: a 96 kB particle snapshot) under the 355 kB gas snapshot
# (260 kB: the write that crosses the limit is a data write, which fails quietly; a lower
# limit makes HDF5's metadata write past it and Open MPI print a line of its own)
run 260 "$tmp/gsnap" --set 'bed.mass=0.01 kg' --set 'time.snapshot_interval=0.01 s' --set 'time.checkpoint_interval=0 s'; rc=$?
check "gas snapshot: exit 2, one line naming the file" "[ $rc -eq 2 ] && [ \$(errors '$tmp/gsnap.err' | wc -l) -eq 1 ] && errors '$tmp/gsnap.err' | grep -q '^spraybed: error: cannot write .*gsnap/gas_000000.h5 (disk full?)'"
check "gas snapshot: run.json failed, the partial snapshot removed" "grep -q '\"status\": \"failed\"' '$tmp/gsnap/run.json' && [ ! -e '$tmp/gsnap/gas_000000.h5' ] && clean '$tmp/gsnap'"

# snapshots fit, the first checkpoint (2.3 MB) does not
run 1500 "$tmp/ck" --set 'time.snapshot_interval=0.025 s' --set 'time.checkpoint_interval=0.025 s'; rc=$?
check "checkpoint: exit 2, one line naming the checkpoint" "[ $rc -eq 2 ] && [ \$(errors '$tmp/ck.err' | wc -l) -eq 1 ] && errors '$tmp/ck.err' | grep -q 'into checkpoint .*ck/checkpoint_50.h5.tmp (disk full?)'"
check "checkpoint: run.json failed, no .tmp, no checkpoint_50.h5" "grep -q '\"status\": \"failed\"' '$tmp/ck/run.json' && clean '$tmp/ck' && [ ! -e '$tmp/ck/checkpoint_50.h5' ]"
check "checkpoint: the snapshots written before stay (2 in the series)" "[ -s '$tmp/ck/particles_00001.h5' ] && [ \$(grep -c '<Time ' '$tmp/ck/particles.xmf') -eq 2 ]"

# no snapshots; the checkpoints (6.3 MB) fit, the growing track file (uncompressed, 45
# bytes an impact) does not (at 7 MB, about 0.47 s): the last complete checkpoint stays.  The failed write may have left the
# track file's HDF5 metadata half written: then a restart cannot append to it and says so
# in one line (a known limit, docs/checkpoint.md); otherwise it continues and the events
# account for the deposits.  Never a crash, never a mix.
run 7000 "$tmp/tr" --set 'time.snapshot_interval=0 s' --set 'time.checkpoint_interval=0.02 s' --set 'time.checkpoint_keep=1' \
  --set 'time.end=0.6 s' --set track.deflate=0; rc=$?
check "track file: exit 2, one line naming it" "[ $rc -eq 2 ] && [ \$(errors '$tmp/tr.err' | wc -l) -eq 1 ] && errors '$tmp/tr.err' | grep -q 'cannot write the track file .*tr/track_0000.h5 (disk full?)'"
check "track file: run.json failed, no .tmp, a complete checkpoint left" "grep -q '\"status\": \"failed\"' '$tmp/tr/run.json' && clean '$tmp/tr' && ls '$tmp/tr'/checkpoint_*.h5 >/dev/null 2>&1"
"$SPRAYBED" run --restart "$tmp/tr" >/dev/null 2>"$tmp/trr.err"; rc=$?
if [ $rc -eq 0 ]; then
  check "track file: the restart finishes, the events account for the deposits" "grep -q 'they account for the deposited water and solids' '$tmp/trr.err' && grep -q '\"status\": \"finished\"' '$tmp/tr/run.json'"
else
  check "track file: a restart refuses the damaged track file in one line" "[ $rc -eq 2 ] && [ \$(errors '$tmp/trr.err' | wc -l) -eq 1 ] && grep -q 'track_0000.h5: cannot open the interrupted run' '$tmp/trr.err'"
fi

# unwritable outputs: a run directory under a file or in /proc, results to a full device
touch "$tmp/afile"
"$SPRAYBED" run "$demo" -o "$tmp/afile/run" >/dev/null 2>"$tmp/u1.err"; rc=$?
check "run -o under a file: exit 2, one line" "[ $rc -eq 2 ] && [ \$(wc -l <'$tmp/u1.err') -eq 1 ] && grep -q 'cannot create run directory .*afile/run (Not a directory)' '$tmp/u1.err'"
"$SPRAYBED" run "$demo" -o /proc/sys/spraybed-run >/dev/null 2>"$tmp/u2.err"; rc=$?
check "run -o in /proc: exit 2, one line" "[ $rc -eq 2 ] && [ \$(wc -l <'$tmp/u2.err') -eq 1 ]"
for cmd in "props --T 85degC" "estimate $SRC/cases/gf3/gf3-ref.cfg" "check $demo --explain"; do
  # shellcheck disable=SC2086
  "$SPRAYBED" $cmd >/dev/full 2>"$tmp/u3.err"; rc=$?
  check "$cmd >/dev/full: exit 2, 'write failed'" "[ $rc -eq 2 ] && grep -q 'write failed' '$tmp/u3.err'"
done

[ $fail -eq 0 ]
