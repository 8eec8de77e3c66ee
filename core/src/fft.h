// 2-D DFT of a plane in double precision (kissfft), for the periodic component and the sinc basis.
// Internal to core. Thread-safe; deterministic for any thread count.
#pragma once

#include <complex>
#include <vector>

#include "blendtile/plane.h"

namespace blendtile::internal {

// A W×H grid of complex samples, row-major.
struct Spectrum {
  int width = 0;
  int height = 0;
  std::vector<std::complex<double>> bins;
  std::complex<double>& at(int q, int r) { return bins[static_cast<size_t>(r) * width + q]; }
};

// Unnormalized forward DFT: X(q, r) = Σ x(u, v) e^{-2πi(qu/W + rv/H)}.
Spectrum forward_dft(const Plane& plane);
// Inverse of forward_dft (divides by W·H); returns the real part.
Plane inverse_dft_real(Spectrum spectrum);

// The signed frequency of bin k of an n-point DFT: k for k ≤ n/2, k − n above.
inline int signed_frequency(int k, int n) { return k <= n / 2 ? k : k - n; }

}  // namespace blendtile::internal
