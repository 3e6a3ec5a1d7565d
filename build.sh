#!/bin/sh
# SPDX-License-Identifier: MIT
# lighthill quick start: installs the Debian packages it needs (if missing), builds with CMake,
# then runs what you ask for.
#   ./build.sh swim [OPTIONS]   the main job: the built-in AmphiBot III swimming (lighthill swim)
#   ./build.sh test             the test suite (ctest)
#   ./build.sh asan             the test suite in an AddressSanitizer + UBSan build
#   ./build.sh build            just build (build/lighthill)
#   ./build.sh figures [DIR]    rerun section 5 into DIR (default out/): CSVs and PNG figures
# swim, test, build and figures share build/ and compile with the same flags (Release, warnings as
# errors), so that one after another recompiles nothing; test adds only configure-time checks
# (the LH_REQUIRE_* options: a missing test dependency is an error, not a skipped test).
# Environment: LH_BUILD_DIR (default build), LH_NO_APT=1 (install no packages: use what is there).
set -eu
cd "$(dirname "$0")"
PKGS="build-essential cmake pkg-config libcjson-dev libmujoco-dev python3 python3-matplotlib python3-numpy
  python3-pytest python3-scipy libopenmpi-dev openmpi-bin python3-pil ffmpeg chromium libnlopt-dev libcminpack-dev
  python3-pip python3-setuptools python3-wheel python3-venv"
BUILD=${LH_BUILD_DIR:-build}
# the flags of every build in $BUILD; the test command's configure-time checks
FLAGS="-DCMAKE_BUILD_TYPE=Release -DLH_WERROR=ON"
CHECKS="-DLH_REQUIRE_MUJOCO=ON -DLH_REQUIRE_PYTHON_TESTS=ON -DLH_REQUIRE_MPI=ON -DLH_REQUIRE_VIEW_TESTS=ON
  -DLH_REQUIRE_NLOPT=ON -DLH_REQUIRE_CMINPACK=ON"
# apt-get waits up to 10 minutes for the dpkg lock another apt-get (unattended-upgrades) holds
APT="apt-get -o DPkg::Lock::Timeout=600"

deps() {
  [ "${LH_NO_APT:-}" = 1 ] && return 0
  missing=""
  for p in $PKGS; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
  done
  [ -z "$missing" ] && return 0
  echo "build.sh: installing Debian packages:$missing" >&2
  if [ "$(id -u)" = 0 ]; then SUDO=""; elif command -v sudo >/dev/null; then SUDO=sudo; else
    echo "build.sh: run as root: apt-get install -y$missing" >&2; exit 1; fi
  # (DPkg::Lock::Timeout does not cover the lock of apt-get update: wait for that one here)
  tries=0
  until $SUDO env LC_ALL=C $APT update >"${TMPDIR:-/tmp}/lighthill-apt.$$" 2>&1; do
    if ! grep -q "Could not get lock" "${TMPDIR:-/tmp}/lighthill-apt.$$" || [ $tries -ge 120 ]; then
      cat "${TMPDIR:-/tmp}/lighthill-apt.$$" >&2; rm -f "${TMPDIR:-/tmp}/lighthill-apt.$$"; exit 1
    fi
    [ $tries = 0 ] && echo "build.sh: apt-get update waits for the package lists' lock (up to 10 min)" >&2
    tries=$((tries + 1))
    sleep 5
  done
  cat "${TMPDIR:-/tmp}/lighthill-apt.$$"; rm -f "${TMPDIR:-/tmp}/lighthill-apt.$$"
  $SUDO env DEBIAN_FRONTEND=noninteractive $APT install -y --no-install-recommends $missing
}

build() { # build DIR [cmake options]
  dir=$1; shift
  cmake -S . -B "$dir" "$@" >/dev/null
  cmake --build "$dir" -j "$(nproc 2>/dev/null || echo 2)"
}

cmd=${1:-swim}
[ $# -gt 0 ] && shift
case "$cmd" in
  swim) deps; build "$BUILD" $FLAGS; exec "$BUILD/lighthill" swim "$@" ;;
  test) deps; build "$BUILD" $FLAGS $CHECKS; ctest --test-dir "$BUILD" --output-on-failure "$@" ;;
  asan) deps; build build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLH_SANITIZE=ON -DLH_WERROR=ON -DLH_REQUIRE_MUJOCO=ON
        ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
          ctest --test-dir build-asan --output-on-failure "$@" ;;
  build) deps; build "$BUILD" $FLAGS ;;
  figures) deps; build "$BUILD" $FLAGS; sh scripts/reproduce.sh "${1:-out}" "$BUILD/lighthill" ;;
  *) echo "usage: ./build.sh swim|test|asan|build|figures" >&2; exit 2 ;;
esac
