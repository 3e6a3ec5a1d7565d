#!/bin/sh
# SPDX-License-Identifier: MIT
# Install the build tree into a temporary prefix, then build examples/c/swim.c against the
# installed tree (pkg-config, shared and --static; CMake find_package) and run each without
# LD_LIBRARY_PATH where docs/api.md says that works; check that only lh_* symbols are exported,
# that the installed CLI and the installed Python package (at the path docs/python.md gives) work,
# and that `pip install ./python` (python/pyproject.toml) installs a package that imports.
#   test_install.sh SOURCE_DIR BUILD_DIR
set -u
src=$1
bld=$2
. "$(dirname "$0")/harness.sh"
want="AmphiBot III swims at 0.6678 m/s"

cmake --install "$bld" --prefix "$T/p" >"$T/install.log" 2>&1 && ok || { bad "cmake --install: $(tail -5 "$T/install.log")"; }
lib=$(ls "$T"/p/lib*/liblighthill.so.2 2>/dev/null | head -1)
[ -n "$lib" ] && ok || bad "no liblighthill.so.2 installed"
libdir=$(dirname "$lib")
[ -f "$libdir/liblighthill.a" ] && ok || bad "the static library liblighthill.a is not installed"
for f in include/lighthill/lighthill.h include/lighthill/types.h include/lighthill/version.h include/lighthill/io.h \
  include/lighthill/experiments.h bin/lighthill share/lighthill/models/amphibot3.json; do
  [ -e "$T/p/$f" ] && ok || bad "not installed: $f"
done
ls "$T"/p/share/doc/lighthill/conventions.md >/dev/null 2>&1 && ok || bad "docs not installed"
grep -q "^MIT License" "$T"/p/share/doc/lighthill/LICENSE 2>/dev/null && ok || bad "LICENSE not installed in share/doc/lighthill"

# only lh_* exported
extra=$(nm -D --defined-only "$lib" | awk '{print $3}' | grep -v '^lh_' | grep -v '^_' )
[ -z "$extra" ] && ok || bad "exported symbols without the lh_ prefix: $extra"
nm -D --defined-only "$lib" | grep -q ' lhu_\| lh_recursion$\| lh_kinematics$' && bad "internal symbols exported" || ok
readelf -d "$lib" | grep -q 'SONAME.*liblighthill.so.2' && ok || bad "SONAME is not liblighthill.so.2"

