// Splat maps and N-layer blends, a row at a time for encoders that stream (layers.h has the
// weights). WeightRows gives each pixel's N layer weights, from one map and thresholds or from
// one map per layer by height; LayerBlendRows weighs N layers with them. A layer is a texture,
// sampled periodically in plane coordinates, or a tile, whose own map with the blend's map
// options is the layer (in colour for a colour tile): either way a blend fetched in pieces joins
// like its map. Rules: options that passed validate()/resolve(); every span, tile set and image
// given must outlive the object; one object per thread.
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "blendtile/gaussian.h"
#include "blendtile/layers.h"
#include "blendtile/map.h"
#include "blendtile/plane.h"
#include "blendtile/tile.h"

namespace blendtile {

// A tile's variants, and their Gaussianized form for a stochastic map (null: made here). As a
// blend layer, a colour tile set (channels() 3 or 4) is given too: the layer is its colour map.
struct MapTiles {
  std::span<const Plane> variants;
  std::shared_ptr<const GaussianTiles> gaussian;
  const TileSet* colour = nullptr;
};

class WeightRows {
 public:
  // The weights of `layers` thresholds on the map of `tiles`.
  WeightRows(const MapTiles& tiles, const MapOptions& map, const LayerOptions& layers);
  // Height blending: layer i's height is the map of heights[i], each with the same options.
  WeightRows(std::span<const MapTiles> heights, const MapOptions& map, double depth);
  ~WeightRows();

  int layers() const { return layers_; }
  const MapOptions& map() const { return map_; }
  // Row `row` of the weights: map.width pixels of layers() interleaved floats.
  void row(int row, float* out);

 private:
  MapOptions map_;
  int layers_;
  bool by_height_;           // one map per layer (else thresholds on one map)
  LayerOptions thresholds_;  // one map
  float depth_ = 0.0f;       // height blending
  std::vector<std::unique_ptr<MapRows>> maps_;
  std::vector<float> samples_;  // one row of each map
  std::vector<float> above_;    // thresholds: each one's two-layer weight along the row
};

// A blend layer: a texture (sampled periodically) or a tile (mapped like the blend's map).
struct BlendLayer {
  const Image* texture = nullptr;
  MapTiles tile;  // when texture is null
};

// Channels of a blend of `layers`: 4 if any has alpha (a texture of 2 or 4 channels, an rgba
// tile), else 3.
int blend_channels(std::span<const BlendLayer> layers);

class LayerBlendRows {
 public:
  // `weights` gives one weight per layer (weights.layers() == layers.size()).
  LayerBlendRows(WeightRows& weights, std::span<const BlendLayer> layers);
  ~LayerBlendRows();
  int channels() const { return channels_; }
  // Row `row` of the blend: map.width × channels() floats, Σ layer × weight.
  void row(int row, float* out);
  struct Source;  // one layer's rows

 private:
  WeightRows& weights_;
  int channels_;
  std::vector<std::unique_ptr<Source>> sources_;
  std::vector<float> weight_row_;
};

// The splat row source: `selection` of the weights, for an 8- or 16-bit encoder (scale 255,
// 65535) or a float one (scale 0).
class SplatRows {
 public:
  SplatRows(WeightRows& weights, const SplatSelection& selection, uint32_t scale);
  int channels() const { return selection_.channels(); }
  void row(int row, float* out);

 private:
  WeightRows& weights_;
  SplatSelection selection_;
  uint32_t scale_;
  std::vector<float> weight_row_;
};

// The integer scale a splat is written at: 255 or 65535 for 8- and 16-bit integer formats, 0 for
// float ones (EXR, 32-bit TIFF, raw).
uint32_t splat_scale(bool float_format, int bits);

// Why a splat's EXR is 32-bit float only: its weights must sum to 1 within 1e-6.
inline constexpr char kSplatExrBits[] =
    "a splat's exr is 32-bit float: half precision cannot keep its weights' sum within 1e-6";

}  // namespace blendtile
