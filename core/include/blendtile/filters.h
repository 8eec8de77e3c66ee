// Periodic analysis (down) and refinement (up) filters of the quadratic B-spline basis, and the
// multi-level low-pass of a tile in any basis (docs/design.md §2.1). All indices wrap
// (periodic_index). Rules for every function here: inputs are not modified, outputs are new values;
// sizes that a function cannot take are reported as a Status by lowpass() and are preconditions
// elsewhere; results are the same for any thread count. Thread-safe.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "blendtile/plane.h"
#include "blendtile/status.h"

namespace blendtile {

// Analysis filter a[m], m = -16 … 15 (Cook & DeRose), as kAnalysisTaps[m + 16].
inline constexpr int kAnalysisFirst = -16;
inline constexpr std::array<float, 32> kAnalysisTaps = {
    0.000334f,  -0.001528f, 0.000410f,  0.003545f,  -0.000938f, -0.008233f, 0.002172f,  0.019120f,
    -0.005040f, -0.044412f, 0.011655f,  0.103311f,  -0.025936f, -0.243780f, 0.033979f,  0.655340f,
    0.655340f,  0.033979f,  -0.243780f, -0.025936f, 0.103311f,  0.011655f,  -0.044412f, -0.005040f,
    0.019120f,  0.002172f,  -0.008233f, -0.000938f, 0.003546f,  0.000410f,  -0.001528f, 0.000334f};

// Refinement filter p[m], m = -2 … 1, as kRefinementTaps[m + 2].
inline constexpr int kRefinementFirst = -2;
inline constexpr std::array<float, 4> kRefinementTaps = {0.25f, 0.75f, 0.75f, 0.25f};

// One periodic pass over n "elements" of `span` floats each, element e at in + e * stride:
//   down: out[i] = Σ_m a[m] · in[(2i + m) mod n], i < n/2     (n even)
//   up:   out[i] = Σ_{k ∈ {⌊i/2⌋, ⌊i/2⌋+1}} p[i − 2k] · in[k mod n], i < 2n
// A row pass is span 1, stride 1; a column pass over a plane is span W, stride W. `out` uses the
// same stride and span.
void down_pass(const float* in, int n, size_t stride, int span, float* out);
// down_pass's row pass (span 1, stride 1), the same floats in the same order of sums, for whole
// rows at a time: `scratch` holds the row's even and odd samples, the period wrapped around, so
// that consecutive outputs read consecutive samples and the sums vectorize.
void down_row(const float* in, int n, float* out, std::vector<float>& scratch);
void up_pass(const float* in, int n, size_t stride, int span, float* out);

// 2-D, separable: rows, then columns. downsample needs even W and H; the result is W/2 × H/2.
// upsample gives 2W × 2H.
Plane downsample(const Plane& plane);
Plane upsample(const Plane& plane);

enum class Basis {
  kBSpline2,  // quadratic B-spline: `levels` times down, then `levels` times up
  kSinc,      // ideal low-pass in the DFT domain: keeps |f| < fs / 2^(levels+1) on each axis
};

// up^L(down^L(plane)) in the given basis; levels 0 returns the plane unchanged. Fails when W or H
// is not a multiple of 2^levels, or levels is outside [0, 12]. Takes the plane by value: a caller
// that moves it in lets it go once downsampled.
Result<Plane> lowpass(Plane plane, Basis basis, int levels);

}  // namespace blendtile
