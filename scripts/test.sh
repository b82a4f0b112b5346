#!/usr/bin/env bash
# Install what is missing, build, and run every test: unit and command tests
# under ctest (against ../shared/data when present), then the fuzzers for a
# short fixed time (CG_FUZZ_SECONDS per harness, default 15).
#
# A test that cannot run here (no corpus, no bridge) exits 77 and ctest shows
# it as skipped, not passed.  Under CI (.ci/run, or CI=true) nothing may be
# skipped for those reasons: CG_REQUIRE_DATA=1 and CG_REQUIRE_BRIDGES=1 make
# such a skip a failure, and the corpus is checked for up front.  Set them to
# 0 to run CI's script on a machine without the corpus.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${CI:-}" = true ] || [ "${CG_CI:-0}" != 0 ]; then
  export CG_REQUIRE_DATA=${CG_REQUIRE_DATA:-1} CG_REQUIRE_BRIDGES=${CG_REQUIRE_BRIDGES:-1}
fi
data=${CG_DATA:-$PWD/../shared/data}
if [ "${CG_REQUIRE_DATA:-0}" != 0 ]; then
  if [ ! -d "$data" ] || [ ! -f "$data/MANIFEST.md" ]; then
    echo "test: the mesh corpus is required (CG_REQUIRE_DATA=1) but $data is missing" \
         "(or has no MANIFEST.md); put the shared corpus at ../shared/data or set CG_DATA" >&2
    exit 1
  fi
  if [ ! -d "$data/../checks" ]; then
    echo "test: $data/../checks (report-vs-manifest, used by tests/cmd/manifest.sh) is missing" >&2
    exit 1
  fi
fi
[ -d "$data" ] || echo "test: no corpus at $data: the tests that need it will be reported as skipped" >&2
bash scripts/build.sh
(cd build && ctest --output-on-failure --no-tests=error -j"$(nproc)")
if [ -x tests/fuzz/run.sh ] || [ -f tests/fuzz/run.sh ]; then
  # a fixed seed and number of runs by default, so the suite is repeatable;
  # CG_FUZZ_RUNS= (empty) with CG_FUZZ_SECONDS=N runs each harness for N s
  CG_FUZZ_RUNS=${CG_FUZZ_RUNS-40000} bash tests/fuzz/run.sh "${CG_FUZZ_SECONDS:-15}"
fi
