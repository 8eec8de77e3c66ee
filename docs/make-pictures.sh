#!/usr/bin/env bash
# Makes the README's pictures with the CLI: a photograph's centre crop and its repeatable tile,
# each alone and tiled 2×2, a Perlin map with variants, a gravel tile's map in cells against
# stochastic (joined and halved with vips, libvips-tools), a 4-layer splat beside its blend, the
# five functions of the map on a Perlin map, and the paper's Fig. 5 (shaded unprocessed noise
# against its shaded repeatable tile, each tiled 2×2). docs/make-pictures.sh [BLENDTILE]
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
# The five functions of the map on one Perlin map (4 variants), side by side.
shade_row=()
for fn in ramp marble wood clouds normal; do
  "$bin" shade --fn "$fn" --perlin --seed 7 --variants 4 --size 128 --width 256 --height 256 \
    --compression 9 -o "$tmp/fn-$fn.png"
  shade_row+=("$tmp/fn-$fn.png")
done
vips arrayjoin "${shade_row[*]}" "$img/shade-functions.png[compression=9,filter=all,strip]" \
  --shim 8 --background 255
# The paper's Fig. 5: a 256² crop of a larger Perlin noise (so not periodic) shaded as it is and
# as a repeatable tile, each tiled 2×2; rows marble, wood, clouds.
"$bin" tile --perlin --seed 3 --size 512 --frequency 4 -o "$tmp/noise512.png"
vips crop "$tmp/noise512.png" "$tmp/noise.png" 0 0 256 256
fig5=()
for fn in marble wood clouds; do
  "$bin" shade --fn "$fn" --texture "$tmp/noise.png" --levels 0 --no-periodize --normalize none \
    --width 512 --height 512 -o "$tmp/fig5-$fn-source.png"
  "$bin" shade --fn "$fn" --texture "$tmp/noise.png" --width 512 --height 512 \
    -o "$tmp/fig5-$fn-tile.png"
  fig5+=("$tmp/fig5-$fn-source.png" "$tmp/fig5-$fn-tile.png")
done
vips arrayjoin "${fig5[*]}" "$tmp/fig5.v" --across 2 --shim 16 --background 255
vips resize "$tmp/fig5.v" "$img/shade-fig5.png[compression=9,filter=all,strip]" 0.5
for fn in marble wood clouds; do
  for kind in source tile; do
    echo "$fn $kind: $("$bin" score "$tmp/fig5-$fn-$kind.png" | grep seam_score)"
  done
done
"$bin" score "$img/source-2x2.png" | grep seam_score
"$bin" score "$img/tile.png" | grep seam_score
