#!/bin/bash
# Volume benchmark (issue 14): cg-sdf / cg-contour against OpenVDB
# (tests/bench/peers/vdb_peer.cpp) and VTK's Flying Edges
# (tests/bench/peers/vtk_flying_edges.py).  Run on demand, never in ctest:
#
#   tests/bench/volume.sh BINDIR [--peer VDB_PEER] [--meshes "M1 M2 .."] [--sizes "128 256 512"]
#                         [--band W] [--threads T] [--runs R] [--dense N | --no-dense]
#                         [--no-contour] [--keep DIR]
#
# BINDIR is a cg build directory: cg-sdf, cg-contour and cg-info are looked
# for there (each one missing drops its columns: with none, only the peers
# run).  vdb_peer defaults to BINDIR/tests/bench/vdb_peer (configure BINDIR
# with -DCG_BENCH=ON), else $VDB_PEER.  The corpus is $CG_DATA, else
# ../shared/data next to the repository.  See tests/bench/README.md.
#
# Bars of the issue (printed, never asserted): OpenVDB meshToLevelSet time /
# cg-sdf time >= 2 at every N; RMS field difference < 0.1 voxel near the
# surface; contouring at least as fast as volumeToMesh and Flying Edges on a
# dense 512^3 grid; cg bytes per active voxel <= OpenVDB's.
set -u

here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
usage() { sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }

[ $# -ge 1 ] || usage
case $1 in -h|--help) usage ;; esac
bindir=$1; shift
peer=${VDB_PEER:-}
data=${CG_DATA:-$repo/../shared/data}
meshes=""
sizes="128 256 512"
band=3
threads=2
runs=1
dense=512
contour=1
keep=""
while [ $# -gt 0 ]; do
  case $1 in
    --peer) peer=$2; shift 2 ;;
    --meshes) meshes=$2; shift 2 ;;
    --sizes) sizes=$2; shift 2 ;;
    --band) band=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --dense) dense=$2; shift 2 ;;
    --no-dense) dense=0; shift ;;
    --no-contour) contour=0; shift ;;
    --keep) keep=$2; shift 2 ;;
    -h|--help) usage ;;
    *) echo "volume.sh: unknown argument $1" >&2; usage ;;
  esac
done
[ -n "$peer" ] || peer=$bindir/tests/bench/vdb_peer
if [ ! -x "$peer" ]; then
  echo "volume.sh: no vdb_peer at $peer (cmake -DCG_BENCH=ON, build target vdb_peer; or --peer PATH)" >&2
  exit 2
fi
command -v jq >/dev/null || { echo "volume.sh: needs jq" >&2; exit 2; }
vtkpy=/usr/bin/python3   # python3-vtk9 is installed for the system python
vtk_ok=0
"$vtkpy" -c 'import vtk, numpy' 2>/dev/null && vtk_ok=1

# The corpus scans (MANIFEST.md): the closed bunny (75,408 triangles), the
# armadillo (libigl's decimation, 86,482: the full-res one is not in the
# corpus), the dragon (871,414).
if [ -z "$meshes" ]; then
  meshes="$data/scans/cgal_bunny00_closed.off $data/more/scans/igl_armadillo.obj $data/large/stanford_dragon_vrip.ply"
fi

sdf=$bindir/cg-sdf; [ -x "$sdf" ] || sdf=""
con=$bindir/cg-contour; [ -x "$con" ] || con=""
info=$bindir/cg-info; [ -x "$info" ] || info=""

if [ -n "$keep" ]; then
  work=$keep; mkdir -p "$work" || exit 2
else
  work=$(mktemp -d "${TMPDIR:-/tmp}/cg-volume.XXXXXX") || exit 2
  trap 'rm -rf "$work"' EXIT
fi

export TBB_NUM_THREADS=$threads OMP_NUM_THREADS=$threads CG_THREADS=$threads

