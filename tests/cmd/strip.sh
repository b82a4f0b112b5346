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
# glTF out: TRIANGLE_STRIP (strips joined by degenerate triangles into one
# primitive; one per strip with --restart) and TRIANGLE_FAN primitives (one
# per fan), decoded here from the GLB/glTF bytes to the input's oriented
# triangles, read back by cg, and passed by the Khronos validator
expect_exit 0 "$BIN/cg-strip" "$M" -o "$T/s.glb"
expect_exit 0 "$BIN/cg-strip" --restart "$M" -o "$T/sr.glb"
expect_exit 0 "$BIN/cg-strip" --fans "$M" -o "$T/f.gltf"
expect_exit 0 "$BIN/cg-strip" --fans -f glb "$M" -o "$T/f.bin.glb"
for g in s.glb sr.glb f.gltf; do
  "$BIN/cg-info" --json "$T/$g" > "$T/$g.json"
  check "$g reads back: same triangles, same euler" [ "$(json "$T/$g.json" "(j['triangles'], j['euler'])")" = "$(json "$T/a.json" "(j['triangles'], j['euler'])")" ]
done
check "glTF strips and fans decode to the input's triangles" python3 - "$T" <<'PY'
import base64, json, struct, sys
from collections import Counter
t = sys.argv[1]
def load(p):
    d = open(p, 'rb').read()
    if d[:4] == b'glTF':
        n = struct.unpack_from('<I', d, 12)[0]
        j = json.loads(d[20:20 + n]); b = d[20 + n + 8:]
    else:
        j = json.loads(d); b = base64.b64decode(j['buffers'][0]['uri'].split(',', 1)[1])
    return j, b
def acc(j, b, i):
    a = j['accessors'][i]; v = j['bufferViews'][a['bufferView']]
    o = v.get('byteOffset', 0) + a.get('byteOffset', 0)
    fmt = {5123: 'H', 5125: 'I', 5126: 'f'}[a['componentType']]
    k = {'SCALAR': 1, 'VEC3': 3}[a['type']]
    x = struct.unpack_from('<%d%s' % (a['count'] * k, fmt), b, o)
    return [x[i:i + k] for i in range(0, len(x), k)] if k > 1 else list(x)
def canon(tr):
    i = tr.index(min(tr)); return tr[i:] + tr[:i]
def tris(p, want_mode):
    j, b = load(p); out = Counter(); modes = set(); pos = {}
    for pr in j['meshes'][0]['primitives']:
        pa = pr['attributes']['POSITION']
        if pa not in pos: pos[pa] = acc(j, b, pa)
        P = pos[pa]; I = acc(j, b, pr['indices']); m = pr['mode']; modes.add(m)
        for k in range(len(I) - 2):
            if m == 5: a, c, d = (I[k + 1], I[k], I[k + 2]) if k % 2 else (I[k], I[k + 1], I[k + 2])
            else: a, c, d = I[0], I[k + 1], I[k + 2]
            if len({a, c, d}) == 3: out[canon((P[a], P[c], P[d]))] += 1
    return out, modes, len(j['meshes'][0]['primitives'])
def ply_tris(p):
    L = open(p).read().split('\n'); h = L.index('end_header')
    nv = int([l for l in L if l.startswith('element vertex')][0].split()[2])
    V = [tuple(struct.unpack('<f', struct.pack('<f', float(x)))[0] for x in l.split()[:3]) for l in L[h + 1:h + 1 + nv]]
    F = [list(map(int, l.split()[1:])) for l in L[h + 1 + nv:] if l.strip()]
    return Counter(canon((V[f[0]], V[f[1]], V[f[2]])) for f in F if len(set(f)) == 3)
want = ply_tris(f"{t}/in.ply")
ok = True
for name, mode, many in (("s.glb", 5, False), ("sr.glb", 5, True), ("f.gltf", 6, True), ("f.bin.glb", 6, True)):
    got, modes, nprim = tris(f"{t}/{name}", mode)
    if got != want or modes != {mode} or (nprim > 1) != many:
        print(name, "modes", modes, nprim, "primitives,", sum((want - got).values()), "missing,", sum((got - want).values()), "extra"); ok = False
sys.exit(0 if ok else 1)
PY
if [ -z "${NODE_PATH:-}" ]; then
  NODE_PATH=$(cd "$(dirname "$0")/../.." && pwd)/build-node/node_modules; [ -d "$NODE_PATH" ] || NODE_PATH=/tmp/cgnode/node_modules
fi
export NODE_PATH
if command -v node >/dev/null 2>&1 && node -e "require('gltf-validator')" >/dev/null 2>&1; then
  for g in s.glb sr.glb f.gltf; do
    check "gltf-validator: $g has no error" node -e '
const v = require("gltf-validator"), fs = require("fs");
v.validateBytes(new Uint8Array(fs.readFileSync(process.argv[1])), {maxIssues: 0}).then(r => {
  if (r.issues.numErrors) { console.log(r.issues.messages.filter(m => m.severity === 0).slice(0, 3).map(m => m.code + " " + m.message).join("; ")); process.exit(1); }
}, e => { console.log(String(e)); process.exit(1); });' "$T/$g"
  done
else
  _part_missing bridge "glTF validator: node or gltf-validator under NODE_PATH=$NODE_PATH missing"
fi
finish

