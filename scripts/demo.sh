#!/usr/bin/env bash
# The main job on bundled data: repair a broken asset, make its LoD chain,
# render previews (defects before/after, the chain side by side).
# Everything goes to out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
B=build; O=out; mkdir -p "$O"
in=data/elephant_holes.off

echo "== 1. what is wrong with $in"
$B/cg-check "$in" || echo "(exit $?: defects found)"

echo "== 2. repair it (report on stderr), check the result"
$B/cg-repair --report "$in" -o "$O/elephant_repaired.ply"
$B/cg-check "$O/elephant_repaired.ply" && echo "repaired mesh is clean"
$B/cg-distance "$in" "$O/elephant_repaired.ply"

echo "== 3. an LoD chain of the repaired mesh"
$B/cg-lod "$O/elephant_repaired.ply" --levels 1,0.5,0.25,0.1,0.03 -o "$O/lod/"
cat "$O/lod/manifest.json"

echo "== 4. previews"
$B/cg-render --defects --size 640x640 "$in" -o "$O/elephant_before.png"
$B/cg-render --defects --size 640x640 "$O/elephant_repaired.ply" -o "$O/elephant_after.png"
$B/cg-render --grid --size 320x320 "$O"/lod/lod*.ply -o "$O/elephant_lod.png"

echo "== 5. the same as one pipe: repair | simplify | render"
$B/cg-repair -q data/block_hole.stl | $B/cg-subdivide --scheme loop --levels 2 | \
  $B/cg-simplify --ratio 0.5 | $B/cg-render -o "$O/block_pipe.png"
echo "== 6. volumes: the holed elephant as a signed distance field (its holes spanned by"
echo "   winding numbers), remeshed by marching cubes, and a smooth union with a sphere"
$B/cg-sdf "$in" --resolution 128 -o "$O/elephant.cgv"
$B/cg-info "$O/elephant.cgv"
$B/cg-contour "$O/elephant.cgv" -o "$O/elephant_remeshed.ply" && $B/cg-check "$O/elephant_remeshed.ply"
$B/cg-sdf "\"$O/elephant.cgv\" |~0.05 translate(0,0.3,0, sphere(0.25))" --resolution 128 | \
  $B/cg-contour - -o "$O/elephant_blob.ply"
$B/cg-render --size 640x640 "$O/elephant.cgv" -o "$O/elephant_volume.png"
ls -l "$O"/*.png
