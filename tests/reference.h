// The filters of docs/design.md §2.1 written as plainly as possible, for tests to hold the
// optimized code against: 2-D sums over both axes at once (not separable passes), in double,
// periodic indices.
#pragma once

#include "blendtile/filters.h"
#include "blendtile/plane.h"

namespace blendtile::test {

inline int wrap(int i, int n) { return ((i % n) + n) % n; }

// d[i][j] = Σ_n Σ_m a[m] a[n] x[(2i+m) mod W][(2j+n) mod H]
inline Plane reference_downsample(const Plane& x) {
  const int w = x.width(), h = x.height();
  Plane d(w / 2, h / 2);
  for (int j = 0; j < h / 2; ++j) {
    for (int i = 0; i < w / 2; ++i) {
      double sum = 0;
      for (int n = -16; n <= 15; ++n) {
        for (int m = -16; m <= 15; ++m) {
          sum += double{kAnalysisTaps[m + 16]} * kAnalysisTaps[n + 16] *
                 x.at(wrap(2 * i + m, w), wrap(2 * j + n, h));
        }
      }
      d.at(i, j) = static_cast<float>(sum);
    }
  }
  return d;
}

// u[x][y] = Σ_l Σ_k p[x−2k] p[y−2l] d[k mod W][l mod H], k ∈ {⌊x/2⌋, ⌊x/2⌋+1}, likewise l
inline Plane reference_upsample(const Plane& d) {
  const int w = d.width(), h = d.height();
  Plane u(2 * w, 2 * h);
  for (int y = 0; y < 2 * h; ++y) {
    for (int x = 0; x < 2 * w; ++x) {
      double sum = 0;
      for (int l = y / 2; l <= y / 2 + 1; ++l) {
        for (int k = x / 2; k <= x / 2 + 1; ++k) {
          sum += double{kRefinementTaps[x - 2 * k + 2]} * kRefinementTaps[y - 2 * l + 2] *
                 d.at(wrap(k, w), wrap(l, h));
        }
      }
      u.at(x, y) = static_cast<float>(sum);
    }
  }
  return u;
}

}  // namespace blendtile::test
