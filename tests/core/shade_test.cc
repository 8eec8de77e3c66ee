// Functions of the map, held to plain double-precision formulas written out here: the tile's
// period kept exactly, seams as good as the tile's, the black-to-white ramp as the map itself,
// normals of unit length pointing down the slope, and pieces at offsets that join exactly.
#include "blendtile/shade.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "blendtile/metrics.h"
#include "blendtile/parallel.h"
#include "blendtile/tile.h"
#include "test_util.h"

namespace blendtile {
namespace {

constexpr ShadeFunction kAll[] = {ShadeFunction::kRamp, ShadeFunction::kMarble,
                                  ShadeFunction::kWood, ShadeFunction::kClouds,
                                  ShadeFunction::kNormal};

std::vector<Plane> perlin_tiles(int w, int h, int variants, uint64_t seed = 3) {
  TileRecipe r;
  r.width = w;
  r.height = h;
  r.seed = seed;
  r.variants = variants;
  r.border = variants > 1 ? std::min(w, h) / 8 : 32;
  if (variants == 1) r.border = default_border(w, h);
  Result<TileSet> set = make_tiles(r, nullptr);
  EXPECT_TRUE(set.ok()) << set.status().ToString();
  return set->variants;
}

ShadeOptions options(ShadeFunction f) {
  ShadeOptions o;
  o.function = f;
  return resolved(o);
}

// The textbook forms, in double, of each function at map value m and plane (x, y).
std::array<double, 3> ramp_reference(const std::vector<ColorStop>& stops, double v) {
  v = std::clamp(v, 0.0, 1.0);
  if (v <= stops.front().pos) return {stops[0].rgb[0], stops[0].rgb[1], stops[0].rgb[2]};
  for (size_t i = 0; i + 1 < stops.size(); ++i) {
    if (v < stops[i + 1].pos) {
      const double t = (v - stops[i].pos) / (stops[i + 1].pos - stops[i].pos);
      std::array<double, 3> c;
      for (int k = 0; k < 3; ++k) c[k] = (1 - t) * stops[i].rgb[k] + t * stops[i + 1].rgb[k];
      return c;
    }
  }
  const ColorStop& last = stops.back();
  return {last.rgb[0], last.rgb[1], last.rgb[2]};
}

double value_reference(const ShadeOptions& o, double m, int64_t x, int64_t y, int w, int h) {
  const double pi = std::numbers::pi;
  switch (o.function) {
    case ShadeFunction::kMarble:
      return 0.5 + 0.5 * std::sin(2 * pi * (o.frequency * double(x) / w + o.strength * m));
    case ShadeFunction::kWood: {
      const double u = std::sin(pi * double(x) / w), v = std::sin(pi * double(y) / h);
      const double ring = o.frequency * std::sqrt((u * u + v * v) / 2) + o.strength * m;
      return ring - std::floor(ring);
    }
    case ShadeFunction::kClouds: {
      const double e0 = 1 - o.cover - o.softness / 2;
      const double t = std::clamp((m - e0) / o.softness, 0.0, 1.0);
      return t * t * (3 - 2 * t);
    }
    default:
      return m;
  }
}

Plane luma(const Image& image) {
  Plane p(image.width(), image.height());
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      const float* c = image.pixel(x, y);
      p.at(x, y) = 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2];
    }
  }
  return p;
}

