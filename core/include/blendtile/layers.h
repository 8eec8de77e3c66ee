// Weights of N blend layers at each pixel, and their splat (control) maps. Two ways to weigh:
// - thresholds on one map: layer i covers the map values between t(i) and t(i+1), with smooth
//   transitions of width s; with two layers the weights are exactly (1 − w, w) of blend_weight;
// - height blending of N maps, one per layer: bᵢ = max(hᵢ − max_j h_j + depth, 0), normalized.
// Weights are non-negative and sum to 1 (within float rounding). Integer splats are rounded by
// largest remainder over all N layers, so every pixel's channels sum exactly to 255 or 65535.
// Thread-safe: pure functions. Rules: the weighing functions take options that passed validate().
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "blendtile/status.h"

namespace blendtile {

inline constexpr int kMinLayers = 2;
inline constexpr int kMaxLayers = 8;
// Splat maps hold four layers a part (R, G, B, A): parts 1 and 2.
inline constexpr int kLayersPerPart = 4;

struct LayerOptions {
  int layers = 4;                  // N, kMinLayers … kMaxLayers
  std::vector<double> thresholds;  // N − 1, strictly ascending in (0, 1); empty: evenly spaced
  double softness = 0.2;           // s, in [0, 1]; 0 is a hard edge
};

// The thresholds of `layers` evenly spaced layers: i / N for i = 1 … N − 1.
std::vector<double> even_thresholds(int layers);

// Thresholds as a query or the command line gives them: comma-separated numbers. Fails
// (kMalformed, "thresholds") on an entry that is not a number, or empty (so "" too).
Result<std::vector<double>> parse_thresholds(std::string_view text);

// Fills in evenly spaced thresholds when none are given; then Ok, or the first offending
// parameter named ("layers", "thresholds", "softness").
Status resolve(LayerOptions& options);

// The N weights at map value m (out has options.layers floats).
void layer_weights(float m, const LayerOptions& options, float* out);

// Height blending's depth: in [kMinDepth, 1]. The weights take it as a float, where a smaller
// positive depth could become 0 or subnormal.
inline constexpr double kMinDepth = 1e-6;
Status validate_depth(double depth);

// The N weights of heights h (each layer's map value at one pixel).
void height_weights(std::span<const float> heights, float depth, float* out);

// Integer weights summing exactly to `scale`: each weight's share of `scale` rounded down, then
// the units left over given one each to the largest remainders, ties to the lower layer.
void quantize_weights(std::span<const float> weights, uint32_t scale, uint32_t* out);

// Which layers a splat image holds: one part of four (RGBA; layers past N are 0), or one layer
// alone as a grayscale map.
struct SplatSelection {
  int part = 1;   // 1: layers 1–4, 2: layers 5–8
  int layer = 0;  // 1 … N: that layer alone (part is then ignored); 0: a part
  int channels() const { return layer > 0 ? 1 : kLayersPerPart; }
};

// Ok, or "part" / "layer" named: part 2 needs more than four layers, layer at most N.
Status validate(const SplatSelection& selection, int layers);

// One splat row from `width` pixels of N interleaved weights: channels() values a pixel, each
// the weight itself (scale 0, for float outputs) or its quantize_weights share over `scale`
// (255, 65535), so that an 8- or 16-bit encoder gives back the integer share exactly.
void splat_row(const float* weights, int width, int layers, const SplatSelection& selection,
               uint32_t scale, float* out);

}  // namespace blendtile
