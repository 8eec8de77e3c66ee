#include "blendtile/gaussian.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "blendtile/parallel.h"

namespace blendtile {

namespace {

// Acklam's rational approximation (relative error 1.15e-9), then one Halley step on Φ, which
// brings it to double precision.
double acklam_quantile(double p) {
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                                 -2.759285104469687e+02, 1.383577518672690e+02,
                                 -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                                 -1.556989798598866e+02, 6.680131188771972e+01,
                                 -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                                 -2.400758277161838e+00, -2.549732539343734e+00,
                                 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
                                 2.445134137142996e+00, 3.754408661907416e+00};
  constexpr double kLow = 0.02425;
  if (p < kLow || p > 1.0 - kLow) {
    const double q = std::sqrt(-2.0 * std::log(p < kLow ? p : 1.0 - p));
    const double x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
                     ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
    return p < kLow ? x : -x;
  }
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
}

}  // namespace

double normal_cdf(double g) { return 0.5 * std::erfc(-g / std::sqrt(2.0)); }

double normal_quantile(double p) {
  const double x = acklam_quantile(p);
  const double e = normal_cdf(x) - p;
  const double u = e * std::sqrt(2.0 * M_PI) * std::exp(0.5 * x * x);
  return x - u / (1.0 + 0.5 * x * u);
}

double pooled_quantile(std::span<const float> sorted, double u) {
  const double n = static_cast<double>(sorted.size());
  const double pos = std::clamp(u * n - 0.5, 0.0, n - 1.0);
  const size_t i = static_cast<size_t>(pos);
  if (i + 1 >= sorted.size()) return sorted.back();
  const double f = pos - static_cast<double>(i);
  return sorted[i] + f * (static_cast<double>(sorted[i + 1]) - sorted[i]);
}

GaussianTiles::GaussianTiles(std::span<const Plane> variants) {
  const size_t n = variants[0].size();
  const int count = static_cast<int>(variants.size());
  // The standard normal value of each rank, shared by every variant (they have n samples each);
  // Φ⁻¹ is odd, so the upper half mirrors the lower.
  std::vector<float> of_rank(n);
  parallel_for(static_cast<int>((n + 1) / 2), 4096, [&](int begin, int end) {
    for (int k = begin; k < end; ++k) {
      const float g = static_cast<float>(normal_quantile((k + 0.5) / static_cast<double>(n)));
      of_rank[k] = g;
      of_rank[n - 1 - k] = -g;
    }
  });
  // Each variant's samples sorted, by value then position: one 64-bit key per sample, the float's
  // bits made to order as unsigned integers above, the position below.
  std::vector<float> pooled(n * count);
  gaussian_.resize(count);
  parallel_for(count, 1, [&](int begin, int end) {
    std::vector<uint64_t> keys(n);
    for (int v = begin; v < end; ++v) {
      const float* s = variants[v].data();
      for (size_t i = 0; i < n; ++i) {
        // + 0.0f makes −0 into +0: equal values, so ranked by position like any other tie.
        const uint32_t bits = std::bit_cast<uint32_t>(s[i] + 0.0f);
        const uint32_t ordered = (bits & 0x80000000u) ? ~bits : bits | 0x80000000u;
        keys[i] = (uint64_t{ordered} << 32) | i;
      }
      std::sort(keys.begin(), keys.end());
      Plane g(variants[v].width(), variants[v].height());
      float* sorted = pooled.data() + n * v;
      for (size_t k = 0; k < n; ++k) {
        const uint32_t i = static_cast<uint32_t>(keys[k]);
        g.data()[i] = of_rank[k];
        sorted[k] = s[i];
      }
      gaussian_[v] = std::move(g);
    }
  });
  // All variants' values in one order: merge the sorted runs pairwise.
  for (size_t run = n; run < pooled.size(); run *= 2) {
    for (size_t begin = 0; begin + run < pooled.size(); begin += 2 * run) {
      std::inplace_merge(pooled.begin() + begin, pooled.begin() + begin + run,
                         pooled.begin() + std::min(begin + 2 * run, pooled.size()));
    }
  }
  table_.resize(kTableSize);
  for (int i = 0; i < kTableSize; ++i) {
    const double g = -kTableRange + i * (2.0 * kTableRange / (kTableSize - 1));
    table_[i] = static_cast<float>(pooled_quantile(pooled, normal_cdf(g)));
  }
}

}  // namespace blendtile
