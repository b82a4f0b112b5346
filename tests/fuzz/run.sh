#!/usr/bin/env bash
# tests/fuzz/run.sh [SECONDS] - build the libFuzzer harnesses in their own
# clang build directory and run each for SECONDS (default 20).
#
# Seeds: small files (<= 64 KiB) of the matching format from the shared
# corpus (../shared/data, or $CG_DATA) and the repository's data/; nothing is
# copied into the repository.  Exits non-zero when a harness crashes, leaks
# or times out, and prints the reproducer path; reproduce with
#   build-fuzz/tests/fuzz/fuzz_<fmt> <reproducer>
#
# Environment: CG_FUZZ_BUILD (build dir, default <repo>/build-fuzz),
# CG_FUZZ_CC (default clang-14, else clang), CG_FUZZ_TARGETS (default
# "ply obj stl off glb"), CG_DATA (corpus root).
set -u
secs=${1:-20}
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${CG_FUZZ_BUILD:-$root/build-fuzz}
data=${CG_DATA:-$root/../shared/data}
targets=${CG_FUZZ_TARGETS:-"ply obj stl off glb"}
cc=${CG_FUZZ_CC:-}
if [ -z "$cc" ]; then
  if command -v clang-14 >/dev/null 2>&1; then cc=clang-14
  elif command -v clang >/dev/null 2>&1; then cc=clang
  else echo "fuzz: no clang found (apt-get install clang-14 libclang-rt-14-dev)" >&2; exit 2; fi
fi

echo "fuzz: configuring $build with $cc"
cmake -S "$root" -B "$build" -DCMAKE_C_COMPILER="$cc" -DCMAKE_BUILD_TYPE=Release \
      -DCG_FUZZ=ON -DCG_BRIDGES=OFF -DCG_BENCH=OFF -DBUILD_TESTING=ON >"$build.configure.log" 2>&1 \
  || { cat "$build.configure.log" >&2; echo "fuzz: configure failed" >&2; exit 2; }
fuzzers=""
for t in $targets; do fuzzers="$fuzzers fuzz_$t"; done
# shellcheck disable=SC2086
cmake --build "$build" -j2 --target $fuzzers || { echo "fuzz: build failed" >&2; exit 2; }

work=$build/fuzz-work
rm -rf "$work/seeds"
status=0
for t in $targets; do
  bin=$build/tests/fuzz/fuzz_$t
  seeds=$work/seeds/$t corpus=$work/corpus/$t artifacts=$work/artifacts/$t
  mkdir -p "$seeds" "$corpus" "$artifacts"
  # seeds by extension (case-insensitive: .STL exists in the corpus)
  for dir in "$data" "$root/data"; do
    [ -d "$dir" ] || continue
    find "$dir" -type f -iname "*.$t" -size -65537c -print0 2>/dev/null |
      while IFS= read -r -d '' f; do
        cp "$f" "$seeds/$(printf '%s' "$f" | md5sum | cut -c1-12)-$(basename "$f")"
      done
  done
  nseeds=$(find "$seeds" -type f | wc -l)
  dict=""
  [ -f "$root/tests/fuzz/$t.dict" ] && dict="-dict=$root/tests/fuzz/$t.dict"
  echo "fuzz: fuzz_$t for ${secs}s ($nseeds seeds)"
  marker=$work/.start-$t
  touch "$marker"
  before=$(find "$artifacts" -type f | wc -l)
  # shellcheck disable=SC2086
  "$bin" -max_total_time="$secs" -max_len=65536 -rss_limit_mb=2048 -timeout=25 \
         -print_final_stats=1 -artifact_prefix="$artifacts/" $dict "$corpus" "$seeds" \
         >"$work/fuzz_$t.log" 2>&1
  rc=$?
  tail -n 12 "$work/fuzz_$t.log" | grep -E 'stat::number_of_executed_units|stat::peak_rss|Done' || true
  after=$(find "$artifacts" -type f | wc -l)
  if [ $rc -ne 0 ] || [ "$after" -gt "$before" ]; then
    status=1
    echo "fuzz: fuzz_$t FAILED (exit $rc); log: $work/fuzz_$t.log" >&2
    grep -E 'ERROR: |SUMMARY: |fuzz invariant broken|runtime error' "$work/fuzz_$t.log" | head -n 5 >&2
    find "$artifacts" -type f -newer "$marker" -print | sed 's/^/fuzz: reproducer: /' >&2
  fi
done
if [ $status -eq 0 ]; then echo "fuzz: no crash"; fi
exit $status
