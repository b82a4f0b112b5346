#!/bin/bash
# cg-repair: single files, pipes, --closed, --json, batch mode with a broken
# file among good ones, concurrent runs under xargs -P.
. "$(dirname "$0")/common.bash"
R=$BIN/cg-repair
need_bin cg-repair cg-check cg-distance
B=$DATA/broken
need_data broken more/broken

# one file: a cracked CAD STL comes out clean (cg-check exit 0)
expect_exit 0 "$R" "$B/trimesh_featuretype.STL" -o "$T/feat.ply"
expect_exit 0 "$BIN/cg-check" "$T/feat.ply"
expect_exit 0 "$R" --closed "$B/admesh_block_fill-holes-bad.stl" -o "$T/block.stl"
expect_exit 0 "$BIN/cg-check" "$T/block.stl"

# pipes: stdin -> binary PLY on stdout
"$R" < "$B/cgal_cube-shuffled.off" > "$T/pipe.ply" 2>"$T/err"
check "stdout is PLY" [ "$(head -c 3 "$T/pipe.ply")" = "ply" ]

# --closed: an unclosable soup still writes its output, exit 1
expect_exit 1 "$R" --closed "$B/trimesh_soup.stl" -o "$T/soup.ply"
check "output written despite --closed" [ -s "$T/soup.ply" ]
expect_exit 0 "$R" "$B/trimesh_soup.stl" -o "$T/soup2.ply"
# NaN/Inf coordinates: read anyway (cg-repair only), their faces dropped;
# here every vertex is non-finite, so nothing is left, and --closed says so
"$R" --json "$B/draco_inf_nan.obj" -o "$T/nan.ply" >"$T/j.json"; rc=$?
check "inf/nan: read and repaired" [ $rc = 0 ]
check "inf/nan: faces dropped, valid JSON" [ "$(json "$T/j.json" "j['steps'][0]['detail'].split(',')[1].strip().split()[0], j['before']['area'], j['after']['faces']")" = "1 None 0" ]
check "inf/nan: result empty" [ "$(json "$T/j.json" "j['result']")" = "empty" ]
expect_exit 1 "$R" --closed "$B/draco_inf_nan.obj" -o "$T/nan.ply"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv nan 0 inf\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\nf 1 2 5\n' >"$T/tetnan.obj"
expect_exit 0 "$R" --closed "$T/tetnan.obj" -o "$T/tetnan.ply"
expect_exit 0 "$BIN/cg-check" "$T/tetnan.ply"
expect_exit 1 "$BIN/cg-check" "$T/tetnan.obj"   # read, and the NaN vertex reported as a defect
check "cg-check names the NaN vertex" grep -q "1 vertices with NaN or Inf" "$T/out"
expect_exit 2 "$R" --max-hole x "$B/trimesh_soup.stl"

# --report on stderr, --json on stdout
"$R" --report "$B/assimp_sphereWithHole.stl" -o "$T/s.ply" >"$T/out" 2>"$T/err"
check "report on stderr" grep -q "boundary edges" "$T/err"
check "report lists steps" grep -q "fill" "$T/err"
check "nothing on stdout" [ ! -s "$T/out" ]
"$R" --json "$B/assimp_sphereWithHole.stl" -o "$T/s.ply" >"$T/j.json"
check "json shape" [ "$(json "$T/j.json" "j['result'], j['before']['boundary_edges'], j['after']['boundary_edges'], j['after']['closed'], len(j['steps']) > 5, j['holes_filled'] >= 1")" = "ok 9 0 True True True" ]
"$R" --no-fill --json "$B/assimp_sphereWithHole.stl" -o "$T/s.ply" >"$T/j.json"
check "--no-fill leaves the hole" [ "$(json "$T/j.json" "j['result'], j['after']['boundary_edges'] > 0")" = "open True" ]

