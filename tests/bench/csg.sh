#!/bin/bash
# Mesh-boolean benchmark: the whole cg-csg process against CGAL's
# corefinement (peers/cgal_corefine.cpp) and the manifold library (npm
# manifold-3d, peers/manifold_csg.mjs), same run, same inputs; every result
# judged by CGAL (peers/csg_check.cpp).  Run on demand, never in ctest:
#
#   tests/bench/csg.sh BINDIR [--cases "sphere20k sphere500k cubecyl bunny"] [--ops "union .."]
#                      [--runs R] [--manifold DIR] [--no-exact] [--check-peers]
#                      [--json FILE] [--keep DIR]
#
# BINDIR is a build configured with -DCG_BENCH=ON (BINDIR/tests/bench/
# cgal_corefine and csg_check; BINDIR/cg-csg, skipped with a note when
# missing).  manifold-3d is looked for under DIR/node_modules (--manifold,
# else $CG_MANIFOLD_DIR, else BINDIR/csg-node): npm install --prefix DIR
# manifold-3d.  The inputs are made by csg_inputs.py (/usr/bin/python3,
# numpy) in a temporary directory first; the bunny is the corpus's closed
# one ($CG_DATA, else ../shared/data).  Bars (printed, never asserted):
# cg-csg's whole process <= half of CGAL's operation, < manifold's
# operation; volume within 1e-6 relative of CGAL's (Epeck's exact one).
set -u

here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
usage() { sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }

[ $# -ge 1 ] || usage
case $1 in -h|--help) usage ;; esac
bindir=$1; shift
data=${CG_DATA:-$repo/../shared/data}
cases="sphere20k sphere500k cubecyl bunny"
ops=""
runs=3
mdir=${CG_MANIFOLD_DIR:-}
exact=1
check_peers=0
json=""
keep=""
while [ $# -gt 0 ]; do
  case $1 in
    --cases) cases=$2; shift 2 ;;
    --ops) ops=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --manifold) mdir=$2; shift 2 ;;
    --no-exact) exact=0; shift ;;
    --check-peers) check_peers=1; shift ;;
    --json) json=$2; shift 2 ;;
    --keep) keep=$2; shift 2 ;;
    -h|--help) usage ;;
    *) echo "csg.sh: unknown argument $1" >&2; usage ;;
  esac
done
command -v jq >/dev/null || { echo "csg.sh: needs jq" >&2; exit 2; }
py=/usr/bin/python3
"$py" -c 'import numpy' 2>/dev/null || { echo "csg.sh: needs $py with numpy (python3-numpy)" >&2; exit 2; }
cgal=$bindir/tests/bench/cgal_corefine
check=$bindir/tests/bench/csg_check
csg=$bindir/cg-csg
[ -x "$cgal" ] && [ -x "$check" ] || {
  echo "csg.sh: no $cgal / $check (configure with -DCG_BENCH=ON and libcgal-dev; build cgal_corefine csg_check)" >&2; exit 2; }
notes=()
have_cg=1
if [ ! -x "$csg" ]; then
  have_cg=0; notes+=("no $csg: cg-csg skipped, peers alone")
fi
[ -n "$mdir" ] || mdir=$bindir/csg-node
have_mfd=1
node=${NODE:-node}
if ! command -v "$node" >/dev/null; then
  have_mfd=0; notes+=("no node: manifold skipped")
elif [ ! -f "$mdir/node_modules/manifold-3d/manifold.js" ]; then
  have_mfd=0; notes+=("no manifold-3d under $mdir: manifold skipped (npm install --prefix $mdir manifold-3d)")
fi
bunny=$data/scans/cgal_bunny00_closed.off
if [ -n "$keep" ]; then
  work=$keep; mkdir -p "$work" || exit 2
else
  work=$(mktemp -d "${TMPDIR:-/tmp}/cg-csg-bench.XXXXXX") || exit 2
  trap 'rm -rf "$work"' EXIT
fi
[ -z "$json" ] || : >"$json" || exit 2
. "$here/bench_lib.bash"   # timed, ratio

