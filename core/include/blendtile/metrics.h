// Seam and repetition metrics (docs/design.md §2.5). Tests, benchmarks and the service all report
// these same definitions. Computed in double precision in a fixed order. Thread-safe.
#pragma once

#include "blendtile/plane.h"

namespace blendtile {

// (mean |T[y][0] − T[y][W−1]| + mean |T[0][x] − T[H−1][x]|) / (mean |Δx| + mean |Δy|) over the
// interior neighbour pairs. About 1 when the wrap-around looks like any other pair of neighbours;
// 0 for a flat tile. Needs W, H ≥ 2.
double seam_score(const Plane& tile);

// The same ratio for the pairs that straddle cell boundaries of a map whose cells are
// tile_width × tile_height and whose pixel (0, 0) is a cell corner, against all other pairs.
double cell_seam_score(const Plane& map, int tile_width, int tile_height);

// Pearson correlation of map[y][x] with map[y][x + tile_width] over the pixels where both exist:
// 1 for plain tiling, lower for less visible repetition. 0 when either side is flat.
double period_correlation(const Plane& map, int tile_width);

// Pearson correlation of two planes of one size; 0 when either is flat.
double pearson_correlation(const Plane& a, const Plane& b);

}  // namespace blendtile