# batch: good files, a directory, and a garbage file; originals untouched
mkdir -p "$T/in/sub"
cp "$B/admesh_block_nearby-bad.stl" "$B/cgal_cube-shuffled.off" "$T/in/"
cp "$B/trimesh_multibody.stl" "$T/in/sub/"
head -c 3000 /dev/urandom > "$T/in/garbage.stl"
sum0=$(find "$T/in" -type f | sort | xargs cat | md5sum)
"$R" --json -o "$T/bout/" "$T/in" >"$T/batch.jsonl" 2>"$T/err"; rc=$?
check "batch exit 3 with an unreadable file ($rc)" [ "$rc" = 3 ]
check "batch: one JSON line per file" [ "$(wc -l < "$T/batch.jsonl")" = 4 ]
check "batch: garbage failed, others ok" [ "$(python3 -c "
import json,sys
r={json.loads(l)['file'].split('/')[-1]: json.loads(l)['result'] for l in open(sys.argv[1])}
print(r['garbage.stl'], r['admesh_block_nearby-bad.stl'], r['cgal_cube-shuffled.off'], r['trimesh_multibody.stl'])" "$T/batch.jsonl")" = "failed ok ok ok" ]
check "batch outputs" [ -s "$T/bout/admesh_block_nearby-bad.stl" -a -s "$T/bout/cgal_cube-shuffled.off" -a -s "$T/bout/trimesh_multibody.stl" ]
check "originals untouched" [ "$(find "$T/in" -type f | sort | xargs cat | md5sum)" = "$sum0" ]
# table output and -f
"$R" -f ply -o "$T/out2" "$B/cgal_cube-shuffled.off" "$B/trimesh_soup.stl" >"$T/table" 2>"$T/err"; rc=$?
check "table exit 0 ($rc)" [ "$rc" = 0 ]
check "table rows" grep -q "trimesh_soup.stl *open" "$T/table"
check "-f ply names" [ -s "$T/out2/cgal_cube-shuffled.ply" -a -s "$T/out2/trimesh_soup.ply" ]
# cg.repair/1 (doc/repair-schema.md): every line names its schema; the
# table's figures come from the workers' records, so they match the JSON
# whatever the names hold (quotes, backslashes, bytes that are not UTF-8)
check "json: schema cg.repair/1" [ "$(json "$T/j.json" "j['schema']")" = "cg.repair/1" ]
check "batch json: every line cg.repair/1" [ "$(python3 -c "
import json,sys; print(all(json.loads(l)['schema'] == 'cg.repair/1' for l in open(sys.argv[1])))" "$T/batch.jsonl")" = True ]
mkdir -p "$T/odd"
cp "$B/admesh_block_fill-holes-bad.stl" "$T/odd/q\"uote\\\"result\":\"failed.stl"
cp "$B/trimesh_soup.stl" "$T/odd/$(printf 'n\377t-utf8.stl')"
"$R" -o "$T/oddout/" "$T/odd" >"$T/oddtable" 2>"$T/err"; rc=$?
check "odd names: exit 0 ($rc: $(head -c 200 "$T/err"))" [ "$rc" = 0 ]
check "odd names: quoted name row" grep -q 'failed.stl  *ok  *11  *12  *1 ' "$T/oddtable"
check "odd names: non-UTF-8 name row" grep -aq 'utf8.stl  *open  *100 ' "$T/oddtable"
"$R" --json -o "$T/oddout2/" "$T/odd" >"$T/odd.jsonl" 2>"$T/err"
check "odd names: two JSON lines" [ "$(wc -l < "$T/odd.jsonl")" = 2 ]
expect_exit 1 "$R" --closed -o "$T/out3/" "$B/cgal_cube-shuffled.off" "$B/trimesh_soup.stl"
expect_exit 2 "$R" "$B/cgal_cube-shuffled.off" "$B/trimesh_soup.stl"

