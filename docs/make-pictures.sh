#!/usr/bin/env bash
# Makes the README's pictures with the CLI: a photograph's centre crop and its repeatable tile,
# each alone and tiled 2×2, and a Perlin map with variants. docs/make-pictures.sh [BLENDTILE]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin=${1:-$root/build/cli/blendtile}
img="$root/docs/images"
"$root/scripts/fetch-test-images.sh" "$root/build/testdata" >/dev/null
photo="$root/build/testdata/astronaut.png"
mkdir -p "$img"
common=(--texture "$photo" --size 256 --compression 9)
"$bin" tile "${common[@]}" -o "$img/tile.png" --source-out "$img/source.png"
"$bin" map "${common[@]}" --levels 0 --no-periodize --normalize none --width 512 --height 512 \
  -o "$img/source-2x2.png"
"$bin" map "${common[@]}" --width 512 --height 512 -o "$img/tile-2x2.png"
"$bin" map --perlin --seed 7 --variants 6 --compression 9 --width 1024 --height 384 \
  -o "$img/perlin-map.png"
"$bin" score "$img/source-2x2.png" | grep seam_score
"$bin" score "$img/tile.png" | grep seam_score
