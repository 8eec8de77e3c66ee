// Gaussianized tiles (docs/design.md §2.8): every sample of each variant replaced by the standard
// normal quantile of its rank, and a table that maps a standard normal value back through the
// quantiles of all variants' samples together. Blending Gaussian values with a variance-preserving
// operator and mapping back keeps the tile's histogram (Heitz & Neyret, HPG 2018).
// Rules: variants share one size and hold finite samples (decoders and sources give nothing else);
// ties in value are broken by position, so the ranks, and every output, are the same on every run.
// Immutable once made; share between threads freely.
#pragma once

#include <span>
#include <vector>

#include "blendtile/plane.h"

namespace blendtile {

// Φ⁻¹(p), the standard normal quantile, for 0 < p < 1, to double precision.
double normal_quantile(double p);

// Φ(g), the standard normal distribution function.
double normal_cdf(double g);

class GaussianTiles {
 public:
  // The inverse table's nodes: kTableSize values of g, evenly spaced over [−kTableRange,
  // kTableRange]; outside, the table's end values (the smallest and largest samples) hold.
  static constexpr int kTableSize = 4096;
  static constexpr double kTableRange = 5.0;

  explicit GaussianTiles(std::span<const Plane> variants);

  int width() const { return gaussian_[0].width(); }
  int height() const { return gaussian_[0].height(); }
  int count() const { return static_cast<int>(gaussian_.size()); }
  // Variant v's samples as standard normal values: the sample of rank k (of n) becomes
  // Φ⁻¹((k + ½) / n).
  const Plane& gaussian(int v) const { return gaussian_[v]; }

  // The tile value of standard normal value g: the pooled quantile function Q(Φ(g)), through the
  // table with linear interpolation between its nodes.
  float to_tile(float g) const {
    float t = (g + static_cast<float>(kTableRange)) * kNodesPerUnit;
    t = t < 0.0f ? 0.0f : (t > kTableSize - 1.0f ? kTableSize - 1.0f : t);
    const int i = static_cast<int>(t);
    const int j = i + 1 < kTableSize ? i + 1 : i;
    return table_[i] + (t - static_cast<float>(i)) * (table_[j] - table_[i]);
  }
  const std::vector<float>& table() const { return table_; }

 private:
  static constexpr float kNodesPerUnit = static_cast<float>((kTableSize - 1) / (2.0 * kTableRange));
  std::vector<Plane> gaussian_;
  std::vector<float> table_;
};

// Q(u) of the pooled, sorted samples: linear interpolation at position u·n − ½, clamped to the
// ends. Exposed for the table and its tests.
double pooled_quantile(std::span<const float> sorted, double u);

}  // namespace blendtile
