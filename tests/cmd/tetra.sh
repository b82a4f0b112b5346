# cg-tetra: closed corpus meshes filled with tets (every tet positive, the
# volumes summing to the surface's, the boundary equal to the input with
# --keep-boundary), every output format read back by meshio (/usr/bin/python3)
# and by cg-info, broken input refused or repaired, no file left on failure,
# cg-render --clip on the result.
. "$(dirname "$0")/common.bash"
need_bin cg-tetra cg-info cg-render
need_data scans/bunny_npm_lowres.obj scans/cgal_elephant.off scans/stanford_bunny_bun_zipper.ply \
  broken/trimesh_bunny.ply csg/ballA.off csg/ballB.off
LOW="$DATA/scans/bunny_npm_lowres.obj"
need_bridge tetgen "$BIN/cg-tetra" -q "$LOW" -o "$T/probe.vtu"

expect_exit 0 "$BIN/cg-tetra" --help
expect_exit 2 "$BIN/cg-tetra" "$LOW"                               # no -o
expect_exit 2 "$BIN/cg-tetra" "$LOW" --quality 0.9 -o "$T/x.vtu"   # TetGen never ends below 1
expect_exit 2 "$BIN/cg-tetra" "$LOW" --surface -o "$T/x.vtu"     # --surface writes meshes
check "nothing written for --surface into .vtu" test ! -e "$T/x.vtu"
expect_exit 4 "$BIN/cg-tetra" "$LOW" -o "$T/x.unknown"
check "nothing written for an unknown extension" test ! -e "$T/x.unknown"
expect_exit 3 "$BIN/cg-tetra" "$T/none.off" -o "$T/x.vtu"
check "nothing written on a missing input" test ! -e "$T/x.vtu"
# -o naming the input is refused (--surface writes meshes)
cp "$LOW" "$T/in.obj"
expect_exit 4 "$BIN/cg-tetra" "$T/in.obj" --surface -o "$T/in.obj"
check "the input is untouched" cmp -s "$LOW" "$T/in.obj"

# tets and their figures: tolerance 0.5% on the volume, none negative or flat
judge() { # judge JSON [same-boundary]: prints True when the report holds
  python3 - "$1" "${2:-}" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
t, s = j['tets'], j['surface']
ok = t['tets'] > 0 and t['negative_tets'] == 0 and t['zero_volume_tets'] == 0
ok = ok and abs(t['volume'] - s['volume']) <= 0.005 * abs(s['volume']) and t['min_dihedral'] > 0
if sys.argv[2]:
    ok = ok and t['boundary_faces'] == s['triangles'] and t['points'] >= s['points']
print(ok)
PY
}
for m in scans/bunny_npm_lowres.obj scans/cgal_elephant.off scans/cgal_fandisk.off scans/spot_quadrangulated.obj \
         scans/cgal_bunny00_closed.off more/scans/igl_armadillo.obj; do
  have_data "$m" || continue
  n=$(basename "$m"); n=${n%.*}
  expect_exit 0 "$BIN/cg-tetra" "$DATA/$m" --keep-boundary --json -o "$T/$n.vtu"
  cp "$T/out" "$T/$n.json"
  check "$n: positive tets, volume = the surface's, boundary = the input" test "$(judge "$T/$n.json" 1)" = True
  # the boundary as a mesh: closed, oriented, the input's triangle count and volume
  expect_exit 0 "$BIN/cg-tetra" "$DATA/$m" --keep-boundary --surface -q -o "$T/$n.b.ply"
  expect_exit 0 "$BIN/cg-info" --json "$T/$n.b.ply"
  check "$n: --surface is the closed input" test "$(json "$T/out" "j['closed'] and j['oriented'] and j['faces'] == $(json "$T/$n.json" "j['surface']['triangles']") and abs(j['volume'] - $(json "$T/$n.json" "j['surface']['volume']")) <= 1e-6 * abs(j['volume'])")" = True
done
# quality refinement: more tets, the same volume, dihedrals bounded away from 0
E="$DATA/scans/cgal_elephant.off"
expect_exit 0 "$BIN/cg-tetra" "$E" --quality 1.414 --json -o "$T/eq.msh"
cp "$T/out" "$T/eq.json"
check "quality: positive tets, the volume kept" test "$(judge "$T/eq.json")" = True
check "quality: refined (more tets than plain, dihedral >= 1 deg)" test "$(python3 -c "
import json; a = json.load(open('$T/eq.json'))['tets']; b = json.load(open('$T/cgal_elephant.json'))['tets']
print(a['tets'] > b['tets'] and a['min_dihedral'] >= 1 and a['max_radius_edge'] < b['max_radius_edge'])")" = True
expect_exit 0 "$BIN/cg-tetra" "$E" --max-volume 0.0001 --json -o "$T/ev.node"
check "max volume: no tet above it" test "$(json "$T/out" "j['tets']['max_tet_volume'] <= 0.0001 * (1 + 1e-9)")" = True

