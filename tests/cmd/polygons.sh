#!/bin/bash
# Big and non-convex polygons (one OBJ face each): cg-repair and cg-render
# triangulate them once, properly (cg_triangulate), and finish quickly.
# A lone flat polygon is an open disc: the repair gives its n-2 triangles
# (a few fewer where the degenerate step collapses the strip's tiny end
# caps), the polygon's area, no self-intersection, and does not fill its
# outline (that would lay a second sheet on it).  Timings are printed, not
# asserted; `timeout 60` only catches a blow-up.
. "$(dirname "$0")/common.bash"
need_bin cg-repair cg-render cg-check

# gen KIND N FILE: a polygon as one OBJ face; prints its area (shoelace over
# the float32 coordinates the reader will see)
gen() {
  python3 - "$1" "$2" "$3" <<'PY'
import math, struct, sys
kind, n, path = sys.argv[1], int(sys.argv[2]), sys.argv[3]
f32 = lambda x: struct.unpack('f', struct.pack('f', x))[0]
pts = []
if kind == 'gon':
    pts = [(math.cos(2 * math.pi * i / n), math.sin(2 * math.pi * i / n), 0.0) for i in range(n)]
elif kind == 'star':
    pts = [((1.0 if i % 2 == 0 else 0.4) * math.cos(2 * math.pi * i / n),
            (1.0 if i % 2 == 0 else 0.4) * math.sin(2 * math.pi * i / n), 0.0) for i in range(n)]
elif kind == 'comb':  # n/4 teeth of height 30 on a bar
    t = n // 4
    pts = [(0.0, -1.0, 0.0), (2.0 * t, -1.0, 0.0)]
    for i in reversed(range(t)):
        x0 = 2.0 * i
        pts += [(x0 + 2, 0.0, 0.0), (x0 + 1, 30.0, 0.0), (x0 + 0.5, 30.0, 0.0), (x0 + 0.5, 0.0, 0.0)]
elif kind == 'tilted':  # the star in a tilted plane
    a, b = 0.5, 0.3
    for i in range(n):
        r = 1.0 if i % 2 == 0 else 0.4
        x, y = r * math.cos(2 * math.pi * i / n), r * math.sin(2 * math.pi * i / n)
        pts.append((x * math.cos(b), y * math.cos(a), y * math.sin(a) + x * math.sin(b)))
with open(path, 'w') as f:
    for p in pts:
        f.write('v %r %r %r\n' % p)
    f.write('f ' + ' '.join(str(i + 1) for i in range(len(pts))) + '\n')
P = [tuple(f32(c) for c in p) for p in pts]
nx = ny = nz = 0.0
for i in range(len(P)):
    p, q = P[i], P[(i + 1) % len(P)]
    nx += (p[1] - q[1]) * (p[2] + q[2]); ny += (p[2] - q[2]) * (p[0] + q[0]); nz += (p[0] - q[0]) * (p[1] + q[1])
print(len(P), 0.5 * math.sqrt(nx * nx + ny * ny + nz * nz))
PY
}

si_built() { "$BIN/cg-check" --json --self-intersections "$T/p.ply" 2>/dev/null | grep -q self_intersections; }
have_si=
for spec in gon:1000 gon:16000 star:1000 comb:1000 tilted:1000 star:16000; do
  kind=${spec%%:*}; n=${spec#*:}
  read -r nv area < <(gen "$kind" "$n" "$T/p.obj")
  name="$kind $nv"
  t0=$(date +%s.%N)
  timeout 60 "$BIN/cg-repair" --json "$T/p.obj" -o "$T/p.ply" >"$T/j.json" 2>"$T/err"; rc=$?
  t1=$(date +%s.%N)
  echo "$name: cg-repair $(python3 -c "print('%.2f' % ($t1 - $t0))") s (exit $rc)"
  check "$name: repair exits 0 or 1, not $rc ($(head -c 200 "$T/err"))" [ "$rc" = 0 -o "$rc" = 1 ]
  [ -s "$T/j.json" ] || { bad "$name: no JSON"; continue; }
  # faces: n-2, a few less at most (16000-gons: the strip's end caps)
  check "$name: a triangulated disc ($(json "$T/j.json" "j['after']['faces'], j['after']['vertices'], j['after']['boundary_loops']"))" \
    [ "$(json "$T/j.json" "[a['faces'] >= $nv - 2 - 32 and a['boundary_loops'] == 1 and not a['closed'] for a in [j['after']]][0]")" = True ]
  if [ "$nv" -le 1002 ]; then # exactly: every corner kept, no inner vertex
    check "$name: n-2 faces over the n corners" [ "$(json "$T/j.json" "j['after']['faces'], j['after']['vertices']")" = "$((nv - 2)) $nv" ]
  fi
  check "$name: area $area kept ($(json "$T/j.json" "j['after']['area']"))" \
    [ "$(json "$T/j.json" "abs(j['after']['area'] - $area) <= 1e-5 * $area")" = True ]
  check "$name: no defect but the open border" \
    [ "$(json "$T/j.json" "(j['after']['degenerate_faces'], j['after']['nonmanifold_edges'], j['after']['components'])")" = "(0, 0, 1)" ]
  check "$name: the outline is not filled" [ "$(json "$T/j.json" "j['holes_filled']")" = 0 ]
  if [ -z "$have_si" ]; then
    if have_bridge CGAL si_built; then have_si=yes; else have_si=no; fi
  fi
  if [ "$have_si" = yes ]; then
    timeout 60 "$BIN/cg-check" --json --self-intersections "$T/p.ply" >"$T/c.json" 2>/dev/null
    check "$name: no self-intersection" [ "$(json "$T/c.json" "j['self_intersections']")" = 0 ]
  fi
  # the render of the polygon and of the repaired triangles: the same disc
  t0=$(date +%s.%N)
  timeout 60 "$BIN/cg-render" --size 256x256 "$T/p.obj" -o "$T/p.png" 2>"$T/err"; rc=$?
  t1=$(date +%s.%N)
  echo "$name: cg-render $(python3 -c "print('%.2f' % ($t1 - $t0))") s (exit $rc)"
  check "$name: render exits 0 ($(head -c 200 "$T/err"))" [ "$rc" = 0 ]
  timeout 60 "$BIN/cg-render" --size 256x256 "$T/p.ply" -o "$T/q.png" 2>/dev/null
  check "$name: the polygon renders as its triangles do" python3 -c "
import cgpng, sys
a, b = cgpng.read('$T/p.png'), cgpng.read('$T/q.png')
ma, mb = cgpng.mask(a), cgpng.mask(b)
cov = sum(ma) / len(ma)
ok = (a.w, a.h) == (256, 256) and cov > 0.05 and cgpng.iou(ma, mb) > 0.98
if not ok: print('size', a.w, a.h, 'coverage', cov, 'iou', cgpng.iou(ma, mb))
sys.exit(0 if ok else 1)"
done

# a polygon mesh through the other triangle consumers: cg-strip and
# cg-simplify take the same triangles (n-2 of them)
gen star 1000 "$T/s.obj" >/dev/null
if [ -x "$BIN/cg-strip" ]; then
  timeout 60 "$BIN/cg-strip" --json "$T/s.obj" -o "$T/s.json" >"$T/j.json" 2>"$T/err"
  check "cg-strip: 998 triangles ($(head -c 200 "$T/err"))" [ "$(json "$T/j.json" "j['triangles']")" = 998 ]
fi
finish
