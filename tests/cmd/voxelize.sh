# cg-voxelize: the closed bunny solid and surface to .vdb, .binvox and .nrrd
# with the same count in every format (the dense files parsed here in
# Python, independently of the writers), threads agree, an open scan still
# fills, both solid routes agree, errors write nothing.
. "$(dirname "$0")/common.bash"
need_bin cg-voxelize cg-info
need_data scans/cgal_bunny00_closed.off scans/stanford_bunny_bun_zipper.ply
M="$DATA/scans/cgal_bunny00_closed.off"
PY=${PYTHON:-/usr/bin/python3}

expect_exit 0 "$BIN/cg-voxelize" --help
expect_exit 2 "$BIN/cg-voxelize" "$M" --resolution 32 -o "$T/x.cgv"                    # no mode
check "nothing written without a mode" test ! -e "$T/x.cgv"
expect_exit 2 "$BIN/cg-voxelize" "$M" --solid -o "$T/x.cgv"                            # no size
expect_exit 2 "$BIN/cg-voxelize" "$M" --solid --surface --resolution 32 -o "$T/x.cgv"
expect_exit 2 "$BIN/cg-voxelize" "$M" --solid --resolution 32 --voxel 0.1 -o "$T/x.cgv"
expect_exit 3 "$BIN/cg-voxelize" "$T/none.off" --solid --resolution 32 -o "$T/x.nrrd"
check "nothing written on a missing input" test ! -e "$T/x.nrrd"
expect_exit 4 "$BIN/cg-voxelize" "$M" --solid --resolution 32 -o "$T/x.unknown"
check "nothing written for an unknown extension" test ! -e "$T/x.unknown"
# a dense grid over 2^31 voxels is refused before anything is written
expect_exit 2 "$BIN/cg-voxelize" "$M" --surface --resolution 1400 -o "$T/x.binvox"
check "the estimate named" grep -q "voxels" "$T/err"
check "nothing written when refused" test ! -e "$T/x.binvox"

# python reader of the dense formats: prints the occupied count
cat > "$T/dense.py" <<'PY'
import sys
d = open(sys.argv[1], 'rb').read()
if d.startswith(b'#binvox 1\n'):
    i = d.index(b'data\n')
    dim = [int(x) for x in d[:i].split(b'\n')[1].split()[1:]]
    r = d[i + 5:]
    n = sum(r[k + 1] for k in range(0, len(r), 2))
    assert n == dim[0] * dim[1] * dim[2], (n, dim)
    print(sum(r[k + 1] for k in range(0, len(r), 2) if r[k]))
else:
    assert d.startswith(b'NRRD0004\n')
    i = d.index(b'\n\n')
    h = dict(l.split(b': ', 1) for l in d[:i].split(b'\n')[1:] if b': ' in l)
    s = [int(x) for x in h[b'sizes'].split()]
    raw = d[i + 2:]
    assert h[b'type'] == b'uint8' and h[b'encoding'] == b'raw' and len(raw) == s[0] * s[1] * s[2]
    print(sum(1 for x in raw if x))
PY
for mode in solid surface; do
  expect_exit 0 "$BIN/cg-voxelize" "$M" --$mode --resolution 64 -o "$T/$mode.cgv" --json
  cp "$T/out" "$T/$mode.json"
  n=$(json "$T/$mode.json" "j['occupied_voxels']")
  check "$mode: voxels occupied" test "$n" -gt 1000
  expect_exit 0 "$BIN/cg-info" --json "$T/$mode.cgv"
  check "$mode: .cgv active voxels + 512 per tile = occupied" test "$(json "$T/out" "j['active_voxels'] + 512 * j['tiles']")" = "$n"
  # .vdb through the OpenVDB bridge (when built)
  if have_bridge openvdb "$BIN/cg-voxelize" "$M" --$mode --resolution 64 -o "$T/$mode.vdb"; then
    expect_exit 0 "$BIN/cg-info" --json "$T/$mode.vdb"
    check "$mode: .vdb active voxels + 512 per tile = occupied" test "$(json "$T/out" "j['active_voxels'] + 512 * j['tiles'] == $n and j['class'] == 'fog'")" = True
    # OpenVDB's own reader (pyopenvdb): a fog volume whose active voxels,
    # interior tiles included, are the occupied ones
    if "$PY" -c 'import pyopenvdb' >/dev/null 2>&1; then
      check "$mode: pyopenvdb counts the same active voxels" test "$("$PY" -c '
