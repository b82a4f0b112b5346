#!/usr/bin/env bash
# cg-tetra against TetGen's own CLI (tetgen -pq1.414), each as a whole
# process on the same corpus meshes (cg-tetra: read, check, TetGen in its
# child, check, write .node/.ele/.face; tetgen: read .off, mesh, write
# .node/.ele/.face).  Prints tets, wall and CPU seconds (user + sys of the
# process and its children), tets per CPU second and cg's CPU time over
# TetGen's.  Run on demand, never in CI:
#   tests/bench/tetra.sh BINDIR [QUALITY] [MESH...]
# BINDIR is the build directory; QUALITY defaults to 1.414; the meshes to a
# few closed corpus meshes under $CG_DATA (else ../shared/data).  One run
# each: the machine is shared, so no loops of repeats.
set -u
BIN=${1:?usage: tetra.sh BINDIR [QUALITY] [MESH...]}
Q=${2:-1.414}
shift $(( $# >= 2 ? 2 : 1 ))
DATA=${CG_DATA:-$(dirname "$0")/../../../shared/data}
command -v tetgen >/dev/null || { echo "tetra.sh: the tetgen CLI is missing (apt-get install tetgen)" >&2; exit 2; }
[ -x "$BIN/cg-tetra" ] || { echo "tetra.sh: $BIN/cg-tetra not built" >&2; exit 2; }
if [ $# = 0 ]; then
  set -- "$DATA/scans/cgal_elephant.off" "$DATA/scans/homer.obj" "$DATA/scans/cgal_bear.off" \
         "$DATA/more/scans/rocker-arm.obj" "$DATA/scans/cgal_bunny00_closed.off"
fi
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
# CPU and wall seconds of a command (children included), "cpu wall"
cpu() {
  /usr/bin/time -f "%U %S %e" -o "$T/time" "$@" >"$T/cmd.out" 2>"$T/cmd.err" || { echo "FAILED: $* ($(head -c 200 "$T/cmd.err"))" >&2; return 1; }
  awk '{printf "%.3f %.3f\n", $1 + $2, $3}' "$T/time"
}
printf "%-24s %9s %8s %8s %10s   %9s %8s %8s %10s   %7s\n" mesh cg_tets cg_cpu cg_wall cg_tets/s tg_tets tg_cpu tg_wall tg_tets/s cpu_ratio
tot_cg=0; tot_tg=0; tot_tc=0; tot_tt=0
for m in "$@"; do
  [ -e "$m" ] || { echo "skip $m (absent)" >&2; continue; }
  n=$(basename "$m"); n=${n%.*}
  # TetGen reads .off itself: give it the same surface cg-tetra meshes
  "$BIN/cg-convert" "$m" -o "$T/$n.off" -q || continue
  c=$(cpu "$BIN/cg-tetra" "$T/$n.off" --quality "$Q" --json -o "$T/cg_$n.node") || continue
  ct=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['tets']['tets'])" "$T/cmd.out")
  t=$(cpu tetgen -pq"$Q" -Q "$T/$n.off") || continue
  tt=$(head -1 "$T/$n.1.ele" | awk '{print $1}')
  set -- $c; c_cpu=$1; c_wall=$2
  set -- $t; t_cpu=$1; t_wall=$2
  awk -v n="$n" -v ct="$ct" -v cc="$c_cpu" -v cw="$c_wall" -v tt="$tt" -v tc="$t_cpu" -v tw="$t_wall" 'BEGIN {
    printf "%-24s %9d %8.2f %8.2f %10.0f   %9d %8.2f %8.2f %10.0f   %7.2f\n", n, ct, cc, cw, ct / cc, tt, tc, tw, tt / tc, cc / tc }'
  tot_cg=$(awk -v a="$tot_cg" -v b="$c_cpu" 'BEGIN{print a + b}'); tot_tg=$(awk -v a="$tot_tg" -v b="$t_cpu" 'BEGIN{print a + b}')
  tot_tc=$((tot_tc + ct)); tot_tt=$((tot_tt + tt))
  rm -f "$T"/cg_"$n".* "$T/$n".1.*
done
awk -v a="$tot_cg" -v b="$tot_tg" -v x="$tot_tc" -v y="$tot_tt" 'BEGIN { if (a > 0 && b > 0)
  printf "all: cg-tetra %.0f tets per CPU second, tetgen %.0f; CPU time ratio cg/tetgen %.2f (per tet %.2f)\n", x / a, y / b, a / b, (a / x) / (b / y) }'
