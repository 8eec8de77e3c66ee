#include "blendtile/metrics.h"

#include <cmath>

namespace blendtile {
namespace {

// Running mean of |a − b| over a set of pairs.
struct MeanAbs {
  double sum = 0.0;
  double count = 0.0;
  void add(float a, float b) {
    sum += std::fabs(static_cast<double>(a) - b);
    count += 1.0;
  }
  double mean() const { return count > 0 ? sum / count : 0.0; }
};

double ratio(double seam, double interior) {
  if (interior > 0.0) return seam / interior;
  return seam > 0.0 ? 1e9 : 0.0;
}

// Pearson correlation of the sample pairs visited by for_each_pair(add).
template <class ForEachPair>
double pearson(ForEachPair for_each_pair) {
  double n = 0, sa = 0, sb = 0;
  for_each_pair([&](float a, float b) {
    n += 1;
    sa += a;
    sb += b;
  });
  if (n == 0) return 0.0;
  const double ma = sa / n, mb = sb / n;
  double cov = 0, va = 0, vb = 0;
  for_each_pair([&](float a, float b) {
    cov += (a - ma) * (b - mb);
    va += (a - ma) * (a - ma);
    vb += (b - mb) * (b - mb);
  });
  if (va <= 0 || vb <= 0) return 0.0;
  return cov / std::sqrt(va * vb);
}

}  // namespace

double seam_score(const Plane& t) {
  const int w = t.width(), h = t.height();
  MeanAbs seam_x, seam_y, inner_x, inner_y;
  for (int y = 0; y < h; ++y) {
    seam_x.add(t.at(0, y), t.at(w - 1, y));
    for (int x = 0; x + 1 < w; ++x) inner_x.add(t.at(x, y), t.at(x + 1, y));
  }
  for (int x = 0; x < w; ++x) seam_y.add(t.at(x, 0), t.at(x, h - 1));
  for (int y = 0; y + 1 < h; ++y) {
    for (int x = 0; x < w; ++x) inner_y.add(t.at(x, y), t.at(x, y + 1));
  }
  return ratio(seam_x.mean() + seam_y.mean(), inner_x.mean() + inner_y.mean());
}

double cell_seam_score(const Plane& map, int tile_width, int tile_height) {
  MeanAbs seam_x, seam_y, inner_x, inner_y;
  for (int y = 0; y < map.height(); ++y) {
    for (int x = 1; x < map.width(); ++x) {
      (x % tile_width == 0 ? seam_x : inner_x).add(map.at(x - 1, y), map.at(x, y));
    }
  }
  for (int y = 1; y < map.height(); ++y) {
    MeanAbs& m = (y % tile_height == 0) ? seam_y : inner_y;
    for (int x = 0; x < map.width(); ++x) m.add(map.at(x, y - 1), map.at(x, y));
  }
  return ratio(seam_x.mean() + seam_y.mean(), inner_x.mean() + inner_y.mean());
}

double period_correlation(const Plane& map, int tile_width) {
  return pearson([&](auto&& add) {
    for (int y = 0; y < map.height(); ++y) {
      for (int x = 0; x + tile_width < map.width(); ++x)
        add(map.at(x, y), map.at(x + tile_width, y));
    }
  });
}

double pearson_correlation(const Plane& a, const Plane& b) {
  return pearson([&](auto&& add) {
    for (size_t i = 0; i < a.size() && i < b.size(); ++i) add(a.data()[i], b.data()[i]);
  });
}

}  // namespace blendtile
