# cg-transform on corpus meshes: a chain of every matrix operation against
# numpy (the printed matrix and every vertex and normal, 1e-6 relative),
# volumes scaled by the determinant, mirrors that stay outward and closed,
# --unit / --floor / --center / --units / --align on the measured mesh,
# --print round trips through --matrix, pipes, bad values and the contract
# (nothing written on error, inputs never overwritten).
. "$(dirname "$0")/common.bash"
need_bin cg-transform cg-info cg-check cg-convert
need_data scans/bunny_npm_lowres.obj formats/obj/fuze.obj scans/spot_quadrangulated.obj
BUN="$DATA/scans/bunny_npm_lowres.obj"; FUZE="$DATA/formats/obj/fuze.obj"; QUAD="$DATA/scans/spot_quadrangulated.obj"
X="$BIN/cg-transform"
PY=${PYTHON:-/usr/bin/python3}

expect_exit 0 "$X" --help
check "--help names the operations" grep -q -- "--euler RX,RY,RZ" "$T/out"
expect_exit 2 "$X" "$BUN" -o "$T/x.ply"
check "no operation: said" grep -q "at least one operation" "$T/err"
check "usage: nothing written" test ! -e "$T/x.ply"

info() { "$BIN/cg-info" --json "$1" > "$T/info.json" && json "$T/info.json" "$2"; }
"$BIN/cg-info" --json "$BUN" > "$T/bun.json"
V0=$(json "$T/bun.json" "j['volume']")

# volume scales by the determinant (2 * 3 * 0.5 = 3; a shear keeps it)
expect_exit 0 "$X" "$BUN" --scale 2,3,0.5 -o "$T/s.ply"
check "volume x det" test "$(info "$T/s.ply" "abs(j['volume'] - 3 * $V0) < 1e-5 * 3 * $V0")" = True
expect_exit 0 "$X" "$BUN" --shear 0.5,0,0,0.25,0,0 -o "$T/sh.ply"
check "a shear of det 1 keeps the volume" test "$(info "$T/sh.ply" "abs(j['volume'] - $V0) < 1e-5 * $V0")" = True

# a mirror reverses the windings: the volume stays positive and the solid closed and clean
for ax in x y z; do
  expect_exit 0 "$X" "$BUN" --mirror $ax -o "$T/m$ax.ply"
  check "--mirror $ax: volume positive, not inside out" \
    test "$(info "$T/m$ax.ply" "abs(j['volume'] - $V0) < 1e-6 * $V0 and j['closed'] and not j['inside_out'] and j['oriented']")" = True
  expect_exit 0 "$BIN/cg-check" "$T/m$ax.ply"
done
expect_exit 0 "$X" "$BUN" --scale -1,2,1 --rotate 30,1,1,0 -o "$T/neg.ply"
check "negative scale: volume 2 V, outward" test "$(info "$T/neg.ply" "abs(j['volume'] - 2 * $V0) < 1e-5 * $V0")" = True
# polygons too (quads keep their first corner)
"$BIN/cg-info" --json "$QUAD" > "$T/quad.json"
VQ=$(json "$T/quad.json" "j['volume']")
expect_exit 0 "$X" "$QUAD" --mirror y -o "$T/mq.obj"
check "mirrored quads: outward" test "$(info "$T/mq.obj" "abs(j['volume'] - $VQ) < 1e-6 * abs($VQ) and j['faces'] == 2928")" = True

# data-dependent operations, on the mesh as the operations before left it
expect_exit 0 "$X" "$BUN" --rotate 37,1,2,3 --unit -o "$T/u.ply"
check "--unit: inside [0,1]^3, longest side 1" \
  test "$(info "$T/u.ply" "all(-1e-6 <= a <= 1 + 1e-6 for a in j['bbox']['min'] + j['bbox']['max']) and abs(max(b - a for a, b in zip(j['bbox']['min'], j['bbox']['max'])) - 1) < 1e-6")" = True
