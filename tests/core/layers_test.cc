#include "blendtile/layers.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "blendtile/blend.h"
#include "blendtile/map.h"
#include "blendtile/splat.h"
#include "test_util.h"

namespace blendtile {
namespace {

// smoothstep(e0, e1, x) as textbooks write it, in double.
double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// Layer i's weight written plainly: above its lower threshold and not above its upper one.
std::vector<double> reference_weights(double m, const std::vector<double>& t, double s) {
  const int n = static_cast<int>(t.size()) + 1;
  auto above = [&](int i) {  // i = 0 … n: the cumulative weight past threshold i (1-based)
    if (i == 0) return 1.0;
    if (i == n) return 0.0;
    const double ti = t[i - 1];
    // A hard edge compares floats, as blend_weight does.
    if (s == 0) return static_cast<float>(m) >= static_cast<float>(ti) ? 1.0 : 0.0;
    return smoothstep(ti - s / 2, ti + s / 2, m);
  };
  std::vector<double> w(n);
  for (int i = 0; i < n; ++i) w[i] = above(i) - above(i + 1);
  return w;
}

LayerOptions options(std::vector<double> t, double s) {
  LayerOptions o;
  o.layers = static_cast<int>(t.size()) + 1;
  o.thresholds = std::move(t);
  o.softness = s;
  return o;
}

TEST(Layers, TwoLayersAreTheTwoLayerBlendExactly) {
  for (double t : {0.3, 0.5, 0.71}) {
    for (double s : {0.0, 0.05, 0.2, 1.0}) {
      const LayerOptions o = options({t}, s);
      for (int k = 0; k <= 1000; ++k) {
        const float m = k / 1000.0f;
        float w[2];
        layer_weights(m, o, w);
        const float b = blend_weight(m, {t, s});
        ASSERT_EQ(w[1], b);
        ASSERT_EQ(w[0], 1.0f - b);
      }
    }
  }
}

TEST(Layers, WeightsMatchThePlainFormulaAndSumToOne) {
  const std::vector<std::vector<double>> cases = {
      {0.5}, {0.25, 0.5, 0.75}, {0.1, 0.2, 0.3, 0.5, 0.6, 0.8, 0.9}, {0.4, 0.45}};
  for (const auto& t : cases) {
    for (double s : {0.0, 0.1, 0.3}) {
      const LayerOptions o = options(t, s);
      std::vector<float> w(o.layers);
      for (int k = 0; k <= 2000; ++k) {
        const float m = k / 2000.0f;
        layer_weights(m, o, w.data());
        const std::vector<double> ref = reference_weights(m, t, s);
        double sum = 0;
        for (int i = 0; i < o.layers; ++i) {
          ASSERT_GE(w[i], 0.0f);
          // Overlapping transitions (0.4, 0.45 at s 0.3) are clipped to stay non-negative.
          if (s <= 0.1) {
            ASSERT_NEAR(w[i], ref[i], 2e-6) << m << " layer " << i;
          }
          sum += w[i];
        }
        ASSERT_NEAR(sum, 1.0, 1e-6);
      }
    }
  }
}

TEST(Layers, AHardEdgeGivesEachLayerItsInterval) {
  const LayerOptions o = options({0.25, 0.5, 0.75}, 0.0);
  float w[4];
  for (float m : {0.0f, 0.2f, 0.25f, 0.4f, 0.6f, 0.8f, 1.0f}) {
    layer_weights(m, o, w);
    const int expect = m < 0.25f ? 0 : m < 0.5f ? 1 : m < 0.75f ? 2 : 3;
    for (int i = 0; i < 4; ++i) EXPECT_EQ(w[i], i == expect ? 1.0f : 0.0f) << m;
  }
}

TEST(Layers, ValidationNamesTheParameter) {
  auto field_of = [](LayerOptions o) { return std::string(resolve(o).field()); };
  EXPECT_EQ(field_of(options({0.5}, 0.2)), "");
  LayerOptions one;
  one.layers = 1;
  EXPECT_EQ(field_of(one), "layers");
  LayerOptions nine;
  nine.layers = 9;
  EXPECT_EQ(field_of(nine), "layers");
  LayerOptions wrong_count = options({0.2, 0.4}, 0.1);
  wrong_count.layers = 4;
  EXPECT_EQ(field_of(wrong_count), "thresholds");
  EXPECT_EQ(field_of(options({0.6, 0.3}, 0.1)), "thresholds");
  EXPECT_EQ(field_of(options({0.3, 0.3}, 0.1)), "thresholds");
  EXPECT_EQ(field_of(options({0.0, 0.3}, 0.1)), "thresholds");
  EXPECT_EQ(field_of(options({0.3, 1.0}, 0.1)), "thresholds");
  EXPECT_EQ(field_of(options({0.3}, 1.5)), "softness");
  EXPECT_EQ(field_of(options({0.3}, -0.1)), "softness");
  EXPECT_EQ(std::string(validate_depth(0.0).field()), "depth");
  EXPECT_EQ(std::string(validate_depth(1.5).field()), "depth");
  EXPECT_TRUE(validate_depth(1.0).ok());
}

TEST(Layers, EvenThresholdsByDefault) {
  LayerOptions o;
  o.layers = 5;
  ASSERT_TRUE(resolve(o).ok());
  EXPECT_EQ(o.thresholds, (std::vector<double>{0.2, 0.4, 0.6, 0.8}));
}

TEST(Layers, HeightWeightsMatchThePlainFormula) {
  const Plane h = test::random_plane(6, 500, 7);
  for (float depth : {0.05f, 0.2f, 1.0f}) {
    for (int y = 0; y < h.height(); ++y) {
      const float* row = h.row(y);
      std::vector<float> w(6);
      height_weights({row, 6}, depth, w.data());
      const double top = *std::max_element(row, row + 6);
      std::vector<double> b(6);
      for (int i = 0; i < 6; ++i) b[i] = std::max(row[i] - top + depth, 0.0);
      const double sum = std::accumulate(b.begin(), b.end(), 0.0);
      double total = 0;
      for (int i = 0; i < 6; ++i) {
        ASSERT_NEAR(w[i], b[i] / sum, 1e-6);
        total += w[i];
      }
      ASSERT_NEAR(total, 1.0, 1e-6);
    }
  }
}

// Largest remainder written plainly: floors, then the leftover units one at a time to the layer
// with the largest remainder not yet given one, the lower layer on a tie.
std::vector<uint32_t> reference_quantize(const std::vector<float>& w, uint32_t scale) {
  double sum = 0;
  for (float v : w) sum += v;
  std::vector<uint32_t> q(w.size());
  std::vector<double> r(w.size());
  uint32_t total = 0;
  for (size_t i = 0; i < w.size(); ++i) {
    const double share = w[i] * (scale / sum);
    q[i] = static_cast<uint32_t>(std::floor(share));
    r[i] = share - q[i];
    total += q[i];
  }
  std::vector<bool> given(w.size(), false);
  while (total < scale) {
    size_t best = w.size();
    for (size_t i = 0; i < w.size(); ++i) {
      if (!given[i] && (best == w.size() || r[i] > r[best])) best = i;
    }
    given[best] = true;
    ++q[best];
    ++total;
  }
  return q;
}

TEST(Layers, QuantizedWeightsSumExactlyAndRoundByLargestRemainder) {
  const Plane p = test::random_plane(8, 4000, 11);
  for (uint32_t scale : {255u, 65535u}) {
    for (int y = 0; y < p.height(); ++y) {
      const int n = 2 + y % 7;
      std::vector<float> w(p.row(y), p.row(y) + n);
      if (y % 3 == 0) w[y % n] = 0.0f;  // zeros as well
      double sum = std::accumulate(w.begin(), w.end(), 0.0);
      for (float& v : w) v = static_cast<float>(v / sum);
      std::vector<uint32_t> q(n);
      quantize_weights(w, scale, q.data());
      ASSERT_EQ(std::accumulate(q.begin(), q.end(), 0u), scale);
      ASSERT_EQ(q, reference_quantize(w, scale)) << y;
    }
  }
  uint32_t q[3];
  const std::vector<float> halves = {0.5f, 0.5f};
  quantize_weights(halves, 255, q);
  EXPECT_EQ(q[0], 128u);  // the tie goes to the lower layer
  EXPECT_EQ(q[1], 127u);
}

TEST(Layers, SplatRowsSelectPartsAndLayers) {
  const int n = 6, width = 50;
  const Plane p = test::random_plane(n, width, 3);
  std::vector<float> w(p.samples().begin(), p.samples().end());
  for (int x = 0; x < width; ++x) {
    float* px = w.data() + x * n;
    const double sum = std::accumulate(px, px + n, 0.0);
    for (int i = 0; i < n; ++i) px[i] = static_cast<float>(px[i] / sum);
  }
  std::vector<float> part1(width * 4), part2(width * 4), layer6(width);
  splat_row(w.data(), width, n, {1, 0}, 255, part1.data());
  splat_row(w.data(), width, n, {2, 0}, 255, part2.data());
  splat_row(w.data(), width, n, {1, 6}, 255, layer6.data());
  for (int x = 0; x < width; ++x) {
    int sum = 0;
    for (int c = 0; c < 4; ++c) {
      sum += static_cast<int>(part1[x * 4 + c] * 255.0f + 0.5f);
      sum += static_cast<int>(part2[x * 4 + c] * 255.0f + 0.5f);
    }
    ASSERT_EQ(sum, 255);
    ASSERT_EQ(part2[x * 4 + 2], 0.0f);  // layers 7, 8 do not exist
    ASSERT_EQ(part2[x * 4 + 3], 0.0f);
    ASSERT_EQ(layer6[x], part2[x * 4 + 1]);
  }
  EXPECT_EQ(std::string(validate(SplatSelection{2, 0}, 4).field()), "part");
  EXPECT_EQ(std::string(validate(SplatSelection{1, 5}, 4).field()), "layer");
  EXPECT_TRUE(validate(SplatSelection{2, 0}, 5).ok());
}

std::vector<Plane> variants_of(int w, int h, int k, uint32_t seed) {
  std::vector<Plane> v;
  for (int i = 0; i < k; ++i) v.push_back(test::random_plane(w, h, seed + i));
  return v;
}

TEST(Layers, WeightRowsAreTheWeightsOfTheMap) {
  const std::vector<Plane> tiles = variants_of(16, 12, 3, 5);
  MapOptions map{70, 40, -9, 13, 4};
  LayerOptions o = options({0.2, 0.5, 0.7}, 0.15);
  WeightRows rows({tiles, nullptr}, map, o);
  const Plane m = render_map(tiles, map);
  std::vector<float> row(70 * 4), expect(4);
  for (int y = 0; y < 40; ++y) {
    rows.row(y, row.data());
    for (int x = 0; x < 70; ++x) {
      layer_weights(m.at(x, y), o, expect.data());
      for (int i = 0; i < 4; ++i) ASSERT_EQ(row[x * 4 + i], expect[i]);
    }
  }
}

TEST(Layers, HeightRowsAreTheHeightWeightsOfEachMap) {
  const std::vector<Plane> a = variants_of(16, 16, 2, 1), b = variants_of(12, 20, 1, 9),
                           c = variants_of(8, 8, 3, 20);
  for (Arrangement arrangement : {Arrangement::kCells, Arrangement::kStochastic}) {
    MapOptions map{33, 21, 5, -3, 2, arrangement};
    if (arrangement == Arrangement::kStochastic) map.patch = 6;
    const MapTiles heights[] = {{a, nullptr}, {b, nullptr}, {c, nullptr}};
    WeightRows rows(heights, map, 0.3);
    const Plane ma = render_map(a, map), mb = render_map(b, map), mc = render_map(c, map);
    std::vector<float> row(33 * 3), expect(3);
    for (int y = 0; y < 21; ++y) {
      rows.row(y, row.data());
      for (int x = 0; x < 33; ++x) {
        const float h[] = {ma.at(x, y), mb.at(x, y), mc.at(x, y)};
        height_weights(h, 0.3f, expect.data());
        for (int i = 0; i < 3; ++i) ASSERT_EQ(row[x * 3 + i], expect[i]);
      }
    }
  }
}

int wrap(int64_t i, int n) { return static_cast<int>(((i % n) + n) % n); }

Image random_image(int w, int h, int c, uint32_t seed) {
  const Plane p = test::random_plane(w * c, h, seed);
  Image img(w, h, c);
  std::copy(p.samples().begin(), p.samples().end(), img.data());
  return img;
}

TEST(Layers, TheBlendIsTheWeightSumOfItsLayers) {
  const std::vector<Plane> tiles = variants_of(16, 16, 2, 3), other = variants_of(10, 14, 1, 8);
  const Image t0 = random_image(7, 5, 3, 1), t1 = random_image(9, 4, 4, 2),
              t2 = random_image(5, 5, 1, 3);
  MapOptions map{45, 30, -20, 7, 1};
  const LayerOptions o = options({0.3, 0.5, 0.65}, 0.2);
  WeightRows weights({tiles, nullptr}, map, o);
  const BlendLayer layers[] = {{&t0, {}}, {&t1, {}}, {nullptr, {other, nullptr}}, {&t2, {}}};
  LayerBlendRows blend(weights, layers);
  ASSERT_EQ(blend.channels(), 4);
  const Plane m = render_map(tiles, map), tile_layer = render_map(other, map);
  std::vector<float> row(45 * 4);
  for (int y = 0; y < 30; ++y) {
    blend.row(y, row.data());
    for (int x = 0; x < 45; ++x) {
      const std::vector<double> w = reference_weights(m.at(x, y), o.thresholds, o.softness);
      const int64_t px = map.x + x, py = map.y + y;
      auto texel = [&](const Image& t, int k) {
        const float* p = t.pixel(wrap(px, t.width()), wrap(py, t.height()));
        if (t.channels() == 1) return k == 3 ? 1.0f : p[0];
        if (t.channels() == 3) return k == 3 ? 1.0f : p[k];
        return p[k];
      };
      for (int k = 0; k < 4; ++k) {
        const double gray = k == 3 ? 1.0 : tile_layer.at(x, y);
        const double expect =
            w[0] * texel(t0, k) + w[1] * texel(t1, k) + w[2] * gray + w[3] * texel(t2, k);
        ASSERT_NEAR(row[x * 4 + k], expect, 1e-5) << x << "," << y << " channel " << k;
      }
    }
  }
}

TEST(Layers, TwoLayersBlendAsTheTwoLayerBlendBitForBit) {
  const std::vector<Plane> tiles = variants_of(16, 16, 2, 3);
  const Image a = random_image(7, 5, 3, 1), b = random_image(9, 4, 3, 2);
  MapOptions map{40, 20, 3, -2, 9};
  WeightRows weights({tiles, nullptr}, map, options({0.45}, 0.25));
  const BlendLayer layers[] = {{&a, {}}, {&b, {}}};
  LayerBlendRows blend(weights, layers);
  BlendRows two(tiles, map, a, b, {0.45, 0.25});
  std::vector<float> got(40 * 3), expect(40 * 3);
  for (int y = 0; y < 20; ++y) {
    blend.row(y, got.data());
    two.row(y, expect.data());
    ASSERT_EQ(got, expect) << y;
  }
}

TEST(Layers, SplatPiecesJoinIntoTheWhole) {
  const std::vector<Plane> tiles = variants_of(16, 16, 3, 4);
  const LayerOptions o = options({0.3, 0.6}, 0.2);
  MapOptions whole{64, 48, -10, -10, 6};
  WeightRows all({tiles, nullptr}, whole, o);
  std::vector<float> whole_rows(64 * 48 * 3);
  for (int y = 0; y < 48; ++y) all.row(y, whole_rows.data() + y * 64 * 3);
  for (auto [dx, dy] : {std::pair{0, 0}, {17, 5}, {40, 31}}) {
    MapOptions piece{24, 17, whole.x + dx, whole.y + dy, 6};
    WeightRows part({tiles, nullptr}, piece, o);
    std::vector<float> row(24 * 3);
    for (int y = 0; y < 17; ++y) {
      part.row(y, row.data());
      for (int i = 0; i < 24 * 3; ++i) {
        ASSERT_EQ(row[i], whole_rows[((dy + y) * 64 + dx) * 3 + i]);
      }
    }
  }
}

}  // namespace
}  // namespace blendtile
