// Blending two textures through a blend map (the paper's Fig. 4, docs/design.md §2.6):
// out = A·(1 − w) + B·w with w = smoothstep(t − s/2, t + s/2, M). Both textures are sampled
// periodically in the map's plane coordinates, so a blend fetched in pieces joins like its map.
// Thread-safe. Rules: blend_weight and blend_row take options that passed validate(), blend_row
// images that already have the output's channels (to_channels); neither fails nor throws.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "blendtile/map.h"
#include "blendtile/plane.h"
#include "blendtile/status.h"

namespace blendtile {

struct BlendOptions {
  double threshold = 0.5;  // t, in [0, 1]
  double softness = 0.2;   // s, in [0, 1]; 0 is a hard edge (w = M ≥ t), 1 near linear
};

Status validate(const BlendOptions& options);

// The weight of B at map value m.
float blend_weight(float m, const BlendOptions& options);

// Channels of the blend of a and b: 4 if either has alpha, else 3.
int blend_channels(const Image& a, const Image& b);

// `image` with `channels` (3 or 4) channels: gray spread to RGB, alpha 1 where there was none.
Image to_channels(const Image& image, int channels);

// One row of the blend: `width` pixels of `channels` (both a and b already have that many, see
// to_channels), for plane coordinates (x0 … x0 + width − 1, y), weights from map_row.
void blend_row(const Image& a, const Image& b, const float* map_row, int width, int64_t x0,
               int64_t y, const BlendOptions& options, float* out);

// The blend of a and b through the map of `variants` that `map` describes, a row at a time for
// encoders that stream: render_map_row, then blend_row with a and b at blend_channels(a, b)
// channels (converted once, here, when they have others). `variants`, a and b must outlive the
// object; one object per thread.
class BlendRows {
 public:
  BlendRows(std::span<const Plane> variants, const MapOptions& map, const Image& a, const Image& b,
            const BlendOptions& options);
  // The same with the variants Gaussianized already, for a stochastic map (MapRows); null makes
  // them here.
  BlendRows(std::span<const Plane> variants, const MapOptions& map, const Image& a, const Image& b,
            const BlendOptions& options, std::shared_ptr<const GaussianTiles> gaussian);
  int channels() const { return channels_; }
  // Row `row` (0 ≤ row < map.height) of the blend: map.width × channels() floats.
  void row(int row, float* out);

 private:
  MapRows map_;
  BlendOptions options_;
  int channels_;
  std::optional<Image> a_converted_, b_converted_;
  const Image* a_;
  const Image* b_;
  std::vector<float> map_row_;
};

}  // namespace blendtile
