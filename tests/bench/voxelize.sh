#!/bin/bash
# Solid voxelization benchmark (issue 15): cg-voxelize --solid against
# OpenVDB's route, meshToLevelSet + sdfInteriorMask (vdb_peer solid), on the
# same mesh and voxel, whole process each, and the voxels compared one by
# one.  Run on demand, never in ctest:
#
#   tests/bench/voxelize.sh BINDIR [--peer VDB_PEER] [--meshes "M1 M2 .."] [--sizes "256 512 1024"]
#                           [--threads T] [--runs R] [--keep DIR]
#
# BINDIR is a cg build directory (cg-voxelize); vdb_peer defaults to
# BINDIR/tests/bench/vdb_peer (configure with -DCG_BENCH=ON), else
# $VDB_PEER.  The corpus is $CG_DATA, else ../shared/data.
#
# Bars of the issue (printed, never asserted): the OpenVDB route's whole
# process / cg-voxelize's >= 5; occupied voxels within 1% of OpenVDB's
# interior mask on closed meshes.
set -u

here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
usage() { sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }

[ $# -ge 1 ] || usage
case $1 in -h|--help) usage ;; esac
bindir=$1; shift
peer=${VDB_PEER:-}
data=${CG_DATA:-$repo/../shared/data}
meshes=""
sizes="256 512 1024"
threads=2
runs=1
keep=""
while [ $# -gt 0 ]; do
  case $1 in
    --peer) peer=$2; shift 2 ;;
    --meshes) meshes=$2; shift 2 ;;
    --sizes) sizes=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --keep) keep=$2; shift 2 ;;
    -h|--help) usage ;;
    *) echo "voxelize.sh: unknown argument $1" >&2; usage ;;
  esac
done
[ -n "$peer" ] || peer=$bindir/tests/bench/vdb_peer
[ -x "$peer" ] || { echo "voxelize.sh: no vdb_peer at $peer (cmake -DCG_BENCH=ON; or --peer PATH)" >&2; exit 2; }
vox=$bindir/cg-voxelize
[ -x "$vox" ] || { echo "voxelize.sh: no cg-voxelize in $bindir" >&2; exit 2; }
command -v jq >/dev/null || { echo "voxelize.sh: needs jq" >&2; exit 2; }
# the closed scans of the corpus (MANIFEST.md): the bunny (75,408
# triangles), the armadillo (86,482), the dragon (871,414; closed once its
# duplicate positions are welded); and the open scan of the bunny (five
# holes: cg takes the winding numbers there, OpenVDB's sign is its guess)
if [ -z "$meshes" ]; then
  meshes="$data/scans/cgal_bunny00_closed.off $data/more/scans/igl_armadillo.obj $data/large/stanford_dragon_vrip.ply"
  meshes="$meshes $data/scans/stanford_bunny_bun_zipper.ply"
fi
if [ -n "$keep" ]; then
  work=$keep; mkdir -p "$work" || exit 2
else
  work=$(mktemp -d "${TMPDIR:-/tmp}/cg-voxelize.XXXXXX") || exit 2
  trap 'rm -rf "$work"' EXIT
fi
export TBB_NUM_THREADS=$threads
. "$here/bench_lib.bash"   # timed, ratio

echo "# solid voxelization benchmark  $(date -u +%FT%TZ)  threads=$threads runs=$runs"
echo "# vdb_proc = whole vdb_peer solid process (read + meshToLevelSet, half-width 3 + sdfInteriorMask);"
echo "# vdb_s = its meshToLevelSet + sdfInteriorMask in process; cg_proc = whole cg-voxelize --solid process"
echo "# (read + voxelize + write .vdb); ratio = vdb_proc / cg_proc (bar >= 5); diff = voxels in one set only, % of OpenVDB's"
echo
printf '%-26s %5s %-8s %9s %9s %9s %7s %12s %12s %8s\n' mesh N method vdb_proc vdb_s cg_proc ratio vdb_inside cg_occupied diff%
for m in $meshes; do
  [ -e "$m" ] || { echo "voxelize.sh: $m: no such mesh" >&2; continue; }
  name=$(basename "$m")
  for n in $sizes; do
    cg=$(timed "$vox" "$m" --solid --resolution "$n" --threads "$threads" --json -o "$work/cg.vdb")
    method=-; occ=-
    if [ "$cg" != - ]; then
      method=$(jq -r .method "$work/last.out"); occ=$(jq -r .occupied_voxels "$work/last.out")
    fi
    vdb=$(timed "$peer" solid "$m" "$n" --threads "$threads")
    vdb_s=-; inside=-
    [ "$vdb" != - ] && vdb_s=$(jq -r .seconds "$work/last.out") && inside=$(jq -r .inside_voxels "$work/last.out")
    diff=-
    if [ "$cg" != - ] && [ "$vdb" != - ] && "$peer" solid "$m" "$n" --threads "$threads" --against "$work/cg.vdb" >"$work/cmp.json" 2>/dev/null; then
      diff=$(jq -r '(.only_ours + .only_openvdb) / .inside_voxels * 100 | . * 1000 | round / 1000' "$work/cmp.json")
    fi
    printf '%-26s %5s %-8s %9s %9s %9s %7s %12s %12s %8s\n' "$name" "$n" "$method" "$vdb" "$vdb_s" "$cg" \
      "$(ratio "$vdb" "$cg")" "$inside" "$occ" "$diff"
  done
done
