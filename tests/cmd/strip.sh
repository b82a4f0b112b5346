#!/bin/bash
# cg-strip: PLY tristrips out, read back as the same triangles by cg-info / cg-convert.
. "$(dirname "$0")/common.bash"
M=$DATA/scans/stanford_bunny_bun_zipper.ply
need_data scans/stanford_bunny_bun_zipper.ply
expect_exit 0 "$BIN/cg-strip" "$M" -o "$T/s.ply"
check "tristrips element written" grep -aq "element tristrips 1" "$T/s.ply"
"$BIN/cg-info" --json "$M" > "$T/a.json"; "$BIN/cg-info" --json "$T/s.ply" > "$T/b.json"
check "same triangle count" [ "$(json "$T/a.json" "j['triangles']")" = "$(json "$T/b.json" "j['triangles']")" ]
check "same euler" [ "$(json "$T/a.json" "j['euler']")" = "$(json "$T/b.json" "j['euler']")" ]
"$BIN/cg-strip" --json --for-size "$M" > "$T/st.json"
check "size goal under 1.25 indices per triangle" python3 -c "import json,sys; sys.exit(json.load(open('$T/st.json'))['indices_per_triangle'] > 1.25)"
expect_exit 0 "$BIN/cg-strip" --for-cache --degenerate "$M" -o "$T/c.ply"
expect_exit 0 "$BIN/cg-convert" "$T/c.ply" -o "$T/c.obj"
expect_exit 0 "$BIN/cg-strip" --index bin "$M" -o "$T/s.bin"
expect_exit 0 "$BIN/cg-strip" --from-strip "$T/s.bin" "$M" -o "$T/back.ply"
"$BIN/cg-info" --json "$T/back.ply" > "$T/c.json"
check "index buffer decodes to the same count" [ "$(json "$T/a.json" "j['triangles']")" = "$(json "$T/c.json" "j['triangles']")" ]
# decode independently: the input's triangles (an ascii PLY of what cg read)
# against the strips decoded here -- the bin index buffer (uint32 LE,
# 0xffffffff restarts; odd triangles of a strip swap their first two
# indices; degenerate joins dropped) over the input's vertices, and the
# PLY tristrips files read back by --to-triangles, by positions: the same
# oriented triangles, each as often
"$BIN/cg-convert" -f ply-ascii "$M" -o "$T/in.ply"
expect_exit 0 "$BIN/cg-strip" --to-triangles --ascii "$T/s.ply" -o "$T/s_tri.ply"
expect_exit 0 "$BIN/cg-strip" --to-triangles --ascii "$T/c.ply" -o "$T/c_tri.ply"
expect_exit 0 "$BIN/cg-strip" --for-cache --degenerate --index bin "$M" -o "$T/cd.bin"
check "strips decode to the input's triangles" python3 - "$T" <<'PY'
import sys, struct
from collections import Counter
def ply(p):  # ascii PLY with vertex x y z first, then a face list
    f = open(p); nv = nf = 0
    for l in f:
        w = l.split()
        if w[:2] == ['element', 'vertex']: nv = int(w[2])
        if w[:2] == ['element', 'face']: nf = int(w[2])
        if w == ['end_header']: break
    v = [tuple(f.readline().split()[:3]) for _ in range(nv)]
    faces = [[int(x) for x in f.readline().split()[1:]] for _ in range(nf)]
    return v, faces
def canon(t):  # rotation with the smallest first element: orientation kept
    i = t.index(min(t)); return t[i:] + t[:i]
def tris_of(v, faces):
    return Counter(canon(tuple(v[i] for i in f)) for f in faces if len(set(f)) == 3)
def strips(p):
    d = open(p, 'rb').read(); idx = struct.unpack('<%dI' % (len(d) // 4), d); out = []; cur = []
    for i in list(idx) + [0xffffffff]:
        if i == 0xffffffff:
            for k in range(len(cur) - 2):
                a, b, c = cur[k:k + 3]
                out.append([b, a, c] if k % 2 else [a, b, c])
            cur = []
        else: cur.append(i)
    return out
t = sys.argv[1]
v, faces = ply(f"{t}/in.ply")
want = tris_of(v, faces)
ok = sum(want.values()) > 60000
for name in ("s.bin", "cd.bin"):
    got = tris_of(v, strips(f"{t}/{name}"))
    if got != want: print(name, "decodes to", sum(got.values()), "triangles,", sum((want - got).values()), "missing,", sum((got - want).values()), "extra"); ok = False
for name in ("s_tri.ply", "c_tri.ply"):
    got = tris_of(*ply(f"{t}/{name}"))
    if got != want: print(name, "reads back", sum(got.values()), "triangles,", sum((want - got).values()), "missing"); ok = False
sys.exit(0 if ok else 1)
PY
expect_exit 0 "$BIN/cg-strip" --fans --index json "$M" -o "$T/f.json"
check "fan json" python3 -c "import json; j=json.load(open('$T/f.json')); assert j['primitive']=='triangle_fan'"
expect_exit 2 "$BIN/cg-strip" --fans "$M" -o "$T/x.ply"
finish
