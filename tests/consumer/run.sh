#!/bin/sh
# Installs the build tree into a fresh prefix (cmake --install) and builds two programs outside appfab
# against it: one through find_package(appfab) (CMakeLists.txt here), one through pkg-config appfab.
# Each must read the installed data and compute rho correctly (rho_check.cpp).
#   run.sh BUILD_DIR SOURCE_DIR(tests/consumer) CMAKE CXX
set -eu
build=$1 src=$2 cmake=$3 cxx=$4
work="$build/consumer-test"
rm -rf "$work"
mkdir -p "$work"
prefix="$work/prefix"
"$cmake" --install "$build" --prefix "$prefix" > "$work/install.log"
for f in lib/cmake/appfab/appfabConfig.cmake lib/cmake/appfab/appfabConfigVersion.cmake \
         lib/cmake/appfab/appfabTargets.cmake lib/pkgconfig/appfab.pc lib/libappfab_optics.a \
         include/appfab/optics/rho_table.h share/appfab/data/optics/rho_table_eta1.41.json; do
  [ -e "$prefix/$f" ] || { echo "FAIL: the install has no $f" >&2; exit 1; }
done
data="$prefix/share/appfab/data"
# The installed library, not this source tree, must provide the data: point it there as a user would.
export APPFAB_DATA_DIR="$data"

echo "== find_package(appfab)"
"$cmake" -S "$src" -B "$work/cmake-build" -G Ninja -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_CXX_COMPILER="$cxx" \
  -DCMAKE_BUILD_TYPE=Release > "$work/cmake-configure.log" || { cat "$work/cmake-configure.log"; exit 1; }
[ "$(cat "$work/cmake-build/data_dir.txt")" = "$data" ] || { echo "FAIL: appfab_DATA_DIR is not $data" >&2; exit 1; }
"$cmake" --build "$work/cmake-build" > "$work/cmake-build.log" || { cat "$work/cmake-build.log"; exit 1; }
"$work/cmake-build/rho_check" "$data"

echo "== pkg-config appfab"
export PKG_CONFIG_PATH="$prefix/lib/pkgconfig"
[ "$(pkg-config --variable=datadir appfab)" = "$data" ] || { echo "FAIL: pkg-config datadir" >&2; exit 1; }
# shellcheck disable=SC2046
"$cxx" -O2 -o "$work/rho_check_pc" "$src/rho_check.cpp" $(pkg-config --cflags --libs appfab)
"$work/rho_check_pc" "$data"
echo "ok"
