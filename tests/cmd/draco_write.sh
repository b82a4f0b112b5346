# Draco write (issue 17): cg-convert -f drc / -o x.drc and glTF with
# KHR_draco_mesh_compression (--draco), through the Draco bridge, against
# Debian's draco_encoder / draco_decoder (package draco) at equal settings:
#   - cg's .drc reads back in cg with the same faces, positions within half
#     a grid step of the input (tests/cmd/draco_err.py), uvs too;
#   - draco_decoder decodes cg's .drc to the same faces;
#   - cg reads draco_encoder's .drc of the same input, and the two sizes are
#     printed and compared (measured: the bunny and spot are byte for byte
#     draco_encoder's; fuze is smaller, draco_encoder adds the OBJ's material
#     as an attribute; the colour sphere is smaller, cg drops an alpha that is
#     all 1): cg's is never more than 1% larger;
#   - the glb/gltf passes the Khronos validator (no error, no warning) and
#     reads back in cg;
#   - option values out of range, Draco options with a non-Draco output, and
#     --draco with a non-glTF output are usage errors (exit 2) naming the
#     option, with nothing written.
. "$(dirname "$0")/common.bash"
need_bin cg-convert cg-info
need_data scans/stanford_bunny_bun_zipper.ply formats/obj/fuze.obj formats/ply/draco_test_pos_color.ply \
  scans/spot_triangulated.obj formats/draco/bunny_gltf.drc
need_bridge Draco "$BIN/cg-info" "$DATA/formats/draco/bunny_gltf.drc"
C="$BIN/cg-convert"
PY=/usr/bin/python3 # Debian's python3-numpy
ERR="$(dirname "$0")/draco_err.py"
BUN="$DATA/scans/stanford_bunny_bun_zipper.ply"

faces() { "$BIN/cg-info" --json "$1" >"$T/fj.json" && json "$T/fj.json" 'j["faces"]'; }

# ---- usage: values out of range name the option; nothing written
for bad in "--draco-qp 31" "--draco-qp -1" "--draco-qn 1" "--draco-qt x" "--draco-qc 99" "--draco-cl 11" \
           "--draco-speed 11" "--draco-method fast"; do
  set -- $bad
  expect_exit 2 "$C" "$BUN" -o "$T/u.drc" "$@"
  check "$bad: the option named" grep -q -- "$1" "$T/err"
  check "$bad: nothing written" test ! -e "$T/u.drc"
done
expect_exit 2 "$C" "$BUN" -o "$T/u.ply" --draco-qp 12
check "a Draco option with PLY output: said" grep -q -- "--draco-qp: the output is not Draco" "$T/err"
expect_exit 2 "$C" "$BUN" -o "$T/u.obj" --draco
check "--draco with OBJ output: said" grep -q -- "--draco compresses glb/gltf" "$T/err"
check "usage: nothing written" test ! -e "$T/u.ply" -a ! -e "$T/u.obj"
expect_exit 0 "$C" "$BUN" -o "$T/eq.drc" --draco-qp=12 --draco-speed=3
check "--opt=value form" test -s "$T/eq.drc"

# ---- .drc round trips and the comparison with draco_encoder
have_tools=0
if command -v draco_encoder >/dev/null 2>&1 && command -v draco_decoder >/dev/null 2>&1; then have_tools=1
else _part_missing bridge "draco_encoder / draco_decoder missing (apt-get install draco)"; fi
have_np=0
if "$PY" -c 'import numpy' >/dev/null 2>&1; then have_np=1
else _part_missing bridge "numpy: '$PY -c \"import numpy\"' fails (apt install python3-numpy)"; fi

