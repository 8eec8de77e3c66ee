// The shade encoder in every format: decoded, the pixels of render_shade within each format's
// quantization (an indexed PNG's within its palette's); the same bytes for any thread count.
#include "blendtile/shade_encode.h"

#include <gtest/gtest.h>

#include <cmath>

#include "blendtile/map_encode.h"
#include "blendtile/parallel.h"
#include "blendtile/tile.h"
#include "plain_indexed_shade.h"
#include "test_util.h"

namespace blendtile {
namespace {

std::vector<Plane> tiles() {
  TileRecipe r;
  r.width = r.height = 64;
  r.variants = 2;
  r.border = 8;
  return make_tiles(r, nullptr)->variants;
}

ShadeOptions marble() {
  ShadeOptions o;
  o.function = ShadeFunction::kMarble;
  return o;
}

// The largest difference of decoded samples from the rendered ones.
double worst_difference(const Image& decoded, const Image& rendered) {
  EXPECT_EQ(decoded.width(), rendered.width());
  EXPECT_EQ(decoded.height(), rendered.height());
  EXPECT_EQ(decoded.channels(), 3);
  if (decoded.width() != rendered.width() || decoded.height() != rendered.height() ||
      decoded.channels() != 3) {
    return 1e9;
  }
  double worst = 0;
  const size_t n = size_t(rendered.width()) * rendered.height() * 3;
  for (size_t i = 0; i < n; ++i) {
    worst = std::max(worst, std::abs(double(decoded.data()[i]) - rendered.data()[i]));
  }
  return worst;
}

TEST(ShadeEncode, EveryFormatDecodesToTheRenderedPixels) {
  const std::vector<Plane> t = tiles();
  const MapOptions map{150, 90, -31, 7, 3};
  const Image rendered = render_shade(t, map, marble());
  struct Case {
    Format format;
    int bits, compression;
    double tolerance;
  };
  const Case cases[] = {
      // Indexed (shade_palette.h): within two levels of the RGB PNG's, which rounds.
      {Format::kPng, 8, 6, 2.5 / 255 + 1e-6},
      {Format::kPng, 8, 0, 0.5 / 255 + 1e-6},
      {Format::kPng, 16, 1, 0.5 / 65535 + 1e-6},
      {Format::kTiff, 8, 6, 0.5 / 255 + 1e-6},
      {Format::kTiff, 16, 6, 0.5 / 65535 + 1e-6},
      {Format::kTiff, 32, 6, 0},
      {Format::kExr, 16, 6, 1e-3},
      {Format::kExr, 32, 6, 0},
      {Format::kRaw, 32, 6, 0},
      {Format::kJpeg, 8, 6, 0.25},
  };
  for (const Case& c : cases) {
    EncodeOptions e;
    e.format = c.format;
    e.bits = c.bits;
    e.compression = c.compression;
    Result<Bytes> bytes = encode_shade(t, map, marble(), e);
    ASSERT_TRUE(bytes.ok()) << format_name(c.format) << c.bits << ": " << bytes.status().ToString();
    Result<Image> decoded = c.format == Format::kRaw ? decode_raw(*bytes, map.width, map.height, 3)
                                                     : decode_image(*bytes);
    ASSERT_TRUE(decoded.ok()) << format_name(c.format) << c.bits;
    EXPECT_LE(worst_difference(*decoded, rendered), c.tolerance)
        << format_name(c.format) << " " << c.bits << " bits, level " << c.compression;
  }
}

// 8-bit PNGs of the four functions of one value, either arrangement: indexed, each pixel the
// palette's colour of its value; an RGB PNG where the ramp's colours do not fit a palette.
TEST(ShadeEncode, EightBitPngsAreIndexedWhereThePaletteFits) {
  const std::vector<Plane> t = tiles();
  for (const Arrangement arrangement : {Arrangement::kCells, Arrangement::kStochastic}) {
    MapOptions map{150, 90, -31, 7, 3};
    map.arrangement = arrangement;
    for (ShadeFunction f : {ShadeFunction::kRamp, ShadeFunction::kMarble, ShadeFunction::kWood,
                            ShadeFunction::kClouds}) {
      ShadeOptions o;
      o.function = f;
      Result<Bytes> png = encode_shade(t, map, o, EncodeOptions{});
      ASSERT_TRUE(png.ok());
      EXPECT_EQ((*png)[25], 3) << shade_function_name(f) << ": colour type";
      const Result<Image> got = decode_image(*png),
                          plain = decode_image(plain_indexed(t, map, o, EncodeOptions{}));
      ASSERT_TRUE(got.ok() && plain.ok());
      EXPECT_EQ(worst_difference(*got, *plain), 0) << shade_function_name(f);
    }
    ShadeOptions rgb;
    rgb.stops = *parse_stops("0:ff0000,0.33:00ff00,0.66:0000ff,1:ff0000");
    Result<Bytes> png = encode_shade(t, map, rgb, EncodeOptions{});
    ASSERT_TRUE(png.ok());
    EXPECT_EQ((*png)[25], 2) << "colour type";
    const Result<Image> decoded = decode_image(*png);
    ASSERT_TRUE(decoded.ok());
    EXPECT_LE(worst_difference(*decoded, render_shade(t, map, rgb)), 0.5 / 255 + 1e-6);
  }
}

// Indexed PNGs within two levels of the RGB PNG (level 0) of the same shade, for the defaults
// and a steep ramp (239 levels over 1/16 of u); a hard edge, and any ramp steeper than a level a
// palette step, stays RGB, within the 8-bit rounding of the rendered floats.
TEST(ShadeEncode, IndexedPngsAreWithinTwoLevelsOfRgbAndHardEdgesStayRgb) {
  const std::vector<Plane> t = tiles();
  const MapOptions map{150, 90, -31, 7, 3};
  EncodeOptions rgb;
  rgb.compression = 0;
  auto decoded = [&](const ShadeOptions& o, const EncodeOptions& e) {
    const Result<Bytes> png = encode_shade(t, map, o, e);
    EXPECT_TRUE(png.ok() && png->size() > 25);
    if (!png.ok() || png->size() <= 25) return std::pair{0, Image()};
    const Result<Image> image = decode_image(*png);
    EXPECT_TRUE(image.ok());
    return std::pair{int{(*png)[25]}, image.ok() ? *image : Image()};
  };
  for (ShadeFunction f : {ShadeFunction::kRamp, ShadeFunction::kMarble, ShadeFunction::kWood,
                          ShadeFunction::kClouds}) {
    for (const char* stops : {"", "0:000000,0.5:102030,0.5625:ffffff,1:ffffff"}) {
      ShadeOptions o;
      o.function = f;
      if (*stops) o.stops = *parse_stops(stops);
      const auto [type, indexed] = decoded(o, EncodeOptions{});
      EXPECT_EQ(type, 3) << shade_function_name(f) << " " << stops;
      EXPECT_LE(worst_difference(indexed, decoded(o, rgb).second), 2.0 / 255 + 1e-6)
          << shade_function_name(f) << " " << stops;
    }
    ShadeOptions hard;
    hard.function = f;
    hard.stops = *parse_stops("0:000000,0.5:000000,0.5:ffffff,1:ffffff");
    const auto [type, image] = decoded(hard, EncodeOptions{});
    EXPECT_EQ(type, 2) << shade_function_name(f) << ": a hard edge is RGB";
    EXPECT_LE(worst_difference(image, render_shade(t, map, hard)), 0.5 / 255 + 1e-6);
  }
  // The rule's edge: black to white over 0.004 of u is under a level a step, over 0.003 not.
  ShadeOptions edge;
  edge.stops = *parse_stops("0:000000,0.5:000000,0.504:ffffff,1:ffffff");
  const auto [indexed_type, indexed] = decoded(edge, EncodeOptions{});
  EXPECT_EQ(indexed_type, 3);
  EXPECT_LE(worst_difference(indexed, decoded(edge, rgb).second), 2.0 / 255 + 1e-6);
  edge.stops = *parse_stops("0:000000,0.5:000000,0.503:ffffff,1:ffffff");
  EXPECT_EQ(decoded(edge, EncodeOptions{}).first, 2);
}

// The issue's own check, on the files: the black-to-white ramp's PNG, indexed, decodes within
// 1/255 of the map's, in either arrangement, and to the same byte but where the value rounded to
// its palette step crossed a rounding boundary (under 0.2 % of samples here).
TEST(ShadeEncode, BlackToWhiteRampPngIsTheMapsWithinALevel) {
  const std::vector<Plane> t = tiles();
  for (const Arrangement arrangement : {Arrangement::kCells, Arrangement::kStochastic}) {
    MapOptions map{150, 90, -31, 7, 3};
    map.arrangement = arrangement;
    const Result<Image> ramp = decode_image(*encode_shade(t, map, ShadeOptions{}, EncodeOptions{}));
    const Result<Image> grey = decode_image(*encode_map(t, map, EncodeOptions{}));
    ASSERT_TRUE(ramp.ok() && grey.ok());
    ASSERT_EQ(ramp->channels(), 3);
    int differing = 0;
    double worst = 0;
    for (int y = 0; y < map.height; ++y) {
      for (int x = 0; x < map.width; ++x) {
        for (int k = 0; k < 3; ++k) {
          const double d = std::abs(double{ramp->pixel(x, y)[k]} - grey->pixel(x, y)[0]);
          worst = std::max(worst, d);
          differing += d > 0;
        }
      }
    }
    EXPECT_LE(worst, 1.0 / 255 + 1e-6);
    EXPECT_LE(differing, map.width * map.height * 3 / 100);
  }
}

TEST(ShadeEncode, SameBytesForAnyThreadCountAndFile) {
  const std::vector<Plane> t = tiles();
  const MapOptions map{300, 200, 5, -9, 1, Arrangement::kStochastic};
  for (int level : {0, 1, 6, 9}) {
    EncodeOptions e;
    e.compression = level;
    set_thread_count(1);
    Result<Bytes> one = encode_shade(t, map, marble(), e);
    set_thread_count(3);
    Result<Bytes> three = encode_shade(t, map, marble(), e);
    ASSERT_TRUE(one.ok() && three.ok());
    EXPECT_EQ(*one, *three) << "level " << level;
    test::TempDir dir;
    const std::string path = dir.file("shade.png");
    ASSERT_TRUE(encode_shade_to_file(path, t, map, marble(), e).ok());
    EXPECT_EQ(*read_file(path), *one) << "level " << level;
  }
  set_thread_count(0);
}

}  // namespace
}  // namespace blendtile
