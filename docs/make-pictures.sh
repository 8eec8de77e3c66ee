#!/usr/bin/env bash
# Makes the README's pictures with the CLI: a photograph's centre crop and its repeatable tile,
# each alone and tiled 2×2, a Perlin map with variants, a gravel tile's map in cells against
# stochastic (joined and halved with vips, libvips-tools), and a 4-layer splat beside its blend.
# docs/make-pictures.sh [BLENDTILE]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin=${1:-$root/build/cli/blendtile}
img="$root/docs/images"
"$root/scripts/fetch-test-images.sh" "$root/build/testdata" >/dev/null
photo="$root/build/testdata/astronaut.png"
mkdir -p "$img"
command -v vips >/dev/null || { echo "vips is missing: apt-get install libvips-tools" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
common=(--texture "$photo" --size 256 --compression 9)
"$bin" tile "${common[@]}" -o "$img/tile.png" --source-out "$img/source.png"
"$bin" map "${common[@]}" --levels 0 --no-periodize --normalize none --width 512 --height 512 \
  -o "$img/source-2x2.png"
"$bin" map "${common[@]}" --width 512 --height 512 -o "$img/tile-2x2.png"
"$bin" map --perlin --seed 7 --variants 6 --compression 9 --width 1024 --height 384 \
  -o "$img/perlin-map.png"
# The same 128x128 gravel tile as 1024x1024 maps: its repeats in cells, none in stochastic.
for arrangement in cells stochastic; do
  "$bin" map --texture "$root/build/testdata/gravel.png" --size 128 --width 1024 --height 1024 \
    --arrangement "$arrangement" --compression 1 -o "$tmp/$arrangement.png"
done
vips join "$tmp/cells.png" "$tmp/stochastic.png" "$tmp/joined.v" horizontal --shim 16 \
  --background 255
vips resize "$tmp/joined.v" "$img/cells-stochastic.png[compression=9,filter=all,strip]" 0.5
# A 4-layer splat of a Perlin map beside the blend its weights give (brick, grass, gravel, the
# photograph): layers 1-3 of the splat shown as red, green and blue, layer 4 as black.
t="$root/build/testdata"
splat=(--perlin --seed 3 --size 128 --variants 4 --border 16 --width 512 --height 512
  --thresholds 0.4,0.5,0.6 --softness 0.08)
"$bin" splat "${splat[@]}" --layers 4 -o "$tmp/splat.png"
"$bin" blend "${splat[@]}" --layers "$t/brick.png,$t/grass.png,$t/gravel.png,$photo" \
  -o "$tmp/blend4.png"
vips extract_band "$tmp/splat.png" "$tmp/splat-rgb.v" 0 --n 3
vips join "$tmp/splat-rgb.v" "$tmp/blend4.png" "$img/splat-blend.png[compression=9,filter=all,strip]" \
  horizontal --shim 16 --background 255
"$bin" score "$img/source-2x2.png" | grep seam_score
"$bin" score "$img/tile.png" | grep seam_score
