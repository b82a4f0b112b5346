# cg-scene and cg-convert's glTF scene path: corpus glTF files with node
# hierarchies and instancing listed (counts, names, boxes), flattened
# (= the flattening reader's result: counts, volume, bbox), converted glTF to
# glTF keeping nodes (names and counts from the written JSON), scenes built
# of instances (the mesh stored once), subtrees extracted; every written
# glTF through the Khronos validator (zero errors); cycles and bad values
# refused with the exit codes of cg(7).
. "$(dirname "$0")/common.bash"
need_bin cg-scene cg-convert cg-info
TRUCK=formats/gltf/CesiumMilkTruck/CesiumMilkTruck.gltf
need_data "$TRUCK" formats/gltf/trimesh_nested.glb formats/gltf/2CylinderEngine.glb \
  formats/gltf/CubeScaledInstances/cube_att.gltf
TREES="$TRUCK formats/gltf/trimesh_nested.glb formats/gltf/2CylinderEngine.glb"
for f in more/formats/gltf/TestScene/TestScene.gltf more/formats/gltf/trimesh_simple_pole.glb \
         more/formats/gltf/trimesh_pins.glb; do [ -e "$DATA/$f" ] && TREES="$TREES $f"; done
ALL="$TREES formats/gltf/CubeScaledInstances/cube_att.gltf"
[ -e "$DATA/more/formats/gltf/SpheresScaledInstances/spheres_scaled_instances.gltf" ] &&
  ALL="$ALL more/formats/gltf/SpheresScaledInstances/spheres_scaled_instances.gltf"

# the glTF JSON of a .gltf or .glb, as python: nodes, meshes
cat >"$T/gj.py" <<'PY'
import json, struct, sys
def load(p):
    b = open(p, 'rb').read()
    if b[:4] == b'glTF':
        n = struct.unpack_from('<I', b, 12)[0]
        return json.loads(b[20:20 + n])
    return json.loads(b)
PY
gj() { # gj FILE EXPR over the glTF JSON 'g'
  python3 -c "import sys; sys.path.insert(0, sys.argv[1]); import gj; g = gj.load(sys.argv[2]); print($2)" "$T" "$1"
}

expect_exit 0 "$BIN/cg-scene" --help
expect_exit 2 "$BIN/cg-scene"
expect_exit 2 "$BIN/cg-scene" frobnicate "$DATA/$TRUCK"
expect_exit 2 "$BIN/cg-scene" instance "$DATA/$TRUCK" -o "$T/x.glb"
check "no instance: said" grep -q -- "--at" "$T/err"
expect_exit 2 "$BIN/cg-scene" instance "$DATA/$TRUCK" --at 1,2 -o "$T/x.glb"
expect_exit 2 "$BIN/cg-scene" instance "$DATA/$TRUCK" --at 0,0,0 --scale 0 -o "$T/x.glb"
expect_exit 2 "$BIN/cg-scene" instance "$DATA/$TRUCK" --rotate 90,0,0,1 --at 0,0,0 -o "$T/x.glb"
expect_exit 2 "$BIN/cg-scene" list --at 0,0,0 "$DATA/$TRUCK"
check "usage errors: nothing written" test ! -e "$T/x.glb"