TEST(Shade, ColourFunctionsMatchTheirFormulas) {
  const std::vector<Plane> tiles = perlin_tiles(64, 48, 2);
  const MapOptions map{150, 70, -91, 37, 5};
  const Plane m = render_map(tiles, map);
  for (ShadeFunction f : {ShadeFunction::kRamp, ShadeFunction::kMarble, ShadeFunction::kWood,
                          ShadeFunction::kClouds}) {
    const ShadeOptions o = options(f);
    const Image image = render_shade(tiles, map, o);
    double worst = 0;
    int off = 0;
    for (int y = 0; y < map.height; ++y) {
      for (int x = 0; x < map.width; ++x) {
        const double v = value_reference(o, m.at(x, y), map.x + x, map.y + y, 64, 48);
        const std::array<double, 3> c = ramp_reference(o.stops, v);
        for (int k = 0; k < 3; ++k) {
          const double d = std::abs(image.pixel(x, y)[k] - c[k]);
          worst = std::max(worst, d);
          // Wood's rings jump from light to dark: a float rounding at the jump may land on the
          // other side of it. Allow a few such pixels, nothing else.
          if (d > 1e-3) ++off;
        }
      }
    }
    EXPECT_LE(off, f == ShadeFunction::kWood ? 30 : 0) << shade_function_name(f);
    if (f != ShadeFunction::kWood) {
      EXPECT_LT(worst, 1e-3) << shade_function_name(f);
    }
  }
}

// A tile set over kMaxShadedTileSamples is shaded pixel by pixel rather than once per variant:
// the same formulas hold.
TEST(Shade, LargeTileSetsMatchTheFormulasToo) {
  const int w = 2049, h = 2048;
  ASSERT_GT(int64_t{w} * h, kMaxShadedTileSamples);
  const std::vector<Plane> tiles = {test::random_plane(w, h, 5)};
  const MapOptions map{60, 40, -30, 2030, 0};
  const Plane m = render_map(tiles, map);
  for (ShadeFunction f : {ShadeFunction::kRamp, ShadeFunction::kMarble, ShadeFunction::kWood,
                          ShadeFunction::kClouds}) {
    const ShadeOptions o = options(f);
    const Image image = render_shade(tiles, map, o);
    int off = 0;
    for (int y = 0; y < map.height; ++y) {
      for (int x = 0; x < map.width; ++x) {
        const double v = value_reference(o, m.at(x, y), map.x + x, map.y + y, w, h);
        const std::array<double, 3> c = ramp_reference(o.stops, v);
        for (int k = 0; k < 3; ++k) off += std::abs(image.pixel(x, y)[k] - c[k]) > 1e-3;
      }
    }
    EXPECT_LE(off, f == ShadeFunction::kWood ? 6 : 0) << shade_function_name(f);
  }
}

// A cells map shaded once per variant (normals at the cells' edges from their real neighbours)
// and pixel by pixel: the same floats, for every function.
TEST(Shade, ShadedTilesGiveTheSameFloatsAsEachPixel) {
  // Variants of make_tiles share their border band, so a neighbour across a cell's edge equals
  // the one the tile wraps to; random variants share nothing, and tell the two apart.
  const std::vector<Plane> random = {test::random_plane(32, 16, 1), test::random_plane(32, 16, 2),
                                     test::random_plane(32, 16, 3)};
  for (int variants : {1, 3, 0}) {
    const std::vector<Plane> tiles = variants ? perlin_tiles(32, 16, variants) : random;
    const MapOptions map{150, 70, -47, -9, 6};
    for (ShadeFunction f : kAll) {
      ShadeOptions o = options(f);
      o.strength = f == ShadeFunction::kNormal ? 40 : o.strength;  // steep: edges matter
      const ShadeRows copied(tiles, map, o), each_pixel(tiles, map, o, nullptr, 0);
      std::vector<float> a(size_t(map.width) * map.height * 3), b(a.size());
      copied.rows(0, map.height, a.data());
      each_pixel.rows(0, map.height, b.data());
      size_t differing = 0;
      for (size_t i = 0; i < a.size(); ++i) differing += a[i] != b[i];
      EXPECT_EQ(differing, 0u) << shade_function_name(f) << ", " << tiles.size() << " variants";
    }
  }
}

