#!/usr/bin/env bash
# Uses kdrrf as an installed library, the way a user would (called by the README's test command,
# after the build): `cmake --install` into a temporary prefix; every installed public header
# compiles on its own with the flags of kdrrf.pc; examples/cpp, a separate CMake project, builds
# against the prefix with find_package(kdrrf) and plans a scene; `cpack -G DEB` makes the .deb,
# whose dependencies and file list are checked; as root (or with sudo), the .deb is installed with
# apt-get, its `kdrrf demo` (with the source tree hidden, where a mount namespace can be made) and
# the example built against /usr run from outside the source tree, and the package is removed again.
#   bash scripts/install-test.sh [build-dir]
set -euo pipefail
cd "$(dirname "$0")/.."
source_dir=$(pwd)
build=$(realpath "${1:-build}")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "install-test: $*" >&2; exit 1; }

echo "== cmake --install into $work/prefix"
cmake --install "$build" --prefix "$work/prefix" >/dev/null
prefix=$work/prefix
for f in bin/kdrrf include/kdrrf/version.h include/kdrrf/world/world.h share/kdrrf/models/panda_body.xml; do
  [ -e "$prefix/$f" ] || fail "the install has no $f"
done
lib=$(find "$prefix" -name 'libkdrrf.so.*.*.*' | head -1)
[ -n "$lib" ] || fail "the install has no versioned libkdrrf.so"
soname=$(objdump -p "$lib" | awk '/SONAME/{print $2}')
version=$("$prefix/bin/kdrrf" --version | awk '{print $2}')
[ "$soname" = "libkdrrf.so.${version%.*}" ] || fail "SONAME $soname does not carry version $version's major.minor"
[ -e "$(dirname "$lib")/cmake/kdrrf/kdrrfConfig.cmake" ] || fail "no CMake package config next to $lib"
pc_dir=$(dirname "$(find "$prefix" -name kdrrf.pc | head -1)")

echo "== each public header compiles alone (pkg-config --cflags kdrrf)"
cflags=$(PKG_CONFIG_PATH=$pc_dir pkg-config --cflags kdrrf)
(cd "$prefix/include" && find kdrrf -name '*.h' | sort) > "$work/headers"
[ "$(wc -l < "$work/headers")" -ge 40 ] || fail "only $(wc -l < "$work/headers") public headers installed"
# shellcheck disable=SC2086
xargs -P "$(nproc)" -I{} sh -c 'printf "#include \"%s\"\n" "$1" | g++ -x c++ -fsyntax-only '"$cflags"' - ||
  { echo "install-test: the installed header $1 does not compile alone" >&2; exit 255; }' _ {} < "$work/headers"

echo "== examples/cpp against the prefix"
cmake -S examples/cpp -B "$work/example" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/example" -j"$(nproc)" >/dev/null
(cd "$work" && "$work/example/plan_scene" "$source_dir/scenes/hand-written.yaml" 60) | tee "$work/example.out"
grep -q "kdrrf $version, scene 'hand-written'" "$work/example.out" || fail "the example did not report its run"

echo "== the Debian package"
(cd "$build" && cpack -G DEB -B "$work/deb" >/dev/null)
deb=$(find "$work/deb" -maxdepth 1 -name "kdrrf_${version}_*.deb" | head -1)
[ -n "$deb" ] || fail "cpack made no kdrrf_${version}_<arch>.deb"
dpkg-deb -I "$deb" > "$work/deb.info"
dpkg-deb -c "$deb" > "$work/deb.files"
depends=$(grep '^ Depends:' "$work/deb.info")
for dep in libmujoco2.2.2 libmujoco-dev libc6 libstdc++6 libompl16 libyaml-cpp libcairo2 libpng16 libapriltag; do
  grep -qF " $dep" <<< "$depends" || fail "the .deb does not depend on $dep: $depends"
done
for f in ./usr/bin/kdrrf "./usr/lib/.*libkdrrf.so.$version" ./usr/include/kdrrf/planners/forest_planner.h \
         "./usr/lib/.*cmake/kdrrf/kdrrfConfig.cmake" "./usr/lib/.*pkgconfig/kdrrf.pc" ./usr/share/kdrrf/scenes/hand-written.yaml; do
  grep -E " $f\$" "$work/deb.files" >/dev/null || fail "the .deb holds no $f"
done
if grep -E " \./(work|tmp|root|home)/" "$work/deb.files" >/dev/null; then fail "the .deb holds files outside /usr"; fi
echo "$(basename "$deb"): $(grep -c . "$work/deb.files") entries,$depends"

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if sudo -n true 2>/dev/null; then SUDO=sudo; else
    echo "== not root and no sudo: the .deb is not installed here"; echo "install-test: passed"; exit 0
  fi
fi
if dpkg-query -W -f='${Status}' kdrrf 2>/dev/null | grep -q "install ok installed"; then
  echo "== kdrrf is installed from elsewhere already: the .deb is not installed over it"; echo "install-test: passed"; exit 0
fi
echo "== apt-get install the .deb, run it from outside the source tree, remove it"
cp "$deb" "$work/kdrrf.deb"
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "$work/kdrrf.deb" >/dev/null
remove() { DEBIAN_FRONTEND=noninteractive $SUDO apt-get purge -y -qq kdrrf >/dev/null; }
trap 'remove; rm -rf "$work"' EXIT
mkdir "$work/elsewhere"
# With the source tree out of sight where the system allows it: a mount namespace in which an empty
# tmpfs covers the checkout, so that the installed tool cannot be reading anything from it.
hide=()
if $SUDO unshare --mount true 2>/dev/null; then
  hide=($SUDO unshare --mount sh -c 'mount -t tmpfs none "$0" && exec "$@"' "$source_dir")
  echo "   (the source tree $source_dir is hidden from the installed tool)"
fi
(cd "$work/elsewhere" && env -u KDRRF_SOURCE_DIR "${hide[@]}" /usr/bin/kdrrf demo --objects 6 -o demo) | tee "$work/demo.out"
[ -s "$work/elsewhere/demo/run.json" ] || fail "the installed kdrrf demo wrote no run.json"
cmake -S examples/cpp -B "$work/example-usr" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/example-usr" -j"$(nproc)" >/dev/null
(cd "$work/elsewhere" && "$work/example-usr/plan_scene" /usr/share/kdrrf/scenes/hand-written.yaml 60)
echo "install-test: passed"
