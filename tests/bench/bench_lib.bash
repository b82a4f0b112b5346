# bench_lib.bash - what the shell benchmarks share (sourced; needs $work and
# $runs set by the caller).

# whole-process wall seconds of a command (bash's EPOCHREALTIME around it),
# best of $runs; its stdout goes to $work/last.out, stderr to $work/last.err;
# echoes "-" when it failed.
timed() {
  local best="" r t t0
  for ((r = 0; r < runs; r++)); do
    t0=$EPOCHREALTIME
    if ! "$@" >"$work/last.out" 2>"$work/last.err"; then
      echo "-"; sed 's/^/    | /' "$work/last.err" | head -3 >&2; return 1
    fi
    t=$(awk -v a="$t0" -v b="$EPOCHREALTIME" 'BEGIN{printf "%.3f", b - a}')
    if [ -z "$best" ] || awk "BEGIN{exit !($t < $best)}"; then best=$t; fi
  done
  echo "$best"
}

# a / b to two places, "-" when either is missing
ratio() { awk -v a="$1" -v b="$2" 'BEGIN{ if (a == "-" || b == "-" || b + 0 <= 0) print "-"; else printf "%.2f", a / b }'; }
