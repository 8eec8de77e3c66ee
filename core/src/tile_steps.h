// The pipeline's steps shared by one-channel and colour tiles (tile.cc, colour_tile.cc).
#pragma once

#include <vector>

#include "blendtile/tile.h"

namespace blendtile::detail {

// One plane's source tile and variants, before normalization: a texture plane before fitting
// (variants may crop elsewhere in it), or null for the recipe's Perlin noise.
struct ChannelTiles {
  Plane source;
  std::vector<Plane> variants;
};
// A texture plane of the tile's size is moved into the source (so `full` may be left empty).
Result<ChannelTiles> channel_tiles(const TileRecipe& recipe, Plane* full);

// make_tiles of a colour recipe (channel rgb or rgba) and the texture's planes of its channels
// (extract_planes'); the recipe passed validate().
Result<TileSet> make_colour_tiles(const TileRecipe& recipe, std::vector<Plane> planes);
// tile_metrics of a colour tile: each channel's, the worst of them.
TileMetrics colour_tile_metrics(const TileSet& set);

}  // namespace blendtile::detail
