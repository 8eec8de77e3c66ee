// Rules the codec front (codec.cc, png_codec.cc) and the OpenImageIO module share. Header-only, as
// the module links nothing of the core.
#pragma once

#include <cstdint>
#include <string>

#include "blendtile/codec.h"
#include "blendtile/status.h"

namespace blendtile {

// A decoder's message cut to its first line and 160 bytes, for a problem's detail.
inline std::string first_line(std::string s) {
  s = s.substr(0, s.find('\n'));
  if (s.size() > 160) s = s.substr(0, 160) + "…";
  return s;
}

// Ok, or kTooLarge when a decoded width × height would break options' limits.
inline Status check_decode_size(int64_t width, int64_t height, const DecodeOptions& options) {
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  if (width > options.max_side || height > options.max_side) {
    return Status::TooLarge("the image is " + size + "; no side may be over " +
                                std::to_string(options.max_side) + " pixels",
                            "image");
  }
  const int64_t pixels = width * height;
  if (pixels > options.max_pixels) {
    return Status::TooLarge("the image is " + size + " (" + std::to_string(pixels) +
                                " pixels); the limit is " + std::to_string(options.max_pixels) +
                                " pixels",
                            "image");
  }
  return Status::Ok();
}

// Channels actually written: JPEG carries no alpha, so it is dropped there.
inline int written_channels(Format f, int channels) {
  if (f == Format::kJpeg && (channels == 2 || channels == 4)) return channels - 1;
  return channels;
}

}  // namespace blendtile