// The shaded variants' rows against shading each pixel, for windows whose offsets cut cells
// anywhere, asked in pieces of rows and rendered on any thread count: the same floats. Normals of
// make_tiles' variants, which share their edges, come from the shaded variants alone.
TEST(Shade, ShadedTilesMatchEachPixelInAnyWindowPieceAndThreadCount) {
  const std::vector<Plane> tiles = perlin_tiles(32, 16, 3);
  const MapOptions windows[] = {
      {64, 33, 31, 15, 2}, {97, 40, -1, -1, 9}, {70, 50, 1000000007, -123457, 4}};
  for (const MapOptions& map : windows) {
    for (ShadeFunction f : kAll) {
      ShadeOptions o = options(f);
      o.strength = f == ShadeFunction::kNormal ? 40 : o.strength;
      const ShadeRows copied(tiles, map, o), each_pixel(tiles, map, o, nullptr, 0);
      ASSERT_FALSE(copied.cell_tiles().empty()) << shade_function_name(f);
      ASSERT_TRUE(each_pixel.cell_tiles().empty());
      const size_t row = size_t(map.width) * 3;
      std::vector<float> want(row * map.height), pieces(want.size());
      each_pixel.rows(0, map.height, want.data());
      for (int begin = 0; begin < map.height; begin += 7) {
        copied.rows(begin, std::min(begin + 7, map.height), pieces.data() + row * begin);
      }
      EXPECT_EQ(pieces, want) << shade_function_name(f) << " at " << map.x << "," << map.y;
      for (int threads : {1, 3}) {
        set_thread_count(threads);
        const Image image = render_shade(tiles, map, o);
        EXPECT_TRUE(std::equal(want.begin(), want.end(), image.data()))
            << shade_function_name(f) << ", " << threads << " threads";
      }
      set_thread_count(0);
    }
  }
}

TEST(Shade, BlackToWhiteRampIsTheMap) {
  const std::vector<Plane> tiles = perlin_tiles(64, 64, 3);
  const MapOptions map{200, 130, 13, -71, 9};
  ShadeOptions o;
  o.function = ShadeFunction::kRamp;
  Result<std::vector<ColorStop>> stops = parse_stops("0:000000,1:ffffff");
  ASSERT_TRUE(stops.ok());
  o.stops = *stops;
  const Plane m = render_map(tiles, map);
  const Image image = render_shade(tiles, map, o);
  for (int y = 0; y < map.height; ++y) {
    for (int x = 0; x < map.width; ++x) {
      for (int k = 0; k < 3; ++k) {
        ASSERT_NEAR(image.pixel(x, y)[k], std::clamp(m.at(x, y), 0.0f, 1.0f), 1.0 / 255)
            << x << "," << y;
      }
    }
  }
  // And a ramp of other colours is not the map.
  o.stops = *parse_stops("0:ffffff,1:000000");
  EXPECT_GT(std::abs(render_shade(tiles, map, o).pixel(5, 5)[0] - m.at(5, 5)), 1.0 / 255);
}

// One variant: the map is the tile over and over, and each function of it repeats exactly at the
// tile's period, whatever the window's offset.
TEST(Shade, OneVariantMapsRepeatExactlyAtTheTilePeriod) {
  const int w = 64, h = 48;
  const std::vector<Plane> tiles = perlin_tiles(w, h, 1);
  const MapOptions map{3 * w + 5, 2 * h + 3, -1000003, 777, 1};
  for (ShadeFunction f : kAll) {
    const Image image = render_shade(tiles, map, options(f));
    int differing = 0;
    for (int y = 0; y + h < map.height; ++y) {
      for (int x = 0; x + w < map.width; ++x) {
        for (int k = 0; k < 3; ++k) {
          differing += image.pixel(x, y)[k] != image.pixel(x + w, y)[k];
          differing += image.pixel(x, y)[k] != image.pixel(x, y + h)[k];
        }
      }
    }
    EXPECT_EQ(differing, 0) << shade_function_name(f);
  }
}

TEST(Shade, ShadedTilesSeamNoMoreThanTheTile) {
  const int w = 128, h = 128;
  const std::vector<Plane> tiles = perlin_tiles(w, h, 1, 11);
  const MapOptions map{w, h, 0, 0, 0};  // exactly one period
  for (ShadeFunction f : kAll) {
    const Image image = render_shade(tiles, map, options(f));
    const Plane y = luma(image);
    EXPECT_LE(seam_score(y), 1.3) << shade_function_name(f);
    // Each channel on its own, too.
    for (int k = 0; k < 3; ++k) {
      Plane c(w, h);
      for (int j = 0; j < h; ++j) {
        for (int i = 0; i < w; ++i) c.at(i, j) = image.pixel(i, j)[k];
      }
      if (*std::max_element(c.samples().begin(), c.samples().end()) !=
          *std::min_element(c.samples().begin(), c.samples().end())) {
        EXPECT_LE(seam_score(c), 1.3) << shade_function_name(f) << " channel " << k;
      }
    }
  }
}

