#!/usr/bin/env bash
# Checkpoints and restart on 2 ranks (issue 20, docs/checkpoint.md), the demo with its
# spray (40 and 100 CFD steps): 2N steps versus N steps + restart + N steps on 2 ranks, equal
# byte for byte (both ranks' checkpoint files, monitors.csv, balance.json, the tracked
# events); SIGTERM to mpirun: every rank stops at the same step with a checkpoint,
# run.json "interrupted", and the restart ends equal to the uninterrupted run; one rank
# killed (SIGKILL) in the middle of writing a checkpoint leaves the previous one, which
# the restart takes; a bit flipped in the newest checkpoint is found by its checksum,
# the restart names the file it skips and continues from the older one (a checkpoint of
# 2 ranks continued on 1 and on 4: restart_ranks.sh).
source "$(dirname "$0")/lib/prelude.bash"
same() { cmp -s "$1" "$2"; }
# mpirun (Open MPI 4.1), on SIGTERM, waits odls_base_sigkill_timeout seconds (default 1),
# sends SIGTERM to the ranks, waits as long again and sends SIGKILL (docs/cluster.md).  The
# default leaves the ranks 1 s for a step and the checkpoint, which a loaded 2-core machine
# (ctest -j2 beside other runs) did not always give them; the SIGTERM case below runs
# with 3 s, as docs/cluster.md advises users of big cases to raise it
mpi() { timeout 300 mpirun --oversubscribe -np 2 "$SPRAYBED" "$@"; }
demo="$SRC/cases/demo/demo.cfg"
# the time averages' window set (its default, a quarter of time.end, moves with the end)
cpl=(--set 'time.monitor_interval=0.005 s' --set 'time.snapshot_interval=0.01 s'
     --set 'time.checkpoint_interval=0.01 s' --set 'time.average_from=0.005 s')

# --- 20 steps versus 10 + restart + 10
mpi run "$demo" -o "$tmp/a" "${cpl[@]}" --set 'time.end=0.02 s' 2>"$tmp/a.err"; rc=$?
check "2 ranks: the run exits 0 and leaves both ranks' checkpoint files" \
  "[ $rc -eq 0 ] && [ -s '$tmp/a/checkpoint_40.h5' ] && [ -s '$tmp/a/checkpoint_40.rank1.h5' ] && ! ls '$tmp/a' | grep -q 'tmp\$'"
mpi run "$demo" -o "$tmp/b" "${cpl[@]}" --set 'time.end=0.01 s' 2>/dev/null
mpi run --restart "$tmp/b" --set 'time.end=0.02 s' 2>"$tmp/b.err"; rc=$?
check "2 ranks: restart exits 0, names the checkpoint" "[ $rc -eq 0 ] && grep -q 'restart from .*checkpoint_20.h5 (step 20' '$tmp/b.err'"
check "2 ranks: final checkpoints of both ranks equal byte for byte" \
  "same '$tmp/a/checkpoint_40.h5' '$tmp/b/checkpoint_40.h5' && same '$tmp/a/checkpoint_40.rank1.h5' '$tmp/b/checkpoint_40.rank1.h5'"
check "2 ranks: monitors.csv, balance.json and the snapshot collections equal" \
  "same '$tmp/a/monitors.csv' '$tmp/b/monitors.csv' && same '$tmp/a/balance.json' '$tmp/b/balance.json' && same '$tmp/a/particles.xmf' '$tmp/b/particles.xmf' && same '$tmp/a/gas.xmf' '$tmp/b/gas.xmf'"
"$SPRAYBED" export "$tmp/a" --csv >"$tmp/ea.csv" 2>/dev/null
"$SPRAYBED" export "$tmp/b" --csv >"$tmp/eb.csv" 2>/dev/null
check "2 ranks: tracked events equal (export --csv), impacts recorded" \
  "same '$tmp/ea.csv' '$tmp/eb.csv' && [ \$(wc -l <'$tmp/ea.csv') -gt 100 ]"

# --- SIGTERM to mpirun (a run of 600 steps, long enough to be still running when the
# signal reaches the ranks 3 s later, on a fast machine too), against the uninterrupted
# 600 steps
long=(--set 'time.monitor_interval=0.005 s' --set 'time.snapshot_interval=0.1 s'
      --set 'time.checkpoint_interval=0.1 s' --set 'time.average_from=0.005 s' --set 'time.end=0.3 s')
mpi run "$demo" -o "$tmp/a5" "${long[@]}" 2>/dev/null
OMPI_MCA_odls_base_sigkill_timeout=3 mpirun --oversubscribe -np 2 "$SPRAYBED" run "$demo" -o "$tmp/k" "${long[@]}" 2>"$tmp/k.err" &
pid=$! # mpirun itself
for _ in $(seq 1 1200); do
  [ -s "$tmp/k/monitors.csv" ] && [ "$(wc -l <"$tmp/k/monitors.csv")" -ge 2 ] && break
  sleep 0.05
done
kill -TERM "$pid"
wait "$pid"
check "SIGTERM to mpirun: one line naming the checkpoint, run.json interrupted" \
  "grep -q 'error: interrupted by SIGTERM at t = .*checkpoint_[0-9]*.h5 written; continue with spraybed run --restart' '$tmp/k.err' && grep -q '\"status\": \"interrupted\"' '$tmp/k/run.json'"
