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
  expect_exit 0 "$R" "$LOCAL/bunny_lowres.obj" --size 64x64 --shading $s --transparent -o "$T/s_$s.png"
done
# the modes shade the same silhouette differently: the alpha masks agree,
# the colours inside differ between every two modes; the normals mode maps
# view-space x to red (left side darker than the right)
check "shading modes: same coverage, different pixels" python3 - "$T" <<'PY'
import sys, itertools, cgpng
t = sys.argv[1]
modes = "blinn flat lambert phong cook-torrance normals".split()
img = {m: cgpng.read(f"{t}/s_{m}.png") for m in modes}
msk = {m: cgpng.mask(img[m]) for m in modes}
ok = True
for m in modes:
    cov = sum(msk[m]) / len(msk[m])
    if not 0.1 < cov < 0.8: print(m, "coverage", cov); ok = False
for a, b in itertools.combinations(modes, 2):
    if cgpng.iou(msk[a], msk[b]) < 0.99: print(a, b, "iou", cgpng.iou(msk[a], msk[b])); ok = False
    both = [i for i in range(64 * 64) if msk[a][i] and msk[b][i]]
    d = [max(abs(img[a].px[4 * i + k] - img[b].px[4 * i + k]) for k in range(3)) for i in both]
    # lambert and phong differ by phong's small default highlight only
    if max(d) <= 12 or sum(1 for x in d if x > 6) < 10: print(a, b, "differ by at most", max(d)); ok = False
n = img["normals"]
left = [n.px[4 * (y * 64 + x)] for y in range(64) for x in range(64) if msk["normals"][y * 64 + x] and x < 24]
right = [n.px[4 * (y * 64 + x)] for y in range(64) for x in range(64) if msk["normals"][y * 64 + x] and x >= 40]
if not (left and right and sum(left) / len(left) + 40 < sum(right) / len(right)):
    print("normals: red left", sum(left) / max(1, len(left)), "right", sum(right) / max(1, len(right))); ok = False
sys.exit(0 if ok else 1)
PY
# a material colour shows (copper: red > green > blue), and the wireframe
# draws lines over the same shading (some pixels change, most do not)
expect_exit 0 "$R" "$LOCAL/bunny_lowres.obj" --size 96x96 --material color=#b87333,roughness=0.3,metalness=1 \
  --shading cook-torrance --azimuth 120 --elevation 10 --fov 40 --background white --wireframe --samples 3 -o "$T/m.png"
expect_exit 0 "$R" "$LOCAL/bunny_lowres.obj" --size 96x96 --material color=#b87333,roughness=0.3,metalness=1 \
  --shading cook-torrance --azimuth 120 --elevation 10 --fov 40 --background white --samples 3 -o "$T/m0.png"
expect_exit 0 "$R" "$LOCAL/bunny_lowres.obj" --size 96x96 --shading cook-torrance --azimuth 120 --elevation 10 \
  --fov 40 --background white --samples 3 -o "$T/m1.png"
