# The seed's levels of topology (issue 17): cg-info names each model's level
# (point cloud, wireframe, surface, solid); point-only PLY and XYZ are read
# and written, OBJ l lines and PLY edges count as a wireframe, and Open3D
# reads the point clouds cg writes.
. "$(dirname "$0")/common.bash"
need_bin cg-gen cg-info cg-convert
level() { "$BIN/cg-info" --json "$@" 2>/dev/null | python3 -c 'import json, sys; j = json.load(sys.stdin); print(j["level"], j.get("line_segments", 0))'; }

"$BIN/cg-gen" -q sphere -o "$T/sphere.ply"
"$BIN/cg-gen" -q hypar -o "$T/hypar.ply"
"$BIN/cg-gen" -q klein -o "$T/klein.ply"
"$BIN/cg-gen" -q helix --turns 1 --resolution 12 -o "$T/helix.ply"
"$BIN/cg-gen" -q helix --turns 1 --resolution 12 -o "$T/helix.obj"
check "sphere: solid" test "$(level "$T/sphere.ply")" = "solid 0"
check "hypar: surface" test "$(level "$T/hypar.ply")" = "surface 0"
check "klein (not orientable): surface" test "$(level "$T/klein.ply")" = "surface 0"
check "helix PLY edges: wireframe" test "$(level "$T/helix.ply")" = "wireframe 12"
check "helix OBJ l lines: wireframe" test "$(level "$T/helix.obj")" = "wireframe 12"
check "helix through a pipe: wireframe" test "$(level - < "$T/helix.ply")" = "wireframe 12"
"$BIN/cg-info" "$T/helix.obj" > "$T/h.txt"
check "the text report names the level" grep -q "^level  *wireframe (12 line segments)" "$T/h.txt"

# point clouds: XYZ and point-only PLY, written and read
expect_exit 0 "$BIN/cg-convert" "$T/sphere.ply" -o "$T/pts.xyz"
nv=$("$BIN/cg-info" --json "$T/sphere.ply" | python3 -c 'import json, sys; print(json.load(sys.stdin)["vertices"])')
check "XYZ: one line a point" test "$(grep -c . "$T/pts.xyz")" = "$nv"
check "XYZ: a point cloud" test "$(level "$T/pts.xyz")" = "point cloud 0"
check "XYZ from a pipe (probed): a point cloud" test "$(level - < "$T/pts.xyz")" = "point cloud 0"
expect_exit 0 "$BIN/cg-convert" "$T/pts.xyz" -o "$T/pts.ply"
check "point-only PLY: a point cloud" test "$(level "$T/pts.ply")" = "point cloud 0"
expect_exit 0 "$BIN/cg-convert" "$T/pts.ply" -f xyz -o "$T/back.xyz"
check "XYZ -> PLY -> XYZ: the same text" cmp -s "$T/pts.xyz" "$T/back.xyz"
printf '0 0 0\n1 2\n' > "$T/bad.xyz"
expect_exit 3 "$BIN/cg-info" "$T/bad.xyz"
check "a bad XYZ line is named" grep -q "bad.xyz: line 2" "$T/err"

PY=${PYTHON:-/usr/bin/python3}
if "$PY" -c 'import open3d' >/dev/null 2>&1; then
  r=$("$PY" -c '
import sys, open3d as o3d
print(len(o3d.io.read_point_cloud(sys.argv[1]).points), len(o3d.io.read_point_cloud(sys.argv[2]).points))' "$T/pts.xyz" "$T/pts.ply" 2>/dev/null)
  check "Open3D reads the XYZ and the point-only PLY: $r" test "$r" = "$nv $nv"
else
  _part_missing bridge "Open3D: '$PY -c \"import open3d\"' fails (apt install python3-open3d)"
fi
finish