# input | cg-convert's Draco options | draco_encoder's (the same settings)
while IFS='|' read -r rel copt dopt; do
  [ -n "$rel" ] || continue
  src="$DATA/$rel"; n=$(basename "$rel"); tag="$n${copt:+ ($copt)}"
  qp=$(echo " $copt" | sed -n 's/.*--draco-qp \([0-9]*\).*/\1/p'); qp=${qp:-11}
  qt=$(echo " $copt" | sed -n 's/.*--draco-qt \([0-9]*\).*/\1/p'); qt=${qt:-10}
  rm -f "$T/c.drc"
  expect_exit 0 $C "$src" -o "$T/c.drc" $copt
  nf=$(faces "$src")
  check "$tag: cg reads its .drc back, $nf faces" test "$(faces "$T/c.drc")" = "$nf"
  if [ $have_np = 1 ]; then
    "$C" -q -f ply-ascii "$src" -o "$T/orig.ply" && "$C" -q -f ply-ascii "$T/c.drc" -o "$T/dec.ply"
    e=$("$PY" "$ERR" "$T/orig.ply" "$T/dec.ply" "$qp"); rc=$?
    echo "draco_write: $tag: positions: max error $(echo $e | cut -d' ' -f1), step $(echo $e | cut -d' ' -f2) ($(echo $e | cut -d' ' -f3) steps)"
    check "$tag: positions within half a step ($e)" test $rc = 0
    if grep -q '^property float s$' "$T/orig.ply"; then
      e=$("$PY" "$ERR" "$T/orig.ply" "$T/dec.ply" "$qt" s,t); rc=$?
      check "$tag: uvs within half a step ($e)" test $rc = 0
    fi
  fi
  if [ $have_tools = 1 ]; then
    draco_decoder -i "$T/c.drc" -o "$T/dd.ply" >"$T/dd.log" 2>&1
    check "$tag: draco_decoder decodes cg's .drc to $nf faces" test "$(faces "$T/dd.ply" 2>/dev/null)" = "$nf"
    draco_encoder -i "$src" -o "$T/r.drc" $dopt >"$T/de.log" 2>&1
    check "$tag: cg reads draco_encoder's .drc, $nf faces" test "$(faces "$T/r.drc")" = "$nf"
    sc=$(stat -c %s "$T/c.drc"); sr=$(stat -c %s "$T/r.drc")
    echo "draco_write: $tag: cg $sc bytes, draco_encoder $dopt $sr bytes ($(( (sc * 1000 / sr + 5) / 10 ))%)"
    check "$tag: cg's .drc ($sc) within 1% of draco_encoder's ($sr)" test $((sc * 100)) -le $((sr * 101))
  fi
done <<'EOF'
scans/stanford_bunny_bun_zipper.ply||
scans/stanford_bunny_bun_zipper.ply|--draco-qp 14 --draco-cl 10|-qp 14 -cl 10
scans/stanford_bunny_bun_zipper.ply|--draco-qp 8 --draco-cl 3|-qp 8 -cl 3
formats/obj/fuze.obj||
formats/obj/fuze.obj|--draco-qp 16 --draco-qt 12 --draco-qn 10|-qp 16 -qt 12 -qn 10
formats/ply/draco_test_pos_color.ply||
scans/spot_triangulated.obj|--draco-cl 10|-cl 10
EOF

# the bunny is byte for byte what draco_encoder makes at its defaults
if [ $have_tools = 1 ]; then
  "$C" -q "$BUN" -o "$T/c.drc"; draco_encoder -i "$BUN" -o "$T/r.drc" >/dev/null 2>&1
  check "bunny: the same bytes as draco_encoder" cmp -s "$T/c.drc" "$T/r.drc"
fi

# qp 0: positions exact; sequential keeps the same faces; stdout works
expect_exit 0 "$C" "$DATA/formats/obj/fuze.obj" -o "$T/q0.drc" --draco-qp 0 --draco-method sequential
if [ $have_np = 1 ]; then
  "$C" -q -f ply-ascii "$DATA/formats/obj/fuze.obj" -o "$T/orig.ply" && "$C" -q -f ply-ascii "$T/q0.drc" -o "$T/dec.ply"
  check "qp 0: exact positions" "$PY" "$ERR" "$T/orig.ply" "$T/dec.ply" 0
fi
"$C" -q -f drc "$DATA/formats/obj/fuze.obj" >"$T/so.drc"
check "-f drc to stdout" test "$(faces "$T/so.drc")" = 1000
# the colours come back (8-bit, exact)
"$C" -q "$DATA/formats/ply/draco_test_pos_color.ply" -o "$T/col.drc"
"$C" -q -f ply-ascii "$T/col.drc" -o "$T/col.ply"
check "colours kept" grep -q '^property uchar red$' "$T/col.ply"

