# cg-octree: adaptive octrees of corpus meshes (a closed bunny, the open
# zippered scan, a broken decimation), a volume and an expression: the
# stats JSON, the contour a closed manifold (the open and broken inputs
# too: their inside is the winding number's), fewer triangles than uniform marching cubes, volume output, the
# --cells preview through cg-render --lines, errors leaving nothing behind.
. "$(dirname "$0")/common.bash"
need_bin cg-octree cg-check cg-render cg-sdf cg-contour
need_data scans/cgal_bunny00_closed.off scans/stanford_bunny_bun_zipper.ply broken/trimesh_bunny.ply
O="$BIN/cg-octree"
CLOSED="$DATA/scans/cgal_bunny00_closed.off"

# closed bunny: stats, a closed manifold contour, cells
expect_exit 0 "$O" --depth 7 --json "$CLOSED" -o "$T/b.ply" --cells "$T/cells.obj"
cp "$T/out" "$T/b.json"
check "json: depth 7" test "$(json "$T/b.json" 'j["depth"]')" = 7
check "json: 1 + 8 * inner nodes" test "$(json "$T/b.json" 'j["nodes"] == 1 + 8 * (j["nodes"] - j["leaves"])')" = True
check "json: levels sum to the totals" test "$(json "$T/b.json" 'sum(l["nodes"] for l in j["levels"]) == j["nodes"] and sum(l["leaves"] for l in j["levels"]) == j["leaves"]')" = True
check "json: 8 nodes at level 1, occupancy 1" test "$(json "$T/b.json" 'j["levels"][1]["nodes"] == 8 and j["levels"][1]["occupancy"] == 1')" = True
check "json: bytes per leaf ~41" test "$(json "$T/b.json" '36 <= j["bytes_per_leaf"] <= 48 and j["bytes"] > 36 * j["nodes"]')" = True
check "json: surface on the finest levels" test "$(json "$T/b.json" 'j["levels"][7]["surface_leaves"] > 0 and j["surface_leaves"] <= j["leaves"]')" = True
check "json: closed manifold contour" test "$(json "$T/b.json" 'j["closed"] and j["manifold"] and j["oriented"] and j["volume"] > 0')" = True
expect_exit 0 "$BIN/cg-check" "$T/b.ply"
check "cells: 8 vertices and 12 lines per leaf" test "$(grep -c '^l ' "$T/cells.obj")" = "$(( 12 * $(json "$T/b.json" 'j["leaves"]') ))"
# fewer triangles than uniform MC at the finest cell
h=$(json "$T/b.json" 'j["finest_cell"]')
expect_exit 0 "$BIN/cg-sdf" --voxel "$h" "$CLOSED" -o "$T/b.cgv"
expect_exit 0 "$BIN/cg-contour" --json "$T/b.cgv" -o "$T/mc.ply"
check "fewer triangles than uniform MC" test "$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['triangles'] < json.load(open(sys.argv[2]))['triangles'])" "$T/b.json" "$T/out")" = True
# the preview: boxes drawn over the contour
expect_exit 0 "$BIN/cg-render" --size 256x256 "$T/b.ply" -o "$T/plain.png"
expect_exit 0 "$BIN/cg-render" --size 256x256 --lines "$T/cells.obj" "$T/b.ply" -o "$T/cells.png"
check "cells png non-empty" test -s "$T/cells.png"
check "cells png is a PNG" test "$(head -c 4 "$T/cells.png" | tail -c 3)" = PNG
check "cells drawn" test "$(cmp -s "$T/plain.png" "$T/cells.png"; echo $?)" = 1
expect_exit 3 "$BIN/cg-render" --lines "$T/nope.obj" "$T/b.ply" -o "$T/x.png"
check "render: no png after a bad --lines" test ! -e "$T/x.png"

# balanced, surface cells only
expect_exit 0 "$O" --depth 7 --balance --json "$CLOSED" -o "$T/bb.ply" --cells "$T/sc.obj" --cells-surface
check "balanced" test "$(json "$T/out" 'j["balanced"] and j["closed"] and j["manifold"]')" = True
check "surface cells only" test "$(grep -c '^l ' "$T/sc.obj")" = "$(( 12 * $(json "$T/out" 'j["surface_leaves"]') ))"

# open scan and broken mesh (winding-number signs): closed manifold contours
for m in scans/stanford_bunny_bun_zipper.ply broken/trimesh_bunny.ply; do
  expect_exit 0 "$O" --depth 7 --json "$DATA/$m" -o "$T/o.ply"
  check "$m: a contour" test "$(json "$T/out" 'j["triangles"] > 1000')" = True
  "$BIN/cg-check" --json "$T/o.ply" >"$T/chk" 2>/dev/null
  check "$m: watertight (no boundary edge)" test "$(json "$T/chk" 'j["boundary_edges"]')" = 0
done

# a volume in, a volume out
expect_exit 0 "$O" --depth 7 "$T/b.cgv" -o "$T/v.ply"
expect_exit 0 "$BIN/cg-check" "$T/v.ply"
expect_exit 0 "$O" --depth 7 --quiet "$CLOSED" -o "$T/r.cgv"
check "quiet: nothing on stderr" test ! -s "$T/err"
expect_exit 0 "$BIN/cg-contour" "$T/r.cgv" -o "$T/r.ply"

# a fog volume (a solid voxelization, dense inside): turned outward
if [ -x "$BIN/cg-voxelize" ]; then
  expect_exit 0 "$BIN/cg-voxelize" --solid --resolution 48 "$CLOSED" -o "$T/fog.cgv"
  expect_exit 0 "$O" --depth 6 --iso 0.5 --json "$T/fog.cgv" -o "$T/fog.ply"
  check "fog: closed manifold facing out" test "$(json "$T/out" 'j["closed"] and j["manifold"] and j["volume"] > 0')" = True
fi

# an expression
expect_exit 0 "$O" --depth 6 --json 'torus(1, 0.3) | sphere(0.5)' -o "$T/e.obj"
check "expression: closed manifold" test "$(json "$T/out" 'j["closed"] and j["manifold"]')" = True
# stdout: the PLY stream, stats on stderr
"$O" --depth 5 'sphere(1)' 2>"$T/err" | "$BIN/cg-check" - >/dev/null 2>&1
check "pipe: a closed mesh on stdout" test "${PIPESTATUS[1]}" = 0

# errors: one line, non-zero, no output
expect_exit 2 "$O" "$CLOSED" -o "$T/n1.ply"
expect_exit 2 "$O" --depth 2 "$CLOSED" -o "$T/n1.ply"
expect_exit 2 "$O" --depth x "$CLOSED" -o "$T/n1.ply"
expect_exit 3 "$O" --depth 6 "$T/missing.ply" -o "$T/n1.ply" --cells "$T/n1.obj"
check "missing input: one line" test "$(wc -l <"$T/err")" = 1
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1 2\n' >"$T/bad.ply"
expect_exit 3 "$O" --depth 6 "$T/bad.ply" -o "$T/n1.ply" --cells "$T/n1.obj"
check "bad input: one line" test "$(wc -l <"$T/err")" = 1
expect_exit 3 "$O" --depth 6 'sphere(1' -o "$T/n1.ply"
expect_exit 3 "$O" --depth 6 'plane(0,0,1,0)' -o "$T/n1.ply"
check "no output left behind" test -z "$(ls "$T" | grep '^n1')"
expect_exit 4 "$O" --depth 6 "$T/b.ply" -o "$T/b.ply"
finish
