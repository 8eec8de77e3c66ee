// A map row as runs of tile rows (docs/design.md §2.3), shared by render_map_row and the map
// encoder (blendtile_io).
#pragma once

#include <algorithm>
#include <cstdint>

#include "blendtile/map.h"
#include "blendtile/periodic.h"

namespace blendtile {

// The tile row that row `row` of the map shows.
inline int map_tile_row(const MapOptions& o, int tile_height, int row) {
  return periodic_index(o.y + row, tile_height);
}

// Calls f(variant, tile_x, length, map_x) for each run of row `row` that falls in one cell, left
// to right: map pixels [map_x, map_x + length) are the tile row's [tile_x, tile_x + length) of
// that cell's variant (among `variants`).
template <typename F>
void for_each_cell_run(const MapOptions& o, int tile_width, int tile_height, int variants, int row,
                       F&& f) {
  const int64_t cy = period_of(o.y + row, tile_height);
  int64_t gx = o.x;
  for (int i = 0; i < o.width;) {
    const int64_t cx = period_of(gx, tile_width);
    const int tx = periodic_index(gx, tile_width);
    const int length = std::min(tile_width - tx, o.width - i);
    f(cell_variant(o.seed, cx, cy, variants), tx, length, i);
    i += length;
    gx += length;
  }
}

}  // namespace blendtile
