#include "blendtile/filters.h"

#include <algorithm>
#include <string>
#include <vector>

#include "blendtile/parallel.h"
#include "blendtile/periodic.h"
#include "fft.h"

namespace blendtile {
namespace {

// out[0..span) += weight · in[0..span): the per-sample math of every pass, in one place.
inline void accumulate(float weight, const float* in, int span, float* out) {
  for (int j = 0; j < span; ++j) out[j] += weight * in[j];
}

// Rows per parallel range, sized so a range is a few hundred kilobytes of work.
int grain_for(int width) { return width >= 1024 ? 4 : width >= 256 ? 16 : 64; }

}  // namespace

void down_pass(const float* in, int n, size_t stride, int span, float* out) {
  constexpr int kTaps = static_cast<int>(kAnalysisTaps.size());
  for (int i = 0; i < n / 2; ++i) {
    float* o = out + static_cast<size_t>(i) * stride;
    for (int j = 0; j < span; ++j) o[j] = 0.0f;
    const int first = 2 * i + kAnalysisFirst;
    if (first >= 0 && first + kTaps <= n) {
      // Fast path: the whole window lies inside [0, n), no index needs wrapping.
      for (int t = 0; t < kTaps; ++t) {
        accumulate(kAnalysisTaps[t], in + static_cast<size_t>(first + t) * stride, span, o);
      }
    } else {
      for (int t = 0; t < kTaps; ++t) {
        const int e = periodic_index(first + t, n);
        accumulate(kAnalysisTaps[t], in + static_cast<size_t>(e) * stride, span, o);
      }
    }
  }
}

void down_row(const float* in, int n, float* out, std::vector<float>& scratch) {
  // Tap t of output i reads sample 2i + kAnalysisFirst + t: for t = 2m, even sample
  // i + m + kAnalysisFirst / 2, for t = 2m + 1 the odd one; `pad` of them wrapped on each side.
  constexpr int kTaps = static_cast<int>(kAnalysisTaps.size());
  constexpr int pad = -kAnalysisFirst / 2;
  static_assert(kAnalysisFirst % 2 == 0 && kTaps == 2 * (2 * pad));
  const int half = n / 2, length = half + 2 * pad;
  if (half == 0) return;
  scratch.resize(2 * static_cast<size_t>(length));
  float* even = scratch.data();
  float* odd = even + length;
  for (int j = 0; j < length; ++j) {
    const int e = periodic_index(2 * (j - pad), n);
    even[j] = in[e];
    odd[j] = in[periodic_index(e + 1, n)];
  }
  constexpr int kBlock = 64;
  for (int i0 = 0; i0 < half; i0 += kBlock) {
    const int count = std::min(kBlock, half - i0);
    float* o = out + i0;
    for (int i = 0; i < count; ++i) o[i] = 0.0f;
    for (int t = 0; t < kTaps; ++t) {
      const float* from = (t % 2 == 0 ? even : odd) + i0 + t / 2;
      accumulate(kAnalysisTaps[t], from, count, o);
    }
  }
}

void up_pass(const float* in, int n, size_t stride, int span, float* out) {
  for (int i = 0; i < 2 * n; ++i) {
    float* o = out + static_cast<size_t>(i) * stride;
    for (int j = 0; j < span; ++j) o[j] = 0.0f;
    const int k0 = i / 2;
    for (int k = k0; k <= k0 + 1; ++k) {
      const float weight = kRefinementTaps[i - 2 * k - kRefinementFirst];
      const int e = periodic_index(k, n);
      accumulate(weight, in + static_cast<size_t>(e) * stride, span, o);
    }
  }
}

namespace {

// Planes a lowpass has done with, kept for the way back up: each upsample's two planes have the
// sizes of a downsample's on the way down (its row plane and its input), so none is allocated
// (and page-faulted) anew. A plane of another size is never handed out.
class SparePlanes {
 public:
  // A width × height plane whose samples are not written yet.
  Plane take(int width, int height) {
    const size_t n = static_cast<size_t>(width) * height;
    for (size_t i = 0; i < spares_.size(); ++i) {
      if (spares_[i].size() != n) continue;
      Plane p = Plane::reshaped(std::move(spares_[i]), width, height);
      spares_.erase(spares_.begin() + static_cast<std::ptrdiff_t>(i));
      return p;
    }
    return Plane::uninitialized(width, height);
  }
  void give(Plane p) {
    if (!p.empty()) spares_.push_back(std::move(p));
  }

