#!/bin/sh
# lighthill quick start: installs the Debian packages it needs (if missing), builds with CMake,
# then runs what you ask for.
#   ./build.sh swim [OPTIONS]   the main job: the built-in AmphiBot III swimming (lighthill swim)
#   ./build.sh test             the test suite (ctest)
#   ./build.sh asan             the test suite in an AddressSanitizer + UBSan build
#   ./build.sh build            just build (build/lighthill)
#   ./build.sh figures [DIR]    rerun section 5 into DIR (default out/): CSVs and PNG figures
set -eu
cd "$(dirname "$0")"
PKGS="build-essential cmake pkg-config libcjson-dev libmujoco-dev python3 python3-matplotlib python3-numpy
  python3-pytest python3-scipy libopenmpi-dev openmpi-bin python3-pil ffmpeg chromium libnlopt-dev"

deps() {
  missing=""
  for p in $PKGS; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
  done
  [ -z "$missing" ] && return 0
  echo "build.sh: installing Debian packages:$missing" >&2
  if [ "$(id -u)" = 0 ]; then SUDO=""; elif command -v sudo >/dev/null; then SUDO=sudo; else
    echo "build.sh: run as root: apt-get install -y$missing" >&2; exit 1; fi
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends $missing
}

build() { # build DIR [cmake options]
  dir=$1; shift
  cmake -S . -B "$dir" "$@" >/dev/null
  cmake --build "$dir" -j "$(nproc 2>/dev/null || echo 2)"
}

cmd=${1:-swim}
[ $# -gt 0 ] && shift
case "$cmd" in
  swim) deps; build build -DCMAKE_BUILD_TYPE=Release; exec build/lighthill swim "$@" ;;
  test) deps; build build -DCMAKE_BUILD_TYPE=Release -DLH_WERROR=ON -DLH_REQUIRE_MUJOCO=ON -DLH_REQUIRE_PYTHON_TESTS=ON -DLH_REQUIRE_MPI=ON -DLH_REQUIRE_VIEW_TESTS=ON -DLH_REQUIRE_NLOPT=ON; ctest --test-dir build --output-on-failure "$@" ;;
  asan) deps; build build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLH_SANITIZE=ON -DLH_WERROR=ON -DLH_REQUIRE_MUJOCO=ON
        ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
          ctest --test-dir build-asan --output-on-failure "$@" ;;
  build) deps; build build -DCMAKE_BUILD_TYPE=Release ;;
  figures) deps; build build -DCMAKE_BUILD_TYPE=Release; sh scripts/reproduce.sh "${1:-out}" build/lighthill ;;
  *) echo "usage: ./build.sh swim|test|asan|build|figures" >&2; exit 2 ;;
esac
