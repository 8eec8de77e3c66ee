// Resampling a plane to another size (texture.h's fit "resize"): separable, with the Catmull-Rom
// cubic (B = 0, C = 1/2 of Mitchell & Netravali)
//   k(x) = 1.5|x|³ − 2.5|x|² + 1              for |x| < 1
//          −0.5|x|³ + 2.5|x|² − 4|x| + 2      for 1 ≤ |x| < 2, else 0,
// stretched by the scale when shrinking so that it low-passes (support 2·max(1, in/out) input
// pixels). Output pixel o of an axis has its centre at (o + ½)·in/out in input coordinates;
// input pixel i at i + ½. Its weights are k((i + ½ − centre) / max(1, in/out)) over the input
// pixels inside the image, divided by their sum, so a constant stays constant and edges are not
// darkened. Rows first, then columns; weights and sums in double, the row pass kept in float.
// Deterministic: the same bytes on every machine and thread count. Thread-safe.
#pragma once

#include "blendtile/plane.h"

namespace blendtile {

// The Catmull-Rom cubic k(x) above.
double catmull_rom(double x);

// `plane` resampled to width × height (each ≥ 1). The same size gives the same samples.
Plane resample(const Plane& plane, int width, int height);

}  // namespace blendtile
