#include "blendtile/periodic_component.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "blendtile/metrics.h"
#include "fft.h"
#include "test_util.h"

namespace blendtile {
namespace {

using test::max_abs_diff;
using test::random_plane;

// The discrete periodic Laplacian, written out.
Plane periodic_laplacian(const Plane& s) {
  Plane out(s.width(), s.height());
  for (int y = 0; y < s.height(); ++y) {
    for (int x = 0; x < s.width(); ++x) {
      out.at(x, y) = s.at_periodic(x + 1, y) + s.at_periodic(x - 1, y) + s.at_periodic(x, y + 1) +
                     s.at_periodic(x, y - 1) - 4 * s.at(x, y);
    }
  }
  return out;
}

Plane ramp(int w, int h) {
  Plane p(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) p.at(x, y) = 0.7f * x / w + 0.3f * y / h;
  }
  return p;
}

TEST(PeriodicComponent, BoundaryImageIsTheEdgeMismatch) {
  const Plane r = random_plane(6, 4, 1);
  const Plane v = boundary_image(r);
  EXPECT_FLOAT_EQ(v.at(0, 1), r.at(5, 1) - r.at(0, 1));
  EXPECT_FLOAT_EQ(v.at(5, 1), r.at(0, 1) - r.at(5, 1));
  EXPECT_FLOAT_EQ(v.at(2, 0), r.at(2, 3) - r.at(2, 0));
  EXPECT_FLOAT_EQ(v.at(2, 3), r.at(2, 0) - r.at(2, 3));
  EXPECT_FLOAT_EQ(v.at(0, 0), (r.at(5, 0) - r.at(0, 0)) + (r.at(0, 3) - r.at(0, 0)));
  EXPECT_EQ(v.at(2, 1), 0.0f);
}

// The smooth component as the formula reads: the 2-D DFT of the boundary image, divided, inverted.
Plane plain_smooth_component(const Plane& r) {
  internal::Spectrum s = internal::forward_dft(boundary_image(r));
  for (int k = 0; k < r.height(); ++k) {
    for (int q = 0; q < r.width(); ++q) {
      const double den = 2.0 * std::cos(2.0 * std::numbers::pi * q / r.width()) +
                         2.0 * std::cos(2.0 * std::numbers::pi * k / r.height()) - 4.0;
      s.at(q, k) = q == 0 && k == 0 ? 0.0 : s.at(q, k) / den;
    }
  }
  return internal::inverse_dft_real(std::move(s));
}

TEST(PeriodicComponent, FastSmoothPartMatchesTheFormula) {
  // Even and odd sizes: the fast path's column mirroring and row pairing differ for each. 31x50
  // takes kissfft's generic butterfly on several threads (a shared kissfft raced there).
  // 1024x768: single-precision transforms of a large tile still match the double formula.
  for (auto [w, h] :
       {std::pair{64, 48}, {31, 50}, {30, 17}, {2, 8}, {1, 5}, {7, 1}, {256, 256}, {1024, 768}}) {
    const Plane r = random_plane(w, h, w * 31 + h);
    EXPECT_LT(max_abs_diff(smooth_component(r), plain_smooth_component(r)), 1e-4) << w << "x" << h;
  }
}

TEST(PeriodicComponent, SmoothPartSolvesThePoissonEquation) {
  // Δs = v is what ŝ = v̂ / (2cos + 2cos − 4) means in the signal domain.
  for (auto [w, h] : {std::pair{64, 48}, {30, 50}, {2, 8}}) {
    const Plane r = random_plane(w, h, w * h);
    EXPECT_LT(max_abs_diff(periodic_laplacian(smooth_component(r)), boundary_image(r)), 1e-4)
        << w << "x" << h;
  }
}

TEST(PeriodicComponent, PartsAddUpAndKeepTheMean) {
  const Plane r = random_plane(40, 24, 2);
  const Plane p = periodic_component(r);
  const Plane s = smooth_component(r);
  Plane sum = p;
  double mean_s = 0;
  for (size_t i = 0; i < sum.size(); ++i) {
    sum.data()[i] += s.data()[i];
    mean_s += s.data()[i];
  }
  EXPECT_LT(max_abs_diff(sum, r), 1e-6);
  EXPECT_NEAR(mean_s / s.size(), 0.0, 1e-6);
}

TEST(PeriodicComponent, RemovesEdgeMismatch) {
  // Fine texture on a strong gradient: the gradient is all the edge mismatch.
  Plane r = random_plane(64, 64, 5, 0.0f, 0.05f);
  const Plane g = ramp(64, 64);
  for (size_t i = 0; i < r.size(); ++i) r.data()[i] += g.data()[i];
  EXPECT_GT(seam_score(r), 5.0);
  EXPECT_LT(seam_score(periodic_component(r)), 1.3);
}

TEST(PeriodicComponent, KeepsSmoothPeriodicImages) {
  Plane c(128, 96);
  for (int y = 0; y < 96; ++y) {
    for (int x = 0; x < 128; ++x) c.at(x, y) = std::sin(2 * M_PI * (1.0 * x / 128 + 1.0 * y / 96));
  }
  // Its wrap-around steps are like any other step, so only a faint smooth part goes.
  EXPECT_GT(pearson_correlation(periodic_component(c), c), 0.999);
  EXPECT_LT(seam_score(periodic_component(c)), 1.3);
}

}  // namespace
}  // namespace blendtile