# ---- glTF with KHR_draco_mesh_compression
src=${CG_SRC:-$(cd "$(dirname "$0")/../.." && pwd)}
if [ -z "${NODE_PATH:-}" ]; then
  NODE_PATH=$src/build-node/node_modules; [ -d "$NODE_PATH" ] || NODE_PATH=/tmp/cgnode/node_modules
fi
export NODE_PATH
have_val=0
if command -v node >/dev/null 2>&1 && node -e "require('gltf-validator')" >/dev/null 2>&1; then have_val=1
else _part_missing bridge "glTF validator: node or gltf-validator under NODE_PATH=$NODE_PATH missing"; fi
cat >"$T/val.js" <<'EOF'
// node val.js FILE V T: no validator error or warning, its vertex and triangle counts
const v = require('gltf-validator'), fs = require('fs');
const [f, V, T] = process.argv.slice(2);
v.validateBytes(new Uint8Array(fs.readFileSync(f)), {maxIssues: 0}).then(r => {
  const e = r.issues.messages.filter(m => m.severity <= 1).slice(0, 5).map(m => m.code + ' ' + (m.pointer || '') + ' ' + m.message);
  const bad = [];
  if (r.issues.numErrors || r.issues.numWarnings) bad.push(r.issues.numErrors + ' errors, ' + r.issues.numWarnings + ' warnings: ' + e.join('; '));
  if ((r.info.totalVertexCount || 0) != V) bad.push('totalVertexCount ' + r.info.totalVertexCount + ', cg ' + V);
  if ((r.info.totalTriangleCount || 0) != T) bad.push('totalTriangleCount ' + r.info.totalTriangleCount + ', cg ' + T);
  if (bad.length) { console.log(f + ': ' + bad.join(', ')); process.exit(1); }
}, err => { console.log(f + ': validator failed: ' + err); process.exit(1); });
EOF
for rel in scans/stanford_bunny_bun_zipper.ply formats/obj/fuze.obj formats/ply/draco_test_pos_color.ply; do
  n=$(basename "$rel"); nf=$(faces "$DATA/$rel")
  for f in glb gltf; do
    expect_exit 0 "$C" "$DATA/$rel" --draco --draco-qp 12 -o "$T/$n.$f"
    "$BIN/cg-info" --json "$T/$n.$f" >"$T/g.json"
    check "$n.$f: cg reads it back, $nf faces" test "$(json "$T/g.json" 'j["faces"]')" = "$nf"
    check "$n.$f: the same points as the .drc" test "$(json "$T/g.json" 'j["vertices"]')" = \
      "$("$C" -q "$DATA/$rel" -o "$T/same.drc" --draco-qp 12 && "$BIN/cg-info" --json "$T/same.drc" | python3 -c 'import json,sys; print(json.load(sys.stdin)["vertices"])')"
    [ $have_val = 1 ] && check "gltf-validator on $n.$f" node "$T/val.js" "$T/$n.$f" "$(json "$T/g.json" 'j["vertices"]')" "$nf"
  done
  # the extension as the spec wants it: required, accessors without bufferView
  "$C" -q -f gltf "$DATA/$rel" --draco -o - >"$T/x.gltf"
  check "$n: KHR_draco_mesh_compression required and used, accessors without bufferView" test "$(python3 -c '
import json, sys
j = json.load(open(sys.argv[1])); e = "KHR_draco_mesh_compression"
p = j["meshes"][0]["primitives"][0]; x = p["extensions"][e]
ok = e in j["extensionsUsed"] and e in j["extensionsRequired"] and all("bufferView" not in a for a in j["accessors"])
ok = ok and x["bufferView"] == 0 and set(x["attributes"]) == set(p["attributes"]) and "min" in j["accessors"][p["attributes"]["POSITION"]]
print(ok)' "$T/x.gltf")" = True
done
# uvs through glTF (flipped on write and read) are the .drc's
if [ $have_np = 1 ]; then
  "$C" -q "$DATA/formats/obj/fuze.obj" --draco -o "$T/fz.glb" && "$C" -q -f ply-ascii "$T/fz.glb" -o "$T/fzg.ply"
  "$C" -q -f ply-ascii "$DATA/formats/obj/fuze.obj" -o "$T/orig.ply"
  check "fuze.glb: uvs within half a step" "$PY" "$ERR" "$T/orig.ply" "$T/fzg.ply" 10 s,t
fi
finish
