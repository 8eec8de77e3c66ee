// Decoding straight into the planes a tile recipe starts from (texture.h): the recipe's channel,
// or its colour channels, as float planes, and where the recipe crops, only the crop. The rows are
// converted one at a time as they are decoded, so neither the whole image in floats nor a whole
// plane outside the crop ever exists. Follows codec.h's rules. Thread-safe.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "blendtile/codec.h"
#include "blendtile/plane.h"
#include "blendtile/status.h"
#include "blendtile/texture.h"

namespace blendtile {

// The centre width × height window that fit_to_size's crop takes.
struct CentreCrop {
  int width = 0;
  int height = 0;
};

// The planes extract_planes(*decode_image(bytes, options), channel) gives, each then
// fit_to_size(plane, crop->width, crop->height, Fit::kCrop) where `crop` is given: the same floats
// and the same failures (kA without alpha, a crop larger than the image). A PNG is read only
// down to the crop's last row, so damage below it goes unnoticed.
Result<std::vector<Plane>> decode_planes(std::span<const unsigned char> bytes, Channel channel,
                                         std::optional<CentreCrop> crop,
                                         const DecodeOptions& options = {});

}  // namespace blendtile
