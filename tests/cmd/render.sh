# cg-render: PNG output, options, pipes, contact sheets, defects, errors.
. "$(dirname "$0")/common.bash"
R="$BIN/cg-render"
png_size() { # png_size FILE -> "W H" from the IHDR chunk
  python3 -c "import struct,sys; d=open(sys.argv[1],'rb').read(24); assert d[:8]==b'\x89PNG\r\n\x1a\n'; print(*struct.unpack('>II', d[16:24]))" "$1"
}
# fraction of pixels that differ from the corner pixel (the background)
covered() {
  python3 - "$1" <<'PY'
import sys, zlib, struct
d = open(sys.argv[1], 'rb').read(); p = 8; idat = b''; w = h = ct = 0
while p < len(d):
    n, t = struct.unpack('>I4s', d[p:p+8]); c = d[p+8:p+8+n]; p += 12 + n
    if t == b'IHDR': w, h, bd, ct = struct.unpack('>IIBB', c[:10])
    if t == b'IDAT': idat += c
raw = zlib.decompress(idat); bpp = {2: 3, 6: 4, 0: 1}[ct]; stride = w * bpp
rows = []; prev = bytearray(stride)
for y in range(h):
    f = raw[y*(stride+1)]; line = bytearray(raw[y*(stride+1)+1:(y+1)*(stride+1)])
    for i in range(stride):
        a = line[i-bpp] if i >= bpp else 0; b = prev[i]; c = prev[i-bpp] if i >= bpp else 0
        if f == 1: line[i] = (line[i] + a) & 255
        elif f == 2: line[i] = (line[i] + b) & 255
        elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
        elif f == 4:
            pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2*c)
            line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
    rows.append(line); prev = line
bg = rows[h//2][:bpp]  # left edge of the middle row
n = sum(1 for y in range(0, h, 2) for x in range(0, w, 2) if abs(rows[y][x*bpp] - rows[y][0]) > 12 or abs(rows[y][x*bpp+2] - rows[y][2]) > 12)
print(round(n / ((h//2) * (w//2)), 3))
PY
}

expect_exit 0 "$R" --help
expect_exit 0 "$R" --version
expect_exit 2 "$R" --no-such-option
expect_exit 2 "$R" --size 0x10 "$LOCAL/spot.obj" -o "$T/x.png"
expect_exit 2 "$R" --view sideways "$LOCAL/spot.obj" -o "$T/x.png"
expect_exit 2 "$R" --shading toon "$LOCAL/spot.obj" -o "$T/x.png"
expect_exit 2 "$R" --material roughness=abc "$LOCAL/spot.obj" -o "$T/x.png"

# default render: a PNG of the default size with the mesh in the middle
expect_exit 0 "$R" "$LOCAL/spot.obj" -o "$T/spot.png"
check "png 1024x1024" test "$(png_size "$T/spot.png")" = "1024 1024"
cov=$(covered "$T/spot.png")
check "mesh covers a sensible part of the frame ($cov)" python3 -c "import sys; sys.exit(not 0.1 < $cov < 0.8)"

# options
expect_exit 0 "$R" "$LOCAL/bunny_lowres.obj" --size 200x120 --view top --ortho --shading flat -o "$T/a.png"
check "png 200x120" test "$(png_size "$T/a.png")" = "200 120"
for s in blinn flat lambert phong cook-torrance normals; do
  expect_exit 0 "$R" "$LOCAL/bunny_lowres.obj" --size 64x64 --shading $s -o "$T/s_$s.png"
done
expect_exit 0 "$R" "$LOCAL/bunny_lowres.obj" --size 96x96 --material color=#b87333,roughness=0.3,metalness=1 \
  --shading cook-torrance --azimuth 120 --elevation 10 --fov 40 --background white --wireframe --samples 3 -o "$T/m.png"
expect_exit 0 "$R" "$LOCAL/bunny_lowres.obj" --size 64x64 --transparent --depth "$T/d.png" --normals "$T/n.png" -o "$T/t.png"
check "depth image written" test "$(png_size "$T/d.png")" = "64 64"
check "normal image written" test "$(png_size "$T/n.png")" = "64 64"
check "transparent output is RGBA" python3 -c "import sys; d=open('$T/t.png','rb').read(); sys.exit(d[25] != 6)"

# pipes: mesh from stdin, PNG to stdout
"$BIN/cg-convert" "$LOCAL/spot.obj" -o - 2>/dev/null | "$R" --size 80x60 -o - > "$T/pipe.png"
check "pipe in and out" test "$(png_size "$T/pipe.png")" = "80 60"

# contact sheet: 2 files x 2 views with labels
expect_exit 0 "$R" "$LOCAL/spot.obj" "$LOCAL/bunny_lowres.obj" --view front --view iso --size 100x100 -o "$T/sheet.png"
check "sheet size (2x2 cells + labels)" test "$(png_size "$T/sheet.png")" = "212 256"

# defects: the elephant's holes are drawn in red
expect_exit 0 "$R" "$LOCAL/elephant_holes.off" --defects --size 256x256 -o "$T/def.png"
check "defect overlay has red pixels" python3 - "$T/def.png" <<'PY'
import sys, zlib, struct
d = open(sys.argv[1], 'rb').read(); p = 8; idat = b''
while p < len(d):
    n, t = struct.unpack('>I4s', d[p:p+8]); c = d[p+8:p+8+n]; p += 12 + n
    if t == b'IHDR': w, h = struct.unpack('>II', c[:8])
    if t == b'IDAT': idat += c
raw = zlib.decompress(idat); stride = 3 * w; prev = bytearray(stride); red = 0
for y in range(h):
    f = raw[y*(stride+1)]; line = bytearray(raw[y*(stride+1)+1:(y+1)*(stride+1)])
    for i in range(stride):
        a = line[i-3] if i >= 3 else 0; b = prev[i]; c = prev[i-3] if i >= 3 else 0
        if f == 1: line[i] = (line[i] + a) & 255
        elif f == 2: line[i] = (line[i] + b) & 255
        elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
        elif f == 4:
            pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2*c)
            line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
    red += sum(1 for x in range(w) if line[3*x] > 180 and line[3*x+1] < 70 and line[3*x+2] < 70)
    prev = line
sys.exit(0 if red > 50 else 1)
PY

# bad input: exit 3 and no output file; unwritable output: exit 4
printf 'v 0 0 0\nf 1 2 3\n' > "$T/bad.obj"
expect_exit 3 "$R" "$T/bad.obj" -o "$T/never.png"
check "no partial output" test ! -e "$T/never.png"
expect_exit 4 "$R" "$LOCAL/spot.obj" --size 32x32 -o "$T/no/such/dir/x.png"
check "no temp files left" test -z "$(ls -A "$T" | grep '^\.')"
finish
