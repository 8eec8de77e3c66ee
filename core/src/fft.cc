#include "fft.h"

#include <kissfft.hh>

#include "blendtile/parallel.h"

namespace blendtile::internal {
namespace {

using cpx = std::complex<double>;

// Transforms every row of the grid in place, then every column.
void transform_2d(Spectrum& s, bool inverse) {
  const int w = s.width, h = s.height;
  // One kissfft per task: its generic (prime-radix) butterfly writes to a scratch buffer inside,
  // so a shared one raced for sizes with a prime factor over 5.
  parallel_for(h, 16, [&](int begin, int end) {
    const kissfft<double> row_fft(w, inverse);
    std::vector<cpx> out(w);
    for (int y = begin; y < end; ++y) {
      cpx* line = &s.bins[static_cast<size_t>(y) * w];
      row_fft.transform(line, out.data());
      std::copy(out.begin(), out.end(), line);
    }
  });
  parallel_for(w, 16, [&](int begin, int end) {
    const kissfft<double> col_fft(h, inverse);
    std::vector<cpx> in(h), out(h);
    for (int x = begin; x < end; ++x) {
      for (int y = 0; y < h; ++y) in[y] = s.bins[static_cast<size_t>(y) * w + x];
      col_fft.transform(in.data(), out.data());
      for (int y = 0; y < h; ++y) s.bins[static_cast<size_t>(y) * w + x] = out[y];
    }
  });
}

}  // namespace

Spectrum forward_dft(const Plane& plane) {
  Spectrum s{plane.width(), plane.height(), {}};
  s.bins.assign(plane.samples().begin(), plane.samples().end());
  transform_2d(s, /*inverse=*/false);
  return s;
}

Plane inverse_dft_real(Spectrum s) {
  transform_2d(s, /*inverse=*/true);
  Plane out(s.width, s.height);
  const double scale = 1.0 / (static_cast<double>(s.width) * s.height);
  for (size_t i = 0; i < s.bins.size(); ++i)
    out.data()[i] = static_cast<float>(s.bins[i].real() * scale);
  return out;
}

}  // namespace blendtile::internal