# every format read back by meshio and by cg-info with the same counts
for ext in vtu msh node; do
  expect_exit 0 "$BIN/cg-tetra" "$E" --quality 1.414 --json -o "$T/f.$ext"
  cp "$T/out" "$T/f.json"
  np=$(json "$T/f.json" "j['tets']['points']"); nt=$(json "$T/f.json" "j['tets']['tets']"); nb=$(json "$T/f.json" "j['tets']['boundary_faces']")
  rd="$T/f.$ext"; [ "$ext" = node ] && rd="$T/f.ele"
  got=$(/usr/bin/python3 - "$rd" <<'PY' 2>"$T/py.err"
import sys, meshio, numpy as np
m = meshio.read(sys.argv[1])
tet = np.concatenate([c.data for c in m.cells if c.type == 'tetra'])
tri = [c.data for c in m.cells if c.type == 'triangle']
p = m.points[tet]
v = np.einsum('ij,ij->i', p[:, 1] - p[:, 0], np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 0])) / 6
print(len(m.points), len(tet), sum(len(t) for t in tri), bool((v > 0).all()))
PY
)
  got=$(echo "$got" | tail -n 1)
  want="$np $nt $([ "$ext" = vtu ] && echo 0 || { [ "$ext" = msh ] && echo "$nb" || echo 0; }) True"
  check "meshio reads .$ext: $got (want $want) $(head -c 200 "$T/py.err")" test "$got" = "$want"
  expect_exit 0 "$BIN/cg-info" --json "$rd"
  check "cg-info reads .$ext" test "$(json "$T/out" "(j['quality']['tets'], j['quality']['points'], j['quality']['negative_tets'])")" = "($nt, $np, 0)"
done
check "the TetGen set is .node .ele .face" test -s "$T/f.node" -a -s "$T/f.ele" -a -s "$T/f.face"

# TetGen's own CLI reads what cg writes (.node/.ele: -r refines a mesh), when installed
if command -v tetgen >/dev/null 2>&1; then
  (cd "$T" && tetgen -rQ f >/dev/null 2>&1)
  check "tetgen -r reads cg's .node/.ele" test -s "$T/f.1.ele"
fi

# open: refused, nothing written; with --repair filled
Z="$DATA/scans/stanford_bunny_bun_zipper.ply"
expect_exit 3 "$BIN/cg-tetra" "$Z" -o "$T/z.vtu"
check "open: the reason is named" grep -q "not closed: 223 boundary edges" "$T/err"
check "open: one line" test "$(wc -l < "$T/err")" = 1
check "open: nothing written" test ! -e "$T/z.vtu"
check "open: no temporary file" test -z "$(ls -A "$T" | grep '^\.z')"
expect_exit 0 "$BIN/cg-tetra" "$Z" --repair --json -o "$T/z.vtu"
check "open + --repair: positive tets, the repaired surface's volume" test "$(judge "$T/out")" = True
check "open + --repair: said so" test "$(json "$T/out" "j['repaired']")" = True
# a damaged one (holes, non-manifold edges, duplicates)
expect_exit 3 "$BIN/cg-tetra" "$DATA/broken/trimesh_bunny.ply" -o "$T/t.msh"
check "damaged: nothing written" test ! -e "$T/t.msh"
expect_exit 0 "$BIN/cg-tetra" "$DATA/broken/trimesh_bunny.ply" --repair --json -o "$T/t.msh"
check "damaged + --repair: positive tets" test "$(judge "$T/out")" = True

# two balls overlapping, one file: self-intersecting, refused (by CGAL's
# exact test, or by TetGen, isolated); --repair unites them
python3 - "$DATA/csg/ballA.off" "$DATA/csg/ballB.off" > "$T/balls.off" <<'PY'
import sys
def rd(p):
    w = [l.split() for l in open(p) if l.strip() and not l.startswith('#')]
    nv, nf = int(w[1][0]), int(w[1][1])
    return w[2:2 + nv], [list(map(int, f[1:])) for f in w[2 + nv:2 + nv + nf]]
(va, fa), (vb, fb) = rd(sys.argv[1]), rd(sys.argv[2])
print('OFF'); print(len(va) + len(vb), len(fa) + len(fb), 0)
for v in va + vb: print(' '.join(v))
for f in fa: print(3, *f)
for f in fb: print(3, *(i + len(va) for i in f))
PY
expect_exit 3 "$BIN/cg-tetra" "$T/balls.off" -o "$T/balls.vtu"
check "self-intersecting: refused with one line" test "$(wc -l < "$T/err")" = 1
check "self-intersecting: nothing written" test ! -e "$T/balls.vtu"
if have_bridge cgal "$BIN/cg-check" --self-intersections "$LOW"; then
  check "self-intersecting: named" grep -q "self-intersecting" "$T/err"
  expect_exit 0 "$BIN/cg-tetra" "$T/balls.off" --repair --json -o "$T/balls.vtu"
  check "self-intersecting + --repair: positive tets" test "$(judge "$T/out")" = True