// A marble whose frequency were not an integer count of veins per tile would not tile: the same
// measure sees it, so the seam score above can fail.
TEST(Shade, SeamScoreSeesAFunctionThatBreaksThePeriod) {
  const int w = 128, h = 128;
  const std::vector<Plane> tiles = perlin_tiles(w, h, 1, 11);
  Plane broken(w, h);
  const Plane m = render_map(tiles, {w, h, 0, 0, 0});
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      broken.at(x, y) = 0.5 + 0.5 * std::sin(2 * std::numbers::pi * (4.5 * x / w + 4 * m.at(x, y)));
    }
  }
  EXPECT_GT(seam_score(broken), 1.3);
}

TEST(Shade, NormalsAreUnitLengthAndPointDownTheSlope) {
  const std::vector<Plane> tiles = perlin_tiles(64, 64, 2);
  const MapOptions map{90, 70, -40, 21, 4};
  // The height with a pixel more on every side, for the test's own differences.
  const Plane h = render_map(tiles, {map.width + 2, map.height + 2, map.x - 1, map.y - 1, 4});
  for (NormalConvention convention : {NormalConvention::kOpenGl, NormalConvention::kDirectX}) {
    ShadeOptions o = options(ShadeFunction::kNormal);
    o.convention = convention;
    const Image image = render_shade(tiles, map, o);
    int agree_x = 0, agree_y = 0, sloped_x = 0, sloped_y = 0;
    for (int y = 0; y < map.height; ++y) {
      for (int x = 0; x < map.width; ++x) {
        const float* c = image.pixel(x, y);
        const double n[3] = {2.0 * c[0] - 1, 2.0 * c[1] - 1, 2.0 * c[2] - 1};
        ASSERT_NEAR(n[0] * n[0] + n[1] * n[1] + n[2] * n[2], 1.0, 1e-5);
        EXPECT_GT(n[2], 0);
        const double dx = (h.at(x + 2, y + 1) - h.at(x, y + 1)) / 2;
        const double dy_down = (h.at(x + 1, y + 2) - h.at(x + 1, y)) / 2;  // image y runs down
        // Up the image is −y: OpenGL's green is up, so it follows +∂h/∂y_down (down the slope).
        const double expect_y = convention == NormalConvention::kOpenGl ? dy_down : -dy_down;
        const double s = o.strength;
        const double len = std::sqrt(s * s * (dx * dx + dy_down * dy_down) + 1);
        EXPECT_NEAR(n[0], -s * dx / len, 1e-4);
        EXPECT_NEAR(n[1], s * expect_y / len, 1e-4);
        if (std::abs(dx) > 1e-4) {
          ++sloped_x;
          agree_x += (n[0] > 0) == (dx < 0);
        }
        if (std::abs(dy_down) > 1e-4) {
          ++sloped_y;
          agree_y += (n[1] > 0) == (expect_y > 0);
        }
      }
    }
    EXPECT_GT(sloped_x, map.width * map.height / 2);
    EXPECT_EQ(agree_x, sloped_x);
    EXPECT_EQ(agree_y, sloped_y);
  }
}

