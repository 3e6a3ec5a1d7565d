#!/bin/sh
# Fuzz the model-file loader: scripts/fuzz.sh [SECONDS]   (default 60)
#
# Builds tests/fuzz/fuzz_model.c and the library sources straight from src/ with clang and
# libFuzzer, AddressSanitizer and UndefinedBehaviorSanitizer (not via the CMake build), then runs
# it for SECONDS on the seed corpus tests/fuzz/corpus/ (inputs up to 64 KiB). Exits non-zero on a
# crash, a sanitizer report, a leak or a timeout; the reproducer is written to
# $FUZZ_OUT/artifacts/ (FUZZ_OUT defaults to build-fuzz/). New inputs found go to
# $FUZZ_OUT/corpus/, not into the source tree. To replay a reproducer:
#   build-fuzz/fuzz_model build-fuzz/artifacts/crash-...
set -eu
secs=${1:-60}
case $secs in '' | *[!0-9]*) echo "usage: $0 [SECONDS]" >&2; exit 2 ;; esac
root=$(cd "$(dirname "$0")/.." && pwd)
out=${FUZZ_OUT:-$root/build-fuzz}
cc=${CC_FUZZ:-clang}
mkdir -p "$out/corpus" "$out/artifacts"
$cc -std=c11 -g -O1 -fno-omit-frame-pointer -ffp-contract=off \
  -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE \
  -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
  -I"$root/include" -I"$root/src" \
  "$root"/src/*.c "$root/tests/fuzz/fuzz_model.c" -lcjson -lm -o "$out/fuzz_model"
echo "fuzz.sh: running $out/fuzz_model for $secs s"
"$out/fuzz_model" -max_len=65536 -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 \
  -dict="$root/tests/fuzz/model.dict" -print_final_stats=1 -artifact_prefix="$out/artifacts/" "$out/corpus" "$root/tests/fuzz/corpus"
