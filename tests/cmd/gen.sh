# cg-gen: every shape runs; closed surfaces pass cg-check as closed
# 2-manifolds with their Euler characteristic (sphere 2, torus 0); Klein
# and Moebius said non-orientable; areas and volumes within the tolerance
# of the exact values; patches and profiles from files; curves as PLY edges
# and OBJ lines; bad parameters exit 2 naming the option and the value;
# independent readers (Open3D, meshio) read what it writes.
. "$(dirname "$0")/common.bash"
need_bin cg-gen cg-check cg-info

expect_exit 0 "$BIN/cg-gen" --help
check "--help lists the shapes" grep -q "nurbs-sphere" "$T/out"
expect_exit 2 "$BIN/cg-gen" -o "$T/x.ply"
expect_exit 2 "$BIN/cg-gen" blob -o "$T/x.ply"
check "unknown shape named" grep -q "blob" "$T/err"
check "usage: nothing written" test ! -e "$T/x.ply"

# every surface: exit 0, the JSON report says ok, and what the surface is
for s in sphere icosphere ellipsoid torus cylinder cone capsule klein mobius hyperboloid helicoid hypar nurbs-sphere; do
  expect_exit 0 "$BIN/cg-gen" "$s" --json -o "$T/$s.ply"
  cp "$T/out" "$T/$s.json"
  check "$s: ok, chord within the tolerance" test "$(json "$T/$s.json" "j['ok'] and j['chord_error'] <= j['tolerance'] and j['faces'] > 0")" = True
