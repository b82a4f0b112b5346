#!/bin/bash
# cg-subdivide: face counts and topology through cg-info.
. "$(dirname "$0")/common.bash"
M=$DATA/scans/bunny_npm_lowres.obj
C=$DATA/scans/spot_control_mesh.obj
need_data scans/bunny_npm_lowres.obj scans/spot_control_mesh.obj scans/cgal_fandisk.off
"$BIN/cg-info" --json "$M" > "$T/a.json"
nf=$(json "$T/a.json" "j['faces']")
for s in loop:16 butterfly:16 midpoint:16 sqrt3:9; do
  expect_exit 0 "$BIN/cg-subdivide" --scheme ${s%:*} --levels 2 "$M" -o "$T/o.ply"
  "$BIN/cg-info" --json "$T/o.ply" > "$T/b.json"
  check "${s%:*} faces x${s#*:}" [ "$(json "$T/b.json" "j['faces']")" = $((nf * ${s#*:})) ]
  check "${s%:*} euler kept" [ "$(json "$T/b.json" "j['euler']")" = "$(json "$T/a.json" "j['euler']")" ]
done
expect_exit 0 "$BIN/cg-subdivide" --scheme catmull-clark --levels 2 "$C" -o "$T/cc.obj"
expect_exit 3 "$BIN/cg-subdivide" --scheme loop "$C" -o "$T/x.ply"
expect_exit 2 "$BIN/cg-subdivide" --scheme nope "$M" -o "$T/x.ply"
expect_exit 0 "$BIN/cg-subdivide" --crease 30 "$DATA/scans/cgal_fandisk.off" -o "$T/f.ply"
finish