# The command, its one-line JSON (stdout, else the last {...} line of
# stderr) appended to $work/runs.jsonl: timed runs this function, so the
# best wall time and the best in-process time come from the same R runs
# (bash builtins only around the command, nothing forked besides it).
logged() {
  "$@" >"$work/one.out" 2>"$work/one.err" || { cat "$work/one.err" >&2; return 1; }
  local l="" x
  while IFS= read -r x; do case $x in '{'*) l=$x ;; esac; done <"$work/one.out"
  if [ -z "$l" ]; then
    while IFS= read -r x; do case $x in '{'*) l=$x ;; esac; done <"$work/one.err"
  fi
  [ -n "$l" ] || l='{}'
  printf '%s\n' "$l" >>"$work/runs.jsonl"
}
# a field of the last run's JSON (jfield), its minimum over the runs (jmin); "-" when missing
jfield() { [ -s "$work/runs.jsonl" ] && jq -r "($1) as \$v | if \$v == null then \"-\" else \$v end" <<<"$(tail -1 "$work/runs.jsonl")" || echo -; }
jmin() { [ -s "$work/runs.jsonl" ] && jq -rs "map($1 | select(. != null)) | if length == 0 then \"-\" else min end" "$work/runs.jsonl" || echo -; }
fmt() { awk -v a="$1" 'BEGIN{ if (a == "-" || a == "") print "-"; else printf "%.3f", a }'; }
# |a - ref| / |ref| in e notation, "-" when either is missing
rel() { awk -v a="$1" -v r="$2" 'BEGIN{ if (a == "-" || r == "-" || r + 0 == 0) print "-"; else { d = (a - r) / r; if (d < 0) d = -d; printf "%.1e", d } }'; }
# csg_check's verdict in a word: ok, or the failed checks
verdict() {
  local j
  j=$("$check" "$1" 2>/dev/null | tail -1)
  [ -n "$j" ] || { echo "unreadable"; return; }
  jq -r 'if .ok then "ok" elif .polygon_mesh == false then "nonmanifold" else
         [ (if .closed then empty else "open" end), (if .self_intersects then "selfint" else empty end),
           (if .outward then empty else "inward" end), (if .bounds_volume then empty else "nobound" end) ] | join(",") end' <<<"$j"
}

echo "# mesh-boolean benchmark  $(date -u +%FT%TZ)  runs=$runs  load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# cg_proc = whole cg-csg process (read, boolean, write PLY); cgal_op = CGAL corefine_and_compute_* alone (Epick),"
echo "# cgal_cpu = its CPU time (sequential: the figure other jobs' load moves least), cgal_proc = its whole process;"
echo "# epeck_op = the same call with Epeck (exact constructions; one run, for the reference volume);"
echo "# mfd_op = manifold-3d $( [ $have_mfd = 1 ] && jq -r .version "$mdir/node_modules/manifold-3d/package.json") boolean alone (WebAssembly, 1 thread), mfd_cpu = its CPU time,"
echo "# mfd_proc = its whole node process; best of $runs each.  r_cgal = cgal_op / cg_proc (bar >= 2), r_mfd = mfd_op / cg_proc (bar > 1)"
for n in ${notes[@]+"${notes[@]}"}; do echo "# note: $n"; done
echo
echo "# generating inputs (not timed)"
"$py" "$here/csg_inputs.py" "$work" --bunny "$bunny" --cases "$cases" >"$work/inputs.txt" || exit 2
sed 's/^/#   /' "$work/inputs.txt"
echo

times_hdr=$(printf '%-11s %-12s %8s %8s %8s %9s %8s %8s %8s %9s %7s %7s' case op cg_proc cgal_op cgal_cpu cgal_proc epeck_op \
  mfd_op mfd_cpu mfd_proc r_cgal r_mfd)
res_hdr=$(printf '%-11s %-12s %8s %8s %8s %19s %8s %8s %8s %8s %-10s %-10s %-10s' case op cg_faces cgal_f mfd_f \
  volume_ref ref d_cg d_cgal d_mfd check_cg check_cgal check_mfd)
