# What cg writes, other tools read (issue 12): real corpus meshes converted
# with cg-convert to OFF, PLY, OBJ, STL, GLB and glTF, then read by
# independent readers, their counts compared exactly with cg-info --json:
#   - Open3D (python3-open3d): vertex and triangle counts, normals/colours;
#   - meshio (python3-meshio): point and cell counts, PLY attribute names;
#   - the Khronos glTF validator (npm gltf-validator): zero errors, and its
#     totalVertexCount / totalTriangleCount.
# Where a reader cannot read a valid file, the check is left out and the
# reason is written here: meshio's OFF reader takes triangles only and its
# OBJ reader wants as many vt/vn as v (no seams); Open3D's OBJ reader
# (assimp, no triangulation) skips polygons; its OFF/PLY polygon
# triangulation fails on non-planar polygons (cgal_mpi); its STL and glTF
# readers (assimp) merge some vertices, so only their triangles are exact
# there (the validator gives the glTF vertex count).
# Readers: PYTHON (default /usr/bin/python3, where Debian's python3-open3d
# and python3-meshio live), NODE_PATH for gltf-validator (default
# /tmp/cgnode/node_modules).  A missing reader skips its part, saying why;
# with none, the test is skipped (exit 77).
. "$(dirname "$0")/common.bash"
need_data
need_bin cg-convert cg-info
PY=${PYTHON:-/usr/bin/python3}
# scripts/deps.sh installs the validator into build-node/
src=${CG_SRC:-$(cd "$(dirname "$0")/../.." && pwd)}
if [ -z "${NODE_PATH:-}" ]; then
  NODE_PATH=$src/build-node/node_modules; [ -d "$NODE_PATH" ] || NODE_PATH=/tmp/cgnode/node_modules
fi
export NODE_PATH

# a missing reader skips its part, and fails under CI (CG_REQUIRE_BRIDGES=1:
# scripts/deps.sh installs all three)
have_o3d=0; have_meshio=0; have_val=0
if "$PY" -c 'import open3d' >/dev/null 2>&1; then have_o3d=1
else _part_missing bridge "Open3D: '$PY -c \"import open3d\"' fails (apt install python3-open3d)"; fi
if "$PY" -c 'import meshio' >/dev/null 2>&1; then have_meshio=1
else _part_missing bridge "meshio: '$PY -c \"import meshio\"' fails (apt install python3-meshio)"; fi
if command -v node >/dev/null 2>&1 && node -e "require('gltf-validator')" >/dev/null 2>&1; then have_val=1
else _part_missing bridge "glTF validator: node or gltf-validator under NODE_PATH=$NODE_PATH missing (npm install --prefix DIR gltf-validator)"; fi
[ $((have_o3d + have_meshio + have_val)) = 0 ] && skip "no independent reader (Open3D, meshio, gltf-validator) is installed"

# The checker: one python process per source mesh (importing Open3D is slow).
cat >"$T/check.py" <<'EOF'
import json, os, subprocess, sys
have_o3d, have_meshio = sys.argv[1] == "1", sys.argv[2] == "1"
nonplanar = sys.argv[3] == "1"
files = sys.argv[4:]
if have_o3d:
    import open3d as o3d
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
if have_meshio:
    import meshio
fails = passes = 0
def check(what, cond):
    global fails, passes
    if cond: passes += 1
    else: fails += 1; print("FAIL: " + what)