expect_exit 0 "$X" "$BUN" --translate 0,0,-40 --rotate 20,1,0,0 --floor -o "$T/f.ply"
check "--floor: min z = 0" test "$(info "$T/f.ply" "abs(j['bbox']['min'][2]) < 1e-6")" = True
expect_exit 0 "$X" "$BUN" --up y --floor -o "$T/fy.ply"
check "--up y --floor: min y = 0" test "$(info "$T/fy.ply" "abs(j['bbox']['min'][1]) < 1e-6")" = True
expect_exit 0 "$X" "$BUN" --translate 5,5,5 --center -o "$T/c.ply"
check "--center: the box centred" test "$(info "$T/c.ply" "all(abs(a + b) < 1e-5 for a, b in zip(j['bbox']['min'], j['bbox']['max']))")" = True
expect_exit 0 "$X" "$BUN" --units mm:m -o "$T/mm.ply"
check "--units mm:m scales by 1e-3" \
  test "$(info "$T/mm.ply" "abs(j['volume'] - 1e-9 * $V0) < 1e-6 * 1e-9 * $V0 and abs(j['bbox']['max'][1] - 1e-3 * 9.65474796) < 1e-9")" = True
expect_exit 0 "$X" "$BUN" --units in:cm --units cm:in -o "$T/in.ply"
check "--units in:cm then back: the volume again" test "$(info "$T/in.ply" "abs(j['volume'] - $V0) < 1e-6 * $V0")" = True

# the numpy check: every matrix operation in one chain, the printed matrix and
# the vertices and normals of fuze (normals, uvs) against an independent numpy composition
CHAIN=(--translate 1,-2,3.5 --rotate 33,1,2,3 --euler 10,-20,30 --quat 0.9,0.1,-0.2,0.3 --pivot 0.1,0.2,0.3
       --scale 1.5,0.7,2 --shear 0.1,0.2,0,0.3,0,-0.1 --mirror y --units in:cm
       --matrix "0.9,0.1,0,1, -0.1,1.1,0.2,0, 0,0.3,0.8,-2, 0,0,0,1")
"$BIN/cg-convert" "$FUZE" -o "$T/fuze.ply"
expect_exit 0 "$X" "$T/fuze.ply" "${CHAIN[@]}" -o "$T/fz.ply" --print
cp "$T/out" "$T/printed.txt"
cat > "$T/np.py" <<'PY'
import sys, math, numpy as np, meshio
inp, out, printed = sys.argv[1:4]
def T(x, y, z): m = np.eye(4); m[:3, 3] = (x, y, z); return m
def L(a): m = np.eye(4); m[:3, :3] = a; return m
def rot(deg, ax):
    k = np.array(ax, float); k /= np.linalg.norm(k); K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    t = math.radians(deg); return L(np.eye(3) + math.sin(t) * K + (1 - math.cos(t)) * K @ K)
def quat(w, x, y, z):
    q = np.array([w, x, y, z]) / np.linalg.norm([w, x, y, z]); w, x, y, z = q
    return L([[1 - 2*(y*y + z*z), 2*(x*y - z*w), 2*(x*z + y*w)], [2*(x*y + z*w), 1 - 2*(x*x + z*z), 2*(y*z - x*w)],
              [2*(x*z - y*w), 2*(y*z + x*w), 1 - 2*(x*x + y*y)]])
piv = np.array([0.1, 0.2, 0.3])
P = lambda m: T(*piv) @ m @ T(*-piv)
steps = [T(1, -2, 3.5), rot(33, (1, 2, 3)), rot(30, (0, 0, 1)) @ rot(-20, (0, 1, 0)) @ rot(10, (1, 0, 0)),
         quat(0.9, 0.1, -0.2, 0.3), P(np.diag([1.5, 0.7, 2, 1])), P(L([[1, 0.1, 0.2], [0, 1, 0.3], [0, -0.1, 1]])),
         P(np.diag([1, -1, 1, 1])), np.diag([2.54, 2.54, 2.54, 1]),
         np.array([[0.9, 0.1, 0, 1], [-0.1, 1.1, 0.2, 0], [0, 0.3, 0.8, -2], [0, 0, 0, 1]])]