// The values the indexed PNGs take, coloured, are rows()'s floats bit for bit, and a cells
// map's variants' values are its shaded variants' (cell_tiles): in both arrangements, with the
// variants shaded and without.
TEST(Shade, ValuesColouredAreTheRowsFloats) {
  const std::vector<Plane> tiles = perlin_tiles(32, 16, 3);
  for (Arrangement arrangement : {Arrangement::kCells, Arrangement::kStochastic}) {
    MapOptions map{600, 40, -47, -9, 6};  // wider than shade_row's blocks of 256
    map.arrangement = arrangement;
    for (ShadeFunction f : {ShadeFunction::kRamp, ShadeFunction::kMarble, ShadeFunction::kWood,
                            ShadeFunction::kClouds}) {
      for (const int64_t max_shaded : {kMaxShadedTileSamples, int64_t{0}}) {
        const ShadeRows rows(tiles, map, options(f), nullptr, max_shaded);
        ASSERT_TRUE(rows.has_values());
        std::vector<float> rgb(size_t(map.width) * map.height * 3),
            u(size_t(map.width) * map.height);
        rows.rows(0, map.height, rgb.data());
        rows.values(0, map.height, u.data());
        size_t differing = 0;
        for (size_t i = 0; i < u.size(); ++i) {
          const std::array<float, 3> c = rows.colours().of(u[i]);
          for (int k = 0; k < 3; ++k) differing += c[k] != rgb[3 * i + k];
        }
        EXPECT_EQ(differing, 0u) << shade_function_name(f) << ", max " << max_shaded;
        const std::span<const float> cells = rows.cell_tiles();
        if (cells.empty()) continue;
        std::vector<float> tile_u(32);
        for (int v = 0; v < 3; ++v) {
          for (int ty = 0; ty < 16; ++ty) {
            rows.tile_values(v, ty, tile_u.data());
            for (int x = 0; x < 32; ++x) {
              const std::array<float, 3> c = rows.colours().of(tile_u[x]);
              const float* want = cells.data() + ((size_t(v) * 16 + ty) * 32 + x) * 3;
              for (int k = 0; k < 3; ++k) differing += c[k] != want[k];
            }
          }
        }
        EXPECT_EQ(differing, 0u) << shade_function_name(f) << ": the variants' values";
      }
    }
  }
  // Normal has no values: zeros.
  const ShadeRows normal(tiles, {20, 5, 0, 0, 1}, options(ShadeFunction::kNormal));
  EXPECT_FALSE(normal.has_values());
  std::vector<float> u(100, 1.0f);
  normal.values(0, 5, u.data());
  EXPECT_EQ(std::count(u.begin(), u.end(), 0.0f), 100);
}

// Normals by each path (pixel by pixel, four or eight at a time, in any window width, so every
// remainder of their loops) are the formula's floats, computed here one operation at a time in
// its order.
TEST(Shade, NormalsAreTheFormulasFloats) {
  const std::vector<Plane> tiles = perlin_tiles(64, 64, 2);
  using Path = ShadeRows::NormalPath;
  for (const Path path : {Path::kPlain, Path::kFourWide, Path::kFastest}) {
    for (const int width : {1, 3, 4, 7, 8, 13, 90}) {
      const MapOptions map{width, 9, -40, 21, 4};
      const Plane h = render_map(tiles, {map.width + 2, map.height + 2, map.x - 1, map.y - 1, 4});
      for (NormalConvention convention : {NormalConvention::kOpenGl, NormalConvention::kDirectX}) {
        ShadeOptions o = options(ShadeFunction::kNormal);
        o.convention = convention;
        ShadeRows rows(tiles, map, o, nullptr, 0);
        rows.set_normal_path(path);
        std::vector<float> got(size_t(map.width) * map.height * 3);
        rows.rows(0, map.height, got.data());
        const float s = static_cast<float>(o.strength);
        const float sy = convention == NormalConvention::kOpenGl ? s : -s;
        size_t differing = 0;
        for (int y = 0; y < map.height; ++y) {
          for (int x = 0; x < map.width; ++x) {
            const float nx = -s * 0.5f * (h.at(x + 2, y + 1) - h.at(x, y + 1));
            const float ny = sy * 0.5f * (h.at(x + 1, y + 2) - h.at(x + 1, y));
            const float inv = 1.0f / std::sqrt(nx * nx + ny * ny + 1.0f);
            const float want[3] = {0.5f * (nx * inv + 1.0f), 0.5f * (ny * inv + 1.0f),
                                   0.5f * (inv + 1.0f)};
            for (int k = 0; k < 3; ++k) {
              differing += got[(size_t(y) * map.width + x) * 3 + k] != want[k];
            }
          }
        }
        EXPECT_EQ(differing, 0u) << width << " wide, path " << static_cast<int>(path);
      }
    }
  }
}

