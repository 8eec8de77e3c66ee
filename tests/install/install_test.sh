#!/usr/bin/env bash
# cmake --install into a fresh prefix, then build two consumers against it, each twice (with
# find_package(blendtile) and with pkg-config): tests/install/core_consumer of the maths library
# alone (blendtile::core, blendtile-core), which must link no file format library, and
# tests/install/io_consumer of the file formats (blendtile::io, blendtile-io). Each must write the
# bytes the CLI writes for the same (default) recipe: the tile's raw floats, its PNG, a PNG map.
#   install_test.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

cmake --install "$build" --prefix "$tmp/prefix" >"$tmp/install.log"
for f in lib/libblendtile_core.a lib/libblendtile_io.a lib/blendtile/blendtile_oiio.so \
  include/blendtile/tile.h include/blendtile/codec.h lib/cmake/blendtile/blendtileConfig.cmake \
  lib/pkgconfig/blendtile-core.pc lib/pkgconfig/blendtile-io.pc bin/blendtile bin/blendtile-server; do
  [[ -e "$tmp/prefix/$f" ]] || { echo "not installed: $f"; ls -R "$tmp/prefix"; exit 1; }
done
# The prefix must stand alone: no path back into the source or build tree.
src=$(cd "$here/../.." && pwd)
if grep -rl -e "$build" -e "$src/core" -e "$src/io" "$tmp/prefix/lib/cmake" "$tmp/prefix/lib/pkgconfig"; then
  echo "the installed package refers to the build or source tree"
  exit 1
fi

echo "== every installed header compiles on its own"
for h in "$tmp"/prefix/include/blendtile/*.h; do
  echo "#include \"blendtile/$(basename "$h")\"" |
    c++ -std=c++20 -fsyntax-only -x c++ -I"$tmp/prefix/include" - || { echo "in $h"; exit 1; }
done

# The maths library's consumer must not load a file format library.
no_format_libraries() {
  if ldd "$1" | grep -E 'libpng|libz\.|libdeflate|OpenImageIO'; then
    echo "$1 (blendtile::core alone) loads a file format library"
    exit 1
  fi
}

echo "== find_package(blendtile): blendtile::core, blendtile::io"
for c in core io; do
  cmake -S "$here/${c}_consumer" -B "$tmp/cmake-$c" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_PREFIX_PATH="$tmp/prefix" >/dev/null
  cmake --build "$tmp/cmake-$c" >/dev/null
done
no_format_libraries "$tmp/cmake-core/core_consumer"
"$tmp/cmake-core/core_consumer" "$tmp/cmake.f32"
"$tmp/cmake-io/io_consumer" "$tmp/cmake.png" "$tmp/cmake-map.png"

echo "== pkg-config --static blendtile-core, blendtile-io"
export PKG_CONFIG_PATH="$tmp/prefix/lib/pkgconfig"
# shellcheck disable=SC2046  # the flags are words
c++ -O2 -o "$tmp/pc-core" "$here/core_consumer/core_consumer.cc" \
  $(pkg-config --static --cflags --libs blendtile-core)
# shellcheck disable=SC2046
c++ -O2 -o "$tmp/pc-io" "$here/io_consumer/io_consumer.cc" \
  $(pkg-config --static --cflags --libs blendtile-io)
no_format_libraries "$tmp/pc-core"
"$tmp/pc-core" "$tmp/pkgconfig.f32"
"$tmp/pc-io" "$tmp/pkgconfig.png" "$tmp/pkgconfig-map.png"

"$tmp/prefix/bin/blendtile" tile --perlin -o "$tmp/cli.png"
"$tmp/prefix/bin/blendtile" tile --perlin -o "$tmp/cli.f32"
"$tmp/prefix/bin/blendtile" map --perlin --width 1024 --height 512 -o "$tmp/cli-map.png"
# JPEG needs the OpenImageIO module: the installed binary must load the prefix's own.
LD_DEBUG=files "$tmp/prefix/bin/blendtile" tile --perlin --size 64 -o "$tmp/cli.jpg" 2>"$tmp/ld.log"
grep -q "$tmp/prefix/bin/../lib/blendtile/blendtile_oiio.so" "$tmp/ld.log" || {
  echo "the installed blendtile did not load $tmp/prefix/lib/blendtile/blendtile_oiio.so"
  grep blendtile_oiio "$tmp/ld.log" | head -3
  exit 1
}
cmp "$tmp/cmake.f32" "$tmp/cli.f32"
cmp "$tmp/pkgconfig.f32" "$tmp/cli.f32"
cmp "$tmp/cmake.png" "$tmp/cli.png"
cmp "$tmp/pkgconfig.png" "$tmp/cli.png"
cmp "$tmp/cmake-map.png" "$tmp/cli-map.png"
cmp "$tmp/pkgconfig-map.png" "$tmp/cli-map.png"
echo "install test: the consumers of blendtile::core and blendtile::io wrote the CLI's bytes" \
  "($(stat -c %s "$tmp/cli.f32") and $(stat -c %s "$tmp/cli.png") bytes)"
