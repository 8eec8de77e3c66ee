#include "blendtile/filters.h"

#include <gtest/gtest.h>

#include <span>

#include "blendtile/variants.h"
#include "reference.h"
#include "test_util.h"

namespace blendtile {
namespace {

using test::max_abs_diff;
using test::random_plane;

using test::wrap;

// The definitions of docs/design.md §2.1, written as plainly as possible.
std::vector<float> plain_down(std::span<const float> x) {
  const int n = static_cast<int>(x.size());
  std::vector<float> d(n / 2, 0.0f);
  for (int i = 0; i < n / 2; ++i) {
    for (int m = -16; m <= 15; ++m) d[i] += kAnalysisTaps[m + 16] * x[wrap(2 * i + m, n)];
  }
  return d;
}

std::vector<float> plain_up(std::span<const float> d) {
  const int h = static_cast<int>(d.size());
  std::vector<float> u(2 * h, 0.0f);
  for (int i = 0; i < 2 * h; ++i) {
    for (int k = i / 2; k <= i / 2 + 1; ++k) u[i] += kRefinementTaps[i - 2 * k + 2] * d[wrap(k, h)];
  }
  return u;
}

TEST(Filters, TapsAreTheDesignsThirtyTwoInOrder) {
  ASSERT_EQ(kAnalysisTaps.size(), 32u);
  EXPECT_FLOAT_EQ(kAnalysisTaps[0], 0.000334f);   // a[-16]
  EXPECT_FLOAT_EQ(kAnalysisTaps[15], 0.655340f);  // a[-1]
  EXPECT_FLOAT_EQ(kAnalysisTaps[16], 0.655340f);  // a[0]
  EXPECT_FLOAT_EQ(kAnalysisTaps[31], 0.000334f);  // a[15]
  double sum = 0;
  for (float a : kAnalysisTaps) sum += a;
  EXPECT_NEAR(sum, 1.0, 1e-5);  // a low-pass keeps the mean
  EXPECT_EQ(kRefinementTaps, (std::array<float, 4>{0.25f, 0.75f, 0.75f, 0.25f}));
}

class LineLength : public ::testing::TestWithParam<int> {};

TEST_P(LineLength, DownPassMatchesPlainLoop) {
  const int n = GetParam();
  const Plane line = random_plane(n, 1, 7 + n, -1, 1);
  std::vector<float> fast(n / 2);
  down_pass(line.data(), n, 1, 1, fast.data());
  EXPECT_EQ(fast, plain_down(line.samples()));
}

TEST_P(LineLength, DownRowIsTheDownPassBitForBit) {
  const int n = GetParam();
  const Plane line = random_plane(n, 1, 5 + n, -1, 1);
  std::vector<float> pass(n / 2), row(n / 2, -7.0f), scratch(3, 9.0f);  // scratch of any state
  down_pass(line.data(), n, 1, 1, pass.data());
  down_row(line.data(), n, row.data(), scratch);
  EXPECT_EQ(row, pass);
}

TEST_P(LineLength, UpPassMatchesPlainLoop) {
  const int n = GetParam();
  const Plane line = random_plane(n, 1, 11 + n, -1, 1);
  std::vector<float> fast(2 * n);
  up_pass(line.data(), n, 1, 1, fast.data());
  EXPECT_EQ(fast, plain_up(line.samples()));
}

// Short lines wrap many times around the 32 taps; long ones use the unwrapped fast path.
INSTANTIATE_TEST_SUITE_P(Lengths, LineLength,
                         ::testing::Values(2, 4, 6, 30, 32, 34, 64, 130, 258, 4096));

TEST(Filters, DownsampleMatchesNonSeparableDefinition) {
  const Plane x = random_plane(40, 36, 3);
  const Plane d = downsample(x);
  ASSERT_EQ(d.width(), 20);
  ASSERT_EQ(d.height(), 18);
  EXPECT_LT(max_abs_diff(d, test::reference_downsample(x)), 1e-5);
}

TEST(Filters, UpsampleMatchesNonSeparableDefinition) {
  const Plane d = random_plane(10, 6, 5);
  const Plane u = upsample(d);
  ASSERT_EQ(u.width(), 20);
  ASSERT_EQ(u.height(), 12);
  EXPECT_LT(max_abs_diff(u, test::reference_upsample(d)), 1e-6);
}

TEST(Filters, DownOfUpIsNearlyIdentity) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    const Plane d = random_plane(64, 48, seed);
    EXPECT_LT(max_abs_diff(downsample(upsample(d)), d), 2e-3) << "seed " << seed;
  }
}

