#include "blendtile/gaussian.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>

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
  // The standard normal value of each rank, shared by every variant (they have n samples each).
  std::vector<float> of_rank(n);
  for (size_t k = 0; k < n; ++k) {
    of_rank[k] = static_cast<float>(normal_quantile((static_cast<double>(k) + 0.5) / n));
  }
  gaussian_.resize(variants.size());
  parallel_for(static_cast<int>(variants.size()), 1, [&](int begin, int end) {
    std::vector<uint32_t> order(n);
    for (int v = begin; v < end; ++v) {
      const float* s = variants[v].data();
      std::iota(order.begin(), order.end(), 0u);
      std::sort(order.begin(), order.end(),
                [s](uint32_t i, uint32_t j) { return s[i] < s[j] || (s[i] == s[j] && i < j); });
      Plane g(variants[v].width(), variants[v].height());
      for (size_t k = 0; k < n; ++k) g.data()[order[k]] = of_rank[k];
      gaussian_[v] = std::move(g);
    }
  });
  std::vector<float> pooled;
  pooled.reserve(n * variants.size());
  for (const Plane& v : variants)
    pooled.insert(pooled.end(), v.samples().begin(), v.samples().end());
  std::sort(pooled.begin(), pooled.end());
  table_.resize(kTableSize);
  for (int i = 0; i < kTableSize; ++i) {
    const double g = -kTableRange + i * (2.0 * kTableRange / (kTableSize - 1));
    table_[i] = static_cast<float>(pooled_quantile(pooled, normal_cdf(g)));
  }
}

}  // namespace blendtile
