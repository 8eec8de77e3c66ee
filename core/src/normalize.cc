#include "blendtile/normalize.h"

#include <algorithm>
#include <limits>

namespace blendtile {
namespace {

void normalize_range(std::vector<Plane>& planes) {
  float lo = std::numeric_limits<float>::infinity();
  float hi = -lo;
  for (const Plane& p : planes) {
    for (float v : p.samples()) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  const bool flat = !(hi > lo);
  const float range = hi - lo;
  // A division, not a multiplication by 1/range: it maps hi to exactly 1.
  for (Plane& p : planes) {
    for (float& v : p.samples()) v = flat ? 0.5f : (v - lo) / range;
  }
}

// Each distinct value maps to the reference's quantile at the value's mid-rank among all samples,
// so equal inputs (the shared border band) give equal outputs.
void normalize_histogram(std::vector<Plane>& planes, const Plane& reference) {
  std::vector<float> ref(reference.samples().begin(), reference.samples().end());
  std::sort(ref.begin(), ref.end());
  std::vector<float> all;
  for (const Plane& p : planes) all.insert(all.end(), p.samples().begin(), p.samples().end());
  std::sort(all.begin(), all.end());

  std::vector<float> keys, mapped;
  const double total = static_cast<double>(all.size());
  for (size_t a = 0; a < all.size();) {
    size_t b = a;
    while (b < all.size() && all[b] == all[a]) ++b;
    const double mid_rank = (static_cast<double>(a) + static_cast<double>(b - 1)) / 2.0;
    const double q = (mid_rank + 0.5) / total;
    const size_t idx = std::min(ref.size() - 1, static_cast<size_t>(q * ref.size()));
    keys.push_back(all[a]);
    mapped.push_back(ref[idx]);
    a = b;
  }
  for (Plane& p : planes) {
    for (float& v : p.samples()) {
      const size_t k = std::lower_bound(keys.begin(), keys.end(), v) - keys.begin();
      v = mapped[k];
    }
  }
}

}  // namespace

void normalize_shared(std::vector<Plane>& planes, Normalize mode, const Plane& reference) {
  switch (mode) {
    case Normalize::kRange:
      normalize_range(planes);
      return;
    case Normalize::kHistogram:
      normalize_histogram(planes, reference);
      return;
    case Normalize::kNone:
      return;
  }
}

}  // namespace blendtile
