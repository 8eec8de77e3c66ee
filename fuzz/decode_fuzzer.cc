// libFuzzer target: the image decode path as an upload meets it: the header first, its declared
// size checked against the limit, then a decode bounded by the same limit (and by OpenImageIO's
// own, set as the server sets it). Checks that what decodes matches its header and the limit.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>

#include "blendtile/codec.h"

namespace {

// Small, so each run is quick; the code under test is the same at any limit.
constexpr int64_t kMaxPixels = int64_t{1} << 20;

void require(bool condition, const char* what) {
  if (condition) return;
  std::fprintf(stderr, "decode_fuzzer: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  blendtile::set_codec_limits(kMaxPixels);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::span<const unsigned char> bytes(data, size);
  blendtile::Result<blendtile::ImageHeader> header = blendtile::read_header(bytes);
  if (!header.ok()) return 0;
  const bool too_large = int64_t{header->width} * header->height > kMaxPixels;
  blendtile::DecodeOptions options;
  options.max_pixels = kMaxPixels;
  blendtile::Result<blendtile::Image> image = blendtile::decode_image(bytes, options);
  if (too_large) require(!image.ok(), "an image over the limit was decoded");
  if (!image.ok()) return 0;
  require(image->width() == header->width && image->height() == header->height,
          "decoded size differs from the header's");
  require(int64_t{image->width()} * image->height() <= kMaxPixels, "decoded past the limit");
  return 0;
}
