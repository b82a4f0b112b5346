#!/usr/bin/env bash
# tests/bench/output_hashes.sh BINDIR [DATA]: what the commands write for a
# fixed set of corpus meshes, as one md5 per (command, file).  Two builds
# that should behave the same (a refactor, a move) must print the same lines:
#   diff <(bash tests/bench/output_hashes.sh old/) <(bash tests/bench/output_hashes.sh build/)
# Only deterministic work is run (no time budgets decide anything here).
set -u
bin=${1:?usage: output_hashes.sh BINDIR [DATA]}
data=${2:-$(cd "$(dirname "$0")/../../../shared/data" && pwd)}
w=$(mktemp -d); trap 'rm -rf "$w"' EXIT
files=(scans/cgal_fandisk.off scans/spot_quadrangulated.obj scans/horse.ply scans/cgal_bunny00_closed.off
       scans/cheburashka.obj broken/cgal_elephant-with-holes.off broken/admesh_block_fill-holes-bad.stl
       broken/trimesh_soup.stl broken/draco_test_nm.obj broken/beetle.obj formats/gltf/2CylinderEngine.glb formats/gltf/Box_Draco.glb
       formats/draco/bunny_gltf.drc)
run() { # run NAME CMD...: hash of the output file $w/o.*
  local name=$1; shift
  rm -f "$w"/o.*
  "$@" >/dev/null 2>&1; local rc=$?
  local h; h=$(cat "$w"/o.* 2>/dev/null | md5sum | cut -c1-12)
  printf '%-28s %-44s exit %d %s\n' "$name" "$f" "$rc" "$h"
}
for f in "${files[@]}"; do
  [ -e "$data/$f" ] || { echo "missing $f"; continue; }
  in=$data/$f
  run convert.ply "$bin/cg-convert" "$in" -o "$w/o.ply"
  run convert.obj "$bin/cg-convert" "$in" -o "$w/o.obj"
  run convert.glb "$bin/cg-convert" "$in" -o "$w/o.glb"
  run info.json sh -c "'$bin/cg-info' --json '$in' > '$w/o.json'"
  run check.json sh -c "'$bin/cg-check' --json '$in' > '$w/o.json'"
  run repair "$bin/cg-repair" -q "$in" -o "$w/o.ply"
  run simplify.0.3 "$bin/cg-simplify" -q --ratio 0.3 "$in" -o "$w/o.ply"
  run subdivide.loop "$bin/cg-subdivide" --scheme loop "$in" -o "$w/o.ply"
  run subdivide.cc "$bin/cg-subdivide" --scheme catmull-clark "$in" -o "$w/o.ply"
  run strip "$bin/cg-strip" -q "$in" -o "$w/o.ply"
  run render "$bin/cg-render" --size 256x256 "$in" -o "$w/o.png"
  run render.defects "$bin/cg-render" --defects --wireframe --size 200x160 "$in" -o "$w/o.png"
done
