#include "blendtile/metrics.h"

#include <gtest/gtest.h>

#include "test_util.h"

namespace blendtile {
namespace {

TEST(Metrics, SeamScoreOfAKnownTile) {
  // Rows 0 1 2 3: interior steps of 1, the wrap a step of 3; columns constant.
  Plane t(4, 2);
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 4; ++x) t.at(x, y) = static_cast<float>(x);
  }
  // (3 + 0) / (1 + 0)
  EXPECT_DOUBLE_EQ(seam_score(t), 3.0);
  EXPECT_DOUBLE_EQ(seam_score(Plane(4, 4, 0.3f)), 0.0);
}

TEST(Metrics, RandomNoiseScoresAboutOne) {
  EXPECT_NEAR(seam_score(test::random_plane(256, 256, 3)), 1.0, 0.1);
}

TEST(Metrics, CellSeamScoreLooksAtCellBoundariesOnly) {
  // A 2x2 tiling of a ramp tile: steps of 1 inside cells, −3 across cell boundaries.
  Plane map(8, 4);
  for (int y = 0; y < 4; ++y) {
    for (int x = 0; x < 8; ++x) map.at(x, y) = static_cast<float>(x % 4);
  }
  EXPECT_DOUBLE_EQ(cell_seam_score(map, 4, 2), 3.0);
}

TEST(Metrics, PeriodCorrelation) {
  Plane map(8, 3);
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 8; ++x) map.at(x, y) = static_cast<float>((x % 4) * (y + 1));
  }
  EXPECT_NEAR(period_correlation(map, 4), 1.0, 1e-12);
  EXPECT_LT(std::fabs(period_correlation(test::random_plane(512, 64, 2), 100)), 0.05);
}

TEST(Metrics, PearsonCorrelation) {
  const Plane a = test::random_plane(32, 32, 1);
  Plane b = a;
  for (float& v : b.samples()) v = 2 - 3 * v;
  EXPECT_NEAR(pearson_correlation(a, b), -1.0, 1e-9);
  EXPECT_NEAR(pearson_correlation(a, a), 1.0, 1e-9);
  EXPECT_EQ(pearson_correlation(a, Plane(32, 32, 1.0f)), 0.0);
}

}  // namespace
}  // namespace blendtile
