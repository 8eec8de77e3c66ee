// Rules libpng's path (png_codec.cc) and the OpenImageIO module share. Header-only, as the module
// links nothing of the core.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>

#include "blendtile/codec.h"
#include "blendtile/status.h"

namespace blendtile {

// Ok, or kTooLarge when a decoded width × height would break options' limits.
inline Status check_decode_size(int64_t width, int64_t height, const DecodeOptions& options) {
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  if (width > options.max_side || height > options.max_side) {
    return Status::TooLarge("image", "the image is " + size + "; no side may be over " +
                                         std::to_string(options.max_side) + " pixels");
  }
  const int64_t pixels = width * height;
  if (pixels > options.max_pixels) {
    return Status::TooLarge("image", "the image is " + size + " (" + std::to_string(pixels) +
                                         " pixels); the limit is " +
                                         std::to_string(options.max_pixels) + " pixels");
  }
  return Status::Ok();
}

// The part of an image a row decode wants: columns [x0, x1) of rows [y0, y1).
struct RowWindow {
  int x0 = 0, x1 = 0, y0 = 0, y1 = 0;
};

// A decode row by row (decode_planes, plane_decode.cc): `start` hears the decoded size once the
// size checks have passed and answers the window it wants, or a failure that ends the decode
// with it; `row` then gets each row y of the window in order, its x1 − x0 pixels of `channels`
// floats each, the very floats decode_image would hold there (valid for the call only).
struct RowRequest {
  std::function<Result<RowWindow>(int width, int height, int channels)> start;
  std::function<void(int y, const float* samples)> row;
};

// decode_image's dispatch, row by row (codec.cc; the module has its own per format).
Status decode_rows(std::span<const unsigned char> bytes, const DecodeOptions& options,
                   const RowRequest& request);

}  // namespace blendtile