fi

# a hollow ball (the inner shell inward): TetGen fills the cavity too, the
# winding number of each region drops it, the volume is the shell's
python3 - "$DATA/csg/ballA.off" > "$T/hollow.off" <<'PY'
import sys
w = [l.split() for l in open(sys.argv[1]) if l.strip() and not l.startswith('#')]
nv, nf = int(w[1][0]), int(w[1][1])
V = [list(map(float, v)) for v in w[2:2 + nv]]; F = [list(map(int, f[1:])) for f in w[2 + nv:2 + nv + nf]]
c = [sum(v[k] for v in V) / nv for k in range(3)]
print('OFF'); print(2 * nv, 2 * nf, 0)
for v in V: print(*v)
for v in V: print(*[c[k] + 0.5 * (v[k] - c[k]) for k in range(3)])
for f in F: print(3, *f)
for f in F: print(3, *[i + nv for i in reversed(f)])
PY
for q in "" "--quality 1.414"; do
  # shellcheck disable=SC2086
  expect_exit 0 "$BIN/cg-tetra" "$T/hollow.off" $q --json -o "$T/hollow.vtu"
  check "hollow ($q): the shell's volume, positive tets" test "$(judge "$T/out")" = True
  check "hollow ($q): the cavity's tets dropped" test "$(json "$T/out" "j['cavity_tets_dropped'] > 0")" = True
done

# TetGen past its time limit is stopped: an error, nothing written
expect_exit 3 "$BIN/cg-tetra" "$E" --quality 1.01 --min-dihedral 30 --time-limit 0.3 -o "$T/slow.vtu"
check "time limit: said so" grep -q "did not finish within" "$T/err"
check "time limit: nothing written" test ! -e "$T/slow.vtu"

# the contract (cg(7)): a full disk leaves nothing, not even part of the
# TetGen set; a signal while TetGen runs ends both processes, nothing left
full=$T/full; mkdir -p "$full"
if [ "$(id -u)" = 0 ] && mount -t tmpfs -o size=64k tmpfs "$full" 2>/dev/null; then
  trap 'umount "$full" 2>/dev/null; rm -rf "$T"' EXIT
  for o in x.node x.vtu x.msh; do
    expect_exit 4 "$BIN/cg-tetra" "$E" --quality 1.414 -o "$full/$o"
    check "full disk ($o): says why" grep -q "No space left on device" "$T/err"
    check "full disk ($o): nothing left ($(ls -A "$full" | tr '\n' ' '))" test -z "$(ls -A "$full")"
  done
  umount "$full"
else
  _part_missing data "full-disk checks need root (mount -t tmpfs)"
fi
mkdir -p "$T/sig"
env --default-signal=TERM "$BIN/cg-tetra" "$E" --quality 1.02 -q -o "$T/sig/slow.vtu" >/dev/null 2>&1 &
pid=$!; sleep 1.5; kill -TERM $pid 2>/dev/null; wait $pid; rc=$?
check "SIGTERM: status 143 ($rc)" test $rc = 143
sleep 0.3
left=$(pgrep -f "$T/sig/slow.vtu" | tr '\n' ' ')
check "SIGTERM: TetGen's child is gone too ($left)" test -z "$left"
[ -n "$left" ] && kill -9 $left 2>/dev/null
check "SIGTERM: nothing left ($(ls -A "$T/sig" | tr '\n' ' '))" test -z "$(ls -A "$T/sig")"

# corrupt tet files: one line naming the file and the line
head -c 3000 "$T/f.vtu" > "$T/cut.vtu"
expect_exit 3 "$BIN/cg-info" "$T/cut.vtu"
check "truncated .vtu: one line naming the file" test "$(grep -c "cut.vtu: line" "$T/err")" = 1
sed '5s/.*/3 1 2 3 999999/' "$T/f.ele" > "$T/bad.ele"; cp "$T/f.node" "$T/bad.node"
expect_exit 3 "$BIN/cg-info" "$T/bad.ele"
check "bad .ele index: the line named" grep -q "bad.ele: line 5: tet 3 has point 999999 out of range" "$T/err"

# cg-render: a tet mesh as its boundary, and crinkle-clipped
expect_exit 0 "$BIN/cg-render" "$T/f.vtu" --size 256x256 -o "$T/whole.png"
expect_exit 0 "$BIN/cg-render" "$T/f.msh" --clip 0,0,1,0 --size 256x256 --wireframe -o "$T/clip.png"
check "clip: a PNG" test -s "$T/clip.png"
expect_exit 0 "$BIN/cg-render" "$LOW" --clip 1,0,0,0 --size 256x256 -o "$T/mclip.png"
expect_exit 2 "$BIN/cg-render" "$T/f.vtu" --clip 0,0,0,1 -o "$T/bad.png"
check "clip: another picture than the whole" test "$(cmp -s "$T/whole.png" "$T/clip.png" && echo same || echo differ)" = differ

finish
