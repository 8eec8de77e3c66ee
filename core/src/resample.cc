#include "blendtile/resample.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "blendtile/parallel.h"

namespace blendtile {
namespace {

// The taps of one output sample: input indices [first, first + weights.size()).
struct Taps {
  int first = 0;
  std::vector<double> weights;
};

// The taps of every output sample of an axis of `in` samples resampled to `out`.
std::vector<Taps> axis_taps(int in, int out) {
  const double scale = static_cast<double>(in) / out;
  const double stretch = std::max(1.0, scale);
  const double support = 2.0 * stretch;
  std::vector<Taps> taps(out);
  for (int o = 0; o < out; ++o) {
    const double centre = (o + 0.5) * scale;
    // Input pixels whose centres i + ½ lie strictly within the support of the centre.
    const int first = std::max(0, static_cast<int>(std::floor(centre - support - 0.5)) + 1);
    const int last = std::min(in - 1, static_cast<int>(std::ceil(centre + support - 0.5)) - 1);
    Taps& t = taps[o];
    t.first = first;
    double sum = 0;
    for (int i = first; i <= last; ++i) {
      const double w = catmull_rom((i + 0.5 - centre) / stretch);
      t.weights.push_back(w);
      sum += w;
    }
    for (double& w : t.weights) w /= sum;
  }
  return taps;
}

}  // namespace

double catmull_rom(double x) {
  x = std::fabs(x);
  if (x < 1.0) return (1.5 * x - 2.5) * x * x + 1.0;
  if (x < 2.0) return ((-0.5 * x + 2.5) * x - 4.0) * x + 2.0;
  return 0.0;
}

Plane resample(const Plane& plane, int width, int height) {
  const int in_w = plane.width(), in_h = plane.height();
  const std::vector<Taps> across = axis_taps(in_w, width);
  const std::vector<Taps> down = axis_taps(in_h, height);
  // Rows: in_h rows of `width` samples.
  Plane rows(width, in_h);
  parallel_for(in_h, 16, [&](int begin, int end) {
    for (int y = begin; y < end; ++y) {
      const float* in = plane.row(y);
      float* out = rows.row(y);
      for (int x = 0; x < width; ++x) {
        const Taps& t = across[x];
        double s = 0;
        for (size_t k = 0; k < t.weights.size(); ++k) s += t.weights[k] * in[t.first + k];
        out[x] = static_cast<float>(s);
      }
    }
  });
  // Columns, a row of the output at a time.
  Plane out(width, height);
  parallel_for(height, 16, [&](int begin, int end) {
    std::vector<double> acc(width);
    for (int y = begin; y < end; ++y) {
      const Taps& t = down[y];
      std::fill(acc.begin(), acc.end(), 0.0);
      for (size_t k = 0; k < t.weights.size(); ++k) {
        const float* in = rows.row(t.first + static_cast<int>(k));
        const double w = t.weights[k];
        for (int x = 0; x < width; ++x) acc[x] += w * in[x];
      }
      float* o = out.row(y);
      for (int x = 0; x < width; ++x) o[x] = static_cast<float>(acc[x]);
    }
  });
  return out;
}

}  // namespace blendtile
