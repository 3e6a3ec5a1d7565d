#!/bin/sh
# SPDX-License-Identifier: MIT
# No fused multiply-add in the shipped library. The pipeline's results are bitwise the same on
# every processor (and every batched lane is bitwise its scalar run) only because each product and
# sum rounds on its own (-ffp-contract=off). GCC's vectorisers can still emit FMA forms (such as
# vfmaddsub) in code compiled for a target with FMA, e.g. an x86-64-v4 clone; this test fails if
# any FMA instruction is in the library, so such a target cannot slip in. Skips without objdump or
# off x86-64.
LIB="$1"
[ -f "$LIB" ] || { echo "usage: test_no_fma.sh path/to/liblighthill.so"; exit 2; }
command -v objdump >/dev/null 2>&1 || { echo "test_no_fma: objdump not found: skipped"; exit 0; }
case "$(uname -m)" in x86_64 | amd64) ;; *) echo "test_no_fma: not x86-64: skipped"; exit 0 ;; esac
n=$(objdump -d --no-show-raw-insn "$LIB" | grep -cE '[[:space:]]v?f(n)?m(add|sub)(sub|add)?[0-9]{3}[ps][sd][[:space:]]')
if [ "$n" -ne 0 ]; then
  echo "test_no_fma: $n FMA instructions in $LIB:"
  objdump -d --no-show-raw-insn "$LIB" | awk '/^[0-9a-f]+ <.*>:/ { f = $2 }
    /[[:space:]]v?f(n)?m(add|sub)(sub|add)?[0-9][0-9][0-9][ps][sd][[:space:]]/ { print f, $0 }' | head -20
  exit 1
fi
echo "test_no_fma: no FMA instruction in $(basename "$LIB")"
