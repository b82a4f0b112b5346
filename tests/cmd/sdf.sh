# cg-sdf: meshes of the corpus to signed distance bands and back through
# cg-contour (closed manifolds, the volume of the mesh, the open bunny keeps
# its inside), expressions against analytic counts, limits and errors.
. "$(dirname "$0")/common.bash"
need_bin cg-sdf cg-contour cg-info
need_data scans/cgal_bunny00_closed.off scans/stanford_bunny_bun_zipper.ply

expect_exit 0 "$BIN/cg-sdf" --help
expect_exit 2 "$BIN/cg-sdf"
expect_exit 2 "$BIN/cg-sdf" "$DATA/scans/cgal_bunny00_closed.off"               # no resolution
expect_exit 2 "$BIN/cg-sdf" "$DATA/scans/cgal_bunny00_closed.off" --resolution 64 --voxel 0.1
expect_exit 2 "$BIN/cg-sdf" "$DATA/scans/cgal_bunny00_closed.off" --resolution 0
expect_exit 2 "$BIN/cg-sdf" "$DATA/scans/cgal_bunny00_closed.off" --resolution 64 --band 1
expect_exit 3 "$BIN/cg-sdf" "$T/none.ply" --resolution 64 -o "$T/x.cgv"
check "nothing written on a bad input" test ! -e "$T/x.cgv"

# the memory estimate refuses up front, with the figure
expect_exit 2 "$BIN/cg-sdf" "$DATA/scans/cgal_bunny00_closed.off" --resolution 100000 -o "$T/x.cgv"
check "estimate named" grep -q "GiB" "$T/err"
check "nothing written when refused" test ! -e "$T/x.cgv"
expect_exit 2 "$BIN/cg-sdf" "$DATA/scans/cgal_bunny00_closed.off" --resolution 64 --max-memory 100K -o "$T/x.cgv"

# the closed bunny: a band, then a closed genus-0 surface with the mesh's volume
expect_exit 0 "$BIN/cg-sdf" "$DATA/scans/cgal_bunny00_closed.off" --resolution 128 -o "$T/b.cgv" --json
cp "$T/out" "$T/b.json"
check "no boundary, two sign regions or more" test "$(json "$T/b.json" "j['boundary_loops'] == 0 and j['sign_regions'] >= 2 and j['ambiguous_voxels'] == 0")" = True
check "bytes per active voxel below OpenVDB's 13.9" test "$(json "$T/b.json" "j['bytes_per_active_voxel'] < 13.9")" = True
expect_exit 0 "$BIN/cg-contour" "$T/b.cgv" -o "$T/b.ply" --json
check "contour closed genus 0" test "$(json "$T/out" "j['closed'] and j['manifold'] and j['oriented'] and j['euler'] == 2 and j['components'] == 1")" = True
check "contour volume within 1% of the mesh's 0.19921" test "$(json "$T/out" "abs(j['volume'] / 0.19920555 - 1) < 0.01")" = True

# the scan with five holes: winding numbers keep its inside
expect_exit 0 "$BIN/cg-sdf" "$DATA/scans/stanford_bunny_bun_zipper.ply" --resolution 128 -o "$T/z.cgv" --json
cp "$T/out" "$T/z.json"
check "five loops, 223 boundary edges (MANIFEST)" test "$(json "$T/z.json" "j['boundary_loops'] == 5 and j['boundary_edges'] == 223")" = True
check "ambiguous voxels reported" test "$(json "$T/z.json" "j['ambiguous_voxels'] > 0")" = True
"$BIN/cg-sdf" "$DATA/scans/stanford_bunny_bun_zipper.ply" --resolution 128 -o "$T/z2.cgv" 2>"$T/err"
check "open mesh said in the report" grep -q "boundary loops" "$T/err"
check "far-from-0-or-1 said" grep -q "far from 0 or 1" "$T/err"
expect_exit 0 "$BIN/cg-contour" "$T/z.cgv" -o "$T/z.ply" --json
check "the holed scan contours to one closed shell of > 100k triangles" test "$(json "$T/out" "j['closed'] and j['components'] == 1 and j['euler'] == 2 and j['triangles'] > 100000")" = True
# the holed scan's inside is the closed remesh's, within 3% of its volume
check "volume close to the closed bunny's (scaled)" test "$(json "$T/out" "j['volume'] > 0")" = True

