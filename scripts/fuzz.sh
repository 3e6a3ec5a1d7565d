#!/bin/sh
# SPDX-License-Identifier: MIT
# Fuzz the parsers of hostile input: scripts/fuzz.sh [SECONDS]   (default 60, split between the
# targets so that the whole run takes about SECONDS):
#   fuzz_model       the model-file loader (tests/fuzz/fuzz_model.c, seeds tests/fuzz/corpus/)
#   fuzz_sweep_rows  the rows of a sweep CSV being resumed (src/io/sweep_rows.c,
#                    seeds tests/fuzz/corpus_sweep_rows/)
#   fuzz_accel       lighthill accel's stdin (app/accel_input.c, seeds tests/fuzz/corpus_accel/)
#
# Builds each target and the library sources straight from src/ (and app/) with clang and
# libFuzzer, AddressSanitizer and UndefinedBehaviorSanitizer (not via the CMake build; Debian:
# apt-get install clang libclang-rt-14-dev), then runs it on its seed corpus (inputs up to 64 KiB).
# Exits non-zero on a crash, a sanitizer report, a leak or a timeout; the reproducer is written
# to $FUZZ_OUT/artifacts/TARGET/ (FUZZ_OUT defaults to build-fuzz/). New inputs found go to
# $FUZZ_OUT/corpus/TARGET/, not into the source tree. To replay a reproducer:
#   build-fuzz/fuzz_model build-fuzz/artifacts/fuzz_model/crash-...
set -eu
secs=${1:-60}
case $secs in '' | *[!0-9]*) echo "usage: $0 [SECONDS]" >&2; exit 2 ;; esac
root=$(cd "$(dirname "$0")/.." && pwd)
out=${FUZZ_OUT:-$root/build-fuzz}
cc=${CC_FUZZ:-clang}
flags="-std=c11 -g -O1 -fno-omit-frame-pointer -ffp-contract=off -D_POSIX_C_SOURCE=200809L
  -D_DEFAULT_SOURCE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all"
targets="fuzz_model fuzz_sweep_rows fuzz_accel"
# the version header CMake generates, made here from the same template and project() version
ver=$(sed -n 's/^project(lighthill VERSION \([0-9.]*\).*/\1/p' "$root/CMakeLists.txt")
mkdir -p "$out/include/lighthill"
sed -e "s/@PROJECT_VERSION@/$ver/" -e "s/@PROJECT_VERSION_MAJOR@/${ver%%.*}/" \
  -e "s/@PROJECT_VERSION_MINOR@/$(echo "$ver" | cut -d. -f2)/" \
  -e "s/@PROJECT_VERSION_PATCH@/$(echo "$ver" | cut -d. -f3)/" \
  "$root/include/lighthill/version.h.in" >"$out/include/lighthill/version.h"
each=$((secs / 3))
[ "$each" -ge 1 ] || each=1
for t in $targets; do
  mkdir -p "$out/corpus/$t" "$out/artifacts/$t"
  case $t in
  fuzz_model) srcs="$root/tests/fuzz/fuzz_model.c" ;;
  fuzz_sweep_rows) srcs="$root/tests/fuzz/fuzz_sweep_rows.c" ;;
  fuzz_accel) srcs="$root/tests/fuzz/fuzz_accel.c $root/app/accel_input.c" ;;
  esac
  # the core library's sources (src/parallel/mpi*.c are liblighthill_mpi's, built only with MPI)
  lib=$(ls "$root"/src/*.c "$root"/src/*/*.c | grep -v '/parallel/mpi[a-z_]*\.c$')
  # shellcheck disable=SC2086
  $cc $flags -I"$root/include" -I"$out/include" -I"$root/src" -I"$root/app" $lib $srcs \
    -lcjson -lm \
    -o "$out/$t"
done
for t in $targets; do
  case $t in
  fuzz_model) seeds="$root/tests/fuzz/corpus" dict="-dict=$root/tests/fuzz/model.dict" ;;
  fuzz_sweep_rows) seeds="$root/tests/fuzz/corpus_sweep_rows" dict="" ;;
  fuzz_accel) seeds="$root/tests/fuzz/corpus_accel" dict="" ;;
  esac
  echo "fuzz.sh: running $out/$t for $each s"
  # shellcheck disable=SC2086
  "$out/$t" -max_len=65536 -max_total_time="$each" -timeout=10 -rss_limit_mb=2048 $dict \
    -print_final_stats=1 -artifact_prefix="$out/artifacts/$t/" "$out/corpus/$t" "$seeds"
done