# pkg-config
pcdir=$(dirname "$(ls "$T"/p/lib*/pkgconfig/lighthill.pc)")
if command -v pkg-config >/dev/null; then
  flags=$(PKG_CONFIG_PATH="$pcdir" pkg-config --cflags --libs lighthill) && ok || bad "pkg-config --cflags --libs lighthill"
  cc -std=c11 -Wall -Wextra -Werror "$src/examples/c/swim.c" $flags -o "$T/swim_pc" 2>"$T/cc.log" && ok || bad "cc with pkg-config: $(cat "$T/cc.log")"
  out=$(LD_LIBRARY_PATH="$libdir" "$T/swim_pc") && ok || bad "swim_pc failed"
  echo "$out" | grep -q "$want" && ok || bad "swim_pc prints '$out', want '$want'"
  # the prefix is not on the dynamic linker's path: the .pc file's rpath variable (docs/api.md)
  rp=$(PKG_CONFIG_PATH="$pcdir" pkg-config --variable=rpath lighthill)
  case "$rp" in -Wl,-rpath,/*) ok ;; *) bad "pkg-config --variable=rpath lighthill gives '$rp'" ;; esac
  cc -std=c11 -Wall -Wextra -Werror "$src/examples/c/swim.c" $flags $rp -o "$T/swim_rp" 2>"$T/cc.log" && ok || bad "cc with the rpath variable: $(cat "$T/cc.log")"
  out=$(env -u LD_LIBRARY_PATH "$T/swim_rp" 2>&1) && ok || bad "swim_rp (rpath) without LD_LIBRARY_PATH failed: $out"
  echo "$out" | grep -q "$want" && ok || bad "swim_rp prints '$out', want '$want'"
  # static: the archive and what it needs (the .pc file's static_libs), the rest dynamic
  stl=$(PKG_CONFIG_PATH="$pcdir" pkg-config --variable=static_libs lighthill)
  cc -std=c11 -Wall -Wextra -Werror "$src/examples/c/swim.c" $(PKG_CONFIG_PATH="$pcdir" pkg-config --cflags lighthill) $stl -o "$T/swim_sl" 2>"$T/cc.log" && ok || bad "cc with the static_libs variable ($stl): $(cat "$T/cc.log")"
  readelf -d "$T/swim_sl" 2>/dev/null | grep -q 'NEEDED.*liblighthill' && bad "swim_sl needs a shared liblighthill" || ok
  out=$(env -u LD_LIBRARY_PATH "$T/swim_sl" 2>&1) && ok || bad "swim_sl (static_libs) failed: $out"
  echo "$out" | grep -q "$want" && ok || bad "swim_sl prints '$out', want '$want'"
  # ... and in a copy of the prefix without the shared library, `pkg-config --static` links
  # liblighthill.a and what its Libs.private lists; the program needs no liblighthill.so at all
  cp -R "$T/p" "$T/ps" && rm -f "$T/ps/${libdir#"$T/p/"}"/liblighthill.so* && ok || bad "copy of the prefix"
  sflags=$(PKG_CONFIG_PATH="$T/ps/${pcdir#"$T/p/"}" pkg-config --static --cflags --libs lighthill) && ok || bad "pkg-config --static"
  cc -std=c11 -Wall -Wextra -Werror "$src/examples/c/swim.c" $sflags -o "$T/swim_st" 2>"$T/cc.log" && ok || bad "cc with pkg-config --static ($sflags): $(cat "$T/cc.log")"
  readelf -d "$T/swim_st" 2>/dev/null | grep -q 'NEEDED.*liblighthill' && bad "swim_st needs a shared liblighthill" || ok
  out=$(env -u LD_LIBRARY_PATH "$T/swim_st" 2>&1) && ok || bad "swim_st (static) failed: $out"
  echo "$out" | grep -q "$want" && ok || bad "swim_st prints '$out', want '$want'"
else
  bad "pkg-config is not installed"
fi

# CMake package
cmake -S "$src/examples/c" -B "$T/ex" -DCMAKE_PREFIX_PATH="$T/p" >"$T/cm.log" 2>&1 && ok || bad "configure the example: $(tail -5 "$T/cm.log")"
cmake --build "$T/ex" >"$T/cb.log" 2>&1 && ok || bad "build the example: $(tail -5 "$T/cb.log")"
# (CMake writes the imported library's directory into the build tree's RUNPATH)
out=$(env -u LD_LIBRARY_PATH "$T/ex/swim" 2>&1) && ok || bad "example (CMake) without LD_LIBRARY_PATH failed: $out"
echo "$out" | grep -q "$want" && ok || bad "example (CMake) prints '$out'"
# the amphibious example (docs/3d.md, Going ashore): exits 0 once the body is out of the water
out=$(cd "$src" && env -u LD_LIBRARY_PATH "$T/ex/go_ashore" 2>&1) && ok || bad "go_ashore (CMake) failed: $out"
echo "$out" | grep -q "gait switch" && ok || bad "go_ashore prints '$out'"
# ... and keeps it in the installed program with CMAKE_INSTALL_RPATH_USE_LINK_PATH (docs/api.md)
cmake --install "$T/ex" --prefix "$T/exi" >"$T/ci.log" 2>&1 && ok || bad "install the example: $(tail -5 "$T/ci.log")"
readelf -d "$T/exi/bin/swim" 2>/dev/null | grep -q "R.*PATH.*$libdir" && ok || bad "the installed example's RUNPATH lacks $libdir"
out=$(env -u LD_LIBRARY_PATH "$T/exi/bin/swim" 2>&1) && ok || bad "installed example without LD_LIBRARY_PATH failed: $out"
echo "$out" | grep -q "$want" && ok || bad "installed example prints '$out'"

# liblighthill_mpi (only in a build with MPI): lh_* symbols only, pkg-config lighthill-mpi and
# the CMake component mpi build examples/c/sweep_mpi.c, which runs on 2 ranks
mlib=$(ls "$T"/p/lib*/liblighthill_mpi.so.2 2>"$T/ls.err" | head -1)
if [ -e "$bld/lighthill-mpi.pc" ]; then # (configured only in a build with MPI)
  [ -n "$mlib" ] && ok || bad "no liblighthill_mpi.so.2 installed"
  [ -e "$T/p/include/lighthill/mpi.h" ] && ok || bad "not installed: include/lighthill/mpi.h"
  extra=$(nm -D --defined-only "$mlib" | awk '{print $3}' | grep -v '^lh_' | grep -v '^_')
  [ -z "$extra" ] && ok || bad "liblighthill_mpi exports symbols without the lh_ prefix: $extra"
  mpiexec=$(sed -n 's/^MPIEXEC_EXECUTABLE:FILEPATH=//p' "$bld/CMakeCache.txt")
  mflags=$(PKG_CONFIG_PATH="$pcdir" pkg-config --cflags --libs lighthill-mpi) && ok || bad "pkg-config lighthill-mpi"
  mflags="$mflags $(PKG_CONFIG_PATH="$pcdir" pkg-config --variable=rpath lighthill-mpi)"
  cc -std=c11 -Wall -Wextra -Werror "$src/examples/c/sweep_mpi.c" $mflags -o "$T/sweep_pc" 2>"$T/mcc.log" && ok || bad "cc with pkg-config lighthill-mpi: $(cat "$T/mcc.log")"
  want_mpi="12 gaits on 2 ranks: the fastest"
  for exe in "$T/sweep_pc" "$T/ex/sweep_mpi"; do
    out=$(env -u LD_LIBRARY_PATH OMPI_MCA_btl_vader_single_copy_mechanism=none "$mpiexec" --allow-run-as-root --oversubscribe -np 2 "$exe" 2>&1) && ok || bad "$exe on 2 ranks failed: $out"
    echo "$out" | grep -q "$want_mpi" && ok || bad "$exe prints '$out', want '$want_mpi'"
  done
  # docs/mpi.md's command for more ranks than cores, as root (README points to it), with the
  # installed CLI (which finds liblighthill_mpi through its RUNPATH) and a grid of 4 short gaits
  grep -A1 '^mpirun -np 4 build/lighthill sweep' "$src/README.md" | grep -q -- '--oversubscribe.*--allow-run-as-root' && ok ||
    bad "README's mpirun example does not say what to add (--oversubscribe, --allow-run-as-root)"
  doc=$(grep -m1 '^mpirun --oversubscribe --allow-run-as-root -np 4 build/lighthill sweep --out sweep.csv$' "$src/docs/mpi.md")
  [ -n "$doc" ] && ok || bad "docs/mpi.md lacks the mpirun command for a small machine as root"
  args=$(echo "$doc" | sed "s|^mpirun ||; s|build/lighthill|$T/p/bin/lighthill|; s|sweep.csv|$T/doc_sweep.csv|")
  (cd "$T" && env -u LD_LIBRARY_PATH OMPI_MCA_btl_vader_single_copy_mechanism=none timeout 120 "$mpiexec" \
    $args --freq 0.8,1 --amp 25,30 --waves 0.5 --duration 2) >"$T/docmpi.log" 2>&1 && ok ||
    bad "docs/mpi.md's command failed: $(tail -5 "$T/docmpi.log")"
  [ "$(tail -n +2 "$T/doc_sweep.csv" 2>/dev/null | wc -l)" = 4 ] && ok || bad "docs/mpi.md's command wrote $(head -3 "$T/doc_sweep.csv" 2>&1)"
