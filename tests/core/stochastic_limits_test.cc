// The stochastic arrangement's edges: the tile-set size it takes, and signed zeros among the
// samples, which are equal values and so ranked by position like any other tie.
#include <gtest/gtest.h>

#include <cmath>

#include "blendtile/gaussian.h"
#include "blendtile/map.h"

namespace blendtile {
namespace {

TEST(StochasticLimits, TileSetsUpTo2To24SamplesAreTaken) {
  EXPECT_TRUE(check_stochastic_tiles(4096, 4096, 1).ok());
  EXPECT_TRUE(check_stochastic_tiles(2048, 2048, 4).ok());
  const Status over = check_stochastic_tiles(2048, 2048, 5);
  EXPECT_EQ(over.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(over.field(), "arrangement");
  EXPECT_NE(over.message().find("20971520"), std::string::npos) << over.message();
}

TEST(StochasticLimits, SignedZerosAreOneValueRankedByPosition) {
  // Positions 0-3 hold −0, +0, −0, +0; by position they take ranks 0-3 in that order, whatever
  // their sign bits.
  Plane p(3, 2);
  const float values[] = {-0.0f, 0.0f, -0.0f, 0.0f, 1.0f, 2.0f};
  for (int i = 0; i < 6; ++i) p.data()[i] = values[i];
  const GaussianTiles g(std::span<const Plane>(&p, 1));
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(g.gaussian(0).data()[i], g.gaussian(0).data()[i + 1]) << "position " << i;
  }
  EXPECT_FLOAT_EQ(g.gaussian(0).data()[0], static_cast<float>(normal_quantile(0.5 / 6)));
}

}  // namespace
}  // namespace blendtile
