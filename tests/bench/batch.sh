#!/bin/bash
# cg-batch against GNU parallel running the same shell pipeline on the same
# files, both with the same number of workers, wall time of the whole batch
# (best of R runs each).  Run on demand, not in ctest:
#   tests/bench/batch.sh [BUILD_DIR] [-j N] [-r R] [--pipe 'cg-repair | cg-simplify --ratio 0.5']
# BUILD_DIR defaults to $CG_BIN, else ./build; the inputs are the corpus's
# broken/ and csg/ meshes ($CG_DATA, else ../shared/data), copied R times
# over so the batch is a few hundred files.  Prints both times and the ratio
# parallel / cg-batch (above 1: cg-batch is faster); checks both wrote the
# same bytes.
set -u
here=$(cd "$(dirname "$0")" && pwd)
BIN=${CG_BIN:-$here/../../build}
J=$(nproc); R=3; COPIES=6
PIPE='cg-repair | cg-simplify --ratio 0.5'
while [ $# -gt 0 ]; do
  case $1 in
    -j) J=$2; shift 2;;
    -r) R=$2; shift 2;;
    --pipe) PIPE=$2; shift 2;;
    *) BIN=$1; shift;;
  esac
done
BIN=$(cd "$BIN" && pwd)
DATA=${CG_DATA:-$here/../../../shared/data}
command -v parallel >/dev/null || { echo "GNU parallel not installed (apt-get install parallel)" >&2; exit 77; }
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
mkdir -p "$T/in"
for k in $(seq "$COPIES"); do
  for f in "$DATA"/broken/*.stl "$DATA"/broken/*.off "$DATA"/broken/*.ply "$DATA"/csg/*.off; do
    b=$(basename "$f"); cp "$f" "$T/in/${b%.*}_$k.${b##*.}"
  done
done
n=$(ls "$T/in" | wc -l)
# the same pipeline as a shell command line for parallel: -q on every stage
# and the output file on the last, the input on the first
first=${PIPE%%|*}; rest=${PIPE#"$first"}
shellpipe="$BIN/${first# } -q {}"
IFS='|' read -ra stages <<< "${rest#|}"
[ -n "$rest" ] && for s in "${stages[@]}"; do s=${s# }; shellpipe="$shellpipe | $BIN/${s% } -q"; done
shellpipe="$shellpipe > $T/par/{/.}.ply"
best() { sort -g | head -1; }
tb=(); tp=()
for r in $(seq "$R"); do
  rm -rf "$T/bat" "$T/par"; mkdir -p "$T/par"
  t0=$(date +%s.%N); "$BIN/cg-batch" -q -j "$J" "$PIPE" "$T/in" -o "$T/bat/"; t1=$(date +%s.%N)
  parallel -j "$J" "$shellpipe" ::: "$T"/in/* 2>/dev/null; t2=$(date +%s.%N)
  tb+=("$(echo "$t1 - $t0" | bc)"); tp+=("$(echo "$t2 - $t1" | bc)")
done
b=$(printf '%s\n' "${tb[@]}" | best); p=$(printf '%s\n' "${tp[@]}" | best)
# parallel leaves an empty file where a pipeline failed; compare the others
same=yes
for f in "$T"/bat/*.ply; do cmp -s "$f" "$T/par/$(basename "$f")" || same=no; done
echo "inputs: $n, workers: $J, pipeline: $PIPE"
echo "cg-batch: $b s   parallel: $p s   ratio parallel/cg-batch: $(echo "scale=2; $p / $b" | bc)   same bytes: $same"