M = np.eye(4)
for s in steps: M = s @ M
got = np.loadtxt(printed)
merr = np.abs(got - M).max() / np.abs(M).max()
a, b = meshio.read(inp), meshio.read(out)
p = a.points.astype(np.float64)
want = p @ M[:3, :3].T + M[:3, 3]
scale = np.abs(want).max()
perr = (np.abs(b.points.astype(np.float64) - want).max(axis=1) / np.maximum(np.abs(want).max(axis=1), 1e-3 * scale)).max()
n = np.stack([a.point_data[k] for k in ('nx', 'ny', 'nz')], 1).astype(np.float64)
nw = n @ np.linalg.inv(M[:3, :3])  # rows: (M^-T n)^T
nw /= np.linalg.norm(nw, axis=1)[:, None]
ng = np.stack([b.point_data[k] for k in ('nx', 'ny', 'nz')], 1).astype(np.float64)
nerr = np.abs(ng - nw).max()
# the windings: reversed (det < 0), so each face's corners 1 and 2 swapped
fa = a.cells_dict['triangle']; fb = b.cells_dict['triangle']
wind = np.linalg.det(M) < 0 and (fa[:, [0, 2, 1]] == fb).all()
print("matrix %.3g vertices %.3g normals %.3g windings %s" % (merr, perr, nerr, wind))
sys.exit(0 if merr < 1e-12 and perr < 1e-6 and nerr < 1e-6 and wind else 1)
PY
if "$PY" -c 'import numpy, meshio' >/dev/null 2>&1; then
  "$PY" "$T/np.py" "$T/fuze.ply" "$T/fz.ply" "$T/printed.txt" > "$T/np.txt" 2>&1; rc=$?
  echo "numpy: $(cat "$T/np.txt")"
  check "numpy agrees within 1e-6 relative ($(cat "$T/np.txt"))" [ $rc = 0 ]
else
  _part_missing bridge "numpy/meshio: '$PY -c \"import numpy, meshio\"' fails (apt install python3-numpy python3-meshio)"
fi

# a projective matrix against numpy: points divided by w, normals by the map's
# Jacobian (here by central differences, independent of cg's closed form)
PM="1,0.1,0,0.5, 0,1,0,0, 0.05,0,1,0, 0.02,-0.03,0.01,1.5"
if "$PY" -c 'import numpy, meshio' >/dev/null 2>&1; then
  expect_exit 0 "$X" "$T/fuze.ply" --matrix "$PM" -o "$T/pz.ply"
  "$PY" - "$T/fuze.ply" "$T/pz.ply" "$PM" > "$T/npp.txt" 2>&1 <<'PY'
import sys, numpy as np, meshio
a, b = meshio.read(sys.argv[1]), meshio.read(sys.argv[2])
M = np.array([float(v) for v in sys.argv[3].split(',')]).reshape(4, 4)
f = lambda p: (lambda h: h[:, :3] / h[:, 3:])(np.c_[p, np.ones(len(p))] @ M.T)
p = a.points.astype(float); want = f(p)
perr = (np.abs(b.points - want).max(1) / np.maximum(np.abs(want).max(1), 1e-3 * np.abs(want).max())).max()
h = 1e-5 * np.abs(p).max()
J = np.stack([(f(p + h * e) - f(p - h * e)) / (2 * h) for e in np.eye(3)], 2)  # J[v, i, j] = d f_i / d p_j
n = np.stack([a.point_data[k] for k in ('nx', 'ny', 'nz')], 1).astype(float)
nw = np.einsum('vji,vj->vi', np.linalg.inv(J), n)  # J^-T n
nw /= np.linalg.norm(nw, axis=1)[:, None]
ng = np.stack([b.point_data[k] for k in ('nx', 'ny', 'nz')], 1)
nerr = np.abs(ng - nw).max()
print("projective: vertices %.3g normals %.3g" % (perr, nerr))
sys.exit(0 if perr < 1e-6 and nerr < 1e-5 else 1)
PY
  rc=$?
  echo "numpy: $(cat "$T/npp.txt")"
  check "numpy agrees on a projective matrix ($(cat "$T/npp.txt"))" [ $rc = 0 ]
