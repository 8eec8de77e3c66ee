// Moisan's periodic-plus-smooth decomposition (JMIV 2011): R = p + s, with p periodic (no edge
// mismatch when tiled) and s smooth. Removing s is what lets a photograph tile without a seam;
// a low-pass alone only smears the mismatch. Thread-safe; deterministic for any thread count.
#pragma once

#include "blendtile/plane.h"

namespace blendtile {

// The boundary image v of R: for each row, v[y][0] += R[y][W−1] − R[y][0] and
// v[y][W−1] += R[y][0] − R[y][W−1]; likewise for each column. Zero inside.
Plane boundary_image(const Plane& r);

// The smooth component s: ŝ(q,r) = v̂(q,r) / (2cos(2πq/W) + 2cos(2πr/H) − 4), ŝ(0,0) = 0.
Plane smooth_component(const Plane& r);

// The periodic component p = R − s. Keeps R's mean. Needs W, H ≥ 1.
Plane periodic_component(const Plane& r);

}  // namespace blendtile
