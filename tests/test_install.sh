#!/bin/sh
# Install the build tree into a temporary prefix, then build examples/c/swim.c against the
# installed tree twice (pkg-config; CMake find_package) and run both; check that only lh_*
# symbols are exported and that the installed CLI and Python package work.
#   test_install.sh SOURCE_DIR BUILD_DIR
set -u
src=$1
bld=$2
. "$(dirname "$0")/harness.sh"
want="AmphiBot III swims at 0.6678 m/s"

cmake --install "$bld" --prefix "$T/p" >"$T/install.log" 2>&1 && ok || { bad "cmake --install: $(tail -5 "$T/install.log")"; }
lib=$(ls "$T"/p/lib*/liblighthill.so.1 2>/dev/null | head -1)
[ -n "$lib" ] && ok || bad "no liblighthill.so.1 installed"
for f in include/lighthill/lighthill.h include/lighthill/version.h include/lighthill/io.h \
  include/lighthill/experiments.h bin/lighthill share/lighthill/models/amphibot3.json; do
  [ -e "$T/p/$f" ] && ok || bad "not installed: $f"
done
ls "$T"/p/share/doc/lighthill/conventions.md >/dev/null 2>&1 && ok || bad "docs not installed"

# only lh_* exported
extra=$(nm -D --defined-only "$lib" | awk '{print $3}' | grep -v '^lh_' | grep -v '^_' )
[ -z "$extra" ] && ok || bad "exported symbols without the lh_ prefix: $extra"
nm -D --defined-only "$lib" | grep -q ' lhu_\| lh_recursion$\| lh_kinematics$' && bad "internal symbols exported" || ok
readelf -d "$lib" | grep -q 'SONAME.*liblighthill.so.1' && ok || bad "SONAME is not liblighthill.so.1"

# pkg-config
pcdir=$(dirname "$(ls "$T"/p/lib*/pkgconfig/lighthill.pc)")
if command -v pkg-config >/dev/null; then
  flags=$(PKG_CONFIG_PATH="$pcdir" pkg-config --cflags --libs lighthill) && ok || bad "pkg-config --cflags --libs lighthill"
  cc -std=c11 -Wall -Wextra -Werror "$src/examples/c/swim.c" $flags -o "$T/swim_pc" 2>"$T/cc.log" && ok || bad "cc with pkg-config: $(cat "$T/cc.log")"
  out=$(LD_LIBRARY_PATH="$(dirname "$lib")" "$T/swim_pc") && ok || bad "swim_pc failed"
  echo "$out" | grep -q "$want" && ok || bad "swim_pc prints '$out', want '$want'"
else
  bad "pkg-config is not installed"
fi

# CMake package
cmake -S "$src/examples/c" -B "$T/ex" -DCMAKE_PREFIX_PATH="$T/p" >"$T/cm.log" 2>&1 && ok || bad "configure the example: $(tail -5 "$T/cm.log")"
cmake --build "$T/ex" >"$T/cb.log" 2>&1 && ok || bad "build the example: $(tail -5 "$T/cb.log")"
out=$(LD_LIBRARY_PATH="$(dirname "$lib")" "$T/ex/swim") && ok || bad "example (CMake) failed"
echo "$out" | grep -q "$want" && ok || bad "example (CMake) prints '$out'"

# liblighthill_mpi (only in a build with MPI): lh_* symbols only, pkg-config lighthill-mpi and
# the CMake component mpi build examples/c/sweep_mpi.c, which runs on 2 ranks
mlib=$(ls "$T"/p/lib*/liblighthill_mpi.so.1 2>"$T/ls.err" | head -1)
if [ -e "$bld/lighthill-mpi.pc" ]; then # (configured only in a build with MPI)
  [ -n "$mlib" ] && ok || bad "no liblighthill_mpi.so.1 installed"
  [ -e "$T/p/include/lighthill/mpi.h" ] && ok || bad "not installed: include/lighthill/mpi.h"
  extra=$(nm -D --defined-only "$mlib" | awk '{print $3}' | grep -v '^lh_' | grep -v '^_')
  [ -z "$extra" ] && ok || bad "liblighthill_mpi exports symbols without the lh_ prefix: $extra"
  mpiexec=$(sed -n 's/^MPIEXEC_EXECUTABLE:FILEPATH=//p' "$bld/CMakeCache.txt")
  mflags=$(PKG_CONFIG_PATH="$pcdir" pkg-config --cflags --libs lighthill-mpi) && ok || bad "pkg-config lighthill-mpi"
  cc -std=c11 -Wall -Wextra -Werror "$src/examples/c/sweep_mpi.c" $mflags -o "$T/sweep_pc" 2>"$T/mcc.log" && ok || bad "cc with pkg-config lighthill-mpi: $(cat "$T/mcc.log")"
  want_mpi="12 gaits on 2 ranks: the fastest"
  for exe in "$T/sweep_pc" "$T/ex/sweep_mpi"; do
    out=$(OMPI_MCA_btl_vader_single_copy_mechanism=none LD_LIBRARY_PATH="$(dirname "$lib")" "$mpiexec" --allow-run-as-root --oversubscribe -np 2 "$exe" 2>&1) && ok || bad "$exe on 2 ranks failed: $out"
    echo "$out" | grep -q "$want_mpi" && ok || bad "$exe prints '$out', want '$want_mpi'"
  done
