#!/usr/bin/env bash
# cmake --install into a fresh prefix, then build tests/install/consumer against it twice, with
# find_package(blendtile) and with pkg-config, and check both write the bytes the CLI writes for
# the same (default) recipe: its tile, and a map of it.
#   install_test.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

cmake --install "$build" --prefix "$tmp/prefix" >"$tmp/install.log"
for f in lib/libblendtile_core.a lib/blendtile/blendtile_oiio.so include/blendtile/tile.h lib/cmake/blendtile/blendtileConfig.cmake \
  lib/pkgconfig/blendtile.pc bin/blendtile bin/blendtile-server; do
  [[ -e "$tmp/prefix/$f" ]] || { echo "not installed: $f"; ls -R "$tmp/prefix"; exit 1; }
done
# The prefix must stand alone: no path back into the source or build tree.
if grep -rl -e "$build" -e "$(cd "$here/../.." && pwd)/core" "$tmp/prefix/lib/cmake" "$tmp/prefix/lib/pkgconfig"; then
  echo "the installed package refers to the build or source tree"
  exit 1
fi

echo "== every installed header compiles on its own"
for h in "$tmp"/prefix/include/blendtile/*.h; do
  echo "#include \"blendtile/$(basename "$h")\"" |
    c++ -std=c++20 -fsyntax-only -x c++ -I"$tmp/prefix/include" - || { echo "in $h"; exit 1; }
done

echo "== find_package(blendtile)"
cmake -S "$here/consumer" -B "$tmp/cmake-build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$tmp/prefix" >/dev/null
cmake --build "$tmp/cmake-build" >/dev/null
"$tmp/cmake-build/consumer" "$tmp/cmake.png" "$tmp/cmake-map.png"

echo "== pkg-config --static blendtile"
export PKG_CONFIG_PATH="$tmp/prefix/lib/pkgconfig"
# shellcheck disable=SC2046  # the flags are words
c++ -O2 -o "$tmp/pc-consumer" "$here/consumer/consumer.cc" $(pkg-config --static --cflags --libs blendtile)
"$tmp/pc-consumer" "$tmp/pkgconfig.png" "$tmp/pkgconfig-map.png"

"$tmp/prefix/bin/blendtile" tile --perlin -o "$tmp/cli.png"
"$tmp/prefix/bin/blendtile" map --perlin --width 1024 --height 512 -o "$tmp/cli-map.png"
# JPEG needs the OpenImageIO module: the installed binary must load the prefix's own.
LD_DEBUG=files "$tmp/prefix/bin/blendtile" tile --perlin --size 64 -o "$tmp/cli.jpg" 2>"$tmp/ld.log"
grep -q "$tmp/prefix/bin/../lib/blendtile/blendtile_oiio.so" "$tmp/ld.log" || {
  echo "the installed blendtile did not load $tmp/prefix/lib/blendtile/blendtile_oiio.so"
  grep blendtile_oiio "$tmp/ld.log" | head -3
  exit 1
}
cmp "$tmp/cmake.png" "$tmp/cli.png"
cmp "$tmp/pkgconfig.png" "$tmp/cli.png"
cmp "$tmp/cmake-map.png" "$tmp/cli-map.png"
cmp "$tmp/pkgconfig-map.png" "$tmp/cli-map.png"
echo "install test: both consumers wrote the CLI's bytes ($(stat -c %s "$tmp/cli.png") bytes)"
