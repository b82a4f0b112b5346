# cg-render with volumes: a .cgv input, a volume stream on stdin, --volume
# beside a mesh (one picture, one depth buffer), --iso, errors.  The volumes
# come from cg-sdf; without it the test is skipped.
. "$(dirname "$0")/common.bash"
R="$BIN/cg-render"
need_bin cg-render
[ -x "$BIN/cg-sdf" ] || skip "cg-sdf not built: no command makes a .cgv yet"
"$BIN/cg-sdf" 'sphere(1)' --resolution 48 -o "$T/ball.cgv" >/dev/null 2>&1 || skip "cg-sdf cannot write a .cgv"
"$BIN/cg-sdf" 'translate(0,0,0.9,sphere(0.35))' --voxel 0.02 -o "$T/bead.cgv" >/dev/null 2>&1 ||
  skip "cg-sdf cannot write a .cgv"

# fraction of covered pixels (alpha > 0) of an RGBA picture
cov() { python3 -c "import cgpng,sys; i=cgpng.read(sys.argv[1]); print(sum(cgpng.mask(i))/(i.w*i.h))" "$1"; }

# a volume input: framed, a ball in the middle
expect_exit 0 "$R" --size 96x96 --transparent "$T/ball.cgv" -o "$T/v.png"
c=$(cov "$T/v.png")
check "ball covers a disc ($c)" python3 -c "import sys; sys.exit(not 0.45 < $c < 0.75)"
check "centre covered, corner not" python3 -c "
import cgpng; i = cgpng.read('$T/v.png'); assert i.pixel(48, 48)[3] == 255 and i.pixel(0, 0)[3] == 0"

# stdin: the same picture; --volume with no input: the same picture
expect_exit 0 sh -c "'$R' --size 96x96 --transparent < '$T/ball.cgv' > '$T/s.png'"
check "volume stream on stdin" cmp -s "$T/v.png" "$T/s.png"
expect_exit 0 "$R" --size 96x96 --transparent --volume "$T/ball.cgv" -o "$T/n.png"
check "--volume alone" cmp -s "$T/v.png" "$T/n.png"

# a larger iso: a larger ball (the framing is the volume's, unchanged)
expect_exit 0 "$R" --size 96x96 --transparent --iso 0.08 "$T/ball.cgv" -o "$T/i.png"
ci=$(cov "$T/i.png")
check "--iso grows the ball ($c -> $ci)" python3 -c "import sys; sys.exit(not $ci > $c + 0.02)"

# a mesh and a volume in one picture: the red bead pokes out of the ball
# mesh where it is nearer, and is hidden where it is inside
if [ -x "$BIN/cg-contour" ] && "$BIN/cg-contour" "$T/ball.cgv" -o "$T/ball.ply" >/dev/null 2>&1; then
  expect_exit 0 "$R" --size 128x128 --view front "$T/ball.ply" --volume "$T/bead.cgv" --volume-color red -o "$T/mv.png"
  check "bead in front of the ball, ball around it" python3 -c "
import cgpng
a = cgpng.read('$T/mv.png')
r, g, _ = a.rgb(64, 64); assert r > g + 60, a.rgb(64, 64)       # the bead at the centre
blue = sum(1 for y in range(a.h) for x in range(a.w) if a.rgb(x, y)[2] > a.rgb(x, y)[0] + 15)
assert blue > 0.2 * a.w * a.h, blue                              # the grey-blue ball around it
red = sum(1 for y in range(a.h) for x in range(a.w) if a.rgb(x, y)[0] > a.rgb(x, y)[1] + 60)
assert 0.02 * a.w * a.h < red < 0.25 * a.w * a.h, red"
  # the bead's far half is inside the ball: in a back view the bead is hidden
  expect_exit 0 "$R" --size 128x128 --view back "$T/ball.ply" --volume "$T/bead.cgv" --volume-color red -o "$T/mb.png"
  check "bead hidden behind the ball" python3 -c "
import cgpng
a = cgpng.read('$T/mb.png')
assert not any(a.rgb(x, y)[0] > a.rgb(x, y)[1] + 60 for y in range(a.h) for x in range(a.w))"
  # a sheet of a mesh and a volume
  expect_exit 0 "$R" --size 64x64 --grid "$T/ball.ply" "$T/ball.cgv" -o "$T/g.png"
else
  _part_missing bridge "cg-contour not built or failing: mesh + volume parts skipped"
fi

# depth and normal images with a volume
expect_exit 0 "$R" --size 64x64 "$T/ball.cgv" --depth "$T/d.png" --normals "$T/nn.png" -o "$T/x.png"
check "depth image written" test -s "$T/d.png"

# errors
expect_exit 3 "$R" --volume "$T/missing.cgv" -o "$T/x.png"
expect_exit 2 "$R" --iso nope "$T/ball.cgv" -o "$T/x.png"
expect_exit 2 "$R" --volume-color nope "$T/ball.cgv" -o "$T/x.png"
head -c 100 "$T/ball.cgv" > "$T/cut.cgv"
expect_exit 3 "$R" "$T/cut.cgv" -o "$T/x.png"
finish