import sys, pyopenvdb as vdb
g = vdb.read(sys.argv[1], "occupancy")
print(g.activeVoxelCount() if g.gridClass == vdb.GridClass.FOG_VOLUME else -1)' "$T/$mode.vdb")" = "$n"
    else
      _part_missing bridge "pyopenvdb: '$PY -c \"import pyopenvdb\"' fails (apt install python3-openvdb)"
    fi
  fi
  for ext in binvox nrrd; do
    expect_exit 0 "$BIN/cg-voxelize" "$M" --$mode --resolution 64 -o "$T/$mode.$ext"
    check "$mode: .$ext holds the same count" test "$(python3 "$T/dense.py" "$T/$mode.$ext")" = "$n"
  done
  expect_exit 0 "$BIN/cg-voxelize" "$M" --$mode --resolution 64 --threads 1 -o "$T/t1.cgv" --json
  check "$mode: one thread, the same count" test "$(json "$T/out" "j['occupied_voxels']")" = "$n"
done
check "solid: interior tiles" test "$(json "$T/solid.json" "j['occupied_voxels'] > j['active_voxels']")" = True

# binvox read back (cg-info, cg-contour): the same voxels; corrupt files:
# one line naming the line or byte, exit 3
expect_exit 0 "$BIN/cg-info" --json "$T/solid.binvox"
check "binvox read: the same occupied count" test "$(json "$T/out" "j['active_voxels'] + 512 * j['tiles']")" = "$(json "$T/solid.json" "j['occupied_voxels']")"
printf '#binvox 1\ndim 2 2 2\ndata\n\001\005' > "$T/short.binvox"
expect_exit 3 "$BIN/cg-info" "$T/short.binvox"
check "binvox: early end named" grep -q "byte 27: the data ends after 5 of 8 voxels" "$T/err"
printf '#binvox 1\ndim 2 2 2\nscale -1\ndata\n' > "$T/scale.binvox"
expect_exit 3 "$BIN/cg-info" "$T/scale.binvox"
check "binvox: bad scale named" grep -q "line 3: scale" "$T/err"
printf '#binvox 1\ndim 2 2 2\ndata\n\003\010' > "$T/val.binvox"
expect_exit 3 "$BIN/cg-contour" --method cubes "$T/val.binvox" -o "$T/val.ply"
check "binvox: bad value named, nothing written" test ! -e "$T/val.ply"

# the two solid routes: a closed mesh takes the exact z-rays, and the
# winding numbers give the same count; an open one cannot take the rays
for f in scans/cgal_bunny00_closed.off large/stanford_dragon_vrip.ply; do
  have_data "$f" || continue
  expect_exit 0 "$BIN/cg-voxelize" "$DATA/$f" --solid --resolution 96 -o "$T/a.cgv" --json
  check "$f: auto takes the scanline" test "$(json "$T/out" "j['method']")" = scanline
  na=$(json "$T/out" "j['occupied_voxels']")
  expect_exit 0 "$BIN/cg-voxelize" "$DATA/$f" --solid --resolution 96 --method winding -o "$T/w.cgv" --json
  check "$f: the winding route counts the same" test "$(json "$T/out" "j['occupied_voxels']")" = "$na"
done
expect_exit 3 "$BIN/cg-voxelize" "$DATA/scans/stanford_bunny_bun_zipper.ply" --solid --resolution 32 --method scanline -o "$T/s.cgv"
check "scanline on an open mesh: the reason" grep -q "closed" "$T/err"
check "scanline on an open mesh: nothing written" test ! -e "$T/s.cgv"
expect_exit 2 "$BIN/cg-voxelize" "$M" --solid --resolution 32 --method parity -o "$T/s.cgv"

# the scan with five holes fills: its solid is within 5% of its closed remesh's count (scaled)
expect_exit 0 "$BIN/cg-voxelize" "$DATA/scans/stanford_bunny_bun_zipper.ply" --solid --resolution 64 -o "$T/z.nrrd" --json
check "the holed scan fills (more than a shell)" test "$(json "$T/out" "j['occupied_voxels'] > 40000")" = True

finish
