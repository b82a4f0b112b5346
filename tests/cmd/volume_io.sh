#!/bin/bash
# Volumes on the command line (issue 14): cg-info on .vdb and .cgv, the cg
# volume stream on stdin and stdout, cg-convert between .vdb and .cgv
# (lossless both ways), meshes still described as before, and the errors:
# truncated .vdb / .cgv exit 3 with one line, wrong formats, overwriting
# the input.
. "$(dirname "$0")/common.bash"
need_bin cg-info cg-convert
SRC=${CG_SRC:-$(dirname "$0")/../..}

# without the bridge: small .cgv streams made from the format's description
python3 "$SRC/tests/fuzz/cgv_seeds.py" "$T/seeds"
expect_exit 0 "$BIN/cg-info" --json "$T/seeds/full.cgv"; cp "$T/out" "$T/f.json"
check "seed: kind" [ "$(json "$T/f.json" "j['kind']")" = volume ]
check "seed: active voxels" [ "$(json "$T/f.json" "j['active_voxels']")" = 3 ]
check "seed: tiles" [ "$(json "$T/f.json" "j['tiles']")" = 2 ]
check "seed: world bbox" [ "$(json "$T/f.json" "j['bbox_min'] == [-32, 1, 30.5] and j['bbox_max'] == [-28, 5.5, 31]")" = True ]
cat "$T/seeds/full.cgv" | "$BIN/cg-info" --json > "$T/g.json"
check "seed: stdin" [ "$(json "$T/g.json" "j['active_voxels']")" = 3 ]
expect_exit 0 "$BIN/cg-info" "$T/seeds/empty.cgv"
check "empty volume" grep -q "^bbox  *none" "$T/out"
"$BIN/cg-convert" "$T/seeds/full.cgv" -o "$T/full2.cgv"
check "cgv -> cgv canonical" cmp -s "$T/seeds/full.cgv" "$T/full2.cgv"
head -c 500 "$T/seeds/full.cgv" > "$T/seedcut.cgv"
expect_exit 3 "$BIN/cg-info" "$T/seedcut.cgv"
check "truncated seed: byte offset" grep -q "seedcut.cgv: byte 500: truncated" "$T/err"
if [ -e "$DATA/formats/vdb/spot_levelset.vdb" ] && ! "$BIN/cg-info" "$DATA/formats/vdb/spot_levelset.vdb" >/dev/null 2>&1; then
  expect_exit 3 "$BIN/cg-info" "$DATA/formats/vdb/spot_levelset.vdb"
  check "no bridge: says so" grep -q "OpenVDB support not built" "$T/err"
fi

V=formats/vdb/spot_levelset.vdb
if ! have_data $V || ! have_bridge OpenVDB "$BIN/cg-info" "$DATA/$V"; then finish; exit; fi

# OpenVDB is a module loaded on first use (bridge/openvdb/cg_openvdb_load.c):
# a command that meets no .vdb does not load it, one that does loads the
# module beside it, and a module that cannot be loaded is one line naming
# the path tried (exit 3 reading, 4 writing, no output left)
if [ -e "$BIN/libcg_openvdb.so" ]; then
  bin=$(cd "$BIN" && pwd -P)
  check "cg-info does not link libopenvdb" sh -c "! ldd '$BIN/cg-info' | grep -q libopenvdb"
  LD_DEBUG=files "$BIN/cg-info" --version >/dev/null 2>"$T/ld.txt"
  check "cg-info --version loads no OpenVDB" sh -c "! grep -q openvdb '$T/ld.txt'"
  LD_DEBUG=files "$BIN/cg-info" "$DATA/$V" >/dev/null 2>"$T/ld.txt"
  check "a .vdb loads the module beside the command" grep -q "file=$bin/libcg_openvdb.so " "$T/ld.txt"
  check "and OpenVDB with it" grep -q "file=libopenvdb" "$T/ld.txt"
  expect_exit 3 env CG_BRIDGE_DIR="$T/none" "$BIN/cg-info" "$DATA/$V"
  check "no module: one line naming the path ($(head -c 300 "$T/err"))" \
    grep -q "spot_levelset.vdb: OpenVDB bridge: libcg_openvdb.so not found (tried $T/none/libcg_openvdb.so)" "$T/err"
  check "no module: one line" test "$(wc -l < "$T/err")" = 1
  mkdir -p "$T/junk" && printf 'not an ELF file' > "$T/junk/libcg_openvdb.so"
  expect_exit 3 env CG_BRIDGE_DIR="$T/junk" "$BIN/cg-info" "$DATA/$V"
  check "broken module: the path and dlerror ($(head -c 300 "$T/err"))" \
    grep -q "OpenVDB bridge: cannot load $T/junk/libcg_openvdb.so: .*$T/junk/libcg_openvdb.so: " "$T/err"
  "$BIN/cg-convert" "$DATA/$V" -o "$T/m.cgv" 2>/dev/null
  expect_exit 4 env CG_BRIDGE_DIR="$T/none" "$BIN/cg-convert" "$T/m.cgv" -o "$T/m.vdb"
  check "writing without the module: says so ($(head -c 300 "$T/err"))" grep -q "m.vdb: OpenVDB bridge: libcg_openvdb.so not found" "$T/err"
  check "writing without the module: no output" test ! -e "$T/m.vdb"
  check "writing without the module: no temporary file" test -z "$(ls -A "$T" | grep '^\.m\.vdb')"
  expect_exit 0 env CG_BRIDGE_DIR="$bin" "$BIN/cg-convert" "$T/m.cgv" -o "$T/m.vdb"
  check "CG_BRIDGE_DIR names the module's folder" test -s "$T/m.vdb"
