// Rules libpng's path (png_codec.cc) and the OpenImageIO module share. Header-only, as the module
// links nothing of the core.
#pragma once

#include <cstdint>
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

}  // namespace blendtile