// The low-pass passes its planes' buffers on from the way down to the way up: the same floats as
// the passes one after another, each with planes of its own, at every depth.
TEST(Filters, LowpassIsItsPassesOneAfterAnother) {
  for (int levels : {1, 2, 3, 4}) {
    const Plane p = random_plane(96, 80, static_cast<uint32_t>(levels));
    Plane plain = p;
    for (int l = 0; l < levels; ++l) plain = downsample(plain);
    for (int l = 0; l < levels; ++l) plain = upsample(plain);
    EXPECT_EQ(*lowpass(p, Basis::kBSpline2, levels), plain) << levels << " levels";
  }
}

TEST(Filters, DownsampleIsShiftEquivariant) {
  const Plane x = random_plane(64, 32, 9);
  // Shifting the input by two samples shifts the output by one.
  const Plane a = downsample(circular_shift(x, 6, -4));
  const Plane b = circular_shift(downsample(x), 3, -2);
  EXPECT_LT(max_abs_diff(a, b), 1e-6);
}

TEST(Filters, UpsampleIsShiftEquivariant) {
  const Plane d = random_plane(16, 12, 13);
  const Plane a = upsample(circular_shift(d, 5, 3));
  const Plane b = circular_shift(upsample(d), 10, 6);
  EXPECT_LT(max_abs_diff(a, b), 1e-6);
}

TEST(Filters, LowpassKeepsConstants) {
  for (Basis basis : {Basis::kBSpline2, Basis::kSinc}) {
    Result<Plane> p = lowpass(Plane(32, 32, 0.25f), basis, 2);
    ASSERT_TRUE(p.ok());
    EXPECT_LT(max_abs_diff(*p, Plane(32, 32, 0.25f)), 1e-5);
  }
}

TEST(Filters, LevelsZeroIsIdentity) {
  const Plane x = random_plane(30, 10, 4);
  EXPECT_EQ(*lowpass(x, Basis::kBSpline2, 0), x);
  EXPECT_EQ(*lowpass(x, Basis::kSinc, 0), x);
}

Plane cosine(int w, int h, int q, int r) {
  Plane p(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x)
      p.at(x, y) = std::cos(2 * M_PI * (double(q) * x / w + double(r) * y / h));
  }
  return p;
}

TEST(Filters, SincKeepsFrequenciesBelowCutoffAndRemovesTheRest) {
  // 64 samples, 1 level: frequencies with |q| < 64 / 4 = 16 stay, the others go.
  const Plane below = cosine(64, 64, 15, 3);
  EXPECT_LT(max_abs_diff(*lowpass(below, Basis::kSinc, 1), below), 1e-5);
  const Plane at = cosine(64, 64, 16, 0);
  EXPECT_LT(max_abs_diff(*lowpass(at, Basis::kSinc, 1), Plane(64, 64)), 1e-5);
  const Plane vertical = cosine(64, 32, 1, 8);  // 8 ≥ 32/4 on the short axis
  EXPECT_LT(max_abs_diff(*lowpass(vertical, Basis::kSinc, 1), Plane(64, 32)), 1e-5);
}

TEST(Filters, LowpassRejectsSizesItCannotHalve) {
  Result<Plane> r = lowpass(Plane(12, 8), Basis::kBSpline2, 3);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(r.status().field(), "levels");
  EXPECT_FALSE(lowpass(Plane(8, 8), Basis::kBSpline2, 13).ok());
  EXPECT_FALSE(lowpass(Plane(8, 8), Basis::kBSpline2, -1).ok());
}

}  // namespace
}  // namespace blendtile