fi
same_volume() { # same_volume A.json B.json: every field but the source equal
  python3 - "$1" "$2" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
a.pop("source"); b.pop("source")
sys.exit(a != b)
PY
}

# .vdb: the counts MANIFEST.md gives (190092 active voxels, voxel 0.01342)
expect_exit 0 "$BIN/cg-info" --json "$DATA/$V"; cp "$T/out" "$T/a.json"
check "kind volume" [ "$(json "$T/a.json" "j['kind']")" = volume ]
check "schema" [ "$(json "$T/a.json" "j['schema']")" = cg.volume/1 ]
check "active voxels" [ "$(json "$T/a.json" "j['active_voxels']")" = 190092 ]
check "voxel size" [ "$(json "$T/a.json" "abs(j['voxel_size'] - 0.01342) < 5e-5")" = True ]
check "class" [ "$(json "$T/a.json" "j['class']")" = level_set ]
check "grid name" [ "$(json "$T/a.json" "j['grid']")" = spot ]
check "bytes per active voxel" [ "$(json "$T/a.json" "abs(j['bytes'] / j['active_voxels'] - j['bytes_per_active_voxel']) < 0.01")" = True ]
check "world bbox inside out" [ "$(json "$T/a.json" "all(a < b for a, b in zip(j['bbox_min'], j['bbox_max']))")" = True ]
check "interior voxels" [ "$(json "$T/a.json" "j['interior_voxels'] > 0")" = True ]
expect_exit 0 "$BIN/cg-info" "$DATA/$V"
check "text: active voxels" grep -q "^active voxels  *190092$" "$T/out"
check "text: kind" grep -q "^kind  *volume$" "$T/out"

# .cgv: the same volume; on stdin too; cg-convert's stdout is the volume stream
expect_exit 0 "$BIN/cg-convert" "$DATA/$V" -o "$T/s.cgv"
check "native magic" [ "$(head -c 6 "$T/s.cgv")" = CGVOL1 ]
"$BIN/cg-info" --json "$T/s.cgv" > "$T/b.json"
check ".cgv describes the same volume" same_volume "$T/a.json" "$T/b.json"
cat "$T/s.cgv" | "$BIN/cg-info" --json - > "$T/c.json"
check "stdin: the same volume" same_volume "$T/a.json" "$T/c.json"
check "stdin source" [ "$(json "$T/c.json" "j['source']")" = "<stdin>" ]
"$BIN/cg-convert" "$DATA/$V" | "$BIN/cg-info" --json > "$T/d.json"
check "pipe: the same volume" same_volume "$T/a.json" "$T/d.json"
cat "$T/s.cgv" | "$BIN/cg-convert" > "$T/p.cgv"
check "stream through cg-convert unchanged" cmp -s "$T/s.cgv" "$T/p.cgv"

# .cgv -> .vdb -> .cgv: byte for byte
expect_exit 0 "$BIN/cg-convert" "$T/s.cgv" -o "$T/r.vdb"
expect_exit 0 "$BIN/cg-convert" "$T/r.vdb" -o "$T/r.cgv"
check "vdb round trip lossless" cmp -s "$T/s.cgv" "$T/r.cgv"
"$BIN/cg-convert" -f vdb "$T/s.cgv" > "$T/t.vdb"
check "-f vdb to stdout" [ "$(od -An -tx1 -N4 "$T/t.vdb" | tr -d ' ')" = 20424456 ]

# meshes and volumes together: an array, the mesh report as before
"$BIN/cg-info" --json "$LOCAL/spot.obj" "$T/s.cgv" > "$T/m.json"
check "mixed array" [ "$(json "$T/m.json" "[e.get('kind', e['schema']) for e in j]")" = "['cg.report/1', 'volume']" ]

# errors
head -c 50000 "$DATA/$V" > "$T/cut.vdb"
expect_exit 3 "$BIN/cg-info" "$T/cut.vdb"
check "truncated .vdb: one line" [ "$(wc -l < "$T/err")" = 1 ]
check "truncated .vdb: names the file" grep -q "cut.vdb: .*truncated" "$T/err"
head -c 50000 "$T/s.cgv" > "$T/cut.cgv"
expect_exit 3 "$BIN/cg-info" "$T/cut.cgv"
check "truncated .cgv: byte offset" grep -q "cut.cgv: byte 50000: truncated" "$T/err"
check "truncated .cgv: one line" [ "$(wc -l < "$T/err")" = 1 ]
expect_exit 3 sh -c "head -c 3000 '$T/s.cgv' | '$BIN/cg-info' -"
check "truncated stream on stdin" grep -q "<stdin>: byte 3000: truncated" "$T/err"
printf 'CGVOL1\n\0garbage' > "$T/bad.cgv"
expect_exit 3 "$BIN/cg-convert" "$T/bad.cgv" -o "$T/never.cgv"
check "nothing written on bad input" [ ! -e "$T/never.cgv" ]
expect_exit 4 "$BIN/cg-convert" "$T/s.cgv" -o "$T/x.ply"
check "volume to a mesh extension" grep -q "cannot tell the volume format" "$T/err"
check "no file left" [ ! -e "$T/x.ply" ]
expect_exit 2 "$BIN/cg-convert" "$T/s.cgv" -f ply -o "$T/x.cgv"
expect_exit 2 "$BIN/cg-convert" "$LOCAL/spot.obj" -f cgv -o "$T/x.ply"
expect_exit 4 "$BIN/cg-convert" "$T/s.cgv" -o "$T/s.cgv"
check "refuses to overwrite the input" grep -q "refusing to overwrite the input" "$T/err"
check "input intact" cmp -s "$T/s.cgv" "$T/p.cgv"
finish