check "SIGTERM to mpirun: a complete checkpoint of both ranks, no temporary" \
  "ls '$tmp/k' | grep -q '^checkpoint_[0-9]*.rank1.h5\$' && ! ls '$tmp/k' | grep -q 'tmp\$'"
mpi run --restart "$tmp/k" 2>/dev/null; rc=$?
check "SIGTERM to mpirun: the restart finishes equal to the uninterrupted run" \
  "[ $rc -eq 0 ] && same '$tmp/a5/checkpoint_600.h5' '$tmp/k/checkpoint_600.h5' && same '$tmp/a5/checkpoint_600.rank1.h5' '$tmp/k/checkpoint_600.rank1.h5' && same '$tmp/a5/monitors.csv' '$tmp/k/monitors.csv' && same '$tmp/a5/balance.json' '$tmp/k/balance.json'"

# --- rank 1 killed in the middle of writing checkpoint 20
SPRAYBED_TEST_KILL_IN_CHECKPOINT=40:1 mpi run "$demo" -o "$tmp/x" "${cpl[@]}" --set 'time.end=0.02 s' >/dev/null 2>&1
# mpirun may return while the killed job's rank 0 still exits: its lock names it until then
lp=$(cut -d' ' -f1 "$tmp/x/.spraybed.lock" 2>/dev/null)
for _ in $(seq 1 100); do [ -n "$lp" ] && kill -0 "$lp" 2>/dev/null || break; sleep 0.1; done
check "SIGKILL of rank 1 in checkpoint 40: no complete checkpoint 40" "[ ! -e '$tmp/x/checkpoint_40.h5' ] && [ -s '$tmp/x/checkpoint_20.h5' ]"
mpi run --restart "$tmp/x" 2>"$tmp/x.err"; rc=$?
check "SIGKILL of rank 1: the restart takes checkpoint 20 and ends equal to the uninterrupted run" \
  "[ $rc -eq 0 ] && grep -q 'restart from .*checkpoint_20.h5' '$tmp/x.err' && same '$tmp/a/checkpoint_40.rank1.h5' '$tmp/x/checkpoint_40.rank1.h5' && same '$tmp/a/monitors.csv' '$tmp/x/monitors.csv'"

# --- a bit flipped in the newest checkpoint (in the data of rank 1's part)
flip() { python3 -c "
import sys; p = sys.argv[1]; b = bytearray(open(p, 'rb').read()); b[len(b) // 2] ^= 0x10; open(p, 'wb').write(b)" "$1"; }
cp -r "$tmp/b" "$tmp/f"
flip "$tmp/f/checkpoint_40.rank1.h5"
mpi run --restart "$tmp/f" 2>"$tmp/f.err"; rc=$?
check "bit flip: the restart names the damaged file it skips, continues from the older one, ends equal" \
  "[ $rc -eq 0 ] && grep -q 'warning: skipping checkpoint 40: .*checkpoint_40.rank1.h5' '$tmp/f.err' && grep -q 'restart from .*checkpoint_20.h5' '$tmp/f.err' && same '$tmp/a/checkpoint_40.rank1.h5' '$tmp/f/checkpoint_40.rank1.h5' && [ -e '$tmp/f/checkpoint_40.h5.damaged' ]"
rm -f "$tmp/f"/checkpoint_40*
flip "$tmp/f/checkpoint_20.h5"
mpi run --restart "$tmp/f" 2>"$tmp/f2.err"; rc=$?
check "bit flip, no older checkpoint: one line naming the file, exit 2" \
  "[ $rc -eq 2 ] && [ \$(grep -c 'error:' '$tmp/f2.err') -eq 1 ] && grep -q 'error: .* holds no usable checkpoint.*checkpoint_20.h5' '$tmp/f2.err'"

# --- DEM only on 2 ranks: 200 steps versus 100 + restart + 100
gf3="$SRC/cases/gf3/gf3-ref.cfg"
dem=(--set gas.enabled=false --set 'spray.rate=0 g/min' --set 'bed.mass=0.02 kg' --set 'dem.agitation=0.2 m/s'
     --set 'time.monitor_interval=0.005 s' --set 'time.snapshot_interval=0.01 s' --set 'time.checkpoint_interval=0.01 s')
mpi run "$gf3" -o "$tmp/d2n" "${dem[@]}" --set 'time.end=0.02 s' 2>/dev/null
mpi run "$gf3" -o "$tmp/dn" "${dem[@]}" --set 'time.end=0.01 s' 2>/dev/null
mpi run --restart "$tmp/dn" --set 'time.end=0.02 s' 2>/dev/null; rc=$?
check "DEM only, 2 ranks: both ranks' final checkpoints, monitors.csv and particles_final.csv equal" \
  "[ $rc -eq 0 ] && same '$tmp/d2n/checkpoint_200.h5' '$tmp/dn/checkpoint_200.h5' && same '$tmp/d2n/checkpoint_200.rank1.h5' '$tmp/dn/checkpoint_200.rank1.h5' && same '$tmp/d2n/monitors.csv' '$tmp/dn/monitors.csv' && same '$tmp/d2n/particles_final.csv' '$tmp/dn/particles_final.csv'"

exit $fail
