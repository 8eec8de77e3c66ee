#include <gtest/gtest.h>

#include "blendtile/map.h"
#include "blendtile/metrics.h"
#include "blendtile/tile.h"
#include "blendtile/variants.h"
#include "test_util.h"

namespace blendtile {
namespace {

using test::load_test_image;

TileRecipe with_variants(TileRecipe r, int k) {
  r.variants = k;
  r.border = default_border(r.width, r.height);
  return r;
}

TileRecipe texture_recipe(int size) {
  TileRecipe r;
  r.source = SourceKind::kTexture;
  r.width = r.height = size;
  return r;
}

// True where the window is 0: within `border` pixels of an edge.
bool in_border_band(int x, int y, int w, int h, int border) {
  return std::min(x + 0.5, w - x - 0.5) <= border || std::min(y + 0.5, h - y - 0.5) <= border;
}

void expect_shared_border(const TileSet& set, int border) {
  const Plane& t = set.variants[0];
  for (size_t k = 1; k < set.variants.size(); ++k) {
    const Plane& v = set.variants[k];
    int inside_differs = 0;
    for (int y = 0; y < t.height(); ++y) {
      for (int x = 0; x < t.width(); ++x) {
        if (in_border_band(x, y, t.width(), t.height(), border)) {
          // Bit for bit, compared as integers so -0 and NaN cannot hide a difference.
          ASSERT_EQ(std::bit_cast<uint32_t>(v.at(x, y)), std::bit_cast<uint32_t>(t.at(x, y)))
              << "variant " << k << " at " << x << "," << y;
        } else if (v.at(x, y) != t.at(x, y)) {
          ++inside_differs;
        }
      }
    }
    EXPECT_GT(inside_differs, 0) << "variant " << k << " should differ inside";
  }
}

TEST(Variants, ShareTheBorderBandBitForBit) {
  for (Normalize n : {Normalize::kRange, Normalize::kHistogram, Normalize::kNone}) {
    TileRecipe r = with_variants(TileRecipe(), 4);
    r.normalize = n;
    const TileSet set = *make_tiles(r, nullptr);
    ASSERT_EQ(set.variants.size(), 4u);
    expect_shared_border(set, r.border);
  }
}

TEST(Variants, TexturesUseOtherCropsOrShifts) {
  const Image image = load_test_image("gravel.png");  // 512x512
  ASSERT_FALSE(image.empty());
  for (int size : {128, 512}) {  // other crops; then the whole image, so shifts
    const TileRecipe r = with_variants(texture_recipe(size), 3);
    Result<TileSet> set = make_tiles(r, &image);
    ASSERT_TRUE(set.ok()) << set.status().ToString();
    expect_shared_border(*set, r.border);
  }
}

TEST(Variants, WindowIsZeroOnTheBandAndOneInside) {
  const Plane w = variant_window(64, 32, 4);
  EXPECT_EQ(w.at(0, 10), 0.0f);
  EXPECT_EQ(w.at(3, 10), 0.0f);  // centre 3.5 ≤ 4
  EXPECT_GT(w.at(5, 10), 0.0f);
  EXPECT_EQ(w.at(32, 16), 1.0f);
  EXPECT_EQ(w.at(60, 16), 0.0f);
  // C1: the ramp's steps shrink towards both ends.
  EXPECT_LT(w.at(4, 16) - w.at(3, 16), w.at(6, 16) - w.at(5, 16));
}

TEST(Variants, MixKeepsTheContrast) {
  const Plane t = test::random_plane(64, 64, 1);
  const Plane s = test::random_plane(64, 64, 2);
  const Plane half(64, 64, 0.5f);  // w = 0.5 everywhere: the worst dip a plain mix would give
  const Plane m = mix_variant(t, s, half);
  auto variance = [](const Plane& p) {
    double mean = 0, var = 0;
    for (float v : p.samples()) mean += v;
    mean /= p.size();
    for (float v : p.samples()) var += (v - mean) * (v - mean);
    return var / p.size();
  };
  EXPECT_NEAR(variance(m) / variance(t), 1.0, 0.1);
}

TEST(Map, PiecesAtOffsetsJoinIntoTheWhole) {
  const TileSet set = *make_tiles(with_variants(TileRecipe(), 5), nullptr);
  const MapOptions whole{700, 530, -123, 77, 9};
  const Plane full = render_map(set.variants, whole);
  // Four pieces of uneven sizes, fetched on their own.
  const int sx = 301, sy = 190;
  for (auto [x0, y0, w, h] : {std::tuple{0, 0, sx, sy},
                              {sx, 0, 700 - sx, sy},
                              {0, sy, sx, 530 - sy},
                              {sx, sy, 700 - sx, 530 - sy}}) {
    const Plane piece = render_map(set.variants, {w, h, whole.x + x0, whole.y + y0, whole.seed});
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) ASSERT_EQ(piece.at(x, y), full.at(x0 + x, y0 + y));
    }
  }
}

TEST(Map, EveryPixelComesFromItsCellsVariant) {
  const TileSet set = *make_tiles(with_variants(TileRecipe(), 3), nullptr);
  const MapOptions o{600, 300, -1000, 5, 3};
  const Plane map = render_map(set.variants, o);
  for (int y = 0; y < o.height; ++y) {
    for (int x = 0; x < o.width; ++x) {
      const int64_t gx = o.x + x, gy = o.y + y;
      const int64_t cx = static_cast<int64_t>(std::floor(gx / 256.0)),
                    cy = static_cast<int64_t>(std::floor(gy / 256.0));
      const Plane& v = set.variants[cell_variant(o.seed, cx, cy, 3)];
      ASSERT_EQ(map.at(x, y), v.at_periodic(gx, gy)) << x << "," << y;
    }
  }
}

TEST(Map, VariantsHideTheRepetitionAndKeepCellsSeamless) {
  const TileSet plain = *make_tiles(TileRecipe(), nullptr);
  const TileSet varied = *make_tiles(with_variants(TileRecipe(), 8), nullptr);
  const MapOptions o{2048, 1024, 0, 0, 1};
  const Plane plain_map = render_map(plain.variants, o);
  const Plane varied_map = render_map(varied.variants, o);
  const double plain_corr = period_correlation(plain_map, 256);
  const double varied_corr = period_correlation(varied_map, 256);
  std::printf("  period_correlation plain %.3f, 8 variants %.3f; cell_seam_score %.3f\n",
              plain_corr, varied_corr, cell_seam_score(varied_map, 256, 256));
  EXPECT_NEAR(plain_corr, 1.0, 1e-9);
  EXPECT_LT(varied_corr, 0.7);
  EXPECT_LT(cell_seam_score(varied_map, 256, 256), 1.3);
  // Several variants are actually used.
  std::set<int> used;
  for (int cy = 0; cy < 4; ++cy) {
    for (int cx = 0; cx < 8; ++cx) used.insert(cell_variant(1, cx, cy, 8));
  }
  EXPECT_GE(used.size(), 5u);
}

TEST(Map, RejectsBadSizes) {
  EXPECT_EQ(validate(MapOptions{0, 10}, 1000).field(), "width");
  EXPECT_EQ(validate(MapOptions{10, -1}, 1000).field(), "height");
  EXPECT_EQ(validate(MapOptions{100, 100}, 1000).code(), StatusCode::kTooLarge);
  EXPECT_EQ(validate(MapOptions{1, 1, int64_t{1} << 50, 0}, 1000).field(), "x");
  EXPECT_TRUE(validate(MapOptions{10, 10, -5, -5}, 1000).ok());
}

}  // namespace
}  // namespace blendtile