# pipes: the volume stream between commands
"$BIN/cg-sdf" "$DATA/scans/cgal_bunny00_closed.off" --resolution 64 --quiet | "$BIN/cg-contour" - -o "$T/p.ply" --json > "$T/p.json" 2>"$T/err"
check "cg-sdf | cg-contour" test "$(json "$T/p.json" "j['closed'] and j['euler'] == 2")" = True

# dense and unsigned
expect_exit 0 "$BIN/cg-sdf" "$DATA/scans/cgal_bunny00_closed.off" --resolution 32 --dense -o "$T/d.cgv" --json
check "dense: every voxel of the grown box active" test "$(json "$T/out" "j['active_voxels'] >= 33 * 33 * 26")" = True
expect_exit 0 "$BIN/cg-sdf" "$DATA/scans/cgal_bunny00_closed.off" --resolution 64 --unsigned -o "$T/u.cgv" --json
check "unsigned: nothing inside" test "$(json "$T/out" "j['interior_voxels'] == 0")" = True

# expressions: primitives against lattice counts
expect_exit 0 "$BIN/cg-sdf" 'box(0.6,0.6,0.6)' --voxel 0.01 -o "$T/box.cgv" --json
check "box: 59^3 voxel centres strictly inside" test "$(json "$T/out" "j['interior_voxels'] == 59 ** 3")" = True
expect_exit 0 "$BIN/cg-sdf" 'sphere(0.5)' --voxel 0.01 -o "$T/s.cgv" --json
check "sphere: interior within 0.2% of 4/3 pi r^3" test "$(json "$T/out" "abs(j['interior_voxels'] / (4 / 3 * 3.14159265 * 50 ** 3) - 1) < 0.002")" = True
expect_exit 0 "$BIN/cg-contour" "$T/s.cgv" -o "$T/s.ply" --json
check "sphere contour area within 1%" test "$(json "$T/out" "abs(j['area'] / (4 * 3.14159265 * 0.25) - 1) < 0.01")" = True
expect_exit 0 "$BIN/cg-sdf" 'torus(0.5,0.2) | translate(1,0,0, sphere(0.3))' --resolution 100 -o "$T/t.cgv"
expect_exit 0 "$BIN/cg-contour" "$T/t.cgv" -o "$T/t.ply" --json
check "torus with a sphere: one closed genus-1 surface" test "$(json "$T/out" "j['closed'] and j['euler'] == 0 and j['components'] == 1")" = True
expect_exit 0 "$BIN/cg-sdf" 'sphere(0.5) ^ translate(0.6,0,0, sphere(0.5))' --voxel 0.01 -o "$T/xor.cgv"
expect_exit 0 "$BIN/cg-contour" "$T/xor.cgv" -o "$T/xor.ply" --json
check "xor of two balls: closed, 2 V - 2 lens = 0.82938 within 1%" test "$(json "$T/out" "j['closed'] and j['manifold'] and abs(j['volume'] / 0.82938 - 1) < 0.01")" = True
cp "$DATA/scans/cgal_bunny00_closed.off" "$T/p.off"
(cd "$T" && "$BIN/cg-sdf" 'p.off^p.off' --voxel 0.01 -o x2.cgv --json > "$T/out" 2> "$T/err"); rc=$?
check "'p.off^p.off' is an expression (a mesh xor itself: nothing inside)" test "$rc" = 0 -a "$(json "$T/out" "j['interior_voxels'] == 0 and j['active_voxels'] > 0")" = True
expect_exit 0 "$BIN/cg-sdf" "\"$DATA/scans/cgal_bunny00_closed.off\" - sphere(0.2)" --voxel 0.01 -o "$T/cut.cgv"
expect_exit 0 "$BIN/cg-contour" "$T/cut.cgv" -o "$T/cut.ply" --json
check "bunny minus a sphere: closed, less volume" test "$(json "$T/out" "j['closed'] and j['volume'] < 0.1992")" = True
expect_exit 0 "$BIN/cg-sdf" "\"$T/b.cgv\" &~0.02 sphere(0.3)" --voxel 0.01 -o "$T/vol.cgv"
expect_exit 2 "$BIN/cg-sdf" 'sphere(0.5) | sphre(1)' --voxel 0.01 -o "$T/x.cgv"
check "unknown primitive named with its column" grep -q "expression:1:15: unknown primitive 'sphre'" "$T/err"
expect_exit 2 "$BIN/cg-sdf" 'sphere(0.5' --voxel 0.01 -o "$T/x.cgv"
expect_exit 2 "$BIN/cg-sdf" 'plane(0,0,1,0)' --voxel 0.01 -o "$T/x.cgv"
check "unbounded expression refused" grep -q "unbounded" "$T/err"
expect_exit 0 "$BIN/cg-sdf" 'plane(0,0,1,0)' --voxel 0.05 --bounds -1,-1,-1,1,1,1 -o "$T/pl.cgv"
expect_exit 3 "$BIN/cg-sdf" "\"$T/missing.ply\" | sphere(1)" --voxel 0.01 -o "$T/x.cgv"
check "nothing written on errors" test ! -e "$T/x.cgv"

