#!/usr/bin/env bash
# Install what is missing, build, and run every test: unit and command tests
# under ctest (against ../shared/data when present), then the fuzzers for a
# short fixed time.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
(cd build && ctest --output-on-failure --no-tests=error -j"$(nproc)")
if [ -x tests/fuzz/run.sh ] || [ -f tests/fuzz/run.sh ]; then
  bash tests/fuzz/run.sh "${CG_FUZZ_SECONDS:-15}"
fi
