#!/usr/bin/env bash
# A real full disk (issue 20, defect 4): the run directory on a 2 MB tmpfs, the demo with
# two snapshots (0.7 MB of parcels each, 0.36 MB of gas) and its track file: what is
# written after the second particle snapshot (the track file's next rows, or the second gas
# snapshot) does not fit.  One error line naming that file, exit 2, run.json "failed" with
# the same reason
# (rewritten in place when no block is left for a new file; before, the line named
# run.json and run.json stayed "running"), the lock gone.  Needs root to mount the
# tmpfs (exit 77, skipped, otherwise; tests/cli/disk_full.sh covers the file size limit).
source "$(dirname "$0")/lib/prelude.bash"
mkdir -p "$tmp/m"
mount -t tmpfs -o size=2m tmpfs "$tmp/m" 2>/dev/null || { echo "skip: cannot mount a tmpfs (not root?)"; exit 77; }
trap 'umount "$tmp/m"; rm -rf "$tmp"' EXIT
"$SPRAYBED" run "$SRC/cases/demo/demo.cfg" -o "$tmp/m/r" --set 'time.end=0.02 s' \
  --set 'time.snapshot_interval=0.01 s' 2>"$tmp/err" >/dev/null; rc=$?
errors() { grep -e '^spraybed: error' -e '^spraybed: internal' -e 'rror' "$1"; }
check "full disk: exit 2, one error line naming the file that did not fit" \
  "[ $rc -eq 2 ] && [ \$(errors '$tmp/err' | wc -l) -eq 1 ] && grep -Eq '^spraybed: error: cannot write (the track file )?[^ ]*/r/(gas_000001|track_0000)\.h5 \(disk full\?\)' '$tmp/err'"
file=$(grep -Eo '[^ ]*/r/(gas_000001|track_0000)\.h5' "$tmp/err" | head -1)
check "full disk: run.json \"failed\" with the same reason, no lock left" \
  "grep -q '\"status\": \"failed\"' '$tmp/m/r/run.json' && grep -q '$file (disk full' '$tmp/m/r/run.json' && [ ! -e '$tmp/m/r/.spraybed.lock' ]"
exit $fail