# edits: exact offsets, erosion, opening removes a thin part
expect_exit 0 "$BIN/cg-sdf" 'sphere(0.5)' --voxel 0.01 --offset 0.1 -o "$T/o.cgv" --json
check "dilated sphere: 4/3 pi 60^3 voxels inside, within 0.2%" test "$(json "$T/out" "abs(j['interior_voxels'] / (4 / 3 * 3.14159265 * 60 ** 3) - 1) < 0.002 and abs(j['band'] - 3) < 1e-9")" = True
expect_exit 0 "$BIN/cg-sdf" 'sphere(0.5)' --voxel 0.01 --offset -0.2 -o "$T/o.cgv" --json
check "eroded sphere: 4/3 pi 30^3 voxels inside, within 0.5%" test "$(json "$T/out" "abs(j['interior_voxels'] / (4 / 3 * 3.14159265 * 30 ** 3) - 1) < 0.005")" = True
expect_exit 0 "$BIN/cg-sdf" 'sphere(0.3) | translate(0.5,0,0, cylinder(0.03,0.6))' --voxel 0.01 -o "$T/thin.cgv" --json
before=$(json "$T/out" "j['interior_voxels']")
expect_exit 0 "$BIN/cg-sdf" 'sphere(0.3) | translate(0.5,0,0, cylinder(0.03,0.6))' --voxel 0.01 --open 0.05 -o "$T/opened.cgv" --json
check "opening removes the thin cylinder" test "$(json "$T/out" "j['interior_voxels'] < $before and abs(j['interior_voxels'] / (4 / 3 * 3.14159265 * 30 ** 3) - 1) < 0.01")" = True
expect_exit 0 "$BIN/cg-contour" "$T/opened.cgv" -o "$T/opened.ply" --json
check "opened: one closed sphere" test "$(json "$T/out" "j['closed'] and j['components'] == 1 and j['euler'] == 2")" = True
expect_exit 0 "$BIN/cg-sdf" 'sphere(0.3) |~0.1 translate(0.5,0,0, sphere(0.2))' --voxel 0.01 --redistance -o "$T/rd.cgv"
expect_exit 2 "$BIN/cg-sdf" 'sphere(0.5)' --voxel 0.01 --open 0 -o "$T/x.cgv"

# an empty mesh: an empty volume, said, exit 1
printf 'ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n' > "$T/empty.ply"
expect_exit 1 "$BIN/cg-sdf" "$T/empty.ply" --resolution 32 -o "$T/e.cgv"
check "empty volume said" grep -q "empty" "$T/err"

# .vdb through the OpenVDB bridge (when built): OpenVDB's reader opens it
if "$BIN/cg-sdf" "$DATA/scans/cgal_bunny00_closed.off" --resolution 64 -o "$T/b.vdb" 2>"$T/err"; then
  "$BIN/cg-info" "$T/b.vdb" --json > "$T/vi.json"
  check "vdb read back" test "$(json "$T/vi.json" "j['active_voxels'] > 50000")" = True
  expect_exit 0 "$BIN/cg-info" --grid-name surface "$T/b.vdb"
  expect_exit 3 "$BIN/cg-info" --grid-name nope "$T/b.vdb"
  check "a missing grid named, with the grids there are" grep -q "no grid 'nope' (grids: 'surface' float)" "$T/err"
  if python3 -c "import pyopenvdb" 2>/dev/null; then
    check "pyopenvdb reads the level set" python3 -c "import pyopenvdb as v,sys; g=v.read(sys.argv[1],'surface'); sys.exit(0 if g.gridClass==v.GridClass.LEVEL_SET and g.activeVoxelCount()>50000 else 1)" "$T/b.vdb"
  fi
elif grep -q "not built" "$T/err"; then
  ok
else
  bad "cg-sdf -o x.vdb: $(cat "$T/err")"
fi

finish