done
# closed ones: cg-check finds no defect; closed, manifold, oriented, the right Euler characteristic
for se in sphere:2 icosphere:2 ellipsoid:2 torus:0 cylinder:2 cone:2 capsule:2 nurbs-sphere:2; do
  s=${se%%:*}; e=${se##*:}
  expect_exit 0 "$BIN/cg-check" "$T/$s.ply"
  expect_exit 0 "$BIN/cg-info" --json "$T/$s.ply"
  check "$s: closed manifold, euler $e" test "$(json "$T/out" "j['closed'] and j['manifold'] and j['oriented'] and not j['inside_out'] and j['euler'] == $e and j['boundary_edges'] == 0 and j['degenerate_faces'] == 0")" = True
  # the volume is within T * area of the exact one, the area within 2 T / (smallest radius of curvature)
  check "$s: volume and area within the tolerance" test "$(json "$T/$s.json" "abs(j['volume']['mesh'] - j['volume']['exact']) <= j['tolerance'] * j['area']['exact'] and abs(j['area']['relative_error']) <= 2 * j['tolerance'] / 0.25")" = True
done
# non-orientable: said so in the report; cg-check finds the orientation conflicts
for s in klein mobius; do
  check "$s: non-orientable in the report" test "$(json "$T/$s.json" "not j['orientable'] and j['mesh']['orientation_conflicts'] > 0 and j['euler'] == 0 and j['mesh']['euler'] == 0")" = True
  expect_exit 1 "$BIN/cg-check" "$T/$s.ply"
  check "$s: cg-check names the orientation" grep -q "inconsistent face orientation" "$T/out"
done
check "klein: closed, self-intersecting immersion" test "$(json "$T/klein.json" "j['closed'] and j['self_intersecting'] and j['mesh']['closed'] and j['mesh']['manifold']")" = True
check "mobius: one boundary loop" test "$(json "$T/mobius.json" "not j['closed'] and j['mesh']['boundary_loops'] == 1")" = True
check "hyperboloid: an annulus" test "$(json "$T/hyperboloid.json" "j['euler'] == 0 and j['mesh']['boundary_loops'] == 2 and j['orientable']")" = True
check "helicoid, hypar: discs" test "$(json "$T/helicoid.json" "j['mesh']['euler'] == 1") $(json "$T/hypar.json" "j['mesh']['euler'] == 1")" = "True True"
for s in klein mobius hyperboloid helicoid hypar; do
  check "$s: area within 1e-3" test "$(json "$T/$s.json" "abs(j['area']['relative_error']) <= 1e-3")" = True
done

# a finer tolerance: the errors shrink with it
expect_exit 0 "$BIN/cg-gen" sphere --radius 2 --tolerance 1e-4 --json -o "$T/fine.ply"
check "sphere r 2, T 1e-4: volume within T * area" test "$(json "$T/out" "abs(j['volume']['mesh'] - 32 / 3 * 3.141592653589793) <= 1e-4 * 16 * 3.141592653589793 and j['chord_error'] <= 1e-4")" = True
# --resolution: N around
expect_exit 0 "$BIN/cg-gen" sphere --resolution 16 --json -o "$T/r16.ply"
check "sphere --resolution 16: 114 vertices" test "$(json "$T/out" "j['vertices'] == 114 and j['faces'] == 224 and j['resolution'] == 16")" = True
expect_exit 0 "$BIN/cg-gen" torus --resolution 3 -o "$T/r3.ply"
expect_exit 0 "$BIN/cg-check" "$T/r3.ply"

# a pipe: PLY on stdout, the report on stderr
"$BIN/cg-gen" -q torus --major 2 --minor 0.5 | "$BIN/cg-info" --json - > "$T/pipe.json"
check "stdout into cg-info: a torus" test "$(json "$T/pipe.json" "j['closed'] and j['euler'] == 0 and j['genus'] == 1")" = True
"$BIN/cg-gen" sphere --json 2>"$T/json.err" >/dev/null
check "--json with the mesh on stdout: the JSON on stderr" test "$(json "$T/json.err" "j['shape']")" = sphere

# revolve: a profile inline and from a file
expect_exit 0 "$BIN/cg-gen" revolve --profile '0,1 0.5,0.5 0.5,-0.5 0,-1' --json -o "$T/rev.ply"
check "revolve inline: closed, exact by Pappus" test "$(json "$T/out" "j['closed'] and j['euler'] == 2 and j['ok'] and abs(j['volume']['exact'] - 3.141592653589793 * (0.25 + 0.25 / 3)) < 1e-12")" = True
printf '# vase\n0.2 0\n0.5 0.3\n0.3 0.8\n0.4 1.0\n' > "$T/vase.txt"
expect_exit 0 "$BIN/cg-gen" revolve --profile "$T/vase.txt" --json -o "$T/vase.ply"
check "revolve from a file: open (two rims)" test "$(json "$T/out" "not j['closed'] and j['mesh']['boundary_loops'] == 2 and j['ok']")" = True
expect_exit 4 "$BIN/cg-gen" revolve --profile "$T/vase.txt" -o "$T/vase.txt"
check "the profile file is not overwritten" grep -q vase "$T/vase.txt"

# patches: a Bezier, a B-spline and the NURBS sphere from control files
cat > "$T/bez.txt" <<'P'
# a bicubic Bezier patch
size 4 4
0 0 0
0 1 0.5
0 2 0.5
0 3 0
1 0 0.5
1 1 1.5
1 2 1.5
1 3 0.5
2 0 0.5
2 1 1.5
2 2 1.5
2 3 0.5
3 0 0
3 1 0.5
3 2 0.5
3 3 0
P
expect_exit 0 "$BIN/cg-gen" bezier "$T/bez.txt" --json -o "$T/bez.ply"
check "bezier: an open disc" test "$(json "$T/out" "j['mesh']['euler'] == 1 and j['mesh']['boundary_loops'] == 1 and j['ok']")" = True
{ echo "degree 3 2"; echo "size 5 4"; for i in 0 1 2 3 4; do for j in 0 1 2 3; do echo "$i, $j, $(( (i * j) % 3 ))"; done; done; } > "$T/bs.txt"
expect_exit 0 "$BIN/cg-gen" bspline "$T/bs.txt" -o "$T/bs.ply"
python3 - "$T/sphere.nurbs" <<'P'
import math, sys
s = math.sqrt(0.5)
half = [(0, -1, 1), (1, -1, s), (1, 0, 1), (1, 1, s), (0, 1, 1)]
c9 = [(1, 0, 1), (1, 1, s), (0, 1, 1), (-1, 1, s), (-1, 0, 1), (-1, -1, s), (0, -1, 1), (1, -1, s), (1, 0, 1)]
with open(sys.argv[1], "w") as f:
    f.write("# the 9-point circle revolved by the 5-point half circle, radius 2\ndegree 2 2\nsize 5 9\n")
    f.write("knots-u 0 0 0 0.5 0.5 1 1 1\nknots-v 0 0 0 0.25 0.25 0.5 0.5 0.75 0.75 1 1 1\n")
    for r, z, w in half:
        for x, y, v in c9:
            f.write("%.17g %.17g %.17g %.17g\n" % (2 * r * x, 2 * r * y, 2 * z, w * v))
P
expect_exit 0 "$BIN/cg-gen" nurbs "$T/sphere.nurbs" --json -o "$T/nsphere.ply"
check "nurbs sphere from a file: closed, exact values by quadrature" test "$(json "$T/out" "j['closed'] and j['mesh']['closed'] and j['mesh']['euler'] == 2 and abs(j['area']['exact'] - 16 * 3.141592653589793) < 1e-8 and abs(j['volume']['exact'] - 32 / 3 * 3.141592653589793) < 1e-8")" = True
expect_exit 0 "$BIN/cg-check" "$T/nsphere.ply"
# the same sphere as JSON
python3 - "$T/sphere.nurbs" "$T/nsphere.json" <<'P'
import json, sys
rows = [l.split() for l in open(sys.argv[1]) if l[0] in "-0123456789"]
pts = [[[float(x) for x in rows[9 * i + j]] for j in range(9)] for i in range(5)]
json.dump({"degree": [2, 2], "knots": [[0, 0, 0, .5, .5, 1, 1, 1], [0, 0, 0, .25, .25, .5, .5, .75, .75, 1, 1, 1]], "points": pts}, open(sys.argv[2], "w"))
P
expect_exit 0 "$BIN/cg-gen" nurbs "$T/nsphere.json" --json -o "$T/jsphere.ply"
check "nurbs sphere from JSON: closed, euler 2" test "$(json "$T/out" "j['mesh']['closed'] and j['mesh']['euler'] == 2 and abs(j['area']['exact'] - 16 * 3.141592653589793) < 1e-8")" = True
check "text and JSON: the same mesh" cmp -s "$T/nsphere.ply" "$T/jsphere.ply"
expect_exit 4 "$BIN/cg-gen" nurbs "$T/sphere.nurbs" -o "$T/sphere.nurbs"
check "the control file is not overwritten" grep -q "9-point" "$T/sphere.nurbs"

# curves: PLY edges (default) and OBJ l lines
expect_exit 0 "$BIN/cg-gen" helix --radius 1 --turns 3 --pitch 0.5 --json -o "$T/helix.ply"
cp "$T/out" "$T/helix.json"
check "helix: length within the tolerance" test "$(json "$T/out" "j['dimension'] == 1 and abs(j['length']['relative_error']) < 1e-3 and j['segments'] == j['vertices'] - 1")" = True
check "helix PLY: an edge element" grep -aq "element edge" "$T/helix.ply"
expect_exit 0 "$BIN/cg-gen" nurbs-circle --radius 2 -o "$T/circle.obj"
check "circle OBJ: one closed l statement" test "$(grep -c '^l ' "$T/circle.obj")" = 1
check "circle OBJ: ends where it starts" test "$(awk '$1 == "l" { print $2 == $NF }' "$T/circle.obj")" = 1
expect_exit 2 "$BIN/cg-gen" helix -o "$T/helix.stl"
check "a curve is not STL" test ! -e "$T/helix.stl"

# bad parameters: exit 2, the option and the value named, nothing written
refuse() { # refuse PATTERN ARGS...
  local pat=$1; shift
  expect_exit 2 "$BIN/cg-gen" "$@" -o "$T/bad.ply"
  check "cg-gen $*: names '$pat'" grep -q -- "$pat" "$T/err"
}
refuse "\-\-radius -1" sphere --radius -1
refuse "\-\-tolerance 0" sphere --tolerance 0
refuse "\-\-tolerance -0.5" torus --tolerance -0.5
refuse "\-\-minor 3" torus --major 1 --minor 3
refuse "\-\-radii 1,0,1" ellipsoid --radii 1,0,1
refuse "\-\-height -2" cylinder --height -2
refuse "\-\-resolution 2" sphere --resolution 2
refuse "\-\-radius: expected a number, got 'x'" sphere --radius x
refuse "give one" sphere --tolerance 1e-3 --resolution 8
refuse "\-\-major 1" klein --major 1 --minor 1
refuse "profile point 2" revolve --profile '0,1 -1,0 0,-1'
sed 's/^size 5 9$/size 5 2/' "$T/sphere.nurbs" | awk 'NR <= 5 || (NR > 5 && NR <= 15)' > "$T/few.nurbs"
sed -i 's/^knots-v .*/knots-v 0 0 0 1 1/' "$T/few.nurbs"
refuse "size 2 (v): a degree 2 NURBS needs at least 3 control points" nurbs "$T/few.nurbs"
sed 's/^0 0 -2 1$/0 0 -2 0/' "$T/sphere.nurbs" > "$T/w0.nurbs"
refuse "weight 0 of control point (0, 0)" nurbs "$T/w0.nurbs"
sed 's/^0 0 -2 1$/0 0 -2 -1/' "$T/sphere.nurbs" > "$T/wneg.nurbs"
refuse "weight -1" nurbs "$T/wneg.nurbs"
refuse "\-\-radius 1e+300: must be at most 1e30" sphere --radius 1e300
refuse "\-\-tolerance" sphere --tolerance 1e-12
refuse "\-\-tolerance" icosphere --tolerance 1e-12
check "nothing written on bad parameters" test ! -e "$T/bad.ply"
# a very fine curve finishes (the counts grow by the square root, not one by one)
expect_exit 0 timeout 60 "$BIN/cg-gen" nurbs-circle --tolerance 1e-7 --json -o "$T/fine.obj"
check "nurbs-circle at 1e-7: within it" test "$(json "$T/out" "j['chord_error'] <= 1e-7 and j['closed']")" = True
# a broken control file is bad input (exit 3), its line named
printf 'size 2 2\n0 0 0\n1 0 zero\n' > "$T/broken.txt"
expect_exit 3 "$BIN/cg-gen" bezier "$T/broken.txt" -o "$T/bad.ply"
check "broken control file: the line named" grep -q "broken.txt:3" "$T/err"
expect_exit 3 "$BIN/cg-gen" bezier "$T/none.txt" -o "$T/bad.ply"

# the contract: a full disk leaves nothing, a broken pipe ends quietly, a link to the control file is refused
ln -s "$T/sphere.nurbs" "$T/link.nurbs"
expect_exit 4 "$BIN/cg-gen" nurbs "$T/sphere.nurbs" -o "$T/link.nurbs"
check "-o through a link to the control file: refused" grep -q "refusing to overwrite" "$T/err"
full=$T/full; mkdir -p "$full"
if [ "$(id -u)" = 0 ] && mount -t tmpfs -o size=64k tmpfs "$full" 2>/dev/null; then
  expect_exit 4 "$BIN/cg-gen" sphere --tolerance 1e-4 -o "$full/s.ply"
  check "full disk: the error named" grep -q "No space left" "$T/err"
  check "full disk: nothing left" test -z "$(ls -A "$full")"
  expect_exit 4 "$BIN/cg-gen" helix --turns 2000 -o "$full/h.obj"
  check "full disk (a curve): nothing left" test -z "$(ls -A "$full")"
  umount "$full"
fi
( "$BIN/cg-gen" sphere --tolerance 1e-4 2>"$T/pipe.err"; echo $? > "$T/pipe.rc" ) | head -c 100 > /dev/null
check "broken pipe: status 141, quiet" test "$(cat "$T/pipe.rc"):$(wc -c < "$T/pipe.err")" = "141:0"

# independent readers
PY=${PYTHON:-/usr/bin/python3}
if "$PY" -c 'import open3d' >/dev/null 2>&1; then
  r=$("$PY" -c '
import sys, open3d as o3d
m = o3d.io.read_triangle_mesh(sys.argv[1])
l = o3d.io.read_line_set(sys.argv[2])
print(len(m.vertices), len(m.triangles), m.is_watertight(), m.is_edge_manifold(), m.is_orientable(), len(l.points), len(l.lines))' "$T/torus.ply" "$T/helix.ply" 2>/dev/null)
  want="$(json "$T/torus.json" "'%d %d' % (j['vertices'], j['faces'])") True True True $(json "$T/helix.json" "'%d %d' % (j['vertices'], j['segments'])")"
  check "Open3D reads the torus (watertight, manifold, orientable) and the helix: $r / $want" test "$r" = "$want"
else
  _part_missing bridge "Open3D: '$PY -c \"import open3d\"' fails (apt install python3-open3d)"
fi
if "$PY" -c 'import meshio' >/dev/null 2>&1; then
  for s in sphere klein; do
    r=$("$PY" -c 'import sys, meshio; m = meshio.read(sys.argv[1]); print(len(m.points), sum(len(c.data) for c in m.cells))' "$T/$s.ply" 2>/dev/null)
    check "meshio reads the $s: $r" test "$r" = "$(json "$T/$s.json" "'%d %d' % (j['vertices'], j['faces'])")"
  done
else
  _part_missing bridge "meshio: '$PY -c \"import meshio\"' fails (apt install python3-meshio)"
fi
finish
