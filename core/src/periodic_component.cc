#include "blendtile/periodic_component.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <kissfft.hh>
#include <numbers>
#include <vector>

#include "blendtile/parallel.h"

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

// v is the sum of two separable images: the row mismatches d(y) at columns 0 and W−1, and the
// column mismatches e(x) at rows 0 and H−1. Its spectrum is therefore
//   v̂(q,r) = D(r)·(1 − e^{2πiq/W}) + E(q)·(1 − e^{2πir/H}),
// with D and E the 1-D DFTs of d and e: two short transforms instead of a 2-D one. s is real, so
// only the columns q ≤ W/2 of the inverse are needed (the rest are their conjugates), and the row
// pass takes two real rows per complex transform.
Plane smooth_component(const Plane& r) {
  using cpx = std::complex<double>;
  const int w = r.width(), h = r.height();
  const double two_pi = 2.0 * std::numbers::pi;
  std::vector<cpx> d(h), e(w), big_d(h), big_e(w);
  for (int y = 0; y < h; ++y) d[y] = static_cast<double>(r.at(w - 1, y)) - r.at(0, y);
  for (int x = 0; x < w; ++x) e[x] = static_cast<double>(r.at(x, h - 1)) - r.at(x, 0);
  const kissfft<double> forward_h(h, false), forward_w(w, false);
  forward_h.transform(d.data(), big_d.data());
  forward_w.transform(e.data(), big_e.data());
  std::vector<cpx> shift_q(w), shift_r(h);
  std::vector<double> cos_q(w), cos_r(h);
  for (int q = 0; q < w; ++q) {
    shift_q[q] = 1.0 - std::polar(1.0, two_pi * q / w);
    cos_q[q] = 2.0 * std::cos(two_pi * q / w);
  }
  for (int k = 0; k < h; ++k) {
    shift_r[k] = 1.0 - std::polar(1.0, two_pi * k / h);
    cos_r[k] = 2.0 * std::cos(two_pi * k / h);
  }

  // Columns q = 0 … W/2 of ŝ, inverse-transformed over r; stored column by column.
  const int columns = w / 2 + 1;
  std::vector<cpx> g(static_cast<size_t>(columns) * h);
  // One kissfft per task: its generic (prime-radix) butterfly writes to a scratch buffer inside.
  parallel_for(columns, 8, [&](int begin, int end) {
    const kissfft<double> inverse_h(h, true);
    std::vector<cpx> column(h);
    for (int q = begin; q < end; ++q) {
      for (int k = 0; k < h; ++k) {
        column[k] = q == 0 && k == 0 ? cpx(0.0)
                                     : (big_d[k] * shift_q[q] + big_e[q] * shift_r[k]) /
                                           (cos_q[q] + cos_r[k] - 4.0);
      }
      inverse_h.transform(column.data(), &g[static_cast<size_t>(q) * h]);
    }
  });

  Plane s(w, h);
  const double scale = 1.0 / (static_cast<double>(w) * h);
  const int pairs = (h + 1) / 2;
  parallel_for(pairs, 8, [&](int begin, int end) {
    const kissfft<double> inverse_w(w, true);
    std::vector<cpx> in(w), out(w);
    for (int p = begin; p < end; ++p) {
      const int y1 = 2 * p, y2 = std::min(2 * p + 1, h - 1);
      const cpx i_unit(0.0, y2 != y1 ? 1.0 : 0.0);
      for (int q = 0; q < w; ++q) {
        // G(q) for q > W/2 is conj(G(W − q)).
        const bool mirrored = q >= columns;
        const size_t col = static_cast<size_t>(mirrored ? w - q : q) * h;
        cpx a = g[col + y1], b = g[col + y2];
        if (mirrored) {
          a = std::conj(a);
          b = std::conj(b);
        }
        in[q] = a + i_unit * b;
      }
      inverse_w.transform(in.data(), out.data());
      for (int x = 0; x < w; ++x) {
        s.at(x, y1) = static_cast<float>(out[x].real() * scale);
        if (y2 != y1) s.at(x, y2) = static_cast<float>(out[x].imag() * scale);
      }
    }
  });
  return s;
}

Plane periodic_component(const Plane& r) {
  Plane p = r;
  const Plane s = smooth_component(r);
  for (size_t i = 0; i < p.size(); ++i) p.data()[i] -= s.data()[i];
  return p;
}

}  // namespace blendtile
