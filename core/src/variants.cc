#include "blendtile/variants.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace blendtile {
namespace {

std::vector<float> ramp(int n, int border) {
  std::vector<float> r(n);
  for (int i = 0; i < n; ++i) {
    const double d = std::min(i + 0.5, n - i - 0.5);  // pixel centre to the nearest edge
    const double t = std::clamp((d - border) / border, 0.0, 1.0);
    r[i] = static_cast<float>(t * t * (3.0 - 2.0 * t));
  }
  return r;
}

}  // namespace

Plane variant_window(int width, int height, int border) {
  const std::vector<float> rx = ramp(width, border), ry = ramp(height, border);
  Plane w(width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) w.at(x, y) = rx[x] * ry[y];
  }
  return w;
}

Plane mix_variant(const Plane& tile, const Plane& other, const Plane& window) {
  double sum = 0.0;
  for (float v : tile.samples()) sum += v;
  const float mu = static_cast<float>(sum / static_cast<double>(tile.size()));
  Plane out = tile;
  for (size_t i = 0; i < out.size(); ++i) {
    const float w = window.data()[i];
    if (w == 0.0f) continue;  // the border band stays T bit for bit
    const float t = tile.data()[i] - mu, s = other.data()[i] - mu;
    const float norm = std::sqrt(w * w + (1.0f - w) * (1.0f - w));
    out.data()[i] = mu + (w * s + (1.0f - w) * t) / norm;
  }
  return out;
}

Plane circular_shift(const Plane& plane, int dx, int dy) {
  const int w = plane.width(), h = plane.height();
  Plane out(w, h);
  for (int y = 0; y < h; ++y) {
    const float* in = plane.row(periodic_index(static_cast<int64_t>(y) + dy, h));
    float* o = out.row(y);
    for (int x = 0; x < w; ++x) o[x] = in[periodic_index(static_cast<int64_t>(x) + dx, w)];
  }
  return out;
}

}  // namespace blendtile
