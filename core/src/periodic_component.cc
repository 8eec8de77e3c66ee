#include "blendtile/periodic_component.h"

#include <cmath>
#include <numbers>
#include <vector>

#include "fft.h"

namespace blendtile {

Plane boundary_image(const Plane& r) {
  const int w = r.width(), h = r.height();
  Plane v(w, h);
  for (int y = 0; y < h; ++y) {
    const float d = r.at(w - 1, y) - r.at(0, y);
    v.at(0, y) += d;
    v.at(w - 1, y) -= d;
  }
  for (int x = 0; x < w; ++x) {
    const float d = r.at(x, h - 1) - r.at(x, 0);
    v.at(x, 0) += d;
    v.at(x, h - 1) -= d;
  }
  return v;
}

Plane smooth_component(const Plane& r) {
  const int w = r.width(), h = r.height();
  internal::Spectrum s = internal::forward_dft(boundary_image(r));
  std::vector<double> cos_q(w), cos_r(h);
  for (int q = 0; q < w; ++q) cos_q[q] = 2.0 * std::cos(2.0 * std::numbers::pi * q / w);
  for (int k = 0; k < h; ++k) cos_r[k] = 2.0 * std::cos(2.0 * std::numbers::pi * k / h);
  for (int k = 0; k < h; ++k) {
    for (int q = 0; q < w; ++q) {
      if (q == 0 && k == 0) {
        s.at(0, 0) = 0.0;
        continue;
      }
      s.at(q, k) /= cos_q[q] + cos_r[k] - 4.0;
    }
  }
  return internal::inverse_dft_real(std::move(s));
}

Plane periodic_component(const Plane& r) {
  Plane p = r;
  const Plane s = smooth_component(r);
  for (size_t i = 0; i < p.size(); ++i) p.data()[i] -= s.data()[i];
  return p;
}

}  // namespace blendtile
