// Variants against visible repetition (docs/design.md §2.3): another instance S of the tile mixed
// into the inside of the tile T through a window that is 0 on a border band, so every variant keeps
// T's border band bit for bit and any arrangement of variants is seamless. Thread-safe.
#pragma once

#include "blendtile/plane.h"

namespace blendtile {

// The mixing window of a width × height tile: 0 where a pixel centre lies within `border` pixels of
// an edge, rising with smoothstep (C1) over the next `border` pixels to 1 inside. Separable:
// w(x, y) = ramp(x) · ramp(y). border ≥ 1.
Plane variant_window(int width, int height, int border);

// T_k = μ + (w(S − μ) + (1 − w)(T − μ)) / sqrt(w² + (1 − w)²), μ the mean of T; exactly T where
// w is 0. The variance-preserving mix keeps the contrast through the ramp.
Plane mix_variant(const Plane& tile, const Plane& other, const Plane& window);

// `plane` shifted circularly: out(x, y) = plane((x + dx) mod W, (y + dy) mod H).
Plane circular_shift(const Plane& plane, int dx, int dy);

}  // namespace blendtile
