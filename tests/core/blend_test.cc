#include "blendtile/blend.h"

#include <gtest/gtest.h>

#include "test_util.h"

namespace blendtile {
namespace {

Image random_image(int w, int h, int c, uint32_t seed) {
  const Plane p = test::random_plane(w * c, h, seed);
  Image img(w, h, c);
  std::copy(p.samples().begin(), p.samples().end(), img.data());
  return img;
}

// smoothstep(e0, e1, x) as textbooks write it.
double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

TEST(Blend, WeightZeroGivesAAndOneGivesB) {
  const Image a = random_image(16, 8, 3, 1), b = random_image(16, 8, 3, 2);
  const BlendOptions o;  // threshold 0.5, softness 0.2: w = 0 below 0.4, 1 above 0.6
  std::vector<float> map_row(16), out(16 * 3);
  for (int i = 0; i < 16; ++i) map_row[i] = i % 2 ? 0.95f : 0.05f;
  blend_row(a, b, map_row.data(), 16, 0, 3, o, out.data());
  for (int i = 0; i < 16; ++i) {
    const float* expect = (i % 2 ? b : a).pixel(i, 3);
    for (int k = 0; k < 3; ++k) ASSERT_EQ(out[i * 3 + k], expect[k]) << i;
  }
}

TEST(Blend, MatchesTheFormula) {
  const Image a = random_image(7, 5, 4, 3), b = random_image(5, 9, 4, 4);
  const BlendOptions o{0.4, 0.3};
  const int width = 40;
  std::vector<float> map_row(width), out(width * 4);
  for (int i = 0; i < width; ++i) map_row[i] = i / float(width);
  const int64_t x0 = -13, y = 22;
  blend_row(a, b, map_row.data(), width, x0, y, o, out.data());
  for (int i = 0; i < width; ++i) {
    const double w = smoothstep(0.4 - 0.15, 0.4 + 0.15, map_row[i]);
    // Both textures are sampled periodically in plane coordinates.
    const float* pa = a.pixel(((x0 + i) % 7 + 7) % 7, y % 5);
    const float* pb = b.pixel(((x0 + i) % 5 + 5) % 5, y % 9);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(out[i * 4 + k], pa[k] * (1 - w) + pb[k] * w, 1e-6);
  }
}

TEST(Blend, SoftnessZeroIsAHardEdge) {
  const BlendOptions o{0.5, 0.0};
  EXPECT_EQ(blend_weight(0.4999f, o), 0.0f);
  EXPECT_EQ(blend_weight(0.5f, o), 1.0f);
  const BlendOptions linear{0.5, 1.0};
  EXPECT_NEAR(blend_weight(0.5f, linear), 0.5f, 1e-6);
  EXPECT_GT(blend_weight(0.1f, linear), 0.0f);
}

TEST(Blend, ChannelsAreWidenedToRgbOrRgba) {
  Image gray(2, 1, 1, 0.25f);
  const Image rgb = to_channels(gray, 3);
  EXPECT_EQ(rgb.channels(), 3);
  EXPECT_EQ(rgb.pixel(1, 0)[2], 0.25f);
  const Image rgba = to_channels(rgb, 4);
  EXPECT_EQ(rgba.pixel(0, 0)[3], 1.0f);
  EXPECT_EQ(blend_channels(Image(1, 1, 3), Image(1, 1, 2)), 4);
  EXPECT_EQ(blend_channels(Image(1, 1, 1), Image(1, 1, 3)), 3);
}

// The whole composition (map row, channel widening, blend) against a plain per-pixel reference:
// a gray texture without alpha blended with an RGBA one, through a map of three variants.
TEST(Blend, RowsMatchAPlainComposition) {
  const Image a = random_image(6, 5, 1, 5), b = random_image(9, 4, 4, 6);
  std::vector<Plane> variants;
  for (uint32_t v = 0; v < 3; ++v) variants.push_back(test::random_plane(8, 6, 10 + v));
  const MapOptions map{29, 17, -11, 5, 42};
  const BlendOptions o{0.55, 0.25};
  BlendRows rows(variants, map, a, b, o);
  ASSERT_EQ(rows.channels(), 4);
  auto mod = [](int64_t v, int64_t n) { return static_cast<int>(((v % n) + n) % n); };
  auto floor_div = [](int64_t v, int64_t n) { return v >= 0 ? v / n : -((-v + n - 1) / n); };
  std::vector<float> out(map.width * 4);
  for (int y = 0; y < map.height; ++y) {
    rows.row(y, out.data());
    const int64_t py = map.y + y;
    for (int x = 0; x < map.width; ++x) {
      const int64_t px = map.x + x;
      const int v = cell_variant(map.seed, floor_div(px, 8), floor_div(py, 6), 3);
      const double m = variants[v].at(mod(px, 8), mod(py, 6));
      const double w = smoothstep(0.55 - 0.125, 0.55 + 0.125, m);
      const double gray = a.pixel(mod(px, 6), mod(py, 5))[0];
      const double pa[4] = {gray, gray, gray, 1.0};
      const float* pb = b.pixel(mod(px, 9), mod(py, 4));
      for (int k = 0; k < 4; ++k) {
        ASSERT_NEAR(out[x * 4 + k], pa[k] * (1 - w) + pb[k] * w, 1e-6) << x << "," << y << " " << k;
      }
    }
  }
}

TEST(Blend, RejectsOutOfRangeOptions) {
  EXPECT_EQ(validate(BlendOptions{1.5, 0.2}).field(), "threshold");
  EXPECT_EQ(validate(BlendOptions{0.5, -0.1}).field(), "softness");
  EXPECT_TRUE(validate(BlendOptions{}).ok());
}

}  // namespace
}  // namespace blendtile