# self-intersections (bridged builds only: cg-check knows --self-intersections)
MB=$DATA/more/broken
si_built() { "$BIN/cg-check" --json --self-intersections "$B/cgal_cube-shuffled.off" 2>/dev/null | grep -q self_intersections; }
if have_bridge CGAL si_built; then
  # coplanar overlapping faces of a CAD part: cut out and refilled
  "$R" --json "$MB/admesh_conveyor_basic_reference.stl" -o "$T/conv.ply" >"$T/j.json"
  check "conveyor: pairs found, none left" [ "$(json "$T/j.json" "j['self_intersections_before'] > 0, j['self_intersections_after']")" = "True 0" ]
  "$BIN/cg-check" --json --self-intersections "$T/conv.ply" >"$T/c.json"
  check "conveyor: clean closed solid" [ "$(json "$T/c.json" "j['self_intersections'], j['closed'], j['manifold'], j['volume'] > 0")" = "0 True True True" ]
  # shells stuck into each other (chair legs): united, the rest cut and refilled
  "$R" "$MB/trimesh_chair_model.obj" -o "$T/chair.ply" 2>"$T/err"
  "$BIN/cg-check" --json --self-intersections "$T/chair.ply" >"$T/c.json"
  check "chair: clean closed solid" [ "$(json "$T/c.json" "j['self_intersections'], j['closed'], j['manifold'], j['volume'] > 0")" = "0 True True True" ]
  "$BIN/cg-distance" --json "$MB/trimesh_chair_model.obj" "$T/chair.ply" >"$T/d.json"
  check "chair: shape kept" [ "$(json "$T/d.json" "j['fraction_a_within'] >= 0.99")" = "True" ]
  # beetle: patches over its wide openings cross the surface; filled by the
  # self-intersection step instead, the result is a clean solid
  "$R" "$B/beetle.obj" -o "$T/beetle.ply" 2>"$T/err"
  "$BIN/cg-check" --json --self-intersections "$T/beetle.ply" >"$T/c.json"
  check "beetle: clean closed solid" [ "$(json "$T/c.json" "j['self_intersections'], j['closed'], j['manifold'], j['volume'] > 0")" = "0 True True True" ]
  # a cow with a self-intersecting fold: cut out and refilled
  "$R" "$MB/igl_cow.off" -o "$T/cow.ply" 2>"$T/err"
  "$BIN/cg-check" --json --self-intersections "$T/cow.ply" >"$T/c.json"
  check "cow: no self-intersections" [ "$(json "$T/c.json" "j['self_intersections'], j['closed']")" = "0 True" ]
  # three cylinders crossing through one point, in one file: one solid
  C=$DATA/csg
  if have_data csg/igl_xcylinder.obj csg/igl_ycylinder.obj csg/igl_zcylinder.obj; then
    awk 'FNR == 1 { base = nv } /^v / { nv++; print; next }
         /^f / { printf "f"; for (i = 2; i <= NF; i++) { split($i, a, "/"); printf " %d", a[1] + base } print "" }' \
      "$C/igl_xcylinder.obj" "$C/igl_ycylinder.obj" "$C/igl_zcylinder.obj" >"$T/cyl3.obj"
    expect_exit 0 "$R" --closed "$T/cyl3.obj" -o "$T/cyl3.ply"
    "$BIN/cg-check" --json --self-intersections "$T/cyl3.ply" >"$T/c.json"
    check "three cylinders: one clean solid" [ "$(json "$T/c.json" "j['self_intersections'], j['closed'], j['manifold'], j['components'], j['volume'] > 0")" = "0 True True 1 True" ]
  fi
fi

# concurrent runs under xargs -P2 never collide
mkdir -p "$T/px"
printf '%s\0' "$T/in/admesh_block_nearby-bad.stl" "$T/in/cgal_cube-shuffled.off" "$T/in/sub/trimesh_multibody.stl" |
  xargs -0 -P2 -I{} sh -c '"$0" "$1" -o "$2/$(basename "$1").ply"' "$R" {} "$T/px"
check "xargs -P2 outputs" [ "$(ls "$T/px"/*.ply 2>/dev/null | wc -l)" -ge 3 ]
check "no temporaries left" [ -z "$(ls -a "$T/px" "$T/bout" | grep -E '^\.(tmp|cg)')" ]
finish
