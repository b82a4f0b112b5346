# cg-contour: level sets in the native volume stream (.cgv, written here by
# python from doc/volume-format.md) to closed meshes; methods, iso, json,
# pipes, the empty result and errors, exit codes.
. "$(dirname "$0")/common.bash"
need_bin cg-contour cg-info cg-check

# cgv FILE KIND: a 32^3 block of full leaves (every voxel active) holding
# the signed distance of a sphere of radius 10 ("sphere") or of a box of
# half sizes 9, 7, 5 ("box"; its corners on cell centres, where the
# sampled distances are exact enough for DC to find them) about (16.3,
# 15.8, 16.1), resp. (16.5, 15.5, 16.5); background +3.
cgv() {
  python3 - "$1" "$2" <<'PY'
import math, struct, sys, zlib
path, kind = sys.argv[1], sys.argv[2]
c = (16.3, 15.8, 16.1) if kind == "sphere" else (16.5, 15.5, 16.5)
def f(i, j, k):
    p = (i - c[0], j - c[1], k - c[2])
    if kind == "sphere":
        return math.sqrt(sum(x * x for x in p)) - 10
    q = [abs(p[0]) - 9, abs(p[1]) - 7, abs(p[2]) - 5]
    out = math.sqrt(sum(max(x, 0) ** 2 for x in q))
    return out if out > 0 else max(q)
name = b"surface"
body = bytearray()
body += struct.pack("<3i", 0, 0, 0) + struct.pack("<8Q", *([0] * 8))  # one node, no tiles
nleaves = 0
for lx in range(0, 32, 8):
    for ly in range(0, 32, 8):
        for lz in range(0, 32, 8):
            body += struct.pack("<3iB", lx, ly, lz, 0) + struct.pack("<8Q", *([2**64 - 1] * 8))
            vals = [f(lx + (o >> 6), ly + ((o >> 3) & 7), lz + (o & 7)) for o in range(512)]
            body += struct.pack("<512f", *vals)
            nleaves += 1
total = 72 + len(name) + len(body) + 4
head = b"CGVOL1\n\0" + struct.pack("<Qd3dfIIIII", total, 1.0, 0.0, 0.0, 0.0, 3.0, 1, 1, nleaves, len(name), 0)
data = head + name + body
open(path, "wb").write(data + struct.pack("<I", zlib.crc32(data) & 0xffffffff))
PY
}
cgv "$T/sphere.cgv" sphere
cgv "$T/box.cgv" box

expect_exit 0 "$BIN/cg-contour" --help
expect_exit 2 "$BIN/cg-contour" --no-such-option "$T/sphere.cgv"
expect_exit 2 "$BIN/cg-contour" --method xx "$T/sphere.cgv"
expect_exit 2 "$BIN/cg-contour" --adaptivity -1 "$T/sphere.cgv"
expect_exit 2 "$BIN/cg-contour" --iso nan "$T/sphere.cgv"
expect_exit 3 "$BIN/cg-contour" < /dev/null   # no file: stdin, empty here
expect_exit 3 "$BIN/cg-contour" "$T/does-not-exist.cgv" -o "$T/x.ply"
printf 'not a volume' > "$T/junk.cgv"
expect_exit 3 "$BIN/cg-contour" "$T/junk.cgv" -o "$T/x.ply"

