# Scalar volumes of medical imaging (issue 15): a synthetic CT (a 64^3 int16
# sphere of value 1000 in 0, spacing 0.5) as NRRD (attached, gzip, detached
# .nhdr) and MetaImage (.mha, .mhd), iso-surfaced by cg-contour, described
# by cg-info; bad input exits 3 with one line naming the file.
. "$(dirname "$0")/common.bash"
need_bin cg-contour cg-info

# ct FORMAT PATH: the sphere of radius 12 (world) about (16.1, 15.9, 16.2)
# with origin (0, 0, 0)
ct() {
  python3 - "$1" "$2" <<'PY'
import gzip, os, struct, sys, zlib
fmt, path = sys.argv[1], sys.argv[2]
n, h, r, c = 64, 0.5, 12.0, (16.1, 15.9, 16.2)
vals = []
for z in range(n):
    for y in range(n):
        for x in range(n):
            d2 = (x * h - c[0]) ** 2 + (y * h - c[1]) ** 2 + (z * h - c[2]) ** 2
            vals.append(1000 if d2 <= r * r else 0)
data = struct.pack("<%dh" % len(vals), *vals)
head = "NRRD0004\ntype: short\ndimension: 3\nsizes: 64 64 64\nendian: little\nspace: RAS\n" \
       "space directions: (0.5,0,0) (0,0.5,0) (0,0,0.5)\nspace origin: (0,0,0)\n"
meta = "ObjectType = Image\nNDims = 3\nDimSize = 64 64 64\nElementType = MET_SHORT\n" \
       "BinaryData = True\nBinaryDataByteOrderMSB = False\nElementSpacing = 0.5 0.5 0.5\nOffset = 0 0 0\n"
if fmt == "nrrd":
    open(path, "wb").write((head + "encoding: raw\n\n").encode() + data)
elif fmt == "gzip":
    open(path, "wb").write((head + "encoding: gzip\n\n").encode() + gzip.compress(data))
elif fmt == "nhdr":
    open(path, "w").write(head + "encoding: raw\ndata file: ct.raw\n")
    open(os.path.join(os.path.dirname(path), "ct.raw"), "wb").write(data)
elif fmt == "mha":
    open(path, "wb").write((meta + "ElementDataFile = LOCAL\n").encode() + data)
elif fmt == "mhd":
    open(path, "w").write(meta + "ElementDataFile = ct.raw\n")
    open(os.path.join(os.path.dirname(path), "ct.raw"), "wb").write(data)
PY
}
mkdir -p "$T/a" "$T/b"
ct nrrd "$T/ct.nrrd"
ct gzip "$T/ctz.nrrd"
ct mha "$T/ct.mha"
ct nhdr "$T/a/ct.nhdr"
ct mhd "$T/b/ct.mhd"
want="abs(j['volume'] / (4 / 3 * 3.141592653589793 * 12 ** 3) - 1) < 0.02"
for f in "$T/ct.nrrd" "$T/ctz.nrrd" "$T/ct.mha" "$T/a/ct.nhdr" "$T/b/ct.mhd"; do
  case $f in *ctz.nrrd) python3 -c "import zlib" 2>/dev/null || continue;; esac
  expect_exit 0 "$BIN/cg-contour" "$f" --iso 500 -o "$T/bone.ply" --json
  check "$(basename "$f"): closed manifold" test "$(json "$T/out" "j['closed'] and j['manifold'] and j['oriented']")" = True
  check "$(basename "$f"): sphere volume within 2%" test "$(json "$T/out" "$want")" = True
  expect_exit 0 "$BIN/cg-info" --json "$f"
  check "$(basename "$f"): cg-info describes the volume" \
    test "$(json "$T/out" "j['voxel_size'] == 0.5 and j['active_voxels'] == 64 ** 3 and j['class'] == 'fog' and j['value_max'] == 1000")" = True
done
expect_exit 0 "$BIN/cg-info" "$T/ct.mha"
check "cg-info text" grep -q 'fog' "$T/out"
# through stdin: attached data works, a detached header names its data file
expect_exit 0 sh -c "'$BIN/cg-contour' --iso 500 - -o '$T/s.ply' < '$T/ct.nrrd'"
expect_exit 3 sh -c "'$BIN/cg-contour' --iso 500 - -o '$T/s.ply' < '$T/a/ct.nhdr'"
check "stdin .nhdr names the data file" grep -q 'ct.raw' "$T/err"

# errors: exit 3, one line naming the file (and the header line)
one_line() { test "$(wc -l < "$T/err")" = 1 && grep -q "$1" "$T/err"; }
head -c 3000 "$T/ct.nrrd" > "$T/short.nrrd"
expect_exit 3 "$BIN/cg-contour" "$T/short.nrrd" --iso 500 -o "$T/x.ply"
check "truncated: one line" one_line "short.nrrd: byte 3000: the data end"
sed 's/^type: short/type: int12/' "$T/ct.nrrd" > "$T/type.nrrd" 2>/dev/null
expect_exit 3 "$BIN/cg-contour" "$T/type.nrrd" --iso 500 -o "$T/x.ply"
check "unknown type: line 2" one_line "type.nrrd: line 2: unknown type 'int12'"
printf 'NRRD0004\ntype: short\ndimension: 3\nsizes: 4 4 4\nendian: little\nspacings: 1 1 2\n\n' > "$T/aniso.nrrd"
head -c 128 /dev/zero >> "$T/aniso.nrrd"
expect_exit 3 "$BIN/cg-contour" "$T/aniso.nrrd" --iso 500 -o "$T/x.ply"
check "anisotropic: named spacings" one_line "aniso.nrrd: line 6: spacings 1 1 2 differ"
rm "$T/b/ct.raw"
expect_exit 3 "$BIN/cg-info" "$T/b/ct.mhd"
check "missing data file: one line" one_line "ct.raw"
check "no output left behind" test ! -e "$T/x.ply"
# cg-voxelize's NRRD reads back as the same volume as its .cgv: the same surface
if [ -x "$BIN/cg-voxelize" ] && [ -f "$LOCAL/bunny_lowres.obj" ]; then
  expect_exit 0 "$BIN/cg-voxelize" "$LOCAL/bunny_lowres.obj" --resolution 40 --solid -o "$T/vb.nrrd"
  expect_exit 0 "$BIN/cg-voxelize" "$LOCAL/bunny_lowres.obj" --resolution 40 --solid -o "$T/vb.cgv"
  expect_exit 0 "$BIN/cg-contour" "$T/vb.nrrd" --iso 0.5 -o "$T/vn.ply" --json; cp "$T/out" "$T/vn.json"
  expect_exit 0 "$BIN/cg-contour" "$T/vb.cgv" --iso 0.5 -o "$T/vc.ply" --json
  check "voxelized NRRD = .cgv surface" test "$(python3 -c "import json,sys; a,b=(json.load(open(f)) for f in sys.argv[1:]); print(a['triangles']==b['triangles'] and abs(a['volume']-b['volume'])<1e-4*abs(b['volume']) and a['volume']>0)" "$T/vn.json" "$T/out")" = True
fi
finish
