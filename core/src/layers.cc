#include "blendtile/layers.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>

#include "blendtile/blend.h"

namespace blendtile {

std::vector<double> even_thresholds(int layers) {
  std::vector<double> t;
  for (int i = 1; i < layers; ++i) t.push_back(static_cast<double>(i) / layers);
  return t;
}

Result<std::vector<double>> parse_thresholds(std::string_view text) {
  std::vector<double> t;
  size_t pos = 0;
  while (true) {
    const size_t comma = std::min(text.find(',', pos), text.size());
    const std::string_view part = text.substr(pos, comma - pos);
    double v = 0;
    const char* end = part.data() + part.size();
    auto [p, ec] = std::from_chars(part.data(), end, v);
    if (part.empty() || ec != std::errc() || p != end) {
      return Status::Malformed("thresholds", "must be comma-separated numbers, not '" +
                                                 std::string(part.substr(0, 40)) + "'");
    }
    t.push_back(v);
    if (comma == text.size()) return t;
    pos = comma + 1;
  }
}

Status resolve(LayerOptions& o) {
  if (o.layers < kMinLayers || o.layers > kMaxLayers) {
    return Status::InvalidArgument("layers", "must be from " + std::to_string(kMinLayers) + " to " +
                                                 std::to_string(kMaxLayers) + " layers, not " +
                                                 std::to_string(o.layers));
  }
  if (o.thresholds.empty()) o.thresholds = even_thresholds(o.layers);
  if (static_cast<int>(o.thresholds.size()) != o.layers - 1) {
    return Status::InvalidArgument(
        "thresholds", std::to_string(o.layers) + " layers need " + std::to_string(o.layers - 1) +
                          " thresholds, not " + std::to_string(o.thresholds.size()));
  }
  for (size_t i = 0; i < o.thresholds.size(); ++i) {
    const double t = o.thresholds[i];
    if (!(t > 0.0 && t < 1.0)) {
      return Status::InvalidArgument("thresholds", "each must be a number in (0, 1)");
    }
    // As floats, since the weights compare floats: ascending doubles must stay apart.
    if (i > 0 && !(static_cast<float>(t) > static_cast<float>(o.thresholds[i - 1]))) {
      return Status::InvalidArgument("thresholds", "must be strictly ascending");
    }
  }
  if (!(o.softness >= 0.0 && o.softness <= 1.0)) {
    return Status::InvalidArgument("softness", "must be a number in [0, 1]");
  }
  return Status::Ok();
}

void layer_weights(float m, const LayerOptions& o, float* out) {
  // above[i]: how far m is past threshold i, the two-layer weight of B. Each layer is the part
  // above its lower threshold and not above its upper one; kept non-increasing so no difference
  // goes negative in float.
  const int n = o.layers;
  float previous = 1.0f;
  for (int i = 0; i + 1 < n; ++i) {
    const float above = std::min(previous, blend_weight(m, {o.thresholds[i], o.softness}));
    out[i] = (i == 0 ? 1.0f - above : previous - above);
    previous = above;
  }
  out[n - 1] = previous;
}

Status validate_depth(double depth) {
  // The weights use depth as a float: a positive double can become 0 or subnormal there.
  if (!(depth >= kMinDepth && depth <= 1.0)) {
    return Status::InvalidArgument("depth", "must be a number in [1e-6, 1]");
  }
  return Status::Ok();
}

void height_weights(std::span<const float> h, float depth, float* out) {
  const float top = *std::max_element(h.begin(), h.end());
  float sum = 0.0f;
  for (size_t i = 0; i < h.size(); ++i) {
    out[i] = std::max(h[i] - top + depth, 0.0f);
    sum += out[i];
  }
  // The highest layer has weight depth > 0, so the sum is never 0.
  for (size_t i = 0; i < h.size(); ++i) out[i] /= sum;
}

void quantize_weights(std::span<const float> w, uint32_t scale, uint32_t* out) {
  const int n = static_cast<int>(w.size());
  double sum = 0.0;
  for (float v : w) sum += std::max(v, 0.0f);
  std::array<double, kMaxLayers> remainder{};
  uint32_t given = 0;
  const double per_weight = scale / sum;
  for (int i = 0; i < n; ++i) {
    const double share = std::max(w[i], 0.0f) * per_weight;
    out[i] = static_cast<uint32_t>(share);  // ≥ 0: truncation is the floor
    remainder[i] = share - out[i];
    given += out[i];
  }
  // At most n − 1 units are left (n when rounding took a share just short of the next integer):
  // each to the largest remainder not given one yet, the lower layer on a tie.
  for (int round = 0; given < scale; ++given, ++round) {
    if (round == n) {  // every layer had one: round again from the first
      round = 0;
      remainder.fill(0.0);
    }
    int best = 0;
    for (int i = 1; i < n; ++i) {
      if (remainder[i] > remainder[best]) best = i;
    }
    ++out[best];
    remainder[best] = -1.0;
  }
}

Status validate(const SplatSelection& s, int layers) {
  if (s.layer != 0) {
    if (s.layer < 1 || s.layer > layers) {
      return Status::InvalidArgument(
          "layer", "must be from 1 to the number of layers (" + std::to_string(layers) + ")");
    }
    return Status::Ok();
  }
  if (s.part < 1 || s.part > 2) return Status::InvalidArgument("part", "must be 1 or 2");
  if (s.part == 2 && layers <= kLayersPerPart) {
    return Status::InvalidArgument(
        "part", "part 2 holds layers 5-8; there are only " + std::to_string(layers) + " layers");
  }
  return Status::Ok();
}

void splat_row(const float* weights, int width, int n, const SplatSelection& s, uint32_t scale,
               float* out) {
  const int first = s.layer > 0 ? s.layer - 1 : (s.part - 1) * kLayersPerPart;
  const int count = s.channels();
  std::array<uint32_t, kMaxLayers> shares{};
  for (int x = 0; x < width; ++x, weights += n, out += count) {
    if (scale != 0) quantize_weights({weights, static_cast<size_t>(n)}, scale, shares.data());
    for (int c = 0; c < count; ++c) {
      const int layer = first + c;
      if (layer >= n) {
        out[c] = 0.0f;
      } else {
        out[c] = scale == 0 ? weights[layer]
                            : static_cast<float>(shares[layer]) / static_cast<float>(scale);
      }
    }
  }
}

}  // namespace blendtile
