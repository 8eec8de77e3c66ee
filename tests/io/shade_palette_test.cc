// The indexed shade's palette against the colours it stands for, each step's 8-bit colour
// computed here from ShadeColours: exact where 256 entries hold every colour, else within one
// level; none where 256 entries within one level do not reach.
#include "shade_palette.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "png_codec.h"

namespace blendtile {
namespace {

ShadeOptions with(ShadeFunction f, const char* stops = nullptr) {
  ShadeOptions o;
  o.function = f;
  if (stops != nullptr) o.stops = *parse_stops(stops);
  return o;
}

// The largest difference, over every step and channel, of the step's entry from its colour.
int worst_level(const ShadePalette& palette, const ShadeColours& colours) {
  int worst = 0;
  for (int g = 0; g <= ShadePalette::kSteps; ++g) {
    const std::array<float, 3> c = colours.of(static_cast<float>(g) / ShadePalette::kSteps);
    const int entry = palette.index(g);
    EXPECT_LT(size_t(3 * entry + 2), palette.rgb().size()) << g;
    for (int k = 0; k < 3; ++k) {
      worst = std::max(worst, std::abs(int{palette.rgb()[3 * entry + k]} - quantize_u8(c[k])));
    }
  }
  return worst;
}

TEST(ShadePalette, GreyRampIsExact) {
  const ShadeColours colours(with(ShadeFunction::kRamp));
  const ShadePalette palette(colours);
  ASSERT_TRUE(palette.fits());
  EXPECT_EQ(palette.rgb().size(), 3u * 256);
  EXPECT_EQ(worst_level(palette, colours), 0);
}

TEST(ShadePalette, DefaultsFitWithinOneLevel) {
  for (ShadeFunction f : {ShadeFunction::kMarble, ShadeFunction::kWood, ShadeFunction::kClouds}) {
    const ShadeColours colours(with(f));
    const ShadePalette palette(colours);
    ASSERT_TRUE(palette.fits()) << shade_function_name(f);
    EXPECT_LE(worst_level(palette, colours), 1) << shade_function_name(f);
  }
}

TEST(ShadePalette, RampsBeyondIt) {
  // Black to white and back, 16 times (32 stops, the most): 256 greys, exact.
  std::string greys;
  for (int i = 0; i < kMaxColorStops; ++i) {
    greys += (i ? "," : "") + std::to_string(i / (kMaxColorStops - 1.0)) +
             (i % 2 ? ":ffffff" : ":000000");
  }
  const ShadeColours back_and_forth(with(ShadeFunction::kRamp, greys.c_str()));
  const ShadePalette exact(back_and_forth);
  ASSERT_TRUE(exact.fits());
  EXPECT_EQ(worst_level(exact, back_and_forth), 0);
  // Red, green, blue and back: over 256 colours, 128 + 128 + 128 within one level.
  const ShadeColours rgb(with(ShadeFunction::kRamp, "0:ff0000,0.33:00ff00,0.66:0000ff,1:ff0000"));
  EXPECT_FALSE(ShadePalette(rgb).fits());
  // Two colours apart by 255 in every channel: about 128 entries.
  const ShadeColours two(with(ShadeFunction::kRamp, "0:00ff00,1:ff00ff"));
  const ShadePalette near(two);
  ASSERT_TRUE(near.fits());
  EXPECT_EQ(worst_level(near, two), 1);
  EXPECT_LE(near.rgb().size(), 3u * 130);
}

TEST(ShadePalette, StoreRoundsEachValueToItsStep) {
  const ShadePalette palette(ShadeColours(with(ShadeFunction::kMarble)));
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> any(-0.1f, 1.1f);
  std::vector<float> u(10003);  // four at a time, and three more
  for (float& x : u) x = any(rng);
  u[0] = 0.0f, u[1] = 1.0f, u[2] = std::nextafter(1.0f, 0.0f);
  const float inf = std::numeric_limits<float>::infinity();
  u[5] = -0.0f, u[6] = inf, u[7] = -inf, u[8] = std::numeric_limits<float>::quiet_NaN();
  u[10001] = std::numeric_limits<float>::quiet_NaN(), u[10002] = inf;
  std::vector<uint8_t> stored(u.size());
  palette.store(u.data(), u.size(), stored.data());
  for (size_t i = 0; i < u.size(); ++i) {
    const double clamped = std::isnan(u[i]) ? 0.0 : std::clamp(double{u[i]}, 0.0, 1.0);
    const int step = static_cast<int>(std::floor(clamped * ShadePalette::kSteps + 0.5));
    ASSERT_EQ(stored[i], palette.index(step)) << u[i];
  }
}

}  // namespace
}  // namespace blendtile