 private:
  std::vector<Plane> spares_;
};

Plane downsample(const Plane& plane, SparePlanes& spare) {
  const int w = plane.width(), h = plane.height();
  Plane rows = spare.take(w / 2, h);  // every pass writes each output
  parallel_for(h, grain_for(w), [&](int begin, int end) {
    std::vector<float> scratch;
    for (int y = begin; y < end; ++y) down_row(plane.row(y), w, rows.row(y), scratch);
  });
  Plane out = spare.take(w / 2, h / 2);
  // Column pass in vertical strips, so that ranges are independent and thread-count-free.
  const int strip = 256;
  const int strips = (w / 2 + strip - 1) / strip;
  parallel_for(strips, 1, [&](int begin, int end) {
    for (int s = begin; s < end; ++s) {
      const int x0 = s * strip;
      const int span = std::min(strip, w / 2 - x0);
      down_pass(rows.data() + x0, h, rows.width(), span, out.data() + x0);
    }
  });
  spare.give(std::move(rows));
  return out;
}

Plane upsample(const Plane& plane, SparePlanes& spare) {
  const int w = plane.width(), h = plane.height();
  Plane rows = spare.take(2 * w, h);
  parallel_for(h, grain_for(2 * w), [&](int begin, int end) {
    for (int y = begin; y < end; ++y) up_pass(plane.row(y), w, 1, 1, rows.row(y));
  });
  Plane out = spare.take(2 * w, 2 * h);
  const int strip = 256;
  const int strips = (2 * w + strip - 1) / strip;
  parallel_for(strips, 1, [&](int begin, int end) {
    for (int s = begin; s < end; ++s) {
      const int x0 = s * strip;
      const int span = std::min(strip, 2 * w - x0);
      up_pass(rows.data() + x0, h, rows.width(), span, out.data() + x0);
    }
  });
  spare.give(std::move(rows));
  return out;
}

}  // namespace

Plane downsample(const Plane& plane) {
  SparePlanes none;
  return downsample(plane, none);
}

Plane upsample(const Plane& plane) {
  SparePlanes none;
  return upsample(plane, none);
}

namespace {

Plane sinc_lowpass(Plane plane, int levels) {
  internal::Spectrum s = internal::forward_dft(plane);
  plane = Plane();
  const int64_t scale = int64_t{1} << (levels + 1);
  for (int r = 0; r < s.height; ++r) {
    const bool keep_r = std::abs(internal::signed_frequency(r, s.height)) * scale < s.height;
    for (int q = 0; q < s.width; ++q) {
      const bool keep_q = std::abs(internal::signed_frequency(q, s.width)) * scale < s.width;
      if (!(keep_r && keep_q)) s.at(q, r) = 0.0;
    }
  }
  return internal::inverse_dft_real(std::move(s));
}

}  // namespace

Result<Plane> lowpass(Plane plane, Basis basis, int levels) {
  if (levels < 0 || levels > 12) {
    return Status::InvalidArgument("levels",
                                   "must be between 0 and 12, got " + std::to_string(levels));
  }
  const int step = 1 << levels;
  if (plane.width() % step != 0 || plane.height() % step != 0) {
    return Status::InvalidArgument("levels", "a tile of " + std::to_string(plane.width()) + "x" +
                                                 std::to_string(plane.height()) +
                                                 " cannot be halved " + std::to_string(levels) +
                                                 " times: both sides must be multiples of " +
                                                 std::to_string(step));
  }
  if (levels == 0) return plane;
  if (basis == Basis::kSinc) return sinc_lowpass(std::move(plane), levels);
  // Every plane made on the way down is kept for the way up (SparePlanes): the input, a half, a
  // quarter, … plane, under two planes at once (docs/design.md §2.12).
  SparePlanes spare;
  Plane p = std::move(plane);
  for (int pass = 0; pass < 2 * levels; ++pass) {
    Plane next = pass < levels ? downsample(p, spare) : upsample(p, spare);
    spare.give(std::move(p));
    p = std::move(next);
  }
  return p;
}

}  // namespace blendtile