# marching cubes: closed manifold, sphere volume and Euler characteristic
expect_exit 0 "$BIN/cg-contour" "$T/sphere.cgv" -o "$T/s.ply" --json
check "json on stdout with -o" test "$(json "$T/out" "j['closed'] and j['manifold'] and j['oriented'] and j['euler'] == 2 and j['method'] == 'mc'")" = True
check "sphere volume within 2%" test "$(json "$T/out" "abs(j['volume'] / (4 / 3 * 3.141592653589793 * 1000) - 1) < 0.02")" = True
expect_exit 0 "$BIN/cg-check" "$T/s.ply"
"$BIN/cg-info" --json "$T/s.ply" > "$T/info.json"
check "cg-info agrees" test "$(json "$T/info.json" "j['closed'] and j['manifold']")" = True
expect_exit 0 "$BIN/cg-contour" "$T/sphere.cgv" -o "$T/s.ply"
check "summary line" grep -q 'mc: [0-9]* triangles, [0-9]* vertices, closed manifold' "$T/err"
expect_exit 0 "$BIN/cg-contour" -q "$T/sphere.cgv" -o "$T/s.ply"
check "quiet is quiet" test ! -s "$T/err"
# the same for one and two threads
"$BIN/cg-contour" -q --threads 1 "$T/sphere.cgv" -o "$T/s1.ply"
check "threads 1 = threads 2" cmp -s "$T/s.ply" "$T/s1.ply"
# iso: the -2 level set is the sphere of radius 8
expect_exit 0 "$BIN/cg-contour" --iso -2 "$T/sphere.cgv" -o "$T/s8.obj" --json
check "iso -2" test "$(json "$T/out" "abs(j['volume'] / (4 / 3 * 3.141592653589793 * 512) - 1) < 0.03")" = True
# a pipe: binary PLY on stdout, the volume on stdin
"$BIN/cg-contour" -q - < "$T/sphere.cgv" | "$BIN/cg-info" --json > "$T/info.json"
check "pipe" test "$(json "$T/info.json" "j['closed'] and j['manifold'] and j['faces'] > 1000")" = True

# dual contouring: closed manifold; the box's corners are vertices
expect_exit 0 "$BIN/cg-contour" --method dc "$T/box.cgv" -o "$T/b.obj" --json
check "dc box closed" test "$(json "$T/out" "j['closed'] and j['manifold'] and j['euler'] == 2 and j['method'] == 'dc'")" = True
check "dc box volume" test "$(json "$T/out" "abs(j['volume'] / (18 * 14 * 10) - 1) < 0.01")" = True
check "dc box corner" python3 - "$T/b.obj" <<'PY'
import sys
vs = [tuple(map(float, l.split()[1:4])) for l in open(sys.argv[1]) if l.startswith("v ")]
c = (16.5, 15.5, 16.5)
worst = 0
for sx in (-1, 1):
    for sy in (-1, 1):
        for sz in (-1, 1):
            q = (c[0] + 9 * sx, c[1] + 7 * sy, c[2] + 5 * sz)
            worst = max(worst, min(sum((a - b) ** 2 for a, b in zip(v, q)) ** 0.5 for v in vs))
sys.exit(0 if worst < 0.05 else 1)
PY

# adaptivity: fewer triangles, still closed
expect_exit 0 "$BIN/cg-contour" --adaptivity 0.25 "$T/sphere.cgv" -o "$T/a.ply" --json
check "adaptivity simplifies" test "$(json "$T/out" "j['simplified'] and j['triangles'] < j['triangles_before'] and j['closed']")" = True

