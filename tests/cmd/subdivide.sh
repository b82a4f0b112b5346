#!/bin/bash
# cg-subdivide: face counts and topology through cg-info.
. "$(dirname "$0")/common.bash"
M=$DATA/scans/bunny_npm_lowres.obj
C=$DATA/scans/spot_control_mesh.obj
need_data scans/bunny_npm_lowres.obj scans/spot_control_mesh.obj scans/cgal_fandisk.off
"$BIN/cg-info" --json "$M" > "$T/a.json"
nf=$(json "$T/a.json" "j['faces']")
for s in loop:16 butterfly:16 midpoint:16 sqrt3:9; do
  expect_exit 0 "$BIN/cg-subdivide" --scheme ${s%:*} --levels 2 "$M" -o "$T/o.ply"
  "$BIN/cg-info" --json "$T/o.ply" > "$T/b.json"
  check "${s%:*} faces x${s#*:}" [ "$(json "$T/b.json" "j['faces']")" = $((nf * ${s#*:})) ]
  check "${s%:*} euler kept" [ "$(json "$T/b.json" "j['euler']")" = "$(json "$T/a.json" "j['euler']")" ]
done
expect_exit 0 "$BIN/cg-subdivide" --scheme catmull-clark --levels 2 "$C" -o "$T/cc.obj"
# Catmull-Clark: every n-gon gives n quads, so level 1 has one quad per
# input corner and level 2 four times that, all quads
cc_faces=$(awk '/^f / { n += NF - 1 } END { print 4 * n }' "$C")
check "catmull-clark: $cc_faces quads after 2 levels" \
  [ "$(awk '/^f / { f++; if (NF != 5) bad++ } END { print f, bad + 0 }' "$T/cc.obj")" = "$cc_faces 0" ]
# the quad cube [-1,1]^3: 1 level gives 24 quads on 26 vertices; smooth
# corners move to (5/9, 5/9, 5/9) (face point 1/3, edge midpoints 2/3:
# (F + 2R + (n-3)P)/n with n = 3); with --crease 30 every cube edge (90
# degrees) is sharp, corners (3 sharp edges) stay put, edge points are
# midpoints and face points centroids: every vertex stays on the cube
printf 'v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\nf 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n' >"$T/cube.obj"
expect_exit 0 "$BIN/cg-subdivide" --scheme catmull-clark "$T/cube.obj" -o "$T/cube1.obj"
expect_exit 0 "$BIN/cg-subdivide" --scheme catmull-clark --crease 30 "$T/cube.obj" -o "$T/cube1c.obj"
expect_exit 0 "$BIN/cg-subdivide" --scheme catmull-clark --levels 3 --crease 30 "$T/cube.obj" -o "$T/cube3c.obj"
check "catmull-clark cube: counts, smooth corners, creased corners kept" python3 - "$T" <<'PY'
import sys, itertools
def obj(p):
    v, f = [], []
    for l in open(p):
        w = l.split()
        if w and w[0] == 'v': v.append(tuple(float(x) for x in w[1:4]))
        if w and w[0] == 'f': f.append([int(x.split('/')[0]) for x in w[1:]])
    return v, f
t = sys.argv[1]
ok = True
corners = set(itertools.product((-1.0, 1.0), repeat=3))
v, f = obj(f"{t}/cube1.obj")
if (len(v), len(f), {len(x) for x in f}) != (26, 24, {4}): print("smooth:", len(v), len(f)); ok = False
moved = [p for p in v if all(abs(abs(c) - 5 / 9) < 1e-6 for c in p)]
if len(moved) != 8: print("smooth corners at 5/9:", len(moved)); ok = False
if any(max(abs(c) for c in p) > 1 - 1e-3 and p not in corners and sum(abs(c) for c in p) > 2.99 for p in v): ok = False
for name, nf in (("cube1c", 24), ("cube3c", 24 * 16)):
    v, f = obj(f"{t}/{name}.obj")
    if len(f) != nf or {len(x) for x in f} != {4}: print(name, "faces", len(f)); ok = False
    if not corners <= set(v): print(name, "creased corners moved"); ok = False
    off = [p for p in v if abs(max(abs(c) for c in p) - 1) > 1e-6]
    if off: print(name, len(off), "vertices off the cube, e.g.", off[0]); ok = False
sys.exit(0 if ok else 1)
PY
expect_exit 3 "$BIN/cg-subdivide" --scheme loop "$C" -o "$T/x.ply"
expect_exit 2 "$BIN/cg-subdivide" --scheme nope "$M" -o "$T/x.ply"
# fandisk with creases: Loop's x4 faces, and its sharp features kept better
# than without: the Hausdorff distance to the input (measured by cg-distance)
# is smaller with creases
F=$DATA/scans/cgal_fandisk.off
expect_exit 0 "$BIN/cg-subdivide" --crease 30 "$F" -o "$T/f.ply"
expect_exit 0 "$BIN/cg-subdivide" "$F" -o "$T/f0.ply"
"$BIN/cg-info" --json "$F" > "$T/a.json"; "$BIN/cg-info" --json "$T/f.ply" > "$T/b.json"
check "fandisk: faces x4" [ "$(json "$T/b.json" "j['faces']")" = $(( $(json "$T/a.json" "j['faces']") * 4 )) ]
"$BIN/cg-distance" --json --samples 20000 "$F" "$T/f.ply" > "$T/dc.json"
"$BIN/cg-distance" --json --samples 20000 "$F" "$T/f0.ply" > "$T/d0.json"
check "fandisk: creases keep the shape closer ($(json "$T/dc.json" "j['hausdorff_rel']") vs $(json "$T/d0.json" "j['hausdorff_rel']"))" \
  python3 -c "import json,sys; a, b = (json.load(open(p))['hausdorff_rel'] for p in sys.argv[1:]); sys.exit(not a < 0.7 * b)" "$T/dc.json" "$T/d0.json"
finish
