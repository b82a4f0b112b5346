# cg-merge: corpus meshes concatenated (counts and volumes add up, a group
# per input, attributes kept only when all have them, polygons kept), from
# files and stdin; bad input and the contract (nothing written, inputs
# never overwritten).
. "$(dirname "$0")/common.bash"
need_bin cg-merge cg-info
need_data csg/ballA.off csg/ballB.off scans/spot_quadrangulated.obj scans/bunny_npm_lowres.obj
A="$DATA/csg/ballA.off"; B="$DATA/csg/ballB.off"; Q="$DATA/scans/spot_quadrangulated.obj"

expect_exit 0 "$BIN/cg-merge" --help
expect_exit 2 "$BIN/cg-merge" -o "$T/x.ply"
check "usage: nothing written" test ! -e "$T/x.ply"

# two balls: the sums, two components, a group named after each file
for f in "$A" "$B" "$Q"; do "$BIN/cg-info" --json "$f" > "$T/$(basename "$f").json"; done
expect_exit 0 "$BIN/cg-merge" "$A" "$B" -o "$T/ab.obj" --json
cp "$T/out" "$T/ab.json"
check "counts add up" test "$(json "$T/ab.json" "j['vertices'] == 3800 and j['faces'] == 7592 and j['parts'] == 2 and j['groups'] == 2")" = True
expect_exit 0 "$BIN/cg-info" --json "$T/ab.obj"
va=$(json "$T/ballA.off.json" "j['volume']"); vb=$(json "$T/ballB.off.json" "j['volume']")
check "volumes add up, two components" test "$(json "$T/out" "abs(j['volume'] - ($va + $vb)) < 1e-6 * ($va + $vb) and j['components'] == 2 and j['closed']")" = True
check "a group per input" test "$(grep '^g ' "$T/ab.obj" | tr '\n' ' ')" = "g ballA g ballB "

# quads and triangles: polygons stay polygons, faces add up
expect_exit 0 "$BIN/cg-merge" "$Q" "$A" -o "$T/qa.obj" --json
fq=$(json "$T/spot_quadrangulated.obj.json" "j['faces']")
check "polygons kept" test "$(json "$T/out" "j['faces'] == $fq + 3796")" = True
check "quads written as quads" test "$(awk '$1 == "f" && NF == 5' "$T/qa.obj" | wc -l)" -gt 1000
# the quad mesh has uvs, the ball none: dropped, and said
check "uvs dropped, said" test "$(json "$T/out" "j['dropped']['uvs']")" = True
check "the note names them" grep -q "uvs" "$T/err"
expect_exit 0 "$BIN/cg-merge" --no-groups "$A" "$B" -o "$T/ng.obj"
check "--no-groups" test "$(grep -c '^g ' "$T/ng.obj")" = 0

# stdin as one input; one input is a conversion
"$BIN/cg-merge" -q - "$B" -o "$T/s.ply" < "$A"
expect_exit 0 "$BIN/cg-info" --json "$T/s.ply"
check "stdin part" test "$(json "$T/out" "j['faces']")" = 7592

# meshio reads the result (independent reader)
PY=${PYTHON:-/usr/bin/python3}
if "$PY" -c 'import meshio' >/dev/null 2>&1; then
  check "meshio reads the merge" test "$("$PY" -c 'import sys, meshio; m = meshio.read(sys.argv[1]); print(len(m.points), sum(len(c.data) for c in m.cells))' "$T/s.ply")" = "3800 7592"
else
  _part_missing bridge "meshio: '$PY -c \"import meshio\"' fails (apt install python3-meshio)"
fi

# bad input: the file named, nothing written; -o naming an input refused
expect_exit 3 "$BIN/cg-merge" "$A" "$T/none.off" -o "$T/bad.ply"
check "missing input named" grep -q "none.off" "$T/err"
check "nothing written on bad input" test ! -e "$T/bad.ply"
cp "$A" "$T/a.off"
expect_exit 4 "$BIN/cg-merge" "$T/a.off" "$B" -o "$T/a.off"
check "the input is untouched" cmp -s "$A" "$T/a.off"
finish