else
  [ -z "$mlib" ] && ok || bad "liblighthill_mpi installed by a build without MPI"
  [ ! -e "$T/p/include/lighthill/mpi.h" ] && ok || bad "mpi.h installed by a build without MPI"
fi

# the installed CLI finds its library (RUNPATH $ORIGIN/../lib), and runs the main job
readelf -d "$T/p/bin/lighthill" | grep -q 'R.*PATH.*\$ORIGIN/\.\./lib' && ok || bad "the installed CLI's RUNPATH is not \$ORIGIN/../lib: $(readelf -d "$T/p/bin/lighthill" | grep PATH)"
env -u LD_LIBRARY_PATH "$T/p/bin/lighthill" --version | grep -q "lighthill 2\." && ok || bad "installed CLI --version"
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

# the installed Python package, at the path docs/python.md gives (<prefix>/lib/python3/dist-packages
# for the prefix /usr, else <prefix>/lib/python3.N/dist-packages with /usr/bin/python3's 3.N),
# finds the installed library (no LIGHTHILL_LIBRARY, not in the tree); with the first python3 on
# PATH, or Debian's, that has numpy
py=""
if [ -d "$src/python/lighthill" ] && grep -q '^LH_INSTALL_PYTHON:BOOL=ON' "$bld/CMakeCache.txt"; then
  if [ "$(sed -n 's/^CMAKE_INSTALL_PREFIX:PATH=//p' "$bld/CMakeCache.txt")" = /usr ]; then
    py="$T/p/lib/python3/dist-packages"
  else
    py="$T/p/lib/python$(/usr/bin/python3 -c 'import sys; print("%d.%d" % sys.version_info[:2])')/dist-packages"
  fi
  [ -f "$py/lighthill/__init__.py" ] && ok || bad "the Python package is not at $py: $(ls -d "$T"/p/lib/python*/*/lighthill)"
fi
interp=""
for c in python3 /usr/bin/python3; do
  if command -v "$c" >/dev/null && "$c" -c "import numpy" 2>/dev/null; then interp=$c; break; fi
