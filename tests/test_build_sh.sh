#!/bin/sh
# SPDX-License-Identifier: MIT
# build.sh, the quick start CI runs: `./build.sh swim` then `./build.sh test` compile with the same
# flags (the second recompiles nothing), a held apt lock is waited for, and GCC's note on the
# 32-byte vector ABI is not printed. build.sh runs with cmake, apt-get, dpkg-query, sudo and sleep
# replaced by stand-ins that log what they are asked (the configure steps are the real cmake's,
# into a temporary build directory; nothing is compiled or installed but the two checked files).
#   test_build_sh.sh SOURCE_DIR
set -u
src=$1
. "$(dirname "$0")/harness.sh"
real_cmake=$(command -v cmake)
mkdir -p "$T/bin"
# cmake: configure for real (logged); --build only logs, and leaves a stand-in DIR/lighthill
cat >"$T/bin/cmake" <<EOF
#!/bin/sh
if [ "\$1" = --build ]; then
  echo "build \$2" >>"$T/cmake.log"
  case "\$2" in "$T"/*) ;; *) echo "cmake stand-in: \$2 is not under $T" >&2; exit 1 ;; esac
  printf '#!/bin/sh\necho "lighthill stand-in: \$*"\n' >"\$2/lighthill"; chmod +x "\$2/lighthill"
  exit 0
fi
echo "configure \$*" >>"$T/cmake.log"
case " \$* " in *" -B $T/"*) ;; *) echo "cmake stand-in: not configuring under $T" >&2; exit 1 ;; esac
exec "$real_cmake" "\$@"
EOF
# dpkg-query: nothing is installed; apt-get: the lists' lock is held for the first update
printf '#!/bin/sh\nexit 1\n' >"$T/bin/dpkg-query"
cat >"$T/bin/apt-get" <<EOF
#!/bin/sh
echo "\$*" >>"$T/apt.log"
case "\$*" in *update*)
  if [ ! -e "$T/apt.held" ]; then
    : >"$T/apt.held"
    echo "E: Could not get lock /var/lib/apt/lists/lock. It is held by process 1 (apt-get)" >&2
    exit 100
  fi ;;
esac
exit 0
EOF
printf '#!/bin/sh\nexec "$@"\n' >"$T/bin/sudo"
printf '#!/bin/sh\necho "sleep $*" >>"%s"\n' "$T/apt.log" >"$T/bin/sleep"
chmod +x "$T/bin/"*
run() { # run build.sh COMMAND...: its output in $T/bs.log
  env PATH="$T/bin:$PATH" LH_BUILD_DIR="$T/b" CMAKE_GENERATOR="Unix Makefiles" sh "$src/build.sh" "$@" \
    >"$T/bs.log" 2>&1
}
flags() { # every target's compile flags in the build directory
  find "$T/b" -name flags.make | LC_ALL=C sort | xargs cat
}

# 1. the packages, through a held lock
run swim --quiet && ok || bad "build.sh swim: $(tail -5 "$T/bs.log")"
grep -q "lighthill stand-in: swim --quiet" "$T/bs.log" && ok || bad "build.sh swim did not run lighthill swim: $(tail -3 "$T/bs.log")"
[ "$(grep -c "update" "$T/apt.log")" = 2 ] && ok || bad "apt-get update was not tried again after the lock: $(cat "$T/apt.log")"
grep -q "^sleep " "$T/apt.log" && ok || bad "build.sh did not wait between the tries of apt-get update"
grep -q "waits for the package lists' lock" "$T/bs.log" && ok || bad "build.sh does not say that it waits for the lock"
grep "install" "$T/apt.log" | grep -q -- "-o DPkg::Lock::Timeout=600 install -y --no-install-recommends build-essential" &&
  ok || bad "apt-get install does not wait for the dpkg lock: $(grep install "$T/apt.log")"
grep "update" "$T/apt.log" | grep -q -- "-o DPkg::Lock::Timeout=600 update" && ok || bad "apt-get update without the lock timeout"
for p in python3-pip python3-setuptools python3-wheel python3-venv libcminpack-dev; do # (pip install ./python; lighthill fit)
  grep "install" "$T/apt.log" | grep -q " $p" && ok || bad "build.sh does not install $p"
  grep -qw -- "$p" "$src/.ci/run" && ok || bad ".ci/run does not install $p"
done

# 2. swim, then test: the same compile flags (so nothing is recompiled)
flags >"$T/flags.swim"
[ -s "$T/flags.swim" ] && ok || bad "no flags.make after build.sh swim"
grep -q -- "-Werror" "$T/flags.swim" && ok || bad "build.sh swim does not compile with -Werror"
LH_NO_APT=1 run test -N && ok || bad "build.sh test -N: $(tail -5 "$T/bs.log")"
grep -q "Total Tests:" "$T/bs.log" && ok || bad "build.sh test -N did not run ctest: $(tail -3 "$T/bs.log")"
flags >"$T/flags.test"
cmp -s "$T/flags.swim" "$T/flags.test" && ok ||
  bad "build.sh test compiles with other flags than build.sh swim: $(diff "$T/flags.swim" "$T/flags.test" | head -5)"
for k in MUJOCO PYTHON_TESTS MPI VIEW_TESTS NLOPT; do
  grep -q "^LH_REQUIRE_$k:BOOL=ON" "$T/b/CMakeCache.txt" && ok || bad "build.sh test does not set LH_REQUIRE_$k"
done
LH_NO_APT=1 run build && ok || bad "build.sh build: $(tail -5 "$T/bs.log")"
flags >"$T/flags.build"
cmp -s "$T/flags.swim" "$T/flags.build" && ok || bad "build.sh build compiles with other flags than build.sh swim"
[ "$(grep -c "update" "$T/apt.log")" = 2 ] && ok || bad "LH_NO_APT=1 still ran apt-get"

# 3. no note on the ABI of 32-byte vectors (src/dynamics/simd.h's helpers, in simd.c and batch.c)
for o in src/dynamics/simd.o src/parallel/batch.o; do
  "$real_cmake" --build "$T/b" --target "$o" >"$T/cc.log" 2>&1 && ok || bad "compile $o: $(tail -5 "$T/cc.log")"
  grep -q "ABI for passing parameters" "$T/cc.log" && bad "compiling $o prints GCC's ABI note: $(grep -m1 ABI "$T/cc.log")" || ok
done
finish test_build_sh
