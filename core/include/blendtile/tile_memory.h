// What the tile pipeline holds in memory at its peak, from the plane counts of docs/design.md
// §2.12, so that a server can count a generation before it runs. Thread-safe.
#pragma once

#include <cstddef>

#include "blendtile/tile.h"

namespace blendtile {

// The most bytes of planes make_tiles holds at once for this recipe (which passed validate()),
// its result included, with a texture of source_width × source_height (ignored for Perlin). The
// texture itself, and 1-D scratch, are the caller's.
size_t peak_tile_bytes(const TileRecipe& recipe, int source_width, int source_height);

}  // namespace blendtile