fi

# --print round trips: the printed matrix as --matrix gives the same file
expect_exit 0 "$X" "$T/fuze.ply" --matrix "$(cat "$T/printed.txt")" -o "$T/fz2.ply"
check "--matrix of --print: the same mesh" cmp -s "$T/fz.ply" "$T/fz2.ply"
expect_exit 0 "$X" --print --json --rotate 90,0,0,1 --translate 1,2,3
check "--print --json" test "$(json "$T/out" "j['matrix'] == [[0, -1, 0, 1], [1, 0, 0, 2], [0, 0, 1, 3], [0, 0, 0, 1]] and j['determinant'] == 1 and not j['flipped']")" = True
expect_exit 0 "$X" --print --mirror z
check "--print: four rows" test "$(grep -c . "$T/out")" = 4

# --align: the bunny turned two ways aligns to the same place
expect_exit 0 "$X" "$BUN" --euler 10,70,-30 --translate 3,4,5 --align -o "$T/a1.ply"
expect_exit 0 "$X" "$BUN" --rotate 200,1,-1,0.3 --align -o "$T/a2.ply"
check "--align does not depend on the input's frame" test "$("$PY" -c '
import sys, numpy as np, meshio
a, b = (meshio.read(f).points.astype(float) for f in sys.argv[1:3])
c = a.mean(0); s = np.abs(a).max()
print(np.abs(a - b).max() < 1e-5 * s and np.abs(c).max() < 0.1 * s)' "$T/a1.ply" "$T/a2.ply")" = True
check "--align: the largest spread on x" test "$(info "$T/a1.ply" "(lambda e: e[0] >= e[1] >= e[2])([b - a for a, b in zip(j['bbox']['min'], j['bbox']['max'])])")" = True

# both cores on a large mesh: the same bytes as one
if have_data large/stanford_dragon_vrip.ply; then
  DR="$DATA/large/stanford_dragon_vrip.ply"
  expect_exit 0 "$X" "$DR" --threads 1 --rotate 30,1,2,3 --align --unit --floor --mirror x -o "$T/d1.ply"
  expect_exit 0 "$X" "$DR" --threads 2 --rotate 30,1,2,3 --align --unit --floor --mirror x -o "$T/d2.ply"
  check "--threads 1 and 2: the same file" cmp -s "$T/d1.ply" "$T/d2.ply"
  check "the dragon fitted" test "$(info "$T/d2.ply" "abs(j['bbox']['min'][2]) < 1e-6 and max(j['bbox']['max']) <= 1 + 1e-6")" = True
fi

# pipes: stdin to stdout, and the mesh on stdout with the JSON report on stderr
"$X" -q --scale 2 < "$BUN" | "$X" -q --scale 0.5,1,1 - | "$BIN/cg-info" --json - > "$T/pipe.json"
check "stdin to stdout through two stages" test "$(json "$T/pipe.json" "abs(j['volume'] - 4 * $V0) < 1e-5 * $V0")" = True
"$X" --json --translate 1,0,0 < "$BUN" 2> "$T/pj.json" | "$BIN/cg-info" --json - > "$T/pipe2.json"
check "--json on stderr when stdout carries the mesh" test "$(json "$T/pj.json" "j['vertices'] == 1839 and j['faces'] == 3674")" = True

