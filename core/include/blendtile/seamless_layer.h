// Blend layers made repeatable (docs/design.md §2.9): an ordinary photograph, sampled periodically
// as a blend layer, shows a seam at its own period; its periodic component does not. Thread-safe.
#pragma once

#include "blendtile/plane.h"
#include "blendtile/status.h"
#include "blendtile/tile.h"

namespace blendtile {

// Variant `variant` of a tile set as an image of set.channels() interleaved channels.
Image tile_image(const TileSet& set, int variant);

// The recipe of `image` as a seamless layer: a colour tile (rgba when the image has alpha, else
// rgb) of its own size, cropped to even sides, periodic component, no low-pass (levels 0),
// values kept (normalize none), one variant.
TileRecipe seamless_layer_recipe(const Image& image);

// `image` made repeatable: the tile of seamless_layer_recipe(image). Fails (field "texture") for
// an image under 2 × 2 pixels.
Result<Image> seamless_layer(const Image& image);

}  // namespace blendtile
