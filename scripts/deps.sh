#!/usr/bin/env bash
# Install what cg needs to build and test on Debian 12, skipping what is there.
set -euo pipefail
pkgs=(build-essential cmake pkg-config python3 clang-14 libclang-rt-14-dev
      libpng-dev libcgal-dev libgmp-dev libmpfr-dev libeigen3-dev libboost-dev
      libopenmesh-dev libopenvdb-dev libtbb-dev libtet1.5-dev libdraco-dev
      libassimp-dev libtinyobjloader-dev libmeshoptimizer-dev libosmesa6-dev libosd-dev
      admesh parallel)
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