# list: the truck's 5 nodes, 2 meshes, the wheels mesh placed twice
expect_exit 0 "$BIN/cg-scene" list "$DATA/$TRUCK"
check "list: counts" grep -q "5 nodes, 2 meshes, 3 instances, 3624 faces" "$T/out"
check "list: one line per visit" test "$(wc -l < "$T/out")" = 6
expect_exit 0 "$BIN/cg-scene" list --json "$DATA/$TRUCK"
cp "$T/out" "$T/truck.json"
check "list --json: counts" test "$(json "$T/truck.json" "j['nodes'] == 5 and j['meshes'] == 2 and j['instances'] == 3 and len(j['tree']) == 5")" = True
check "list --json: the wheels mesh has two instances" test "$(json "$T/truck.json" "[m['instances'] for m in j['mesh_list']]")" = "[1, 2]"
"$BIN/cg-info" --json "$DATA/$TRUCK" > "$T/truck.info"
check "list --json: the scene box is the flattened mesh's (exact)" test "$("$BIN/cg-scene" list --json --exact "$DATA/$TRUCK" | python3 -c "
import json, sys; j = json.load(sys.stdin); i = json.load(open(sys.argv[1]))
print(all(abs(a - b) < 1e-5 for a, b in zip(j['bbox']['min'] + j['bbox']['max'], i['bbox']['min'] + i['bbox']['max'])))" "$T/truck.info")" = True
check "list --json: subtree boxes hold their children's" test "$(json "$T/truck.json" "all(c['bbox'] is None or (j['tree'][c['parent']]['subtree_bbox']['min'][k] <= c['bbox']['min'][k] + 1e-9 and j['tree'][c['parent']]['subtree_bbox']['max'][k] >= c['bbox']['max'][k] - 1e-9) for c in j['tree'] if c['parent'] is not None for k in range(3))")" = True
# nested: names and depth
expect_exit 0 "$BIN/cg-scene" list --json "$DATA/formats/gltf/trimesh_nested.glb"
check "list: nested names" test "$(json "$T/out" "[c['name'] for c in j['tree']]")" != "[None, None, None]"
check "list: nested depth" test "$(json "$T/out" "max(c['depth'] for c in j['tree'])")" -ge 1
# a DAG: one node under four parents is four visits
expect_exit 0 "$BIN/cg-scene" list --json "$DATA/formats/gltf/CubeScaledInstances/cube_att.gltf"
check "list: DAG visits" test "$(json "$T/out" "(j['nodes'], j['visits'], j['instances'])")" = "(6, 9, 4)"
# stdin
"$BIN/cg-scene" list --json - < "$DATA/formats/gltf/2CylinderEngine.glb" > "$T/eng.json" 2>"$T/err"
check "list from stdin: 82 nodes, 67 instances" test "$(json "$T/eng.json" "(j['nodes'], j['instances'])")" = "(82, 67)"

# flatten = the flattening reader; glTF to glTF keeps nodes; the validator
if command -v node >/dev/null 2>&1; then
  [ -n "${NODE_PATH:-}" ] || { NODE_PATH=${CG_SRC:-$(dirname "$0")/../..}/build-node/node_modules; [ -d "$NODE_PATH" ] || NODE_PATH=/tmp/cgnode/node_modules; }
  export NODE_PATH
fi
have_val=0
if command -v node >/dev/null 2>&1 && node -e "require('gltf-validator')" >/dev/null 2>&1; then have_val=1
else _part_missing bridge "glTF validator: node or gltf-validator under NODE_PATH=${NODE_PATH:-} missing"; fi
cat >"$T/val.js" <<'JS'
const v = require('gltf-validator'), fs = require('fs');
const f = process.argv[2];
v.validateBytes(new Uint8Array(fs.readFileSync(f)), {maxIssues: 0}).then(r => {
  if (r.issues.numErrors) {
    const e = r.issues.messages.filter(m => m.severity === 0).slice(0, 5).map(m => m.code + ' ' + (m.pointer || ''));
    console.log(f + ': ' + r.issues.numErrors + ' errors: ' + e.join('; ')); process.exit(1);
  }
}, err => { console.log(f + ': validator failed: ' + err); process.exit(1); });
JS
validate() { [ $have_val = 0 ] || check "gltf-validator: zero errors on $2" node "$T/val.js" "$1"; }
cmp_info() { # cmp_info A.json B.json: same vertices, faces, volume and bbox
  python3 - "$1" "$2" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
ok = a['vertices'] == b['vertices'] and a['faces'] == b['faces']
ok = ok and abs(a['volume'] - b['volume']) <= 1e-6 * max(1, abs(b['volume']))
ok = ok and all(abs(x - y) <= 1e-6 * max(1, abs(y)) for x, y in zip(a['bbox']['min'] + a['bbox']['max'], b['bbox']['min'] + b['bbox']['max']))
sys.exit(0 if ok else 1)
PY
}
for rel in $ALL; do
  f="$DATA/$rel"; n=$(basename "$rel")
  "$BIN/cg-convert" -q "$f" -o "$T/$n.flat.ply"   # the flattening reader's result
  "$BIN/cg-info" --json "$T/$n.flat.ply" > "$T/$n.flat.json"
  expect_exit 0 "$BIN/cg-scene" flatten -q "$f" -o "$T/$n.sc.ply"
  "$BIN/cg-info" --json "$T/$n.sc.ply" > "$T/$n.sc.json"
  check "flatten = cg-convert's flattened $n (counts, volume, bbox)" cmp_info "$T/$n.sc.json" "$T/$n.flat.json"
  for ext in glb gltf; do
    expect_exit 0 "$BIN/cg-convert" "$f" -o "$T/$n.$ext"
    "$BIN/cg-info" --json "$T/$n.$ext" > "$T/$n.$ext.json"
    check "glTF to $ext: the same flattened scene ($n)" cmp_info "$T/$n.$ext.json" "$T/$n.flat.json"
    validate "$T/$n.$ext" "$n.$ext"
  done
