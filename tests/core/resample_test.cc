#include "blendtile/resample.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "blendtile/parallel.h"
#include "blendtile/texture.h"
#include "test_util.h"

namespace blendtile {
namespace {

// Catmull-Rom as Mitchell & Netravali write the cubic family, with B = 0 and C = 1/2.
double reference_kernel(double x) {
  const double B = 0.0, C = 0.5;
  x = std::fabs(x);
  if (x < 1) {
    return ((12 - 9 * B - 6 * C) * x * x * x + (-18 + 12 * B + 6 * C) * x * x + (6 - 2 * B)) / 6;
  }
  if (x < 2) {
    return ((-B - 6 * C) * x * x * x + (6 * B + 30 * C) * x * x + (-12 * B - 48 * C) * x +
            (8 * B + 24 * C)) /
           6;
  }
  return 0;
}

// The resampled sample at (ox, oy), straight from resample.h's definition: a double sum over every
// input pixel in both axes' supports, divided by the sum of the weights used.
double reference_sample(const Plane& in, int out_w, int out_h, int ox, int oy) {
  auto weight = [](int i, int o, int n_in, int n_out) {
    const double scale = double(n_in) / n_out;
    const double stretch = scale > 1 ? scale : 1;
    const double d = (i + 0.5 - (o + 0.5) * scale) / stretch;
    return std::fabs(d) < 2 ? reference_kernel(d) : 0.0;
  };
  double sum = 0, weights = 0;
  for (int y = 0; y < in.height(); ++y) {
    const double wy = weight(y, oy, in.height(), out_h);
    if (wy == 0) continue;
    for (int x = 0; x < in.width(); ++x) {
      const double w = wy * weight(x, ox, in.width(), out_w);
      sum += w * in.at(x, y);
      weights += w;
    }
  }
  return sum / weights;
}

TEST(Resample, KernelIsCatmullRom) {
  for (double x = -2.5; x <= 2.5; x += 0.0625) {
    EXPECT_NEAR(catmull_rom(x), reference_kernel(x), 1e-12) << x;
  }
  EXPECT_EQ(catmull_rom(0), 1.0);
  EXPECT_EQ(catmull_rom(1), 0.0);
  EXPECT_EQ(catmull_rom(2), 0.0);
}

// Down, up, and one axis each way, against the double-precision definition.
TEST(Resample, MatchesThePlainDefinition) {
  const Plane in = test::random_plane(37, 23, 7);
  for (const auto [w, h] : {std::pair{12, 9}, std::pair{80, 51}, std::pair{50, 10},
                            std::pair{5, 40}, std::pair{1, 1}, std::pair{36, 24}}) {
    const Plane out = resample(in, w, h);
    ASSERT_EQ(out.width(), w);
    ASSERT_EQ(out.height(), h);
    double worst = 0;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        worst = std::max(worst, std::fabs(out.at(x, y) - reference_sample(in, w, h, x, y)));
      }
    }
    EXPECT_LT(worst, 2e-6) << w << "x" << h;
  }
}

TEST(Resample, SameSizeIsTheIdentityAndConstantsStayConstant) {
  const Plane in = test::random_plane(19, 11, 3);
  EXPECT_EQ(resample(in, 19, 11).samples(), in.samples());
  const Plane flat(30, 20, 0.375f);
  const Plane stretched = resample(flat, 7, 45);
  for (const float v : stretched.samples()) EXPECT_NEAR(v, 0.375f, 1e-6f);
}

TEST(Resample, SameSamplesForAnyThreadCount) {
  const Plane in = test::random_plane(300, 170, 5);
  set_thread_count(1);
  const Plane one = resample(in, 123, 256);
  set_thread_count(4);
  const Plane four = resample(in, 123, 256);
  set_thread_count(0);
  EXPECT_EQ(one.samples(), four.samples());
}

TEST(Resample, FitResizeResamples) {
  const Plane in = test::random_plane(64, 48, 9);
  Result<Plane> fitted = fit_to_size(in, 32, 32, Fit::kResize);
  ASSERT_TRUE(fitted.ok());
  EXPECT_EQ(fitted->samples(), resample(in, 32, 32).samples());
}

}  // namespace
}  // namespace blendtile