// Rows in bytes (rows_u8) are the floats' rows quantized, written here one sample at a time as
// PNG stores them: by every normal path in any window width (every remainder of the eight-wide
// loop), for every function and both arrangements.
TEST(Shade, RowsInBytesAreTheFloatsQuantized) {
  const std::vector<Plane> tiles = perlin_tiles(32, 16, 3);
  using Path = ShadeRows::NormalPath;
  auto quantized = [](float v) {  // quantize.h's rule, by its words
    if (!(v > 0.0f)) return 0;
    if (v >= 1.0f) return 255;
    return static_cast<int>(std::floor(v * 255.0f + 0.5f));
  };
  for (const Arrangement arrangement : {Arrangement::kCells, Arrangement::kStochastic}) {
    for (const ShadeFunction f : kAll) {
      for (const int width : {1, 7, 8, 9, 15, 16, 17, 90}) {
        for (const Path path : {Path::kPlain, Path::kFourWide, Path::kFastest}) {
          const MapOptions map{width, 11, -40, 21, 4, arrangement};
          ShadeOptions o = options(f);
          o.strength = 6;  // steep: normals far from straight up
          ShadeRows rows(tiles, map, o, nullptr, 0);
          rows.set_normal_path(path);
          const size_t row_samples = size_t(width) * 3;
          std::vector<float> floats(row_samples * map.height);
          rows.rows(0, map.height, floats.data());
          std::vector<uint8_t> bytes(row_samples * map.height, 7);
          std::vector<int> order;
          rows.rows_u8(2, map.height, [&](int r) {
            order.push_back(r);
            return bytes.data() + row_samples * r;
          });
          std::vector<int> want_order(map.height - 2);
          std::iota(want_order.begin(), want_order.end(), 2);
          EXPECT_EQ(order, want_order);
          size_t differing = 0;
          for (size_t i = 0; i < bytes.size(); ++i) {
            const int want = i < 2 * row_samples ? 7 : quantized(floats[i]);
            differing += bytes[i] != want;
          }
          EXPECT_EQ(differing, 0u) << shade_function_name(f) << ", " << width << " wide, path "
                                   << static_cast<int>(path);
        }
      }
    }
  }
}

// Heights that are NaN, infinite or huge (whose squared slope overflows) make NaN or clamped
// normals: in bytes, by every path, what quantizing their floats gives (0 for NaN).
TEST(Shade, NormalBytesOfNaNAndHugeHeightsAreTheFloatsQuantized) {
  Plane h = perlin_tiles(32, 16, 1)[0];
  const float specials[] = {std::nanf(""), INFINITY, -INFINITY, 1e30f, -1e30f, 1e19f, 2.0f, -1.0f};
  for (int i = 0; i < 40; ++i) h.at((i * 7) % 32, (i * 5) % 16) = specials[i % 8];
  const std::vector<Plane> tiles = {h};
  ShadeOptions o = options(ShadeFunction::kNormal);
  o.strength = 3;
  using Path = ShadeRows::NormalPath;
  for (const Path path : {Path::kPlain, Path::kFourWide, Path::kFastest}) {
    const MapOptions map{37, 16, 0, 0, 1, Arrangement::kStochastic};
    ShadeRows rows(tiles, map, o, nullptr, 0);
    rows.set_normal_path(path);
    const size_t row_samples = size_t(map.width) * 3;
    std::vector<float> floats(row_samples * map.height);
    rows.rows(0, map.height, floats.data());
    std::vector<uint8_t> bytes(floats.size());
    rows.rows_u8(0, map.height, [&](int r) { return bytes.data() + row_samples * r; });
    size_t differing = 0, nan = 0;
    for (size_t i = 0; i < bytes.size(); ++i) {
      nan += std::isnan(floats[i]);
      const float v = floats[i];
      const int want = !(v > 0.0f) ? 0 : v >= 1.0f ? 255 : static_cast<int>(v * 255.0f + 0.5f);
      differing += bytes[i] != want;
    }
    EXPECT_GT(nan, 0u);
    EXPECT_EQ(differing, 0u) << "path " << static_cast<int>(path);
  }
}

