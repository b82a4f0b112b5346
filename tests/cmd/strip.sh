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
expect_exit 0 "$BIN/cg-strip" --fans --index json "$M" -o "$T/f.json"
check "fan json" python3 -c "import json; j=json.load(open('$T/f.json')); assert j['primitive']=='triangle_fan'"
expect_exit 2 "$BIN/cg-strip" --fans "$M" -o "$T/x.ply"
finish
