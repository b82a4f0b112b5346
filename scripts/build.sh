#!/usr/bin/env bash
# Configure and build cg into build/ (Release, bridges on).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=ON ${CG_CMAKE_ARGS:-} >/dev/null
cmake --build build -j"$(nproc)"
