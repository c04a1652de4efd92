#!/usr/bin/env bash
# A damaged track file is found by its checksum (issue 20, defects 7 and 8;
# docs/tracking.md): the demo with its spray for 20 steps, track files uncompressed
# (track.deflate = 0: a flipped bit in a compressed table already fails HDF5's filter,
# one in an uncompressed one used to be read back as an altered value); one bit flipped
# in the middle of the file, inside the impacts table's rows; `stats`, `export` and
# `report` each stop with exit 2 and one line naming the file and the table; on the
# undamaged file all three exit 0.
source "$(dirname "$0")/lib/prelude.bash"
"$SPRAYBED" run "$SRC/cases/demo/demo.cfg" -o "$tmp/r" --set 'time.end=0.01 s' \
  --set track.deflate=0 2>/dev/null
f="$tmp/r/track_0000.h5"
for c in stats export report; do
  args=("$tmp/r"); [ $c = export ] && args+=(--csv); [ $c = report ] && args+=(-o "$tmp/rep0")
  "$SPRAYBED" $c "${args[@]}" >/dev/null 2>"$tmp/$c.ok"; rc=$?
  check "undamaged track file: $c exits 0" "[ $rc -eq 0 ] && ! grep -q error: '$tmp/$c.ok'"
done
cp "$f" "$tmp/orig.h5"
python3 -c "
import sys; p = sys.argv[1]; b = bytearray(open(p, 'rb').read()); b[len(b) // 2] ^= 0x10; open(p, 'wb').write(b)" "$f"
check "the flipped bit changed the file" "! cmp -s '$f' '$tmp/orig.h5'"
for c in stats export report; do
  args=("$tmp/r"); [ $c = export ] && args+=(--csv); [ $c = report ] && args+=(-o "$tmp/rep1")
  "$SPRAYBED" $c "${args[@]}" >/dev/null 2>"$tmp/$c.err"; rc=$?
  check "a bit flipped in the impacts: $c exits 2 with one line naming the file and its checksum" \
    "[ $rc -eq 2 ] && [ \$(grep -c . '$tmp/$c.err') -eq 1 ] && grep -q \"error: .*track_0000.h5: table 'impacts' does not match its checksum\" '$tmp/$c.err'"
done
exit $fail
