#include "shade_palette.h"

#include <algorithm>
#include <cstdlib>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "png_codec.h"

namespace blendtile {
namespace {

bool near(const std::array<uint8_t, 3>& a, const std::array<uint8_t, 3>& b, int levels) {
  for (int k = 0; k < 3; ++k) {
    if (std::abs(int{a[k]} - int{b[k]}) > levels) return false;
  }
  return true;
}

}  // namespace

ShadePalette::ShadePalette(const ShadeColours& colours) : index_(kSteps + 1) {
  std::vector<Rgb> steps(kSteps + 1);
  for (int g = 0; g <= kSteps; ++g) {
    const std::array<float, 3> c = colours.of(static_cast<float>(g) / kSteps);
    steps[g] = {quantize_u8(c[0]), quantize_u8(c[1]), quantize_u8(c[2])};
  }
  // A step whose colour is more than a level from the next one's: rounding u to a step would move
  // a colour by more than a level (a hard edge spans 16 steps), so such a ramp is written in RGB.
  const bool steep = std::adjacent_find(steps.begin(), steps.end(), [](const Rgb& a, const Rgb& b) {
                       return !near(a, b, 1);
                     }) != steps.end();
  if (steep || (!fill(steps, 0) && !fill(steps, 1))) {
    rgb_.clear();
    index_.clear();
  }
}

// Entries each within `levels` of the steps they stand for, in the order first needed; false if
// more than 256 are.
bool ShadePalette::fill(const std::vector<Rgb>& steps, int levels) {
  std::vector<Rgb> entries;
  int current = -1;
  for (int g = 0; g <= kSteps; ++g) {
    if (current < 0 || !near(steps[g], entries[current], levels)) {
      const auto it = std::find_if(entries.begin(), entries.end(),
                                   [&](const Rgb& e) { return near(steps[g], e, levels); });
      if (it != entries.end()) {
        current = static_cast<int>(it - entries.begin());
      } else if (entries.size() == 256) {
        return false;
      } else {
        entries.push_back(steps[g]);
        current = static_cast<int>(entries.size()) - 1;
      }
    }
    index_[g] = static_cast<uint8_t>(current);
  }
  rgb_.clear();
  for (const Rgb& e : entries) rgb_.insert(rgb_.end(), e.begin(), e.end());
  return true;
}

void ShadePalette::store(const float* u, size_t n, uint8_t* out) const {
  size_t i = 0;
#if defined(__SSE2__)
  // Four steps at a time, as the plain loop's: max(x, 0) is x > 0 ? x : 0 (NaN becomes 0), then
  // min(·, kSteps) and truncation; the entries looked up one by one.
  const __m128 steps = _mm_set1_ps(kSteps), half = _mm_set1_ps(0.5f), zero = _mm_setzero_ps();
  for (; i + 4 <= n; i += 4) {
    const __m128 x = _mm_add_ps(_mm_mul_ps(_mm_loadu_ps(u + i), steps), half);
    alignas(16) int32_t step[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(step),
                    _mm_cvttps_epi32(_mm_min_ps(_mm_max_ps(x, zero), steps)));
    for (int k = 0; k < 4; ++k) out[i + k] = index_[step[k]];
  }
#endif
  for (; i < n; ++i) {
    const float x = u[i] * kSteps + 0.5f;
    out[i] = index_[x > 0.0f ? (x < kSteps ? static_cast<int>(x) : kSteps) : 0];
  }
}

}  // namespace blendtile