# bad values: exit 2, the option and the text named, nothing written
bad_value() { # bad_value WORDS-IN-MESSAGE... -- ARGS...
  local words=() w
  while [ "$1" != -- ]; do words+=("$1"); shift; done; shift
  expect_exit 2 "$X" "$BUN" "$@" -o "$T/bad.ply"
  for w in "${words[@]}"; do check "$* : message names '$w'" grep -qF -- "$w" "$T/err"; done
  check "$* : nothing written" test ! -e "$T/bad.ply"
}
bad_value --scale singular --allow-singular -- --scale 0
bad_value --scale singular -- --translate 1,2,3 --scale 1,0,1
bad_value --matrix singular -- --matrix "1,2,3,0, 2,4,6,0, 0,0,1,0, 0,0,0,1"
bad_value --translate "'x'" -- --translate 1,x,3
bad_value --rotate "4 numbers" -- --rotate 90,0,0,1,5
bad_value --scale "'1e999'" -- --scale 1e999
bad_value --units furlong -- --units mm:furlong
bad_value --mirror "'w'" -- --mirror w
bad_value --quat zero -- --quat 0,0,0,0
bad_value --up "'q'" -- --up q --floor
bad_value "unknown option" -- --twist 3
bad_value "singular" -- --scale 1e-200 --scale 1e-200
# --allow-singular flattens: z extent 0
expect_exit 0 "$X" "$BUN" --scale 1,1,0 --allow-singular -o "$T/flat.ply"
check "--allow-singular flattens" test "$(info "$T/flat.ply" "j['bbox']['min'][2] == 0 and j['bbox']['max'][2] == 0")" = True
# a projective matrix that tears the mesh through w = 0 is refused
expect_exit 2 "$X" "$BUN" --matrix "1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0.2,0,-1" -o "$T/bad.ply"
check "projective through w = 0: said" grep -q "plane at infinity" "$T/err"
check "projective refused: nothing written" test ! -e "$T/bad.ply"
# ... and one that keeps w > 0 maps points by the divide
expect_exit 0 "$X" "$BUN" --matrix "2,0,0,0, 0,2,0,0, 0,0,2,0, 0,0,0,4" -o "$T/half.ply"
check "w = 4 everywhere: half size" test "$(info "$T/half.ply" "abs(j['volume'] - $V0 / 8) < 1e-5 * $V0")" = True
expect_exit 0 "$X" "$BUN" --matrix "1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0.01,0,1" -o "$T/proj.ply"
check "projective: still closed and outward" test "$(info "$T/proj.ply" "j['closed'] and j['volume'] > 0")" = True

# bad input: the file named, exit 3, nothing written
expect_exit 3 "$X" "$T/none.off" --scale 2 -o "$T/bad.ply"
check "missing input named" grep -q "none.off" "$T/err"
check "nothing written on bad input" test ! -e "$T/bad.ply"
printf 'OFF\n0 0 0\n' > "$T/empty.off"
expect_exit 3 "$X" "$T/empty.off" --center -o "$T/bad.ply"
check "--center of nothing: named" grep -q -- "--center" "$T/err"
expect_exit 2 "$X" "$BUN" "$FUZE" --scale 2 -o "$T/bad.ply"

# the contract: -o naming the input (also by a link) is refused, --force allows it
cp "$BUN" "$T/in.obj"; ln -s "$T/in.obj" "$T/link.obj"
expect_exit 4 "$X" "$T/in.obj" --scale 2 -o "$T/in.obj"
check "input untouched" cmp -s "$BUN" "$T/in.obj"
expect_exit 4 "$X" "$T/in.obj" --scale 2 -o "$T/link.obj"
check "input untouched (link)" cmp -s "$BUN" "$T/in.obj"
expect_exit 4 sh -c "'$X' --scale 2 -o '$T/in.obj' < '$T/in.obj'"
check "stdin's file untouched" cmp -s "$BUN" "$T/in.obj"
expect_exit 0 "$X" --force "$T/in.obj" --scale 2 -o "$T/in.obj"
check "--force: replaced, twice the size" test "$(info "$T/in.obj" "abs(j['volume'] - 8 * $V0) < 1e-5 * 8 * $V0")" = True
finish
