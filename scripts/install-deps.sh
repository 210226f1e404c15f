#!/usr/bin/env bash
# Installs the Debian 12 packages kdrrf needs to build, test and run (as root, or with sudo).
# libqhull-dev: libmujoco-dev's CMake config names its headers but the package does not depend on it.
# libboost-*-dev: ${OMPL_LIBRARIES} links these three by file name.
# libcairo2-dev: the pictures of runs (viz/), found with pkg-config.
# chromium: the replay page's browser test (tests/viewer/), headless.
# libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri: the camera of --perception camera renders
# offscreen with MuJoCo through EGL on Mesa's software device (llvmpipe), no display or GPU needed.
# libpng-dev: the tag textures and camera pictures; libapriltag-dev: tag36h11 images, detection and
# tag pose (perception/).
# clang, llvm: the libFuzzer harnesses (scripts/fuzz.sh; clang brings libFuzzer's runtime) and
# llvm-symbolizer, which names the source lines in sanitizer reports (scripts/sanitize.sh too).
# pybind11-dev, python3-pybind11, python3-dev, python3-numpy: the kdrrf Python module (python/),
# built for /usr/bin/python3; python3-pytest runs its tests through CTest; python3-matplotlib the
# plotting example (examples/plan_and_plot.py), which a test runs.
# slurmctld, slurmd, slurm-client, munge: the one-node Slurm cluster on which
# scripts/slurm/test-local-cluster.sh tests the cluster scripts (it starts the daemons itself).
# nodejs, npm: the replay page's script is bundled at build time (viewer/). They are installed only
# when the commands are missing, so that a newer Node.js from elsewhere (whose nodejs package
# conflicts with Debian's npm) is kept; Debian 12's Node.js 18 and npm 9 are enough.
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libmujoco-dev libqhull-dev
  libompl-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev
  libeigen3-dev libfmt-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcairo2-dev
  libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri libpng-dev libapriltag-dev
  chromium
  clang llvm
  pybind11-dev python3-pybind11 python3-dev python3-numpy python3-pytest python3-matplotlib
  slurmctld slurmd slurm-client munge
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
command -v node >/dev/null 2>&1 || missing+=(nodejs)
command -v npm >/dev/null 2>&1 || missing+=(npm)
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