else
  [ -z "$mlib" ] && ok || bad "liblighthill_mpi installed by a build without MPI"
  [ ! -e "$T/p/include/lighthill/mpi.h" ] && ok || bad "mpi.h installed by a build without MPI"
fi

# the installed CLI finds its library (RPATH), and runs the main job
"$T/p/bin/lighthill" --version | grep -q "lighthill 1\." && ok || bad "installed CLI --version"
"$T/p/bin/lighthill" swim --duration 2 --quiet >/dev/null && ok || bad "installed CLI swim"

# the installed CLI writes a page, and renders a GIF with the installed renderer (where the system
# python3 has matplotlib and Pillow)
"$T/p/bin/lighthill" view --out "$T/v.html" --duration 1 --quiet && grep -q "lighthill recording" "$T/v.html" && ok || bad "installed CLI view"
ls "$T"/p/lib/python3*/dist-packages/lighthill/animate.py >/dev/null 2>&1 && ok || bad "the renderer lighthill/animate.py is not installed"
if /usr/bin/python3 -c "import numpy, matplotlib, PIL" 2>/dev/null; then
  # (through a wrapper that notes where the renderer and the library were looked for)
  printf '#!/bin/sh\necho "$PYTHONPATH|$LIGHTHILL_LIBRARY" >"%s"\nexec /usr/bin/python3 "$@"\n' "$T/where" >"$T/py.sh"
  chmod +x "$T/py.sh"
  (cd "$T" && env -u PYTHONPATH -u LIGHTHILL_LIBRARY LIGHTHILL_PYTHON="$T/py.sh" "$T/p/bin/lighthill" animate --out "$T/a.gif" --duration 0.5 --fps 4 --size 64x48 --quiet) >"$T/anim.log" 2>&1 && [ -s "$T/a.gif" ] && ok || bad "installed CLI animate: $(tail -3 "$T/anim.log")"
  case "$(cat "$T/where")" in
    "$T/p/bin/../lib"*/dist-packages\|"$T/p/"*liblighthill.so*) ok ;;
    *) bad "the installed animate used the renderer/library at $(cat "$T/where")" ;;
  esac
fi

# the installed Python package finds the installed library (no LIGHTHILL_LIBRARY, not in the tree)
# (with the first python3 on PATH, or Debian's, that has numpy)
py=$(ls -d "$T"/p/lib/python3*/dist-packages 2>/dev/null | head -1)
interp=""
for c in python3 /usr/bin/python3; do
  if command -v "$c" >/dev/null && "$c" -c "import numpy" 2>/dev/null; then interp=$c; break; fi
done
if [ -n "$py" ] && [ -d "$py/lighthill" ] && [ -n "$interp" ]; then
  (cd "$T" && env -u LIGHTHILL_LIBRARY PYTHONPATH="$py" "$interp" -c "import lighthill; print(lighthill.__version__)") >"$T/py.log" 2>&1 && ok || bad "installed python package: $(cat "$T/py.log")"
  grep -q "^1\." "$T/py.log" && ok || bad "installed python package reports version $(cat "$T/py.log")"
elif [ -d "$src/python/lighthill" ]; then
  echo "test_install: no python3 with numpy: the installed Python package is not checked"
fi

# the installed CLI finds the shipped models by name (eel12, eel12.json) in its
# share/lighthill/models, found from the executable's location: also in a moved prefix, and not
# from the source tree (a model only in the moved prefix is found; the unmoved one lacks it)
TP=$(cd "$T" && pwd -P)
cp -a "$TP/p" "$TP/moved"
sed 's/"name": "eel12"/"name": "onlyhere"/' "$TP/p/share/lighthill/models/eel12.json" \
  >"$TP/moved/share/lighthill/models/onlyhere.json"
for pre in p moved; do
  for name in eel12 eel12.json; do
    (cd / && "$TP/$pre/bin/lighthill" swim --model $name --duration 1 --json) >"$T/m.json" 2>"$T/m.err" &&
      grep -q '"model": "eel12"' "$T/m.json" && ok || bad "installed ($pre) swim --model $name: $(cat "$T/m.err")"
  done
  "$TP/$pre/bin/lighthill" model list >"$T/list.txt" 2>&1
  grep -q "^in $TP/$pre/share/lighthill/models:" "$T/list.txt" && grep -q "^  eel12 " "$T/list.txt" &&
    ok || bad "installed ($pre) model list: $(cat "$T/list.txt")"
done
(cd / && "$TP/moved/bin/lighthill" swim --model onlyhere --duration 1 --json) 2>"$T/m.err" |
  grep -q '"model": "onlyhere"' && ok || bad "the moved prefix's own model: $(cat "$T/m.err")"
(cd / && "$TP/p/bin/lighthill" swim --model onlyhere --duration 1) >/dev/null 2>"$T/m.err"
[ $? -eq 2 ] && grep -q "shipped models: amphibot3, amphibot3_3d, eel12, eel3d, tapered" "$T/m.err" &&
  ok || bad "installed swim --model onlyhere (not shipped): $(cat "$T/m.err")"
finish test_install
