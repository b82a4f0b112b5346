#!/usr/bin/env bash
# Install what cg needs to build and test on Debian 12, skipping what is there.
set -euo pipefail
pkgs=(build-essential cmake pkg-config python3 clang-14 libclang-rt-14-dev
      libpng-dev libcgal-dev libgmp-dev libmpfr-dev libeigen3-dev libboost-dev
      libopenmesh-dev libopenvdb-dev libtbb-dev libtet1.5-dev libdraco-dev
      libassimp-dev libtinyobjloader-dev libmeshoptimizer-dev libosmesa6-dev libosd-dev
      admesh parallel tetgen   # tetgen: the CLI, tests/bench/tetra.sh's peer and a reader of cg's .node/.ele
      draco   # draco_encoder / draco_decoder: tests/cmd/draco_write.sh's peer and a reader of cg's .drc
      python3-numpy python3-open3d python3-meshio python3-openvdb)   # independent readers of cg's outputs (tests)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "deps: installing ${missing[*]}" >&2
  SUDO=; [ "$(id -u)" = 0 ] || SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

# The Khronos glTF validator, for tests/cmd/interop.sh: from npm, into
# build-node/ (node from Debian when the machine has none).
root=$(cd "$(dirname "$0")/.." && pwd)
node_dir=${CG_NODE_DIR:-$root/build-node}
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  SUDO=; [ "$(id -u)" = 0 ] || SUDO=sudo
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends nodejs npm >&2
fi
if [ ! -d "$node_dir/node_modules/gltf-validator" ]; then
  echo "deps: npm install gltf-validator into $node_dir" >&2
  npm install -s --no-audit --no-fund --prefix "$node_dir" gltf-validator@2.0.0-dev.3.10 >&2
fi