. "$here/bench_lib.bash"   # timed, ratio
# best in-process figure of vdb_peer: runs it $runs times, keeps the JSON of
# the run with the smallest "seconds" in $work/peer.json
peer_best() {
  local r s best="" ok=1
  for ((r = 0; r < runs; r++)); do
    if ! "$peer" "$@" >"$work/peer1.json" 2>"$work/last.err"; then ok=0; break; fi
    s=$(jq -r .seconds "$work/peer1.json")
    if [ -z "$best" ] || awk "BEGIN{exit !($s < $best)}"; then best=$s; cp "$work/peer1.json" "$work/peer.json"; fi
  done
  if [ $ok = 0 ]; then sed 's/^/    | /' "$work/last.err" | head -3 >&2; return 1; fi
}
# best in-process contouring time of cg-contour ("contour_seconds" of --json)
cg_contour_in() {
  local r s best="-"
  for ((r = 0; r < runs; r++)); do
    s=$("$con" "$1" -o "$work/cg_in.ply" --json 2>/dev/null | jq -r .contour_seconds) || s=""
    [ -n "$s" ] && [ "$s" != null ] || continue
    if [ "$best" = "-" ] || awk "BEGIN{exit !($s < $best)}"; then best=$s; fi
  done
  rm -f "$work/cg_in.ply"
  echo "$best"
}
# bytes per active voxel of cg's grid, from cg-info --json (any key holding
# "bytes_per_active"), "-" when cg-info or the field is absent
cg_bpa() {
  [ -n "$info" ] || { echo "-"; return; }
  "$info" "$1" --json 2>/dev/null |
    jq -r '[.. | objects | to_entries[] | select(.key | test("bytes_per_active")) | .value] | first // "-"' 2>/dev/null || echo "-"
}

echo "# volume benchmark  $(date -u +%FT%TZ)  threads=$threads band=$band runs=$runs"
echo "# peer: $peer (OpenVDB meshToLevelSet/volumeToMesh; VTK: $([ $vtk_ok = 1 ] && echo "python3-vtk9" || echo "absent (apt-get install python3-vtk9)"))"
echo "# cg: sdf=${sdf:-absent} contour=${con:-absent} info=${info:-absent}"
echo "# vdb_s = meshToLevelSet alone (in process, mesh already read); vdb_proc = whole vdb_peer process (read + build + write);"
echo "# cg_s = whole cg-sdf process (read + build + write); ratio = vdb_s / cg_s (bar >= 2); rms = |cg - vdb| RMS in voxels"
echo "# over OpenVDB's active voxels with |d| < 1 voxel (bar < 0.1); sign = fraction of sign disagreements where |d| > 0.5 voxel"
echo
printf '%-26s %5s %9s %9s %9s %7s %10s %10s %12s %8s %9s\n' mesh N vdb_s vdb_proc cg_s ratio vdb_B/act cg_B/act vdb_active rms sign

lsets=""
for m in $meshes; do
  if [ ! -r "$m" ]; then echo "volume.sh: missing mesh $m" >&2; continue; fi
  name=$(basename "${m%.*}")
  for n in $sizes; do
    out=$work/$name.$n.vdb
    if ! peer_best tolevelset "$m" "$n" --band "$band" --threads "$threads"; then
      printf '%-26s %5s %9s\n' "$name" "$n" "failed"; continue
    fi
    vj=$work/peer.json
    vs=$(jq -r .seconds "$vj"); vb=$(jq -r .bytes_per_active "$vj"); va=$(jq -r .active_voxels "$vj")
    vp=$(timed "$peer" tolevelset "$m" "$n" --band "$band" --threads "$threads" -o "$out")
    lsets="$lsets $out"
    cs="-"; cb="-"; rms="-"; sgn="-"
    if [ -n "$sdf" ]; then
      cout=$work/$name.$n.cg.vdb
      cs=$(timed "$sdf" "$m" --resolution "$n" --band "$band" -o "$cout")
      if [ "$cs" != "-" ] && [ -s "$cout" ]; then
        cb=$(cg_bpa "$cout")
        if "$peer" compare "$out" "$cout" --threads "$threads" >"$work/cmp.json" 2>"$work/last.err"; then
          rms=$(jq -r '.rms_voxels | . * 10000 | round / 10000' "$work/cmp.json")
          sgn=$(jq -r '.sign_disagree_fraction' "$work/cmp.json")
          jq -r 'if ((.voxel_a - .voxel_b) | fabs) > 0.01 * .voxel_a then
                   "    | note: voxel sizes differ (openvdb \(.voxel_a), cg \(.voxel_b)); rms is in OpenVDB voxels" else empty end' \
            "$work/cmp.json" >&2
        else
          sed 's/^/    | compare: /' "$work/last.err" | head -2 >&2
        fi
      fi
    fi
    printf '%-26s %5s %9s %9s %9s %7s %10s %10s %12s %8s %9s\n' "$name" "$n" "$vs" "$vp" "$cs" "$(ratio "$vs" "$cs")" \
      "$vb" "$cb" "$va" "$rms" "$sgn"
  done
