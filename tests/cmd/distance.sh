# cg-distance: known distances, JSON keys, exit codes, stdin.
. "$(dirname "$0")/common.bash"
D=$BIN/cg-distance

expect_exit 0 "$D" --help
expect_exit 0 "$D" --version
expect_exit 2 "$D" --no-such-option
expect_exit 2 "$D" "$LOCAL/spot.obj"
expect_exit 2 "$D" --samples x "$LOCAL/spot.obj" "$LOCAL/spot.obj"
expect_exit 2 "$D" --within -1 "$LOCAL/spot.obj" "$LOCAL/spot.obj"
expect_exit 3 "$D" "$T/missing.ply" "$LOCAL/spot.obj"
check "error names the file" grep -q "missing.ply" "$T/err"
printf 'v 0 0 0\nv 1 0 0\nf 1 2 7\n' > "$T/bad.obj"
expect_exit 3 "$D" "$LOCAL/spot.obj" "$T/bad.obj"

# a mesh to itself: zero
expect_exit 0 "$D" --json --samples 20000 "$LOCAL/spot.obj" "$LOCAL/spot.obj"
cp "$T/out" "$T/self.json"
check "self: hausdorff 0" test "$(json "$T/self.json" "j['hausdorff'] < 1e-6 * j['diagonal']")" = True
check "self: all vertices within" test "$(json "$T/self.json" "j['fraction_a_within']")" = 1
for k in hausdorff mean_ab mean_ba max_ab max_ba rms diagonal hausdorff_rel mean_ab_rel mean_ba_rel \
         max_ab_rel max_ba_rel rms_rel fraction_a_within; do
  check "json key $k" test "$(json "$T/self.json" "'$k' in j")" = True
done

# a translated copy: Hausdorff = the translation for a closed mesh, via a
# transformed OBJ written here (x + 0.05)
awk '$1 == "v" { printf "v %.9g %s %s\n", $2 + 0.05, $3, $4; next } { print }' "$LOCAL/spot.obj" > "$T/moved.obj"
expect_exit 0 "$D" --json --samples 20000 "$LOCAL/spot.obj" "$T/moved.obj"
check "translated: hausdorff ~ 0.05" test "$(json "$T/out" "abs(j['hausdorff'] - 0.05) < 0.002")" = True
check "translated: means below the max" test "$(json "$T/out" "0 < j['mean_ab'] <= j['max_ab']")" = True
check "relative = absolute / diagonal" \
  test "$(json "$T/out" "abs(j['hausdorff_rel'] * j['diagonal'] - j['hausdorff']) < 1e-9")" = True

# stdin for one side; human output names the metrics
expect_exit 0 sh -c "cat '$T/moved.obj' | '$D' --samples 5000 '$LOCAL/spot.obj' -"
check "human output has hausdorff" grep -q "^hausdorff" "$T/out"
check "human output has the vertex share" grep -q "within" "$T/out"
expect_exit 2 "$D" - -

# same seed, same numbers
"$D" --json --seed 5 --samples 1000 "$LOCAL/spot.obj" "$T/moved.obj" > "$T/a.json"
"$D" --json --seed 5 --samples 1000 --threads 1 "$LOCAL/spot.obj" "$T/moved.obj" > "$T/b.json"
check "deterministic" test "$(json "$T/a.json" "j['max_ab']")" = "$(json "$T/b.json" "j['max_ab']")"

# corpus: a mesh with holes vs the closed original, within 3% (the holes)
if have_data broken/cgal_elephant-with-holes.off scans/cgal_elephant.off; then
  expect_exit 0 "$D" --json --samples 20000 "$DATA/broken/cgal_elephant-with-holes.off" "$DATA/scans/cgal_elephant.off"
  check "holes: A lies on B" test "$(json "$T/out" "j['max_ab_rel'] < 1e-6")" = True
  check "holes: B reaches 0.5..5% away" test "$(json "$T/out" "0.005 < j['max_ba_rel'] < 0.05")" = True
fi
finish
