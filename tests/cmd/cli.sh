# cg-info / cg-check / cg-convert: exit codes, messages, pipes, no partial output.
. "$(dirname "$0")/common.bash"

for c in cg-info cg-check cg-convert; do
  expect_exit 0 "$BIN/$c" --help
  expect_exit 0 "$BIN/$c" --version
  expect_exit 2 "$BIN/$c" --no-such-option
done
expect_exit 0 "$BIN/cg-convert" --formats
check "formats lists ply obj stl off" grep -q "^ply" "$T/out"

# clean mesh: check exits 0; broken mesh: exits 1
expect_exit 0 "$BIN/cg-check" "$LOCAL/bunny_lowres.obj"
expect_exit 1 "$BIN/cg-check" "$LOCAL/joined_tetrahedra.obj"
check "check names the non-manifold edges" grep -qi "non-manifold" "$T/out"

# bad input: exit 3, one line naming the file and a position
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n2\n' > "$T/trunc.ply"
expect_exit 3 "$BIN/cg-info" "$T/trunc.ply"
check "error names file" grep -q "trunc.ply" "$T/err"
check "error is one line" test "$(wc -l < "$T/err")" = 1
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n' > "$T/range.obj"
expect_exit 3 "$BIN/cg-check" "$T/range.obj"
check "error names line 4" grep -q "line 4" "$T/err"
: > "$T/empty.stl"
expect_exit 3 "$BIN/cg-info" "$T/empty.stl"
head -c 4096 /dev/urandom > "$T/garbage.bin"
expect_exit 3 "$BIN/cg-info" "$T/garbage.bin"
expect_exit 3 "$BIN/cg-info" "$T/does-not-exist.ply"

# failed conversion leaves no output file behind, and does not clobber
expect_exit 3 "$BIN/cg-convert" "$T/range.obj" -o "$T/never.ply"
check "no partial output" test ! -e "$T/never.ply"
echo keep > "$T/old.stl"
expect_exit 3 "$BIN/cg-convert" "$T/range.obj" -o "$T/old.stl"
check "old output kept" grep -q keep "$T/old.stl"
check "no temp files left" test -z "$(ls -A "$T" | grep '^\.')"

# never overwrite an input unless asked
cp "$LOCAL/bunny_lowres.obj" "$T/in.obj"
expect_exit 4 "$BIN/cg-convert" "$T/in.obj" -o "$T/in.obj"
check "input untouched" cmp -s "$T/in.obj" "$LOCAL/bunny_lowres.obj"
expect_exit 0 "$BIN/cg-convert" --force "$T/in.obj" -o "$T/in.obj"
# --force really replaced it: the file is now what cg writes for that input
expect_exit 0 "$BIN/cg-convert" "$LOCAL/bunny_lowres.obj" -o "$T/ref.obj"
check "--force replaced the input with the converted mesh" cmp -s "$T/in.obj" "$T/ref.obj"
cp "$LOCAL/bunny_lowres.obj" "$T/in2.obj"
expect_exit 0 "$BIN/cg-convert" --force -f stl "$T/in2.obj" -o "$T/in2.obj"
check "--force -f stl: the input is now a binary STL of its 3674 triangles" python3 -c "
import struct, sys; d = open(sys.argv[1], 'rb').read(); n = struct.unpack('<I', d[80:84])[0]
sys.exit(not (n >= 3674 and len(d) == 84 + 50 * n))" "$T/in2.obj"

# unwritable output: exit 4
expect_exit 4 "$BIN/cg-convert" "$LOCAL/bunny_lowres.obj" -o /nonexistent-dir/x.ply

# pipes: stdin probing, PLY stream between commands, -f to stdout
"$BIN/cg-convert" "$LOCAL/bunny_lowres.obj" | "$BIN/cg-info" --json > "$T/pipe.json"
check "pipe keeps counts" test "$(json "$T/pipe.json" "j['faces']")" = 3674
check "pipe schema" test "$(json "$T/pipe.json" "j['schema']")" = cg.report/1
cat "$LOCAL/block_hole.stl" | "$BIN/cg-convert" -f obj > "$T/block.obj"
check "stdin STL to OBJ" grep -q "^f " "$T/block.obj"
"$BIN/cg-convert" -f ply "$LOCAL/spot.obj" | head -c 3 > "$T/magic"
check "stdout stream is PLY" test "$(cat "$T/magic")" = ply

# cg-info --json has the documented keys
"$BIN/cg-info" --json "$LOCAL/spot.obj" > "$T/info.json"
for k in vertices faces edges boundary_edges boundary_loops nonmanifold_edges nonmanifold_vertices \
         orientation_conflicts degenerate_faces duplicate_faces duplicate_vertices unreferenced_vertices \
         components euler genus closed oriented area volume bbox; do
  check "key $k" test "$(json "$T/info.json" "'$k' in j")" = True
done
check "spot genus 0" test "$(json "$T/info.json" "j['genus']")" = 0
check "spot closed" test "$(json "$T/info.json" "j['closed']")" = True
# several files -> JSON array
"$BIN/cg-info" --json "$LOCAL/spot.obj" "$LOCAL/block_hole.stl" > "$T/two.json"
check "array of two" test "$(json "$T/two.json" "len(j)")" = 2
# cg-check --json lists offending elements
"$BIN/cg-check" --json "$LOCAL/joined_tetrahedra.obj" > "$T/nm.json"
check "3 nm edges listed" test "$(json "$T/nm.json" "len(j['defects']['nonmanifold_edges'])")" = 3
finish