echo "$times_hdr"
results=()
for c in $cases; do
  a=$work/${c}_a.ply b=$work/${c}_b.ply
  [ -e "$a" ] && [ -e "$b" ] || continue
  if [ -n "$ops" ]; then cops=$ops
  else case $c in cubecyl) cops=difference ;; bunny) cops=union ;; *) cops="union intersection difference" ;; esac
  fi
  for op in $cops; do
    # cg-csg, whole process
    cg_t=- cg_s=- cg_b=- cg_f=- cg_v=- cg_closed=- cg_chk=-
    if [ $have_cg = 1 ]; then
      : >"$work/runs.jsonl"; rm -f "$work/cg.ply"
      cg_t=$(timed logged "$csg" "$op" "$a" "$b" -o "$work/cg.ply" --json)
      if [ "$cg_t" != - ]; then
        cg_s=$(jmin .seconds); cg_b=$(jmin .seconds_boolean); cg_f=$(jfield .faces); cg_v=$(jfield .volume); cg_closed=$(jfield .closed)
        cg_chk=$(verdict "$work/cg.ply")
      fi
    fi
    # CGAL, Epick: the operation and the process
    : >"$work/runs.jsonl"; rm -f "$work/cgal.ply"
    cgal_p=$(timed logged "$cgal" "$op" "$a" "$b" -o "$work/cgal.ply")
    cgal_t=- cgal_c=- cgal_f=- cgal_v=- cgal_chk=-
    if [ "$cgal_p" != - ]; then
      cgal_t=$(jmin .seconds); cgal_c=$(jmin .cpu_seconds); cgal_f=$(jfield .faces); cgal_v=$(jfield .volume)
      [ $check_peers = 1 ] && cgal_chk=$(verdict "$work/cgal.ply")
    fi
    # CGAL, Epeck: the reference volume (one run, not compared for speed)
    ref=- ref_k=-
    if [ $exact = 1 ] && "$cgal" "$op" "$a" "$b" --exact >"$work/exact.json" 2>"$work/exact.err"; then
      ref=$(jq -r .volume "$work/exact.json"); ref_k=epeck
      ex_t=$(jq -r .seconds "$work/exact.json"); ex_f=$(jq -r .faces "$work/exact.json")
    else
      ex_t=- ex_f=-
      [ "$cgal_v" != - ] && ref=$cgal_v && ref_k=epick
    fi
    # manifold
    mfd_t=- mfd_c=- mfd_p=- mfd_f=- mfd_v=- mfd_chk=-
    if [ $have_mfd = 1 ]; then
      : >"$work/runs.jsonl"; rm -f "$work/mfd.ply"
      mfd_p=$(timed logged "$node" "$here/peers/manifold_csg.mjs" "$op" "$a" "$b" --modules "$mdir" -o "$work/mfd.ply")
      if [ "$mfd_p" != - ]; then
        mfd_t=$(jmin .seconds); mfd_c=$(jmin .cpu_seconds); mfd_f=$(jfield .faces); mfd_v=$(jfield .volume)
        [ $check_peers = 1 ] && mfd_chk=$(verdict "$work/mfd.ply")
      fi
    fi
    printf '%-11s %-12s %8s %8s %8s %9s %8s %8s %8s %9s %7s %7s\n' "$c" "$op" "$cg_t" "$(fmt "$cgal_t")" \
      "$(fmt "$cgal_c")" "$cgal_p" "$(fmt "$ex_t")" "$(fmt "$mfd_t")" "$(fmt "$mfd_c")" "$mfd_p" "$(ratio "$cgal_t" "$cg_t")" "$(ratio "$mfd_t" "$cg_t")"
    results+=("$(printf '%-11s %-12s %8s %8s %8s %19s %8s %8s %8s %8s %-10s %-10s %-10s' "$c" "$op" "$cg_f" "$cgal_f" "$mfd_f" \
      "$ref" "$ref_k" "$(rel "$cg_v" "$ref")" "$(rel "$cgal_v" "$ref")" "$(rel "$mfd_v" "$ref")" "$cg_chk" "$cgal_chk" "$mfd_chk")")
    if [ -n "$json" ]; then
      jq -cn --arg case "$c" --arg op "$op" --arg cg_proc "$cg_t" --arg cg_seconds "$cg_s" --arg cg_boolean "$cg_b" --arg cg_faces "$cg_f" \
        --arg cg_volume "$cg_v" --arg cg_closed "$cg_closed" --arg cg_check "$cg_chk" --arg cgal_op "$cgal_t" --arg cgal_cpu "$cgal_c" --arg cgal_proc "$cgal_p" --arg cgal_faces "$cgal_f" \
        --arg cgal_volume "$cgal_v" --arg cgal_check "$cgal_chk" --arg epeck_op "$ex_t" --arg epeck_faces "$ex_f" \
        --arg volume_ref "$ref" --arg ref_kernel "$ref_k" --arg mfd_op "$mfd_t" --arg mfd_cpu "$mfd_c" --arg mfd_proc "$mfd_p" \
        --arg mfd_faces "$mfd_f" --arg mfd_volume "$mfd_v" --arg mfd_check "$mfd_chk" --argjson runs "$runs" \
        '$ARGS.named | with_entries(.value = (.value | if . == "-" then null elif type == "string" then (tonumber? // .) else . end))' >>"$json"
    fi
  done
done
echo
echo "# faces of each result; volume_ref = CGAL's result volume (ref: epeck = exact constructions, summed exactly;"
echo "# epick when --no-exact); d_* = |volume - volume_ref| / volume_ref (bar <= 1e-6); check_* = csg_check:"
echo "# ok = closed, no self-intersection (PMP::does_self_intersect), outward (is_outward_oriented, does_bound_a_volume)"
echo "# (the peers' outputs are checked with --check-peers only)"
echo "$res_hdr"
for r in ${results[@]+"${results[@]}"}; do echo "$r"; done
