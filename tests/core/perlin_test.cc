#include "blendtile/perlin.h"

#include <gtest/gtest.h>

#include "blendtile/metrics.h"
#include "test_util.h"

namespace blendtile {
namespace {

// The fBm sum straight from the point definition: pixel centres, octave by octave.
Plane plain_fbm(const PerlinOptions& o, int w, int h) {
  Plane out(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      float acc = 0.0f;
      double amplitude = 1.0;
      for (int oct = 0; oct < o.octaves; ++oct, amplitude *= o.gain) {
        const int cx = perlin_cells_x(o, oct), cy = perlin_cells_y(o, oct, w, h);
        const double u = (x + 0.5) * cx / w, v = (y + 0.5) * cy / h;
        acc += static_cast<float>(amplitude) *
               perlin_noise(u, v, cx, cy, perlin_octave_seed(o.seed, oct));
      }
      out.at(x, y) = acc;
    }
  }
  return out;
}

TEST(Perlin, RowWisePathEqualsPointDefinition) {
  PerlinOptions o;
  o.seed = 42;
  for (auto [w, h] : {std::pair{128, 128}, {96, 40}, {64, 256}}) {
    Result<Plane> fast = perlin_fbm(o, w, h);
    ASSERT_TRUE(fast.ok());
    EXPECT_EQ(*fast, plain_fbm(o, w, h)) << w << "x" << h;
  }
}

TEST(Perlin, NoiseIsPeriodicInTheLattice) {
  const uint64_t s = perlin_octave_seed(7, 0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pos(0.0, 5.0);
  for (int i = 0; i < 1000; ++i) {
    const double u = pos(rng), v = pos(rng);
    const float base = perlin_noise(u, v, 5, 3, s);
    EXPECT_NEAR(perlin_noise(u + 5, v, 5, 3, s), base, 1e-5);
    EXPECT_NEAR(perlin_noise(u, v - 3, 5, 3, s), base, 1e-5);
    EXPECT_NEAR(perlin_noise(u - 10, v + 6, 5, 3, s), base, 1e-5);
  }
}

TEST(Perlin, NoiseIsZeroOnLatticePointsAndContinuous) {
  const uint64_t s = perlin_octave_seed(1, 0);
  EXPECT_NEAR(perlin_noise(2.0, 1.0, 4, 4, s), 0.0f, 1e-6);
  EXPECT_NEAR(perlin_noise(1.0 - 1e-7, 0.5, 4, 4, s), perlin_noise(1.0 + 1e-7, 0.5, 4, 4, s), 1e-5);
}

TEST(Perlin, EveryOctaveTilesSeamlessly) {
  PerlinOptions o;
  o.octaves = 1;
  for (int octave = 0; octave < 6; ++octave) {
    o.frequency = 4 << octave;  // octave o of the default recipe
    Result<Plane> p = perlin_fbm(o, 256, 256);
    ASSERT_TRUE(p.ok());
    const double score = seam_score(*p);
    EXPECT_LT(score, 1.3) << "octave " << octave;
    EXPECT_GT(score, 0.7) << "octave " << octave;
  }
  o = PerlinOptions();
  EXPECT_LT(seam_score(*perlin_fbm(o, 256, 128)), 1.3);
}

TEST(Perlin, SeedsChangeTheNoiseAndRepeat) {
  PerlinOptions a, b;
  b.seed = 1;
  EXPECT_NE(*perlin_fbm(a, 64, 64), *perlin_fbm(b, 64, 64));
  EXPECT_EQ(*perlin_fbm(a, 64, 64), *perlin_fbm(a, 64, 64));
}

TEST(Perlin, CellsStaySquareWhereTheAspectAllows) {
  PerlinOptions o;
  EXPECT_EQ(perlin_cells_x(o, 2), 16);
  EXPECT_EQ(perlin_cells_y(o, 2, 256, 128), 8);
  EXPECT_EQ(perlin_cells_y(o, 0, 256, 16), 1);
}

TEST(Perlin, RejectsOutOfRangeOptions) {
  auto field_of = [](PerlinOptions o) { return validate(o).field(); };
  PerlinOptions o;
  EXPECT_TRUE(validate(o).ok());
  o.frequency = 0;
  EXPECT_EQ(field_of(o), "frequency");
  o = {};
  o.octaves = 17;
  EXPECT_EQ(field_of(o), "octaves");
  o = {};
  o.lacunarity = 1;
  EXPECT_EQ(field_of(o), "lacunarity");
  o = {};
  o.gain = 0;
  EXPECT_EQ(field_of(o), "gain");
  o = {};
  o.frequency = 4096;
  o.octaves = 16;
  EXPECT_EQ(field_of(o), "octaves");
  EXPECT_FALSE(perlin_fbm(PerlinOptions(), 1, 64).ok());
}

}  // namespace
}  // namespace blendtile