done
for rel in $TREES; do # trees: the written nodes are the input's, names and all
  f="$DATA/$rel"; n=$(basename "$rel")
  check "glTF to glTF keeps the nodes of $n" test "$(gj "$f" "[(x.get('name'), len(x.get('children', [])), 'mesh' in x) for x in g.get('nodes', [])]")" = \
    "$(gj "$T/$n.glb" "[(x.get('name'), len(x.get('children', [])), 'mesh' in x) for x in g.get('nodes', [])]")"
  check "glTF to glTF keeps the mesh count of $n" test "$(gj "$f" "len(g['meshes'])")" = "$(gj "$T/$n.gltf" "len(g['meshes'])")"
done
check "2CylinderEngine: 82 nodes written" test "$(gj "$T/2CylinderEngine.glb.glb" "len(g['nodes'])")" = 82
check "the DAG written as trees (node 5 copied per parent)" test "$(gj "$T/cube_att.gltf.glb" "len(g['nodes']), len(g['meshes'])")" = "9 1"
# a non-glTF output flattens
expect_exit 0 "$BIN/cg-convert" "$DATA/$TRUCK" -o "$T/truck.obj"
check "glTF to OBJ flattens: groups by node (else mesh) name" test "$(grep -c '^g ' "$T/truck.obj")" = 2

# extract: the wheels' node #4 alone (768 faces) in world space; by name
expect_exit 0 "$BIN/cg-scene" extract '#4' "$DATA/$TRUCK" -o "$T/wheel.ply" --json
check "extract: 768 faces" test "$(json "$T/out" "j['faces']")" = 768
"$BIN/cg-info" --json "$T/wheel.ply" > "$T/wheel.json"
"$BIN/cg-scene" list --json --exact "$DATA/$TRUCK" > "$T/truck.exact.json"
check "extract: in world space (the box list --exact gives)" test "$(json "$T/truck.exact.json" "[round(x, 4) for x in [t for t in j['tree'] if t['node'] == 4][0]['bbox']['max']]")" = "$(json "$T/wheel.json" "[round(x, 4) for x in j['bbox']['max']]")"
expect_exit 0 "$BIN/cg-scene" extract '#3' --local "$DATA/$TRUCK" -o "$T/wl.ply"
"$BIN/cg-info" --json "$T/wl.ply" > "$T/wl.json"
check "extract --local: not placed by the node's own transform" test "$(json "$T/wl.json" "j['bbox']['max'] != $(json "$T/wheel.json" "j['bbox']['max']")")" = True
expect_exit 3 "$BIN/cg-scene" extract nosuchnode "$DATA/$TRUCK" -o "$T/none.ply"
check "extract: a missing node named" grep -q "nosuchnode" "$T/err"
check "extract: nothing written" test ! -e "$T/none.ply"

# instance: one mesh, five placements, stored once
expect_exit 0 "$BIN/cg-scene" instance "$DATA/formats/gltf/trimesh_nested.glb" --at 0,0,0 --at 3,0,0 \
  --rotate 90,0,0,1 --scale 2 --name big --array 3,0,5,0 -o "$T/inst.glb" --json
check "instance: counts" test "$(json "$T/out" "(j['instances'], j['nodes'], j['meshes'])")" = "(5, 5, 1)"
check "instance: the mesh written once" test "$(gj "$T/inst.glb" "len(g['meshes']), len(g['nodes']), sorted(set(x['mesh'] for x in g['nodes']))")" = "1 5 [0]"
check "instance: TRS kept" test "$(gj "$T/inst.glb" "[x for x in g['nodes'] if x.get('name') == 'big'][0]['scale']")" = "[2, 2, 2]"
validate "$T/inst.glb" "instance scene"
expect_exit 0 "$BIN/cg-info" --json "$T/inst.glb"
check "instance: 5 x 36 faces" test "$(json "$T/out" "j['faces']")" = 180
expect_exit 0 "$BIN/cg-scene" instance "$DATA/csg/ballA.off" --into "$DATA/$TRUCK" --at 0,5,0 --name ball -o "$T/into.gltf"
check "--into: the truck's nodes and the ball" test "$(gj "$T/into.gltf" "len(g['nodes']), len(g['meshes']), len(g['scenes'][0]['nodes'])")" = "6 3 2"
validate "$T/into.gltf" "--into scene"