// A ramp in x: the normal of h = x/W leans against +x, and flat ground points straight up.
TEST(Shade, NormalOfAKnownSlope) {
  const int w = 16;
  Plane ramp(w, w);
  for (int y = 0; y < w; ++y) {
    for (int x = 0; x < w; ++x) ramp.at(x, y) = 0.25f + 0.01f * x + 0.02f * y;
  }
  const std::vector<Plane> tiles = {ramp};
  ShadeOptions o = options(ShadeFunction::kNormal);
  o.strength = 10;
  const Image image = render_shade(tiles, {4, 4, 5, 5, 0}, o);
  const double len = std::sqrt(0.1 * 0.1 + 0.2 * 0.2 + 1);
  EXPECT_NEAR(2.0 * image.pixel(1, 1)[0] - 1, -0.1 / len, 1e-5);
  EXPECT_NEAR(2.0 * image.pixel(1, 1)[1] - 1, 0.2 / len, 1e-5);  // OpenGL: h rises down the image
  EXPECT_NEAR(2.0 * image.pixel(1, 1)[2] - 1, 1 / len, 1e-5);
}

// Pieces of a window, rendered on their own, are the window's pixels exactly — normals at the
// pieces' edges included — for both arrangements.
TEST(Shade, PiecesAtOffsetsJoinExactly) {
  const std::vector<Plane> tiles = perlin_tiles(64, 64, 3);
  for (Arrangement arrangement : {Arrangement::kCells, Arrangement::kStochastic}) {
    MapOptions whole{120, 90, -70, -45, 8, arrangement};
    for (ShadeFunction f : kAll) {
      const ShadeOptions o = options(f);
      const Image image = render_shade(tiles, whole, o);
      for (auto [px, py, pw, ph] : {std::array<int, 4>{0, 0, 50, 40},
                                    {50, 0, 70, 40},
                                    {13, 40, 1, 1},
                                    {37, 29, 61, 61},
                                    {119, 89, 1, 1}}) {
        MapOptions piece = whole;
        piece.x = whole.x + px;
        piece.y = whole.y + py;
        piece.width = pw;
        piece.height = ph;
        const Image part = render_shade(tiles, piece, o);
        for (int y = 0; y < ph; ++y) {
          for (int x = 0; x < pw; ++x) {
            for (int k = 0; k < 3; ++k) {
              ASSERT_EQ(part.pixel(x, y)[k], image.pixel(px + x, py + y)[k])
                  << shade_function_name(f) << " " << arrangement_name(arrangement) << " piece "
                  << px << "," << py << " pixel " << x << "," << y;
            }
          }
        }
      }
    }
  }
}

// Rows put one at a time (RowPut) over a range are the rows each shaded by a call of its own, in
// order, for every function and arrangement, shaded variants or not: a normal map's ring of rows
// over a range gives what three rows rendered afresh give.
TEST(Shade, RowsPutOneAtATimeAreEachRowShadedAlone) {
  const std::vector<Plane> tiles = perlin_tiles(64, 64, 2);
  for (Arrangement arrangement : {Arrangement::kCells, Arrangement::kStochastic}) {
    const MapOptions map{150, 40, -7, 11, 2, arrangement};
    for (ShadeFunction f : kAll) {
      for (const int64_t shaded_tile_samples : {int64_t{0}, kMaxShadedTileSamples}) {
        const ShadeRows rows(tiles, map, options(f), nullptr, shaded_tile_samples);
        const size_t row_floats = size_t(map.width) * 3;
        std::vector<float> alone(row_floats * 30), put(row_floats * 30, -1.0f);
        for (int r = 5; r < 35; ++r) rows.rows(r, r + 1, alone.data() + size_t(r - 5) * row_floats);
        int next = 5;
        rows.rows(5, 35, [&](int r, const float* row) {
          EXPECT_EQ(r, next++);
          std::copy_n(row, row_floats, put.data() + size_t(r - 5) * row_floats);
        });
        EXPECT_EQ(next, 35);
        EXPECT_TRUE(put == alone) << shade_function_name(f) << " " << arrangement_name(arrangement)
                                  << ", shaded tiles up to " << shaded_tile_samples;
      }
    }
  }
}

