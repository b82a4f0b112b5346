#!/usr/bin/env bash
# The main job on bundled data: check a broken asset, report on a clean one,
# convert through a pipe.  Outputs go to out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
B=build; mkdir -p out
echo "== defects of a broken asset (data/joined_tetrahedra.obj)"
$B/cg-check data/joined_tetrahedra.obj || echo "(exit $?: defects found, as expected)"
echo "== the bunny with holes in its base"
$B/cg-info data/bunny_lowres.obj
echo "== OBJ -> binary PLY pipe -> STL"
$B/cg-convert data/bunny_lowres.obj | $B/cg-convert -o out/bunny.stl
$B/cg-info --json out/bunny.stl | head -12
