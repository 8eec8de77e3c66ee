// The palette of an indexed 8-bit PNG of ramp, marble, wood or clouds (shade_encode.h). Every
// pixel's colour is a function of one value u (ShadeRows::values), so the image can be one byte a
// pixel: it deflates at about a grey map's cost, on a third of RGB's bytes. A pixel's colour is
// that of u rounded to a step of 1/kSteps, for ramps whose colours change by at most a level from
// one step to the next (a hard edge, stops closer than about 1/257 or clouds of softness near 0
// do not: those are RGB), so rounding u moves a colour by at most a level. The palette holds the
// steps' 8-bit colours when there are 256 or fewer (a grey ramp's 256). Else it holds colours along
// the ramp, each within one level in every channel of the steps' colours it stands for (a colour
// beyond one level of every entry so far becomes one), when 256 do: about 128 for a ramp between
// two colours apart by 255 in every channel, 77 to 143 for wood's, clouds' and marble's defaults.
// So a pixel is within two levels of the RGB PNG's colour in every channel. Else none fits, and the
// PNG is RGB. Thread-safe.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "blendtile/shade.h"

namespace blendtile {

class ShadePalette {
 public:
  static constexpr int kSteps = 1 << 16;

  explicit ShadePalette(const ShadeColours& colours);
  // Whether the colours fit 256 entries; rgb() and index() are empty if not.
  bool fits() const { return !rgb_.empty(); }
  // The entries, 3 bytes each.
  std::span<const uint8_t> rgb() const { return rgb_; }
  // The entry of u = step / kSteps, step in [0, kSteps].
  uint8_t index(int step) const { return index_[step]; }
  // The entries of values u[0, n) (clamped to [0, 1]) into out.
  void store(const float* u, size_t n, uint8_t* out) const;

 private:
  using Rgb = std::array<uint8_t, 3>;
  bool fill(const std::vector<Rgb>& steps, int levels);

  std::vector<uint8_t> rgb_, index_;  // index_: the entry of each step
};

}  // namespace blendtile
