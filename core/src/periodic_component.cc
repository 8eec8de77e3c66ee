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
//
// Memory: the inverse runs inside the output plane, no other whole plane. After the column pass
// g(q, y) = Σ_r ŝ(q, r) e^{2πiry/H} for q ≤ W/2 is W/2 + 1 complex numbers a row, of which
// g(0, y) and, for even W, g(W/2, y) are real (their columns of ŝ are Hermitian): W floats, one
// row of the plane. The row pass then turns each row into s in place. The transforms are single
// precision: s is stored as float, and the double formula is matched to 1e-4 (the tests).
namespace {

using cpxf = std::complex<float>;

// Where g(q, ·) lives in a row of W floats: real slots 0 and (even W) 1, complex pairs after.
struct PackedRow {
  int w;
  int columns() const { return w / 2 + 1; }
  bool real_column(int q) const { return q == 0 || 2 * q == w; }
  // The float index of g(q)'s real part; its imaginary part follows unless real_column(q).
  int slot(int q) const {
    if (q == 0) return 0;
    if (2 * q == w) return 1;
    return 2 * q - (w % 2 == 0 ? 0 : 1);
  }
  cpxf get(const float* row, int q) const {
    const int i = slot(q);
    return real_column(q) ? cpxf(row[i], 0.0f) : cpxf(row[i], row[i + 1]);
  }
  void put(float* row, int q, cpxf v) const {
    const int i = slot(q);
    row[i] = v.real();
    if (!real_column(q)) row[i + 1] = v.imag();
  }
};

// s = the smooth component of r; s is W×H, its prior contents are overwritten.
void smooth_component_into(const Plane& r, Plane& s) {
  using cpx = std::complex<double>;
  const int w = r.width(), h = r.height();
  const double two_pi = 2.0 * std::numbers::pi;
  std::vector<cpx> d(h), e(w), big_d(h), big_e(w);
  for (int y = 0; y < h; ++y) d[y] = static_cast<double>(r.at(w - 1, y)) - r.at(0, y);
  for (int x = 0; x < w; ++x) e[x] = static_cast<double>(r.at(x, h - 1)) - r.at(x, 0);
  {
    const kissfft<double> forward_h(h, false), forward_w(w, false);
    forward_h.transform(d.data(), big_d.data());
    forward_w.transform(e.data(), big_e.data());
  }
  const PackedRow packed{w};
  const int columns = packed.columns();
  std::vector<cpx> shift_q(columns), shift_r(h);
  std::vector<double> cos_q(columns), cos_r(h);
  for (int q = 0; q < columns; ++q) {
    shift_q[q] = 1.0 - std::polar(1.0, two_pi * q / w);
    cos_q[q] = 2.0 * std::cos(two_pi * q / w);
  }
  for (int k = 0; k < h; ++k) {
    shift_r[k] = 1.0 - std::polar(1.0, two_pi * k / h);
    cos_r[k] = 2.0 * std::cos(two_pi * k / h);
  }

  // Column pass, kBlock columns per step so that each row is written a cache line at a time.
  constexpr int kBlock = 8;
  const int blocks = (columns + kBlock - 1) / kBlock;
  // One kissfft per task: its generic (prime-radix) butterfly writes to a scratch buffer inside.
  parallel_for(blocks, 1, [&](int begin, int end) {
    const kissfft<float> inverse_h(h, true);
    std::vector<cpxf> column(h);
    std::vector<cpxf> g(static_cast<size_t>(kBlock) * h);
    for (int b = begin; b < end; ++b) {
      const int q0 = b * kBlock, q1 = std::min(columns, q0 + kBlock);
      for (int q = q0; q < q1; ++q) {
        for (int k = 0; k < h; ++k) {
          const cpx v = q == 0 && k == 0 ? cpx(0.0)
                                         : (big_d[k] * shift_q[q] + big_e[q] * shift_r[k]) /
                                               (cos_q[q] + cos_r[k] - 4.0);
          column[k] = cpxf(static_cast<float>(v.real()), static_cast<float>(v.imag()));
        }
        inverse_h.transform(column.data(), &g[static_cast<size_t>(q - q0) * h]);
      }
      for (int y = 0; y < h; ++y) {
        float* row = s.row(y);
        for (int q = q0; q < q1; ++q) packed.put(row, q, g[static_cast<size_t>(q - q0) * h + y]);
      }
    }
  });

  const float scale = static_cast<float>(1.0 / (static_cast<double>(w) * h));
  const int pairs = (h + 1) / 2;
  parallel_for(pairs, 8, [&](int begin, int end) {
    const kissfft<float> inverse_w(w, true);
    std::vector<cpxf> in(w), out(w);
    for (int p = begin; p < end; ++p) {
      const int y1 = 2 * p, y2 = std::min(2 * p + 1, h - 1);
      const bool two = y2 != y1;
      const float* row1 = s.row(y1);
      const float* row2 = s.row(y2);
      for (int q = 0; q < w; ++q) {
        // G(q) for q > W/2 is conj(G(W − q)).
        const bool mirrored = q >= columns;
        const int c = mirrored ? w - q : q;
        cpxf a = packed.get(row1, c), b = two ? packed.get(row2, c) : cpxf(0.0f);
        if (mirrored) {
          a = std::conj(a);
          b = std::conj(b);
        }
        in[q] = cpxf(a.real() - b.imag(), a.imag() + b.real());  // a + i·b
      }
      inverse_w.transform(in.data(), out.data());
      for (int x = 0; x < w; ++x) {
        s.at(x, y1) = out[x].real() * scale;
        if (two) s.at(x, y2) = out[x].imag() * scale;
      }
    }
  });
}

}  // namespace

Plane smooth_component(const Plane& r) {
  Plane s = Plane::uninitialized(r.width(), r.height());  // the column pass writes every slot
  smooth_component_into(r, s);
  return s;
}

Plane periodic_component(const Plane& r) {
  Plane p = smooth_component(r);
  const float* in = r.data();
  float* out = p.data();
  for (size_t i = 0; i < p.size(); ++i) out[i] = in[i] - out[i];
  return p;
}

}  // namespace blendtile
