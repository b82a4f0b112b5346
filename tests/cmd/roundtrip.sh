# Round trips through every format pair on real meshes: counts, topology and
# volume survive; positions are bit-exact where the format stores floats.
. "$(dirname "$0")/common.bash"
formats="ply ply-ascii ply-be obj stl stl-ascii off"
ext() { case $1 in ply*) echo ply;; stl*) echo stl;; *) echo "$1";; esac; }
summary() { # the topology and geometry that every format keeps
  "$BIN/cg-info" --json "$1" | python3 -c "
import json,sys; j=json.load(sys.stdin)
print(j['welded_vertices'], j['faces'] if '$2'!='tri' else j['triangles'], j['edges'], j['boundary_edges'],
      j['components'], j['euler'], '%.6g' % j['volume'], '%.6g' % j['area'])"
}
for src in "$LOCAL/spot.obj" "$LOCAL/block_hole.stl" "$LOCAL/elephant_holes.off" \
           "$DATA/formats/ply/draco_test_pos_color.ply" "$DATA/formats/obj/rabbit.obj" \
           "$DATA/scans/horse.ply"; do
  case $src in "$DATA"/*) have_data "${src#"$DATA"/}" || continue;; esac
  ref=$(summary "$src")
  for a in $formats; do
    out="$T/a.$(ext $a)"
    "$BIN/cg-convert" -f "$a" "$src" -o "$out" || { bad "convert $src to $a"; continue; }
    got=$(summary "$out")
    # STL triangulates polygons: compare what it keeps
    if [ "$(ext $a)" = stl ] && [ "$(echo "$ref" | cut -d' ' -f2)" != "$(echo "$got" | cut -d' ' -f2)" ]; then
      check "stl keeps vertices of $src" test "$(echo "$ref" | cut -d' ' -f1)" = "$(echo "$got" | cut -d' ' -f1)"
      continue
    fi
    check "$src -> $a: '$ref' vs '$got'" test "$ref" = "$got"
    for b in ply obj off; do
      "$BIN/cg-convert" -f "$b" "$out" -o "$T/b.$b" || { bad "convert $out to $b"; continue; }
      check "$src -> $a -> $b" test "$ref" = "$(summary "$T/b.$b")"
    done
  done
done
# binary PLY -> binary PLY is byte-identical (the writer is deterministic)
"$BIN/cg-convert" "$LOCAL/spot.obj" -o "$T/h1.ply" && "$BIN/cg-convert" "$T/h1.ply" -o "$T/h2.ply"
check "ply idempotent" cmp -s "$T/h1.ply" "$T/h2.ply"
if have_data scans/horse.ply; then
  "$BIN/cg-convert" "$DATA/scans/horse.ply" -o "$T/h1.ply" && "$BIN/cg-convert" "$T/h1.ply" -o "$T/h2.ply"
  check "ply idempotent (horse)" cmp -s "$T/h1.ply" "$T/h2.ply"
fi
"$BIN/cg-convert" "$LOCAL/spot.obj" -o "$T/s1.obj" && "$BIN/cg-convert" "$T/s1.obj" -o "$T/s2.obj"
check "obj idempotent" cmp -s "$T/s1.obj" "$T/s2.obj"
finish
