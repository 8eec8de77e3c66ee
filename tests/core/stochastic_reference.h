// A plain double-precision reference of the stochastic arrangement (docs/design.md §2.8), written
// from the definitions and sharing no code with core's: the triangle of a pixel found from the
// grid's vertex positions, the vertex hash from hash.h, ranks by sorting, Φ⁻¹ by bisection on
// std::erfc, the blend, and the inverse through a table of the same nodes computed here in double.
// The tests hold MapRows to it. Slow and obvious on purpose.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <span>
#include <vector>

#include "blendtile/hash.h"
#include "blendtile/plane.h"

namespace blendtile::test {

inline int64_t floor_div(int64_t a, int64_t b) {
  const int64_t q = a / b;
  return (a % b != 0 && (a < 0) != (b < 0)) ? q - 1 : q;
}

// The grid of side `patch`: vertex (c, r) at plane point (c·patch + r·patch/2, r·row_height),
// row_height the equilateral height rounded to whole pixels.
struct RefGrid {
  int64_t patch = 0;
  int64_t row_height = 0;
  explicit RefGrid(int p)
      : patch(p), row_height(std::max<int64_t>(1, std::llround(p * std::sqrt(3.0) / 2))) {}
};

// The triangle holding plane pixel (X, Y) and its barycentric weights. Writing the point in the
// grid's basis e₁ = (P, 0), e₂ = (P/2, Hr): (X, Y) = s·e₁ + t·e₂ gives t = Y / Hr and
// s = (2·Hr·X − P·Y) / (2·Hr·P), both exact fractions of integers. With c = ⌊s⌋, r = ⌊t⌋,
// u = s − c, v = t − r the pixel lies in the lower triangle (c, r), (c+1, r), (c, r+1) when
// u + v < 1, with weights (1 − u − v, u, v), else in the upper one (c+1, r+1), (c, r+1), (c+1, r)
// with weights (u + v − 1, 1 − u, 1 − v).
struct RefTriangle {
  bool upper = false;
  int64_t c[3] = {0, 0, 0};
  int64_t r[3] = {0, 0, 0};
  int64_t u_numerator = 0;  // u = u_numerator / (2·Hr·P)
  int64_t v_numerator = 0;  // v = v_numerator / Hr
  double w[3] = {0, 0, 0};
};

inline RefTriangle ref_triangle(const RefGrid& g, int64_t x, int64_t y) {
  const int64_t s_den = 2 * g.row_height * g.patch;
  const int64_t s_num = 2 * g.row_height * x - g.patch * y;
  const int64_t c = floor_div(s_num, s_den), r = floor_div(y, g.row_height);
  RefTriangle t;
  t.u_numerator = s_num - c * s_den;
  t.v_numerator = y - r * g.row_height;
  // u + v < 1, cross-multiplied: u_num·Hr + v_num·s_den < s_den·Hr.
  t.upper = t.u_numerator * g.row_height + t.v_numerator * s_den >= s_den * g.row_height;
  const double u = static_cast<double>(t.u_numerator) / s_den;
  const double v = static_cast<double>(t.v_numerator) / g.row_height;
  if (t.upper) {
    const int64_t cs[3] = {c + 1, c, c + 1}, rs[3] = {r + 1, r + 1, r};
    std::copy(cs, cs + 3, t.c), std::copy(rs, rs + 3, t.r);
    // 1 − u − v exactly, in integers, so it is never negative by rounding.
    t.w[0] = static_cast<double>(t.u_numerator * g.row_height + t.v_numerator * s_den -
                                 s_den * g.row_height) /
             (static_cast<double>(s_den) * g.row_height);
    t.w[1] = 1.0 - u, t.w[2] = 1.0 - v;
  } else {
    const int64_t cs[3] = {c, c + 1, c}, rs[3] = {r, r, r + 1};
    std::copy(cs, cs + 3, t.c), std::copy(rs, rs + 3, t.r);
    t.w[0] = static_cast<double>(s_den * g.row_height - t.u_numerator * g.row_height -
                                 t.v_numerator * s_den) /
             (static_cast<double>(s_den) * g.row_height);
    t.w[1] = u, t.w[2] = v;
  }
  return t;
}

// Vertex (c, r): h = hash("stoc", seed, c, r); offset ((h mod 2^32) mod W, (h >> 32) mod H) and,
// with K > 1 variants, variant mix64(h) mod K.
struct RefVertex {
  int variant = 0;
  int64_t offset_x = 0;
  int64_t offset_y = 0;
};

inline RefVertex ref_vertex(uint64_t seed, int64_t c, int64_t r, int w, int h, int k) {
  const uint64_t stoc = (uint64_t{'s'} << 24) | (uint64_t{'t'} << 16) | (uint64_t{'o'} << 8) | 'c';
  const uint64_t hv = hash_values({stoc, seed, static_cast<uint64_t>(c), static_cast<uint64_t>(r)});
  RefVertex v;
  v.offset_x = static_cast<int64_t>((hv % (uint64_t{1} << 32)) % static_cast<uint64_t>(w));
  v.offset_y = static_cast<int64_t>((hv >> 32) % static_cast<uint64_t>(h));
  v.variant = k > 1 ? static_cast<int>(mix64(hv) % static_cast<uint64_t>(k)) : 0;
  return v;
}

// Φ(g) and its inverse by bisection: Φ is increasing, so 200 halvings of [−40, 40] end on the
// double next to the root.
inline double ref_cdf(double g) { return 0.5 * std::erfc(-g / std::sqrt(2.0)); }

inline double ref_quantile(double p) {
  double lo = -40.0, hi = 40.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid == lo || mid == hi) break;
    (ref_cdf(mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Everything the reference needs of the variants: each Gaussianized (the sample of rank k of n,
// ties broken by position, becomes Φ⁻¹((k + ½)/n)), and the inverse table's nodes.
struct RefGaussian {
  int width = 0, height = 0;
  std::vector<std::vector<double>> gaussian;  // per variant, row-major
  std::vector<double> pooled;                 // all variants' samples, sorted
  std::vector<double> table;                  // Q(Φ(g_i)), g_i = −5 + 10·i/4095

  static constexpr int kNodes = 4096;
  static constexpr double kRange = 5.0;

  explicit RefGaussian(std::span<const Plane> variants)
      : width(variants[0].width()), height(variants[0].height()) {
    const size_t n = variants[0].size();
    for (const Plane& p : variants) {
      std::vector<size_t> order(n);
      std::iota(order.begin(), order.end(), size_t{0});
      std::stable_sort(order.begin(), order.end(),
                       [&](size_t i, size_t j) { return p.data()[i] < p.data()[j]; });
      std::vector<double> g(n);
      for (size_t k = 0; k < n; ++k) g[order[k]] = ref_quantile((k + 0.5) / n);
      gaussian.push_back(std::move(g));
      pooled.insert(pooled.end(), p.data(), p.data() + n);
    }
    std::sort(pooled.begin(), pooled.end());
    for (int i = 0; i < kNodes; ++i) {
      table.push_back(quantile(ref_cdf(-kRange + 2 * kRange * i / (kNodes - 1))));
    }
  }

  // The pooled quantile function: linear interpolation of the sorted samples at u·N − ½.
  double quantile(double u) const {
    const double n = static_cast<double>(pooled.size());
    const double pos = std::clamp(u * n - 0.5, 0.0, n - 1);
    const size_t i = static_cast<size_t>(std::floor(pos));
    if (i + 1 >= pooled.size()) return pooled.back();
    return pooled[i] + (pos - i) * (pooled[i + 1] - pooled[i]);
  }

  // Q(Φ(g)) through the table: linear between nodes, the end nodes' values outside [−5, 5].
  double to_tile(double g) const {
    const double t = std::clamp((g + kRange) * (kNodes - 1) / (2 * kRange), 0.0, kNodes - 1.0);
    const int i = static_cast<int>(std::floor(t));
    const int j = std::min(i + 1, kNodes - 1);
    return table[i] + (t - i) * (table[j] - table[i]);
  }

  double at(int variant, int64_t x, int64_t y) const {
    const int64_t tx = ((x % width) + width) % width, ty = ((y % height) + height) % height;
    return gaussian[variant][static_cast<size_t>(ty * width + tx)];
  }
};

// Plane pixel (X, Y) of the stochastic map: Σ wᵢGᵢ / √(Σ wᵢ²) of the three vertices' Gaussianized
// samples, weights raised to `sharpness`, mapped back through the table.
inline double ref_pixel(const RefGaussian& ref, const RefGrid& grid, uint64_t seed,
                        double sharpness, int64_t x, int64_t y) {
  const RefTriangle t = ref_triangle(grid, x, y);
  double sum = 0, squares = 0;
  for (int k = 0; k < 3; ++k) {
    const RefVertex v = ref_vertex(seed, t.c[k], t.r[k], ref.width, ref.height,
                                   static_cast<int>(ref.gaussian.size()));
    const double w = std::pow(t.w[k], sharpness);
    sum += w * ref.at(v.variant, x + v.offset_x, y + v.offset_y);
    squares += w * w;
  }
  return ref.to_tile(sum / std::sqrt(squares));
}

}  // namespace blendtile::test