for f in files:
    cg, ext = json.load(open(f + ".json")), f.rsplit(".", 1)[1]
    V, F, T = cg["vertices"], cg["faces"], cg["triangles"]
    tri = F == T and ext != "stl"  # a triangle mesh (STL: always)
    head = open(f, "rb").read(4096).split(b"end_header")[0] if ext == "ply" else b""
    nrm, uv, col = b" nx\n" in head, b" s\n" in head, b" red\n" in head
    objattr = ext == "obj" and any(l.startswith((b"vt ", b"vn ")) for l in open(f, "rb"))
    if have_o3d:
        m = o3d.io.read_triangle_mesh(f)
        nv, nt = len(m.vertices), len(m.triangles)
        if ext in ("off", "ply") and not nonplanar:
            check(f"open3d {f}: {nv} vertices {nt} triangles, cg {V} {T}", (nv, nt) == (V, T))
            if ext == "ply":
                check(f"open3d {f}: normals {m.has_vertex_normals()}, header {nrm}", m.has_vertex_normals() == nrm)
                check(f"open3d {f}: colours {m.has_vertex_colors()}, header {col}", m.has_vertex_colors() == col)
        elif ext == "obj" and F == T:
            check(f"open3d {f}: {nv} vertices {nt} triangles, cg {V} {T}", (nv, nt) == (V, T))
        elif ext in ("stl", "glb", "gltf"):
            check(f"open3d {f}: {nt} triangles, cg {T}", nt == T)
            check(f"open3d {f}: {nv} vertices, cg {V}", 0 < nv <= (3 * T if ext == "stl" else V))
    if have_meshio and ext in ("off", "ply", "obj", "stl"):
        if (ext == "off" and not tri) or objattr:
            continue  # meshio cannot read these (see the top of interop.sh)
        x = meshio.read(f)
        ncells = sum(len(c.data) for c in x.cells)
        check(f"meshio {f}: {len(x.points)} points {ncells} cells, cg {V} {T if ext == 'stl' else F}",
              (len(x.points), ncells) == (V, T if ext == "stl" else F))
        if ext == "ply":
            keys = set(x.point_data)
            check(f"meshio {f}: normals {sorted(keys)}", ({"nx", "ny", "nz"} <= keys) == nrm)
            check(f"meshio {f}: uvs (s, t) {sorted(keys)}", ({"s", "t"} <= keys) == uv)
            check(f"meshio {f}: colours {sorted(keys)}", ({"red", "green", "blue"} <= keys) == col)
print(f"{passes} {fails}")
EOF
cat >"$T/val.js" <<'EOF'
// node val.js FILE V T: zero validator errors, and its vertex and triangle counts
const v = require('gltf-validator'), fs = require('fs');
const [f, V, T] = process.argv.slice(2);
v.validateBytes(new Uint8Array(fs.readFileSync(f)), {maxIssues: 0}).then(r => {
  const e = r.issues.messages.filter(m => m.severity === 0).slice(0, 5).map(m => m.code + ' ' + (m.pointer || '') + ' ' + m.message);
  const bad = [];
  if (r.issues.numErrors) bad.push(r.issues.numErrors + ' errors: ' + e.join('; '));
  const nv = r.info.totalVertexCount || 0, nt = r.info.totalTriangleCount || 0;
  if (nv != V) bad.push('totalVertexCount ' + nv + ', cg ' + V);
  if (nt != T) bad.push('totalTriangleCount ' + nt + ', cg ' + T);
  if (bad.length) { console.log(f + ': ' + bad.join(', ')); process.exit(1); }
}, err => { console.log(f + ': validator failed: ' + err); process.exit(1); });
EOF

counts() { # counts FILE -> "V F T" from cg-info --json (also left in FILE.json)
  "$BIN/cg-info" --json "$1" >"$1.json" && json "$1.json" '"%d %d %d" % (j["vertices"], j["faces"], j["triangles"])'
}

# source mesh | what it exercises | formats
meshes=(
  "formats/obj/fuze.obj|normals, uvs, mtllib|off ply obj stl glb gltf"
  "formats/ply/draco_test_pos_color.ply|vertex colours|off ply obj stl glb gltf"
  "scans/spot_quadrangulated.obj|quads, uv seams|off ply obj stl glb gltf"
  "formats/obj/rabbit.obj|tri/quad/16-gons, normals|off ply obj stl glb gltf"
  "formats/off/cgal_mpi.off|non-planar 3..10-gons|off ply obj stl glb gltf"
  "scans/horse.ply|normals, 48k vertices|off ply obj stl glb gltf"
  "large/stanford_dragon_vrip.ply|437k vertices: uint32 indices|ply glb gltf")
