// Blend maps: windows of the infinite plane tiled by a tile's variants (docs/design.md §2.3). The
// cell (cx, cy) uses variant hash(seed, cx, cy) mod K, so a map fetched in pieces at offsets joins
// exactly into the whole. Rows are rendered one at a time, for encoders that stream. Thread-safe.
// Rules: render_map_row and render_map take options that passed validate() and variants of one
// size, and never fail; render_map is render_map_row for every row, the same samples for any thread
// count.
#pragma once

#include <cstdint>
#include <span>

#include "blendtile/plane.h"
#include "blendtile/status.h"

namespace blendtile {

struct MapOptions {
  int width = 0;   // pixels, ≥ 1
  int height = 0;  // pixels, ≥ 1
  int64_t x = 0;   // the plane coordinate of the map's top-left pixel (may be negative)
  int64_t y = 0;
  uint64_t seed = 0;  // the arrangement seed
};

// Ok, or the first offending field ("width", "height", "x", "y") named; width × height must stay
// at most max_pixels (kTooLarge).
Status validate(const MapOptions& options, int64_t max_pixels);

// The variant of cell (cx, cy) among `variants` (≥ 1).
int cell_variant(uint64_t seed, int64_t cx, int64_t cy, int variants);

// Writes row `row` (0 ≤ row < height) of the map: options.width samples. All variants share one
// size.
void render_map_row(std::span<const Plane> variants, const MapOptions& options, int row,
                    float* out);

Plane render_map(std::span<const Plane> variants, const MapOptions& options);

}  // namespace blendtile
