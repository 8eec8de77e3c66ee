#!/usr/bin/env bash
# The peak resident memory of `blendtile tile` on a 16-megapixel RGB photograph (4096², a tile of
# its own size): at most BYTES_PER_PIXEL bytes per source pixel, the whole process.
#   tile_peak_rss_test.sh CLI_BIN [BYTES_PER_PIXEL]
# The default bound, 16, is the target: the pipeline's 2.75 planes (11 B/pixel, docs/design.md
# §2.12) plus code, libraries, decoder and encoder rows; the texture is decoded straight into its
# luma plane (plane_decode.h), which becomes the pipeline's source.
set -euo pipefail
cli=$1
bound=${2:-16}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# A colour photograph stand-in: marble through the map of a Perlin tile, 4096² RGB.
"$cli" shade --perlin --size 512 --fn marble --width 4096 --height 4096 -o "$work/photo.png"
peak_kb() { /usr/bin/time -f %M "$@" 2>&1 >/dev/null | tail -1; }
kb=$(peak_kb "$cli" tile --texture "$work/photo.png" -o "$work/tile.png")
pixels=$((4096 * 4096))
echo "blendtile tile 4096x4096: peak RSS $((kb / 1024)) MiB, $((kb * 1024 / pixels)) B/pixel (bound $bound)"
if ((kb * 1024 > bound * pixels)); then
  echo "FAIL: over $bound bytes per source pixel"
  exit 1
fi