done
if [ -d "$py/lighthill" ] && [ -n "$interp" ]; then
  (cd "$T" && env -u LIGHTHILL_LIBRARY PYTHONPATH="$py" "$interp" -c "import lighthill; print(lighthill.__version__); print(lighthill.LIBRARY)") >"$T/py.log" 2>&1 && ok || bad "installed python package: $(cat "$T/py.log")"
  grep -q "^2\." "$T/py.log" && ok || bad "installed python package reports version $(cat "$T/py.log")"
  grep -q "^$T/p/.*liblighthill\.so\.2$" "$T/py.log" && ok || bad "installed python package loaded $(tail -1 "$T/py.log")"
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
[ $? -eq 2 ] && grep -q "shipped models: amphibot3, amphibot3_3d, amphibot3_amphibious, eel12, eel3d, tapered" "$T/m.err" &&
  ok || bad "installed swim --model onlyhere (not shipped): $(cat "$T/m.err")"

# `pip install ./python` (python/pyproject.toml), offline and from a copy (pip builds in the tree):
# with Debian's python3 (python3-pip, python3-setuptools, python3-wheel, python3-venv), else the
# first python3 that has them
pip_py=""
for c in /usr/bin/python3 python3; do
  if command -v "$c" >/dev/null && "$c" -c "import setuptools, wheel, pip, numpy" 2>/dev/null; then pip_py=$c; break; fi
done
if [ -f "$src/python/pyproject.toml" ] && [ -n "$pip_py" ]; then
  cmake_ver=$("$T/p/bin/lighthill" --version | sed -n 's/^lighthill \([0-9.]*\).*/\1/p')
  grep -q "^version = \"$cmake_ver\"" "$src/python/pyproject.toml" && ok || bad "python/pyproject.toml's version is not the library's $cmake_ver"
  # 1. into a directory (--target: pip does not see the interpreter's numpy there, hence
  #    --no-deps), the library copied into the package first: found beside the package's modules
  cp -R "$src/python" "$T/pysrc" && rm -rf "$T/pysrc/build" "$T/pysrc"/*.egg-info && cp "$lib" "$T/pysrc/lighthill/liblighthill.so.2" && ok || bad "copy python/"
  (cd "$T" && "$pip_py" -m pip install --no-build-isolation --no-index --no-deps --target "$T/pt" "$T/pysrc") >"$T/pip.log" 2>&1 && ok || bad "pip install --target: $(tail -5 "$T/pip.log")"
  (cd "$T" && env -u LIGHTHILL_LIBRARY PYTHONPATH="$T/pt" "$pip_py" -c "import lighthill; print(lighthill.__version__); print(lighthill.LIBRARY)") >"$T/py.log" 2>&1 && ok || bad "pip --target package: $(cat "$T/py.log")"
  [ "$(cat "$T/py.log")" = "$(printf '%s\n%s' "$cmake_ver" "$T/pt/lighthill/liblighthill.so.2")" ] && ok || bad "pip --target package: $(cat "$T/py.log")"
  # 2. into a venv that sees the system's packages (numpy), the library named by LIGHTHILL_LIBRARY
  if "$pip_py" -m venv --system-site-packages "$T/venv" >"$T/venv.log" 2>&1; then
    rm -rf "$T/pysrc" && cp -R "$src/python" "$T/pysrc" && rm -rf "$T/pysrc/build" "$T/pysrc"/*.egg-info "$T/pysrc/lighthill"/liblighthill.so*
    (cd "$T" && "$T/venv/bin/python" -m pip install --no-build-isolation --no-index "$T/pysrc") >"$T/pip.log" 2>&1 && ok || bad "pip install in a venv: $(tail -5 "$T/pip.log")"
    (cd "$T" && LIGHTHILL_LIBRARY="$lib" "$T/venv/bin/python" -c "import lighthill, importlib.metadata as md; print(md.version('lighthill')); print(lighthill.__version__); print(lighthill.LIBRARY); print(lighthill.__file__)") >"$T/py.log" 2>&1 && ok || bad "venv package: $(cat "$T/py.log")"
    [ "$(head -3 "$T/py.log")" = "$(printf '%s\n%s\n%s' "$cmake_ver" "$cmake_ver" "$lib")" ] && ok || bad "venv package: $(cat "$T/py.log")"
    grep -q "^$T/venv/lib/python3.*/site-packages/lighthill/__init__.py$" "$T/py.log" && ok || bad "venv package imported from $(tail -1 "$T/py.log")"
  else
    bad "python3 -m venv (Debian: python3-venv): $(tail -3 "$T/venv.log")"
  fi
elif [ -f "$src/python/pyproject.toml" ]; then
  echo "test_install: no python3 with setuptools, wheel and pip: pip install ./python is not checked"
fi
finish test_install
