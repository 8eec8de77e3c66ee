// Normalization of a tile and its variants with one shared mapping (docs/design.md §2.2 step 4).
// Sharing the mapping is what keeps the border band of all variants bit-identical after
// normalization; each mapping is a function of the sample value alone. Thread-safe.
#pragma once

#include <vector>

#include "blendtile/plane.h"
#include "blendtile/status.h"

namespace blendtile {

enum class Normalize {
  kRange,      // affine map of [min, max] over all planes to [0, 1]; a flat input becomes 0.5
  kHistogram,  // rank-match to the reference's value distribution (ties share one value)
  kNone,       // raw values
};

// Applies one mapping, computed over all `planes` together, to each of them. `reference` is used
// by kHistogram only and must not be empty then.
void normalize_shared(std::vector<Plane>& planes, Normalize mode, const Plane& reference);

}  // namespace blendtile