check "material colour and wireframe show" python3 - "$T" <<'PY'
import sys, cgpng
t = sys.argv[1]
w, m0, m1 = (cgpng.read(f"{t}/{n}.png") for n in ("m", "m0", "m1"))
white = (255, 255, 255)
cov = [i for i in range(96 * 96) if max(abs(m0.px[3 * i + k] - 255) for k in range(3)) > 12]
ok = len(cov) > 0.1 * 96 * 96
mean = [sum(m0.px[3 * i + k] for i in cov) / max(1, len(cov)) for k in range(3)]
dflt = [sum(m1.px[3 * i + k] for i in cov) / max(1, len(cov)) for k in range(3)]
if not (mean[0] > mean[1] + 10 and mean[1] > mean[2] + 5): print("copper mean", mean); ok = False
if not dflt[2] > dflt[0]: print("the default material (bluish grey) is not", dflt); ok = False
changed = sum(1 for i in cov if max(abs(w.px[3 * i + k] - m0.px[3 * i + k]) for k in range(3)) > 30)
if not changed > 0.03 * len(cov): print("wireframe changed", changed, "of", len(cov)); ok = False
sys.exit(0 if ok else 1)
PY
# wireframe on a cube (few edges): the lines change a thin share of the
# cube's pixels, and the silhouette stays
printf 'v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\nf 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n' >"$T/cube.obj"
expect_exit 0 "$R" "$T/cube.obj" --size 96x96 --transparent --wireframe -o "$T/cw.png"
expect_exit 0 "$R" "$T/cube.obj" --size 96x96 --transparent -o "$T/c0.png"
check "wireframe draws the cube's edges" python3 - "$T" <<'PY'
import sys, cgpng
t = sys.argv[1]
w, c = cgpng.read(f"{t}/cw.png"), cgpng.read(f"{t}/c0.png")
mw, mc = cgpng.mask(w), cgpng.mask(c)
cov = [i for i in range(96 * 96) if mc[i]]
changed = sum(1 for i in cov if max(abs(w.px[4 * i + k] - c.px[4 * i + k]) for k in range(3)) > 30)
ok = cgpng.iou(mw, mc) > 0.97 and 0.03 * len(cov) < changed < 0.4 * len(cov)
if not ok: print("iou", cgpng.iou(mw, mc), "changed", changed, "of", len(cov))
sys.exit(0 if ok else 1)
PY
expect_exit 0 "$R" "$LOCAL/bunny_lowres.obj" --size 64x64 --transparent --depth "$T/d.png" --normals "$T/n.png" -o "$T/t.png"
check "depth image written" test "$(png_size "$T/d.png")" = "64 64"
check "normal image written" test "$(png_size "$T/n.png")" = "64 64"
check "transparent output is RGBA" python3 -c "import sys; d=open('$T/t.png','rb').read(); sys.exit(d[25] != 6)"
# transparent: alpha 0 off the mesh, 255 inside it; the depth image is
# brighter (nearer) on the mesh than off it and not flat; the normal image
# covers the same pixels as the colour image
check "alpha, depth and normal images agree with the colour image" python3 - "$T" <<'PY'
import sys, cgpng
t = sys.argv[1]
c, d, n = (cgpng.read(f"{t}/{x}.png") for x in "tdn")
a = [c.px[4 * i + 3] for i in range(64 * 64)]
ok = a[0] == 0 and c.pixel(32, 32)[3] == 255 and sum(1 for v in a if v == 255) > 0.1 * 64 * 64
dv = [d.rgb(i % 64, i // 64)[0] for i in range(64 * 64)]
on = [dv[i] for i in range(64 * 64) if a[i] == 255]
off = [dv[i] for i in range(64 * 64) if a[i] == 0]
if not (min(on) > max(off) and max(on) - min(on) > 20): print("depth on", min(on), max(on), "off", min(off), max(off)); ok = False
nm = cgpng.mask(n, bg=n.rgb(0, 0), tol=3)
cm = [v > 0 for v in a]
if cgpng.iou(nm, cm) < 0.95: print("normal image iou", cgpng.iou(nm, cm)); ok = False
sys.exit(0 if ok else 1)
PY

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

# Draco input reads as in every command (cli_read): a .drc file and a glTF
# with KHR_draco_mesh_compression render like any mesh (Draco bridge only)
if [ -d "$DATA" ] && have_data formats/draco/bunny_gltf.drc formats/gltf/Box_Draco.glb &&
   have_bridge Draco "$BIN/cg-info" "$DATA/formats/draco/bunny_gltf.drc"; then
  for f in formats/draco/bunny_gltf.drc formats/gltf/Box_Draco.glb; do
    rm -f "$T/draco.png"
    expect_exit 0 "$R" --size 128x128 "$DATA/$f" -o "$T/draco.png"
    check "$f: png 128x128" test "$(png_size "$T/draco.png" 2>/dev/null)" = "128 128"
    cov=$(covered "$T/draco.png" 2>/dev/null || echo 0)
    check "$f: the mesh covers the picture ($cov)" python3 -c "import sys; sys.exit(0 if float('$cov') > 0.05 else 1)"
  done
  # and as a cell of a contact sheet, beside a plain mesh
  expect_exit 0 "$R" --size 96x96 "$DATA/formats/draco/bunny_gltf.drc" "$LOCAL/spot.obj" -o "$T/draco_sheet.png"
fi

# bad input: exit 3 and no output file; unwritable output: exit 4
printf 'v 0 0 0\nf 1 2 3\n' > "$T/bad.obj"
expect_exit 3 "$R" "$T/bad.obj" -o "$T/never.png"
check "no partial output" test ! -e "$T/never.png"
expect_exit 4 "$R" "$LOCAL/spot.obj" --size 32x32 -o "$T/no/such/dir/x.png"
check "no temp files left" test -z "$(ls -A "$T" | grep '^\.')"
finish