# nothing at iso 100: an empty mesh, said so, exit 1
expect_exit 1 "$BIN/cg-contour" --iso 100 "$T/sphere.cgv" -o "$T/e.ply"
check "empty said" grep -q 'no surface at iso 100' "$T/err"
check "empty mesh written" test -s "$T/e.ply"
# cubes: voxels back to a mesh (a solid's voxels, from cg-voxelize): closed,
# manifold, no self-intersection, its volume the voxels' (to the split
# step), merged below two triangles per face; an edge contact splits
if have_data scans/cgal_bunny00_closed.off broken/trimesh_bunny.ply && [ -x "$BIN/cg-voxelize" ]; then
  for f in scans/cgal_bunny00_closed.off broken/trimesh_bunny.ply; do
    expect_exit 0 "$BIN/cg-voxelize" "$DATA/$f" --solid --resolution 48 -o "$T/vox.cgv" --json
    nvox=$(json "$T/out" "j['occupied_voxels']"); h=$(json "$T/out" "j['voxel_size']")
    expect_exit 0 "$BIN/cg-contour" --method cubes "$T/vox.cgv" -o "$T/cubes.ply" --json
    cp "$T/out" "$T/cubes.json"
    check "$f cubes: closed manifold, all voxels" test "$(json "$T/out" "j['closed'] and j['manifold'] and j['oriented'] and j['method'] == 'cubes' and j['occupied_voxels'] == $nvox")" = True
    check "$f cubes: volume = voxels x h^3" test "$(json "$T/out" "abs(j['volume'] / ($nvox * $h ** 3) - 1) < 1e-3")" = True
    check "$f cubes: merged" test "$(json "$T/out" "j['triangles'] < 2 * j['unit_faces']")" = True
    expect_exit 0 "$BIN/cg-check" --self-intersections "$T/cubes.ply"
    # and smooth, through marching cubes at the occupancy's half
    expect_exit 0 "$BIN/cg-contour" --iso 0.5 "$T/vox.cgv" -o "$T/smooth.ply" --json
    check "$f voxels, smooth: closed, near the voxels' volume" test "$(json "$T/out" "j['closed'] and j['manifold'] and abs(j['volume'] / ($nvox * $h ** 3) - 1) < 0.05")" = True
    "$BIN/cg-contour" -q --method cubes --no-merge "$T/vox.cgv" -o "$T/unit.ply" --json > "$T/u.json"
    # (a face beside an edge contact has the edge's midpoint: a triangle more)
    check "$f cubes: unmerged = 2 per face, the same surface" test "$(json "$T/u.json" "2 * j['unit_faces'] <= j['triangles'] <= 2 * j['unit_faces'] + 4 * j['split_vertices'] and j['closed']")" = True
  done
  # read back by Open3D (an independent reader): the counts
  PY=${PYTHON:-/usr/bin/python3}
  if "$PY" -c 'import open3d' >/dev/null 2>&1; then
    check "open3d reads the cubes" test "$("$PY" -c '
import sys, open3d as o3d
m = o3d.io.read_triangle_mesh(sys.argv[1])
print(len(m.triangles), m.is_edge_manifold(), m.is_vertex_manifold(), m.is_watertight())' "$T/cubes.ply")" = "$(json "$T/cubes.json" "j['triangles']") True True True"
  else
    _part_missing bridge "Open3D: '$PY -c \"import open3d\"' fails (apt install python3-open3d)"
  fi
  # the pipe, and polygons
  "$BIN/cg-voxelize" "$DATA/scans/cgal_bunny00_closed.off" --solid --resolution 24 -q | "$BIN/cg-contour" -q --method cubes --polygons -o "$T/poly.obj"
  check "cubes from a pipe, as polygons" test "$(grep -c '^f' "$T/poly.obj")" -gt 100
  expect_exit 2 "$BIN/cg-contour" --method cubes --adaptivity 1 "$T/vox.cgv" -o "$T/x.ply"
  expect_exit 2 "$BIN/cg-contour" --no-merge "$T/vox.cgv" -o "$T/x.ply"
  check "usage errors write nothing" test ! -e "$T/x.ply"
fi
# two voxels along an edge, from NRRD: split into two closed pieces
python3 - "$T/two.nrrd" <<'PY'
import sys
n = 4
d = bytearray(n ** 3)
d[1 + n * (1 + n * 1)] = 200
d[2 + n * (2 + n * 1)] = 200
open(sys.argv[1], "wb").write(b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 4\nencoding: raw\n\n" + bytes(d))
PY
expect_exit 0 "$BIN/cg-contour" --method cubes --iso 100 "$T/two.nrrd" -o "$T/two.ply" --json
check "edge contact: two closed pieces, 18 vertices" test "$(json "$T/out" "j['closed'] and j['manifold'] and j['components'] == 2 and j['vertices'] == 18 and j['split_vertices'] == 3")" = True
expect_exit 0 "$BIN/cg-check" --self-intersections "$T/two.ply"
finish
