# cg-simplify / cg-lod: targets, manifold output, seams, errors, exit codes.
. "$(dirname "$0")/common.bash"

for c in cg-simplify cg-lod; do
  expect_exit 0 "$BIN/$c" --help
  expect_exit 2 "$BIN/$c" --no-such-option
done
expect_exit 2 "$BIN/cg-simplify" --ratio 0 "$LOCAL/bunny_lowres.obj"
expect_exit 2 "$BIN/cg-simplify" --ratio abc "$LOCAL/bunny_lowres.obj"
expect_exit 3 "$BIN/cg-simplify" "$T/does-not-exist.ply" -o "$T/x.ply"

BUN=$DATA/scans/cgal_bunny00_closed.off
if have_data scans/cgal_bunny00_closed.off; then
  expect_exit 0 "$BIN/cg-simplify" --ratio 0.1 "$BUN" -o "$T/b10.ply" --json
  check "json names faces" grep -q '"faces": 754[0-9]' "$T/out"
  "$BIN/cg-info" --json "$T/b10.ply" > "$T/info.json"
  check "10% is manifold"  test "$(json "$T/info.json" "j['manifold'] and j['closed'] and j['oriented']")" = True
  check "10% face count within 1%" test "$(json "$T/info.json" "abs(j['faces'] - 7541) <= 76")" = True
  expect_exit 0 "$BIN/cg-check" "$T/b10.ply"
  expect_exit 0 "$BIN/cg-simplify" --faces 1000 "$BUN" -o "$T/b1k.ply" -q
  "$BIN/cg-info" --json "$T/b1k.ply" > "$T/info.json"
  check "--faces 1000" test "$(json "$T/info.json" "abs(j['faces'] - 1000) <= 10")" = True
  # a pipe: PLY on stdout
  "$BIN/cg-simplify" --ratio 0.2 -q < "$BUN" | "$BIN/cg-info" --json > "$T/info.json"
  check "pipe works" test "$(json "$T/info.json" "j['manifold']")" = True
  expect_exit 0 "$BIN/cg-simplify" --sloppy --ratio 0.05 "$BUN" -o "$T/s.ply" -q
  "$BIN/cg-info" --json "$T/s.ply" > "$T/info.json"
  check "sloppy under target" test "$(json "$T/info.json" "0 < j['faces'] <= 3771")" = True
  # --error E bounds the Hausdorff distance to the input: measured here by
  # cg-distance with 5x the samples and another seed, against E itself
  # (2% for what denser sampling finds between the simplifier's samples)
  for e in 0.002 0.01; do
    expect_exit 0 "$BIN/cg-simplify" --error $e "$BUN" -o "$T/e$e.ply" --json
    cp "$T/out" "$T/e$e.json"
    check "--error $e: simplified ($(json "$T/e$e.json" "j['faces']") of 75408 faces)" \
      test "$(json "$T/e$e.json" "0 < j['faces'] < 75408 // 4")" = True
    "$BIN/cg-distance" --json --samples 1000000 --seed 7 "$BUN" "$T/e$e.ply" > "$T/d.json"
    check "--error $e: measured Hausdorff $(json "$T/d.json" "j['hausdorff_rel']") <= $e" \
      test "$(json "$T/d.json" "j['hausdorff_rel'] <= 1.02 * $e")" = True
    check "--error $e: the reported distance is cg-distance's" \
      test "$(json "$T/e$e.json" "abs(j['hausdorff'] - $(json "$T/d.json" "j['hausdorff_rel']")) <= 0.05 * $e")" = True
  done
  # the quadric limit: looser (the page says 2 to 4 times below the Hausdorff distance)
  expect_exit 0 "$BIN/cg-simplify" --quadric-error 0.002 "$BUN" -o "$T/q.ply" --json
  check "--quadric-error respected" test "$(json "$T/out" "j['error'] <= 0.002 and j['hausdorff'] is None")" = True
  "$BIN/cg-distance" --json --samples 1000000 --seed 7 "$BUN" "$T/q.ply" > "$T/d.json"
  check "--quadric-error 0.002: Hausdorff $(json "$T/d.json" "j['hausdorff_rel']") within 4 x" \
    test "$(json "$T/d.json" "j['hausdorff_rel'] <= 4 * 0.002")" = True
  # the LoD chain
  expect_exit 0 "$BIN/cg-lod" "$BUN" --levels 1,0.25,0.05 -o "$T/lod" --samples 20000
  check "manifest" test "$(json "$T/lod/manifest.json" "len(j['levels'])")" = 3
  check "level files" test -f "$T/lod/lod2.ply"
  check "levels shrink" test "$(json "$T/lod/manifest.json" "j['levels'][0]['faces'] > j['levels'][1]['faces'] > j['levels'][2]['faces']")" = True
  check "errors grow" test "$(json "$T/lod/manifest.json" "j['levels'][1]['error'] < j['levels'][2]['error'] < 0.02")" = True
  expect_exit 0 "$BIN/cg-lod" "$BUN" --error-steps 0.001,0.004 -o "$T/lode" --samples 20000
  check "error-steps manifest" test "$(json "$T/lode/manifest.json" "j['levels'][1]['faces'] < j['levels'][0]['faces']")" = True
  for k in 0 1; do
    "$BIN/cg-distance" --json --samples 500000 --seed 3 "$BUN" "$T/lode/lod$k.ply" > "$T/d.json"
    check "error step $k: measured $(json "$T/d.json" "j['hausdorff_rel']") within its bound" \
      test "$(json "$T/d.json" "j['hausdorff_rel'] <= 1.02 * [0.001, 0.004][$k]")" = True
  done
fi
# --preview renders the chain side by side through cg-render; no temporary left
expect_exit 0 "$BIN/cg-lod" "$LOCAL/bunny_lowres.obj" --levels 1,0.3,0.1 --preview -o "$T/lodp" --samples 5000
check "preview written" test -s "$T/lodp/preview.png"
check "preview is a PNG" test "$(head -c 4 "$T/lodp/preview.png" | tail -c 3)" = PNG
check "no temporary manifest" test -z "$(ls -A "$T/lodp" | grep '^\.')"

SPOT=$DATA/scans/spot_triangulated.obj
if have_data scans/spot_triangulated.obj; then
  expect_exit 0 "$BIN/cg-simplify" --ratio 0.25 "$SPOT" -o "$T/spot.obj" -q
  "$BIN/cg-info" --json "$T/spot.obj" > "$T/info.json"
  check "spot: seams stitched (closed when welded)" test "$(json "$T/info.json" "j['closed'] and j['manifold']")" = True
  check "spot: uvs kept" grep -q '^vt ' "$T/spot.obj"
fi
finish