# cg-render of scenes: instances drawn from the shared meshes look as the
# flattened mesh does; a camera that sees part of the engine culls instances
if [ -x "$BIN/cg-render" ]; then
  imgdiff() { # imgdiff A.png B.png: mean |difference| per channel < 0.25 and under 0.5% of values off by more than 8
    PYTHONPATH="$(dirname "$0")" python3 - "$1" "$2" <<'PY'
import sys, cgpng
a, b = cgpng.read(sys.argv[1]), cgpng.read(sys.argv[2])
if (a.w, a.h, a.ch) != (b.w, b.h, b.ch): sys.exit(1)
d = [abs(x - y) for x, y in zip(a.px, b.px)]
mean, far = sum(d) / len(d), sum(1 for x in d if x > 8) / len(d)
print(f"mean {mean:.4f} far {far:.5f}", file=sys.stderr)
sys.exit(0 if mean < 0.25 and far < 0.005 else 1)
PY
  }
  for rel in "$TRUCK" formats/gltf/2CylinderEngine.glb; do
    n=$(basename "$rel")
    expect_exit 0 "$BIN/cg-render" --json --size 512x512 "$DATA/$rel" -o "$T/$n.scene.png"
    check "render $n: the scene path, every instance drawn" test "$(json "$T/out" "j['scene'] and j['drawn'] == j['instances'] and j['culled'] == 0")" = True
    expect_exit 0 "$BIN/cg-render" --size 512x512 "$T/$n.sc.ply" -o "$T/$n.flat.png"
    check "render $n: the scene's image is the flattened mesh's" imgdiff "$T/$n.scene.png" "$T/$n.flat.png"
  done
  expect_exit 0 "$BIN/cg-render" --json --size 512x512 --zoom 4 --azimuth 0 --elevation 0 \
    "$DATA/formats/gltf/2CylinderEngine.glb" -o "$T/zoom.png"
  check "render: a close view culls instances (BVH over node boxes)" test "$(json "$T/out" "j['culled'] > 0 and j['drawn'] + j['culled'] + j['offscreen'] == j['instances'] == 67 and j['bvh_visited'] < j['bvh_nodes']")" = True
  expect_exit 0 "$BIN/cg-render" --size 512x512 --zoom 4 --azimuth 0 --elevation 0 "$T/2CylinderEngine.glb.sc.ply" -o "$T/zoomf.png"
  check "render: the culled view is the flattened mesh's" imgdiff "$T/zoom.png" "$T/zoomf.png"
  # instances of one mesh: drawn once each
  expect_exit 0 "$BIN/cg-render" --json --size 256x256 "$T/inst.glb" -o "$T/inst.png"
  check "render: 5 instances of one mesh drawn" test "$(json "$T/out" "(j['meshes'], j['drawn'])")" = "(1, 5)"
fi

# bad input: a cycle, named; exit 3, nothing written
printf '%s' '{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"name":"a","children":[1]},{"name":"b","children":[0]}]}' > "$T/cycle.gltf"
expect_exit 3 "$BIN/cg-scene" list "$T/cycle.gltf"
check "cycle: the node named" grep -q "cycle.gltf: nodes\[[01]\] '[ab]'.*cycle" "$T/err"
expect_exit 3 "$BIN/cg-convert" "$T/cycle.gltf" -o "$T/cyc.glb"
check "cycle: nothing written" test ! -e "$T/cyc.glb"
printf '%s' '{"asset":{"version":"2.0"},"nodes":[{"children":[7]}]}' > "$T/oob.gltf"
expect_exit 3 "$BIN/cg-scene" flatten "$T/oob.gltf" -o "$T/oob.ply"
check "bad child index: the JSON path" grep -q "nodes\[0\].children\[0\]" "$T/err"
# the contract: -o naming the input
cp "$DATA/formats/gltf/trimesh_nested.glb" "$T/n.glb"
expect_exit 4 "$BIN/cg-convert" "$T/n.glb" -o "$T/n.glb"
check "the input is untouched" cmp -s "$DATA/formats/gltf/trimesh_nested.glb" "$T/n.glb"
finish
