#!/usr/bin/env bash
# octree.sh BINDIR --peer VDB_PEER [--meshes "M.."] [--depths "8 9"]
#           [--threads T] [--runs R] [--error E]
# The adaptive octree (cg-octree, issue 15) against OpenVDB's tree of the
# same surface at the same finest voxel size (vdb_peer tree): build time
# and memory, per mesh and depth.  See tests/bench/README.md ("octree").
# Not run in CI: it takes a minute or two on a shared 2-core machine.
set -u
BIN=${1:?usage: octree.sh BINDIR --peer VDB_PEER [--meshes ...] [--depths ...] [--threads T] [--runs R]}
shift
PEER=
DATA=${CG_DATA:-$(cd "$(dirname "$0")/../.." && pwd)/../shared/data}
MESHES="scans/cgal_bunny00_closed.off more/scans/igl_armadillo.obj large/stanford_dragon_vrip.ply"
DEPTHS="8 9"
THREADS=2
RUNS=1
ERROR=
while [ $# -gt 0 ]; do
  case $1 in
    --peer) PEER=$2; shift 2 ;;
    --meshes) MESHES=$2; shift 2 ;;
    --depths) DEPTHS=$2; shift 2 ;;
    --threads) THREADS=$2; shift 2 ;;
    --runs) RUNS=$2; shift 2 ;;
    --error) ERROR="--error $2"; shift 2 ;;
    *) echo "octree.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[ -x "$BIN/cg-octree" ] || { echo "octree.sh: $BIN/cg-octree not built" >&2; exit 2; }
[ -n "$PEER" ] && [ -x "$PEER" ] || { echo "octree.sh: --peer PATH_TO_vdb_peer is required (a -DCG_BENCH=ON build)" >&2; exit 2; }
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT

# field FILE KEY: one value of a one-line JSON object
field() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$1" "$2"; }
# best RUNS of COMMAND, its JSON (stdout) kept in $T/best.json by the smallest KEY
best() {
  local key=$1; shift
  local b= r
  for r in $(seq "$RUNS"); do
    "$@" >"$T/run.json" 2>"$T/run.err" || { echo "octree.sh: failed: $* ($(head -c 300 "$T/run.err"))" >&2; return 1; }
    local v; v=$(field "$T/run.json" "$key")
    if [ -z "$b" ] || python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) < float(sys.argv[2]) else 1)" "$v" "$b"; then
      b=$v; cp "$T/run.json" "$T/best.json"
    fi
  done
}

printf '%-28s %2s %10s | %8s %8s %6s | %10s %9s %7s | %10s %11s %7s | %6s\n' mesh D voxel cg_s vdb_s t_rat \
  cg_bytes cg_leaves B/leaf vdb_bytes vdb_leafvox B/lvox b_rat
for m in $MESHES; do
  [ -e "$DATA/$m" ] || { echo "octree.sh: $DATA/$m absent, skipped" >&2; continue; }
  for d in $DEPTHS; do
    best build_seconds "$BIN/cg-octree" --depth "$d" --threads "$THREADS" $ERROR --json "$DATA/$m" -o "$T/o.ply" || continue
    cp "$T/best.json" "$T/cg.json"
    h=$(field "$T/cg.json" finest_cell)
    best seconds "$PEER" tree "$DATA/$m" --voxel "$h" --threads "$THREADS" || continue
    cp "$T/best.json" "$T/vdb.json"
    python3 - "$T/cg.json" "$T/vdb.json" "$m" "$d" <<'PY'
import json, sys
c, v = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
name = sys.argv[3].split("/")[-1][:28]
print("%-28s %2s %10.4g | %8.3f %8.3f %6.2f | %10d %9d %7.1f | %10d %11d %7.2f | %6.2f" % (
    name, sys.argv[4], c["finest_cell"], c["build_seconds"], v["seconds"], v["seconds"] / c["build_seconds"],
    c["bytes"], c["leaves"], c["bytes_per_leaf"], v["bytes"], v["leaf_voxels"], v["bytes_per_leaf_voxel"],
    v["bytes"] / c["bytes"]))
print("    cg: %d surface leaves, %d triangles, closed manifold %s; openvdb: %d active voxels (%.2f B each), %d leaf nodes" % (
    c["surface_leaves"], c.get("triangles", 0), c.get("closed") and c.get("manifold"), v["active_voxels"],
    v["bytes_per_active"], v["leaf_nodes"]))
PY
  done
done
echo "t_rat = openvdb meshToLevelSet seconds / cg-octree build seconds (both without reading; cg's includes its distance band)"
echo "b_rat = openvdb memUsage / cg octree bytes (the same surface, the same finest voxel)"
