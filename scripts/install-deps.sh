#!/usr/bin/env bash
# Installs the Debian 12 packages kdrrf needs to build, test and run (as root, or with sudo).
# libqhull-dev: libmujoco-dev's CMake config names its headers but the package does not depend on it.
# libboost-*-dev: ${OMPL_LIBRARIES} links these three by file name.
# libcairo2-dev: the pictures of runs (viz/), found with pkg-config.
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libmujoco-dev libqhull-dev
  libompl-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev
  libeigen3-dev libfmt-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcairo2-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
