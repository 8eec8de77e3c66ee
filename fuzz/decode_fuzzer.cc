// libFuzzer target: the image decode path as an upload meets it: the header first, its declared
// size checked against the limit, then a decode bounded by the same limit (and by OpenImageIO's
// own, set as the server sets it). Checks that what decodes matches its header and the limit,
// and, for PNG, that the row decode (png_rows.h for the common kinds) fails where the whole
// decode fails and otherwise gives its samples, whole and in a centre crop.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <span>

#include "blendtile/codec.h"
#include "blendtile/plane_decode.h"

namespace {

// Small, so each run is quick; the code under test is the same at any limit.
constexpr int64_t kMaxPixels = int64_t{1} << 20;

void require(bool condition, const char* what) {
  if (condition) return;
  std::fprintf(stderr, "decode_fuzzer: %s\n", what);
  std::abort();
}

// The red (or gray) plane decoded row by row, within `crop`, against the whole decode's.
void check_rows(std::span<const unsigned char> bytes, const blendtile::DecodeOptions& options,
                const blendtile::Result<blendtile::Image>& image,
                std::optional<blendtile::CentreCrop> crop) {
  auto planes = blendtile::decode_planes(bytes, blendtile::Channel::kR, crop, options);
  require(planes.ok() == image.ok(), "the row decode and the whole decode disagree on failing");
  if (!planes.ok()) return;
  const blendtile::Plane& plane = (*planes)[0];
  const int x0 = (image->width() - plane.width()) / 2, y0 = (image->height() - plane.height()) / 2;
  for (int y = 0; y < plane.height(); ++y) {
    for (int x = 0; x < plane.width(); ++x) {
      const float whole =
          image
              ->data()[(static_cast<size_t>(y + y0) * image->width() + x + x0) * image->channels()];
      require(plane.row(y)[x] == whole, "the row decode's samples differ from the whole decode's");
    }
  }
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
  if (header->format == "png" && !too_large) {
    check_rows(bytes, options, image, std::nullopt);
    if (image.ok()) {
      check_rows(bytes, options, image,
                 blendtile::CentreCrop{(image->width() + 1) / 2, (image->height() + 1) / 2});
    }
  }
  if (!image.ok()) return 0;
  require(image->width() == header->width && image->height() == header->height,
          "decoded size differs from the header's");
  require(int64_t{image->width()} * image->height() <= kMaxPixels, "decoded past the limit");
  return 0;
}