for entry in "${meshes[@]}"; do
  src=${entry%%|*}; rest=${entry#*|}; fmts=${rest#*|}
  [ -f "$DATA/$src" ] || { echo "SKIP (part): $DATA/$src absent" >&2; skipped=$((skipped+1)); continue; }
  name=$(basename "${src%.*}"); outs=()
  for f in $fmts; do
    out="$T/$name.$f"
    if ! "$BIN/cg-convert" "$DATA/$src" -o "$out" 2>"$T/err"; then bad "cg-convert $src -> $f: $(head -c 300 "$T/err")"; continue; fi
    c=$(counts "$out") || { bad "cg-info cannot read its own $out"; continue; }
    ok; outs+=("$out")
    if [ $have_val = 1 ] && { [ "$f" = glb ] || [ "$f" = gltf ]; }; then
      read -r cv _ ct <<<"$c"
      check "gltf-validator on $name.$f ($src: $(echo "$entry" | cut -d'|' -f2))" \
        node "$T/val.js" "$out" "$cv" "$ct"
    fi
  done
  if [ $((have_o3d + have_meshio)) -gt 0 ] && [ ${#outs[@]} -gt 0 ]; then
    nonplanar=0; [ "$name" = cgal_mpi ] && nonplanar=1
    r=$("$PY" "$T/check.py" $have_o3d $have_meshio $nonplanar "${outs[@]}" 2>"$T/pyerr")
    if [ $? != 0 ] || [ -z "$r" ]; then bad "python readers on $src: $(tail -c 400 "$T/pyerr")"; continue; fi
    echo "$r" | grep '^FAIL' >&2
    p=$(echo "$r" | tail -1 | cut -d' ' -f1); n=$(echo "$r" | tail -1 | cut -d' ' -f2)
    pass=$((pass + p)); fail=$((fail + n))
  fi
done

# The PLY a mesh with normals, uvs and colours gives: every attribute named
# so that meshio finds it (s t, nx ny nz, red green blue alpha).
if [ -f "$DATA/formats/obj/fuze.obj" ] && [ $have_meshio = 1 ]; then
  printf 'v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1\n' >"$T/all.obj"
  "$BIN/cg-convert" "$T/all.obj" -o "$T/all.ply" && counts "$T/all.ply" >/dev/null
  check "meshio reads normals, uvs, colours of a cg PLY" "$PY" -c '
import meshio, sys
x = meshio.read(sys.argv[1]); k = set(x.point_data)
sys.exit(0 if {"nx", "ny", "nz", "s", "t", "red", "green", "blue", "alpha"} <= k and len(x.points) == 3 else 1)' "$T/all.ply"
fi

# Plain OFF by default, the variants only with -f off-ext
"$BIN/cg-convert" "$DATA/formats/obj/fuze.obj" -o "$T/p.off" && check "plain OFF header" test "$(head -1 "$T/p.off")" = OFF
"$BIN/cg-convert" -f off-ext "$DATA/formats/obj/fuze.obj" -o "$T/x.off" && check "off-ext header" test "$(head -1 "$T/x.off")" = STNOFF

# cg reads back what it writes and what other tools accept: an empty mesh
# as OBJ, an OBJ with a vendor statement (probed as OBJ, not refused)
printf '# nothing\n' >"$T/empty.obj"
check "empty OBJ converts" "$BIN/cg-convert" "$T/empty.obj" -o "$T/empty2.obj"
check "empty OBJ written by cg reads back" test "$(counts "$T/empty2.obj")" = "0 0 0"
for f in glb gltf; do
  check "empty mesh as $f" "$BIN/cg-convert" "$T/empty.obj" -o "$T/empty.$f"
  check "empty $f reads back" test "$(counts "$T/empty.$f")" = "0 0 0"
  [ $have_val = 1 ] && check "gltf-validator on the empty $f" node "$T/val.js" "$T/empty.$f" 0 0
done
printf 'v 0 0 0\nv 1 0 0\nfoo bar\nv 0 1 0\nf 1 2 3\n' >"$T/vendor.obj"
check "OBJ with an unknown statement is read" test "$(counts "$T/vendor.obj")" = "3 1 1"
# a truncated binary STL is named as such
if [ -f "$DATA/formats/stl/admesh_block_binary.stl" ]; then
  head -c 300 "$DATA/formats/stl/admesh_block_binary.stl" >"$T/cut.stl"
  "$BIN/cg-info" "$T/cut.stl" >/dev/null 2>"$T/err"
  check "truncated binary STL message: $(cat "$T/err")" grep -q "truncated binary STL" "$T/err"
fi
# --no-uvs --no-normals welds the seams they split (spot: 3225 -> 2930)
if [ -f "$DATA/scans/spot_quadrangulated.obj" ]; then
  "$BIN/cg-convert" --no-uvs --no-normals "$DATA/scans/spot_quadrangulated.obj" -o "$T/w.ply"
  check "--no-uvs welds the uv seams" test "$(counts "$T/w.ply")" = "2930 2928 5856"
fi
finish
