#!/bin/sh
# SPDX-License-Identifier: MIT
# Every source file of the tree names the project's licence (LICENSE, MIT) in an SPDX line within
# its first two lines (after a #! or <!DOCTYPE line): C and headers, Python, shell, CMake,
# pkg-config templates, the viewer page. Data (models, corpora, JSON, figures) and docs are not
# source. Usage: test_licence.sh SOURCE_DIR
. "$(dirname "$0")/harness.sh"
SRC=${1:-$(dirname "$0")/..}
grep -q "^MIT License" "$SRC/LICENSE" && ok || bad "LICENSE is not the MIT licence"
n=0
for f in $(cd "$SRC" && find include src app tests examples scripts python bench cmake \
  -type f \( -name '*.c' -o -name '*.h' -o -name '*.in' -o -name '*.py' -o -name '*.sh' \
  -o -name '*.cmake' -o -name '*.html' -o -name '*.toml' -o -name CMakeLists.txt \) \
  -not -path 'tests/bad_models/*' -not -path 'tests/fuzz/corpus*' -not -path '*/__pycache__/*' \
  -not -path 'python/build/*' -not -path '*.egg-info/*' | sort) CMakeLists.txt build.sh .ci/run; do
  n=$((n + 1))
  head -n 2 "$SRC/$f" | grep -q "SPDX-License-Identifier: MIT" && ok || bad "$f: no SPDX line in its first two lines"
done
[ "$n" -gt 100 ] && ok || bad "only $n source files found (is the list broken?)"
finish test_licence