done

if [ $contour = 1 ]; then
  echo
  echo "# contouring OpenVDB's level sets at iso 0: vdb_s = volumeToMesh alone (in process); vdb_proc = whole vdb_peer"
  echo "# tomesh process (read + contour + write PLY); cg_s = whole cg-contour process; cg_in = cg's contouring alone"
  echo "# (in process, contour_seconds); ratio_in = vdb_s / cg_in (the bar: >= 1); ratio_p = vdb_proc / cg_s"
  printf '%-32s %9s %9s %9s %9s %8s %7s %11s %11s\n' grid vdb_s vdb_proc cg_in cg_s ratio_in ratio_p vdb_tris vdb_tri/s
  for g in $lsets; do
    [ -s "$g" ] || continue
    if ! peer_best tomesh "$g" --threads "$threads"; then printf '%-32s failed\n' "$(basename "$g")"; continue; fi
    vs=$(jq -r .seconds "$work/peer.json"); vt=$(jq -r .triangles "$work/peer.json"); vr=$(jq -r .triangles_per_second "$work/peer.json")
    vp=$(timed "$peer" tomesh "$g" --threads "$threads" -o "$work/vdb_mesh.ply")
    cs="-"; ci="-"
    [ -n "$con" ] && cs=$(timed "$con" "$g" -o "$work/cg_mesh.ply") && ci=$(cg_contour_in "$g")
    printf '%-32s %9s %9s %9s %9s %8s %7s %11s %11s\n' "$(basename "$g")" "$vs" "$vp" "$ci" "$cs" "$(ratio "$vs" "$ci")" \
      "$(ratio "$vp" "$cs")" "$vt" "$vr"
  done
fi

if [ "$dense" -gt 0 ] 2>/dev/null; then
  echo
  echo "# dense ${dense}^3 grid (vdb_peer dense/raw: gyroid + ripple + bubble, every voxel active; iso 0)"
  echo "# vtk_s = vtkFlyingEdges3D Update() alone on the in-memory image; vdb_s = volumeToMesh alone; cg_s = whole cg-contour process"
  dv=$work/dense$dense.vdb; dr=$work/dense$dense.raw
  "$peer" dense "$dense" -o "$dv" --threads "$threads" >"$work/dense.json" || { echo "volume.sh: vdb_peer dense failed" >&2; exit 1; }
  echo "# grid: $(jq -c '{active_voxels, bytes_per_active}' "$work/dense.json")"
  vtks="-"; vtkv="-"; vtkt="-"
  if [ $vtk_ok = 1 ]; then
    "$peer" raw "$dense" -o "$dr" --threads "$threads" >/dev/null || { echo "volume.sh: vdb_peer raw failed" >&2; exit 1; }
    if "$vtkpy" "$here/peers/vtk_flying_edges.py" "$dr" "$dense" --threads "$threads" >"$work/vtk.json" 2>"$work/last.err"; then
      vtks=$(jq -r .seconds "$work/vtk.json"); vtkv=$(jq -r .voxels_per_second "$work/vtk.json"); vtkt=$(jq -r .triangles "$work/vtk.json")
    else
      sed 's/^/    | vtk: /' "$work/last.err" | head -3 >&2
    fi
    rm -f "$dr"
  fi
  vs="-"; vt="-"
  if peer_best tomesh "$dv" --threads "$threads"; then
    vs=$(jq -r .seconds "$work/peer.json"); vt=$(jq -r .triangles "$work/peer.json")
  fi
  cs="-"; ci="-"
  [ -n "$con" ] && cs=$(timed "$con" "$dv" -o "$work/cg_dense.ply") && ci=$(cg_contour_in "$dv")
  echo "# cg_in = cg's contouring alone (contour_seconds), the figure comparable to vtk_s and vdb_s"
  printf '%-10s %9s %14s %11s %9s %11s %9s %9s %9s %9s\n' tool vtk_s vtk_voxels/s vtk_tris vdb_s vdb_tris cg_in cg_s vtk/cg_in vdb/cg_in
  printf '%-10s %9s %14s %11s %9s %11s %9s %9s %9s %9s\n' "dense$dense" "$vtks" "$vtkv" "$vtkt" "$vs" "$vt" "$ci" "$cs" \
    "$(ratio "$vtks" "$ci")" "$(ratio "$vs" "$ci")"
  rm -f "$work/cg_dense.ply"
fi