TEST(Shade, SameSamplesForAnyThreadCount) {
  const std::vector<Plane> tiles = perlin_tiles(64, 64, 2);
  const MapOptions map{300, 257, -3, 8, 2};
  for (ShadeFunction f : kAll) {
    set_thread_count(1);
    const Image one = render_shade(tiles, map, options(f));
    set_thread_count(4);
    EXPECT_EQ(render_shade(tiles, map, options(f)), one) << shade_function_name(f);
  }
  set_thread_count(0);
}

TEST(Shade, StopsParseAndPrintCanonically) {
  Result<std::vector<ColorStop>> s = parse_stops("0:000000,0.25:FF8000,0.25:102030,1:ffffff");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->size(), 4u);
  EXPECT_EQ((*s)[1].pos, 0.25);
  EXPECT_EQ((*s)[1].rgb[0], 1.0f);
  EXPECT_EQ((*s)[1].rgb[1], 128 / 255.0f);
  EXPECT_EQ(stops_text(*s), "0:000000,0.25:ff8000,0.25:102030,1:ffffff");
  // Two stops at one position: a hard edge.
  EXPECT_EQ(ramp_color(*s, 0.2499f)[0],
            ramp_color(*s, 0.0f)[0] + (1.0f - 0.0f) * (0.2499f / 0.25f));
  EXPECT_EQ(ramp_color(*s, 0.25f)[0], 0x10 / 255.0f);
  EXPECT_EQ(ramp_color(*s, 1.5f)[2], 1.0f);
  EXPECT_EQ(ramp_color(*s, -1.0f)[2], 0.0f);
}

TEST(Shade, BadStopsAreRefusedNamingStops) {
  for (const char* bad : {"", "0", "0:00000", "0:0000000", "0:gg0000", "x:000000", "-0.1:000000",
                          "1.01:000000", "0.5:000000,0.4:ffffff", "0:000000,", ",0:000000",
                          "0:000000;1:ffffff", "nan:000000", " 0:000000"}) {
    Result<std::vector<ColorStop>> s = parse_stops(bad);
    ASSERT_FALSE(s.ok()) << bad;
    EXPECT_EQ(s.status().code(), StatusCode::kInvalidArgument) << bad;
    EXPECT_EQ(s.status().field(), "stops") << bad;
  }
  std::string many;
  for (int i = 0; i <= kMaxColorStops; ++i) many += (i ? "," : "") + std::string("0.5:000000");
  EXPECT_FALSE(parse_stops(many).ok());
}

TEST(Shade, OptionsOutOfRangeNameTheirField) {
  ShadeOptions o = options(ShadeFunction::kMarble);
  EXPECT_TRUE(validate(o).ok());
  o.frequency = 257;
  EXPECT_EQ(validate(o).field(), "frequency");
  o = options(ShadeFunction::kMarble);
  o.strength = 1001;
  EXPECT_EQ(validate(o).field(), "strength");
  o = options(ShadeFunction::kClouds);
  o.cover = 1.5;
  EXPECT_EQ(validate(o).field(), "cover");
  o = options(ShadeFunction::kClouds);
  o.softness = -0.1;
  EXPECT_EQ(validate(o).field(), "softness");
  ShadeFunction f;
  EXPECT_FALSE(shade_function_from_name("granite", &f));
  for (ShadeFunction g : kAll) {
    ASSERT_TRUE(shade_function_from_name(shade_function_name(g), &f));
    EXPECT_EQ(f, g);
  }
}

}  // namespace
}  // namespace blendtile
