// decode_planes against the path it replaces, decode_image + extract_planes + fit_to_size: the
// same floats, bit for bit, and the same failures, for every format, channel, kind of image and
// crop (every output is content-addressed, so a single differing bit would change tiles).
#include "blendtile/plane_decode.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "blendtile/codec.h"
#include "blendtile/texture.h"
#include "io/png_test_images.h"
#include "test_util.h"

namespace blendtile {
namespace {

constexpr Channel kChannels[] = {Channel::kLuma, Channel::kR,   Channel::kG,   Channel::kB,
                                 Channel::kA,    Channel::kRgb, Channel::kRgba};

// The old path, step by step.
Result<std::vector<Plane>> reference_planes(const Bytes& bytes, Channel channel,
                                            std::optional<CentreCrop> crop,
                                            const DecodeOptions& options) {
  BLENDTILE_ASSIGN_OR_RETURN(Image image, decode_image(bytes, options));
  BLENDTILE_ASSIGN_OR_RETURN(std::vector<Plane> planes, extract_planes(image, channel));
  if (!crop) return planes;
  std::vector<Plane> cropped;
  for (const Plane& p : planes) {
    BLENDTILE_ASSIGN_OR_RETURN(Plane c, fit_to_size(p, crop->width, crop->height, Fit::kCrop));
    cropped.push_back(std::move(c));
  }
  return cropped;
}

bool same_bits(const Plane& a, const Plane& b) {
  return a.width() == b.width() && a.height() == b.height() &&
         std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// Every channel and crop of `bytes` (an image of w × h) both ways.
void expect_same_planes(const Bytes& bytes, int w, int h, const std::string& what,
                        const DecodeOptions& options = {},
                        std::span<const Channel> channels = kChannels) {
  std::vector<std::optional<CentreCrop>> crops = {std::nullopt,
                                                  CentreCrop{w, h},
                                                  CentreCrop{2, 2},
                                                  CentreCrop{w - 1, h - 1},
                                                  CentreCrop{w / 2, h / 3},
                                                  CentreCrop{w + 1, h},
                                                  CentreCrop{w, h + 2}};
  for (Channel channel : channels) {
    for (const auto& crop : crops) {
      const std::string at =
          what + " channel " + std::to_string(static_cast<int>(channel)) +
          (crop ? " crop " + std::to_string(crop->width) + "x" + std::to_string(crop->height)
                : " whole");
      Result<std::vector<Plane>> want = reference_planes(bytes, channel, crop, options);
      Result<std::vector<Plane>> got = decode_planes(bytes, channel, crop, options);
      ASSERT_EQ(got.ok(), want.ok())
          << at << ": " << got.status().ToString() << " / " << want.status().ToString();
      if (!want.ok()) {
        EXPECT_EQ(got.status().code(), want.status().code()) << at;
        EXPECT_EQ(got.status().field(), want.status().field()) << at;
        EXPECT_EQ(got.status().message(), want.status().message()) << at;
        continue;
      }
      ASSERT_EQ(got->size(), want->size()) << at;
      for (size_t i = 0; i < want->size(); ++i) {
        EXPECT_TRUE(same_bits((*got)[i], (*want)[i])) << at << " plane " << i;
      }
    }
  }
}

// A w × h image of `channels` random samples in [0, 1], a few of them outside, for float formats.
Image random_image(int w, int h, int channels, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  Image image(w, h, channels);
  const size_t n = static_cast<size_t>(w) * h * channels;
  for (size_t i = 0; i < n; ++i) image.data()[i] = unit(rng);
  image.data()[1] = 1.75f;
  image.data()[n - 2] = -0.5f;
  return image;
}

Bytes encoded(const Image& image, Format format, int bits) {
  EncodeOptions o;
  o.format = format;
  o.bits = bits;
  o.quality = 90;
  Result<Bytes> bytes = encode_image(image, o);
  EXPECT_TRUE(bytes.ok()) << bytes.status().ToString();
  return bytes.ok() ? *bytes : Bytes();
}

TEST(PlaneDecode, EveryPngKindGivesTheOldPathsPlanes) {
  using test::PngKind;
  const std::vector<std::pair<PngKind, std::string>> kinds = {
      {{PNG_COLOR_TYPE_GRAY, 8}, "gray8"},
      {{PNG_COLOR_TYPE_GRAY, 16}, "gray16"},
      {{PNG_COLOR_TYPE_GRAY, 2}, "gray2"},
      {{PNG_COLOR_TYPE_GRAY, 8, true}, "gray8+tRNS"},
      {{PNG_COLOR_TYPE_GRAY_ALPHA, 8}, "gray+alpha8"},
      {{PNG_COLOR_TYPE_GRAY_ALPHA, 16}, "gray+alpha16"},
      {{PNG_COLOR_TYPE_RGB, 8}, "rgb8"},
      {{PNG_COLOR_TYPE_RGB, 16}, "rgb16"},
      {{PNG_COLOR_TYPE_RGB, 8, true}, "rgb8+tRNS"},
      {{PNG_COLOR_TYPE_RGB_ALPHA, 8}, "rgba8"},
      {{PNG_COLOR_TYPE_RGB_ALPHA, 16}, "rgba16"},
      {{PNG_COLOR_TYPE_PALETTE, 4, true}, "palette4+tRNS"},
      {{PNG_COLOR_TYPE_RGB, 8, false, true}, "rgb8 adam7"},
      {{PNG_COLOR_TYPE_GRAY_ALPHA, 16, false, true}, "gray+alpha16 adam7"},
  };
  uint32_t seed = 11;
  for (const auto& [kind, name] : kinds) {
    expect_same_planes(test::write_png(kind, 37, 23, seed++), 37, 23, name);
  }
  // The same bytes through OpenImageIO's PNG reader.
  DecodeOptions via;
  via.png_via_openimageio = true;
  expect_same_planes(test::write_png({PNG_COLOR_TYPE_RGB_ALPHA, 16}, 37, 23, 3), 37, 23,
                     "rgba16 via OpenImageIO", via);
}

TEST(PlaneDecode, EveryOtherFormatGivesTheOldPathsPlanes) {
  struct Case {
    Format format;
    int bits;
  };
  uint32_t seed = 40;
  for (Case c : {Case{Format::kTiff, 8}, Case{Format::kTiff, 16}, Case{Format::kTiff, 32},
                 Case{Format::kExr, 16}, Case{Format::kExr, 32}, Case{Format::kJpeg, 8}}) {
    for (int channels = 1; channels <= 4; ++channels) {
      if (c.format == Format::kJpeg && (channels == 2 || channels == 4)) continue;  // no alpha
      // More rows than OpenImageIO's band of scan lines, so crops start and end inside bands.
      const Image image = random_image(41, 150, channels, seed++);
      expect_same_planes(encoded(image, c.format, c.bits), 41, 150,
                         std::string(format_name(c.format)) + std::to_string(c.bits) + " " +
                             std::to_string(channels) + " channels");
    }
  }
}

TEST(PlaneDecode, NonFiniteSamplesBecomeZeroAsInTheOldPath) {
  Image image = random_image(9, 7, 3, 5);
  image.data()[4] = std::numeric_limits<float>::quiet_NaN();
  image.data()[20] = std::numeric_limits<float>::infinity();
  image.data()[50] = -std::numeric_limits<float>::infinity();
  expect_same_planes(encoded(image, Format::kExr, 32), 9, 7, "exr with non-finite samples");
  expect_same_planes(encoded(image, Format::kTiff, 32), 9, 7, "tiff with non-finite samples");
}

TEST(PlaneDecode, RealPhotographsGiveTheOldPathsPlanes) {
  for (const char* name : {"coffee.png", "camera.png", "rocket.jpg"}) {
    Result<Bytes> bytes = read_file(test::testdata_dir() + "/" + name);
    ASSERT_TRUE(bytes.ok()) << name;
    Result<ImageHeader> h = read_header(*bytes);
    ASSERT_TRUE(h.ok()) << name;
    // The channels whose arithmetic differs; the copies are covered above.
    const Channel some[] = {Channel::kLuma, Channel::kB, Channel::kRgba};
    expect_same_planes(*bytes, h->width, h->height, name, {}, some);
  }
}

TEST(PlaneDecode, BadBytesAndLimitsFailAsDecodeImageDoes) {
  const Bytes good = test::write_png({PNG_COLOR_TYPE_RGB, 8}, 64, 64, 7);
  DecodeOptions small;
  small.max_pixels = 64 * 63;
  for (const auto& [bytes, options, what] :
       {std::tuple{Bytes(good.begin(), good.begin() + good.size() / 2), DecodeOptions{},
                   "truncated"},
        std::tuple{Bytes{'n', 'o', 't'}, DecodeOptions{}, "not an image"},
        std::tuple{good, small, "over max_pixels"}}) {
    Result<std::vector<Plane>> got = decode_planes(bytes, Channel::kLuma, std::nullopt, options);
    Result<Image> want = decode_image(bytes, options);
    ASSERT_FALSE(got.ok()) << what;
    ASSERT_FALSE(want.ok()) << what;
    EXPECT_EQ(got.status().code(), want.status().code()) << what;
  }
}

}  // namespace
}  // namespace blendtile
