// The cells fast path of shaded and colour maps (cells_png.h) against the plain path, the PNG of
// the rendered rows (shaded pixel by pixel) through encode_rows, or for an indexed shade
// (shade_palette.h) each pixel's value coloured by its palette entry: the same decoded samples for
// every function, windows and offsets across the cells' edges, pieces, depths and levels; the
// same bytes for any thread count, in memory and in a file.
#include "cells_png.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "blendtile/colour_encode.h"
#include "blendtile/colour_map.h"
#include "blendtile/parallel.h"
#include "blendtile/shade_encode.h"
#include "blendtile/tile.h"
#include "plain_indexed_shade.h"
#include "shade_palette.h"
#include "test_util.h"

namespace blendtile {
namespace {

constexpr ShadeFunction kAll[] = {ShadeFunction::kRamp, ShadeFunction::kMarble,
                                  ShadeFunction::kWood, ShadeFunction::kClouds,
                                  ShadeFunction::kNormal};

std::vector<Plane> perlin_tiles() {
  TileRecipe r;
  r.width = 32;
  r.height = 24;
  r.variants = 3;
  r.border = 4;
  return make_tiles(r, nullptr)->variants;
}

// Windows at least two tiles wide, at offsets that cut cells anywhere.
const MapOptions kWindows[] = {
    {150, 70, -47, -9, 6}, {64, 50, 31, 23, 2}, {97, 40, 1000000007, -123457, 4}};

struct Encoding {
  int bits, level;
};
constexpr Encoding kEncodings[] = {{8, 1}, {8, 6}, {16, 9}};

EncodeOptions png(const Encoding& c) {
  EncodeOptions e;
  e.bits = c.bits;
  e.compression = c.level;
  return e;
}

ShadeOptions shade(ShadeFunction f) {
  ShadeOptions o;
  o.function = f;
  if (f == ShadeFunction::kNormal) o.strength = 40;  // steep: the cells' edges matter
  return o;
}

// The plain path: each pixel shaded, the rows through encode_rows.
Bytes plain_shade(std::span<const Plane> tiles, const MapOptions& map, const ShadeOptions& o,
                  const EncodeOptions& e) {
  const ShadeRows each_pixel(tiles, map, o, nullptr, 0);
  return *encode_rows(
      map.width, map.height, kShadeChannels,
      [&](int y, float* row) { each_pixel.rows(y, y + 1, row); }, e);
}

// What encode_shade gives, the plain way: indexed at 8 bits but for normal, else RGB.
Bytes plain_encoded(std::span<const Plane> tiles, const MapOptions& map, const ShadeOptions& o,
                    const EncodeOptions& e) {
  return e.bits == 8 && o.function != ShadeFunction::kNormal ? plain_indexed(tiles, map, o, e)
                                                             : plain_shade(tiles, map, o, e);
}

Image decoded(const Result<Bytes>& bytes) {
  EXPECT_TRUE(bytes.ok()) << bytes.status().ToString();
  Result<Image> image = decode_image(*bytes);
  EXPECT_TRUE(image.ok());
  return image.ok() ? *image : Image();
}

TEST(CellsPng, ShadeDecodesToThePlainPathsPixels) {
  const std::vector<Plane> tiles = perlin_tiles();
  for (const MapOptions& map : kWindows) {
    for (ShadeFunction f : kAll) {
      // The fast path applies: the shaded variants are the map's cells.
      const ShadeRows rows(tiles, map, shade(f));
      ASSERT_FALSE(rows.cell_tiles().empty()) << shade_function_name(f);
      for (const Encoding& c : kEncodings) {
        ASSERT_TRUE(cells_png_applies(32, kShadeChannels, map, png(c)));
        EXPECT_EQ(decoded(encode_shade(tiles, map, shade(f), png(c))),
                  decoded(plain_encoded(tiles, map, shade(f), png(c))))
            << shade_function_name(f) << " at " << map.x << "," << map.y << ", " << c.bits
            << " bits, level " << c.level;
      }
    }
  }
}

// Stretches of a few rows, deflated apart and joined (more of them than are deflated together):
// the plain path's pixels, and the same bytes for any thread count.
TEST(CellsPng, StretchesJoinToThePlainPathsPixels) {
  const std::vector<Plane> tiles = perlin_tiles();
  const MapOptions map{70, 130, -17, 5, 8};
  for (const Encoding& c : kEncodings) {
    const EncodeOptions e = png(c);
    const ShadeRows rows(tiles, map, shade(ShadeFunction::kWood));
    const size_t floats = size_t(32) * 24 * kShadeChannels;
    std::vector<const float*> variants;
    for (size_t at = 0; at < rows.cell_tiles().size(); at += floats) {
      variants.push_back(rows.cell_tiles().data() + at);
    }
    const MapSamples samples = store_cell_samples(variants, 32, 24, kShadeChannels, c.bits);
    const Image plain = decoded(plain_shade(tiles, map, shade(ShadeFunction::kWood), e));
    for (size_t stretch : {size_t{1}, size_t{1000}, size_t{5000}, kCellsStretchBytes}) {
      std::vector<Bytes> got;
      for (int threads : {1, 3}) {
        set_thread_count(threads);
        Bytes out;
        ASSERT_TRUE(
            encode_cells_png(samples, 32, 24, kShadeChannels, map, e, append_to(out), stretch)
                .ok());
        got.push_back(out);
      }
      set_thread_count(0);
      EXPECT_EQ(got[0], got[1]) << stretch << " bytes a stretch";
      EXPECT_EQ(decoded(got[0]), plain) << stretch << " bytes a stretch, " << c.bits << " bits";
    }
  }
}

// The same of an indexed map: tiles of palette entries, stretches of a few rows joined.
TEST(CellsPng, IndexedStretchesJoinToThePlainPathsPixels) {
  const std::vector<Plane> tiles = perlin_tiles();
  const MapOptions map{70, 130, -17, 5, 8};
  const EncodeOptions e = png(kEncodings[1]);
  const ShadeRows rows(tiles, map, shade(ShadeFunction::kWood), nullptr, 0);
  const ShadePalette palette(rows.colours());
  ASSERT_TRUE(palette.fits());
  MapSamples samples;
  samples.row_bytes = 32;
  std::vector<float> u(32);
  for (int v = 0; v < rows.variant_count(); ++v) {
    samples.raw.emplace_back();
    for (int ty = 0; ty < 24; ++ty) {
      rows.tile_values(v, ty, u.data());
      for (float x : u) {
        const double clamped = std::clamp(double{x}, 0.0, 1.0);
        samples.raw.back().push_back(
            palette.index(static_cast<int>(clamped * ShadePalette::kSteps + 0.5)));
      }
    }
  }
  filter_cell_samples(samples, 24);
  const Image plain = decoded(plain_indexed(tiles, map, shade(ShadeFunction::kWood), e));
  for (size_t stretch : {size_t{1}, size_t{1000}, kCellsStretchBytes}) {
    std::vector<Bytes> got;
    for (int threads : {1, 3}) {
      set_thread_count(threads);
      Bytes out;
      ASSERT_TRUE(
          encode_cells_png_indexed(samples, 32, 24, palette.rgb(), map, e, append_to(out), stretch)
              .ok());
      got.push_back(out);
    }
    set_thread_count(0);
    EXPECT_EQ(got[0], got[1]) << stretch << " bytes a stretch";
    EXPECT_EQ(got[0][25], 3) << "colour type";
    EXPECT_EQ(decoded(got[0]), plain) << stretch << " bytes a stretch";
  }
}

TEST(CellsPng, IndexedRefusesPalettesOfNoneOrOver256ColoursAndOtherDepthsOrLevels) {
  MapSamples samples;
  samples.row_bytes = 32;
  samples.raw.assign(1, std::vector<uint8_t>(32 * 24));
  filter_cell_samples(samples, 24);
  const MapOptions map{70, 30, 0, 0, 1};
  const std::vector<uint8_t> many(3 * 257, 0), ragged(5, 0);
  for (const std::span<const uint8_t> rgb :
       {std::span<const uint8_t>{}, std::span<const uint8_t>(many),
        std::span<const uint8_t>(ragged)}) {
    Bytes out;
    EXPECT_EQ(
        encode_cells_png_indexed(samples, 32, 24, rgb, map, png(kEncodings[1]), append_to(out))
            .field(),
        "palette");
    EXPECT_TRUE(out.empty());
  }
  const std::vector<uint8_t> two(6, 0);
  for (const Encoding& c : {Encoding{16, 6}, Encoding{8, 0}}) {
    Bytes out;
    EXPECT_EQ(encode_cells_png_indexed(samples, 32, 24, two, map, png(c), append_to(out)).field(),
              c.bits == 16 ? "bits" : "compression");
    EXPECT_TRUE(out.empty());
  }
}

// A sink that fails part way, while other stretches are still being deflated (tiles of noise,
// so that IDAT chunks are written all along): its status comes back, and nothing is written after
// it.
TEST(CellsPng, AFailingSinkEndsTheEncodeWithItsStatus) {
  const std::vector<Plane> tiles = {test::random_plane(200, 40, 1), test::random_plane(200, 40, 2),
                                    test::random_plane(200, 40, 3)};
  const MapOptions map{600, 2000, -17, 5, 8};
  const ShadeRows rows(tiles, map, shade(ShadeFunction::kRamp));
  const size_t floats = size_t(200) * 40 * kShadeChannels;
  std::vector<const float*> variants;
  for (size_t at = 0; at < rows.cell_tiles().size(); at += floats) {
    variants.push_back(rows.cell_tiles().data() + at);
  }
  const EncodeOptions e = png(kEncodings[1]);
  const MapSamples samples = store_cell_samples(variants, 200, 40, kShadeChannels, e.bits);
  int total = 0;
  ASSERT_TRUE(encode_cells_png(
                  samples, 200, 40, kShadeChannels, map, e,
                  [&](std::span<const unsigned char>) {
                    ++total;
                    return Status::Ok();
                  },
                  20000)
                  .ok());
  ASSERT_GT(total, 30);  // IDAT chunks all along
  for (int threads : {1, 3}) {
    set_thread_count(threads);
    for (int fail_at : {0, 5, total / 3, total / 2, total - 1}) {
      int calls = 0, after = 0;
      const ByteSink sink = [&](std::span<const unsigned char>) {
        if (calls > fail_at) ++after;
        return calls++ == fail_at ? Status::NoSpace("disk full") : Status::Ok();
      };
      const Status status = encode_cells_png(samples, 200, 40, kShadeChannels, map, e, sink, 20000);
      EXPECT_EQ(status.code(), StatusCode::kNoSpace) << "failing at call " << fail_at;
      EXPECT_EQ(after, 0) << "failing at call " << fail_at;
    }
  }
  set_thread_count(0);
}

// Variants that differ on their edges: normals there read across the edge, so the shade is no
// cells map of shaded variants and takes the plain path, to the same pixels.
TEST(CellsPng, NormalsOfVariantsApartAtTheirEdgesTooAreThePlainPathsPixels) {
  const std::vector<Plane> tiles = {test::random_plane(32, 24, 1), test::random_plane(32, 24, 2)};
  const MapOptions& map = kWindows[0];
  const ShadeOptions o = shade(ShadeFunction::kNormal);
  EXPECT_TRUE(ShadeRows(tiles, map, o).cell_tiles().empty());
  EXPECT_EQ(decoded(encode_shade(tiles, map, o, png(kEncodings[1]))),
            decoded(plain_shade(tiles, map, o, png(kEncodings[1]))));
}

// Two pieces of a window side by side, each encoded on its own: the whole's pixels.
TEST(CellsPng, ShadedPiecesJoinExactly) {
  const std::vector<Plane> tiles = perlin_tiles();
  const MapOptions whole{140, 60, -53, 17, 3};
  const MapOptions left{75, 60, -53, 17, 3}, right{65, 60, -53 + 75, 17, 3};
  for (ShadeFunction f : kAll) {
    const Image all = decoded(encode_shade(tiles, whole, shade(f), EncodeOptions{}));
    const Image a = decoded(encode_shade(tiles, left, shade(f), EncodeOptions{}));
    const Image b = decoded(encode_shade(tiles, right, shade(f), EncodeOptions{}));
    ASSERT_EQ(all.width(), 140);
    int differing = 0;
    for (int y = 0; y < whole.height; ++y) {
      for (int x = 0; x < whole.width; ++x) {
        const float* piece = x < 75 ? a.pixel(x, y) : b.pixel(x - 75, y);
        for (int k = 0; k < 3; ++k) differing += piece[k] != all.pixel(x, y)[k];
      }
    }
    EXPECT_EQ(differing, 0) << shade_function_name(f);
  }
}

TEST(CellsPng, ShadeSameBytesForAnyThreadCountAndFile) {
  const std::vector<Plane> tiles = perlin_tiles();
  const MapOptions& map = kWindows[0];
  for (ShadeFunction f : kAll) {
    set_thread_count(1);
    Result<Bytes> one = encode_shade(tiles, map, shade(f), EncodeOptions{});
    set_thread_count(3);
    Result<Bytes> three = encode_shade(tiles, map, shade(f), EncodeOptions{});
    set_thread_count(0);
    ASSERT_TRUE(one.ok() && three.ok());
    EXPECT_EQ(*one, *three) << shade_function_name(f);
    test::TempDir dir;
    const std::string path = dir.file("shade.png");
    ASSERT_TRUE(encode_shade_to_file(path, tiles, map, shade(f), EncodeOptions{}).ok());
    EXPECT_EQ(*read_file(path), *one) << shade_function_name(f);
  }
}

TileSet colour_tiles(Channel channel) {
  Image image = test::load_test_image("coffee.png");
  if (channel == Channel::kRgba) {  // an alpha of its own
    Image rgba(image.width(), image.height(), 4);
    for (int y = 0; y < image.height(); ++y) {
      for (int x = 0; x < image.width(); ++x) {
        std::copy_n(image.pixel(x, y), 3, rgba.pixel(x, y));
        rgba.pixel(x, y)[3] = 0.5f * image.pixel(x, y)[1] + 0.5f * x / image.width();
      }
    }
    image = rgba;
  }
  TileRecipe r;
  r.source = SourceKind::kTexture;
  r.channel = channel;
  r.width = r.height = 40;
  r.variants = 3;
  r.border = 5;
  Result<TileSet> set = make_tiles(r, &image);
  EXPECT_TRUE(set.ok()) << set.status().ToString();
  return set.ok() ? *set : TileSet();
}

TEST(CellsPng, ColourMapDecodesToThePlainPathsPixels) {
  for (Channel channel : {Channel::kRgb, Channel::kRgba}) {
    const TileSet set = colour_tiles(channel);
    for (MapOptions map : kWindows) {
      map.width = std::max(map.width, 80);
      for (const Encoding& c : kEncodings) {
        ASSERT_TRUE(cells_png_applies(40, set.channels(), map, png(c)));
        EXPECT_EQ(decoded(encode_colour_map(set, map, png(c))),
                  decoded(encode_image_rows(colour_map_rows(set, map), png(c))))
            << set.channels() << " channels at " << map.x << "," << map.y << ", " << c.bits
            << " bits, level " << c.level;
      }
    }
  }
}

TEST(CellsPng, ColourMapSameBytesForAnyThreadCountAndFile) {
  const TileSet set = colour_tiles(Channel::kRgba);
  const MapOptions& map = kWindows[0];
  set_thread_count(1);
  Result<Bytes> one = encode_colour_map(set, map, EncodeOptions{});
  set_thread_count(3);
  Result<Bytes> three = encode_colour_map(set, map, EncodeOptions{});
  set_thread_count(0);
  ASSERT_TRUE(one.ok() && three.ok());
  EXPECT_EQ(*one, *three);
  test::TempDir dir;
  const std::string path = dir.file("map.png");
  ASSERT_TRUE(encode_colour_map_to_file(path, set, map, EncodeOptions{}).ok());
  EXPECT_EQ(*read_file(path), *one);
}

}  // namespace
}  // namespace blendtile
