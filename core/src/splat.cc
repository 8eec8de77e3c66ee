#include "blendtile/splat.h"

#include <algorithm>
#include <optional>

#include "blendtile/blend.h"
#include "blendtile/periodic.h"

namespace blendtile {
namespace {

std::unique_ptr<MapRows> map_rows(const MapTiles& tiles, const MapOptions& map) {
  if (map.arrangement == Arrangement::kStochastic && tiles.gaussian) {
    return std::make_unique<MapRows>(tiles.variants, map, tiles.gaussian);
  }
  return std::make_unique<MapRows>(tiles.variants, map);
}

}  // namespace

WeightRows::WeightRows(const MapTiles& tiles, const MapOptions& map, const LayerOptions& layers)
    : map_(map), layers_(layers.layers), thresholds_(layers), samples_(map.width) {
  maps_.push_back(map_rows(tiles, map));
}

WeightRows::WeightRows(std::span<const MapTiles> heights, const MapOptions& map, double depth)
    : map_(map),
      layers_(static_cast<int>(heights.size())),
      depth_(static_cast<float>(depth)),
      samples_(static_cast<size_t>(map.width) * heights.size()) {
  for (const MapTiles& t : heights) maps_.push_back(map_rows(t, map));
}

WeightRows::~WeightRows() = default;

void WeightRows::row(int row, float* out) {
  const int width = map_.width;
  if (depth_ == 0.0f) {
    maps_[0]->row(row, samples_.data());
    for (int x = 0; x < width; ++x) layer_weights(samples_[x], thresholds_, out + x * layers_);
    return;
  }
  for (int i = 0; i < layers_; ++i) maps_[i]->row(row, samples_.data() + size_t{1} * i * width);
  float h[kMaxLayers];
  for (int x = 0; x < width; ++x) {
    for (int i = 0; i < layers_; ++i) h[i] = samples_[size_t{1} * i * width + x];
    height_weights({h, static_cast<size_t>(layers_)}, depth_, out + x * layers_);
  }
}

// One layer's pixels at the blend's channels.
struct LayerBlendRows::Source {
  virtual ~Source() = default;
  virtual void row(int row, float* out) = 0;
};

namespace {

// A texture, converted to the blend's channels once and sampled periodically.
class TextureSource : public LayerBlendRows::Source {
 public:
  TextureSource(const Image& texture, int channels, const MapOptions& map) : map_(map) {
    image_ = &texture;
    if (texture.channels() != channels)
      image_ = &converted_.emplace(to_channels(texture, channels));
  }
  void row(int row, float* out) override {
    const Image& t = *image_;
    const int c = t.channels();
    const int y = periodic_index(map_.y + row, t.height());
    for (int i = 0; i < map_.width; ++i, out += c) {
      const float* p = t.pixel(periodic_index(map_.x + i, t.width()), y);
      std::copy_n(p, c, out);
    }
  }

 private:
  MapOptions map_;
  std::optional<Image> converted_;
  const Image* image_;
};

// A tile: its own map with the blend's options. Tiles are single-channel: their layer is gray
// (and opaque). The one place a tile becomes a layer's pixels.
class TileSource : public LayerBlendRows::Source {
 public:
  TileSource(const MapTiles& tiles, int channels, const MapOptions& map)
      : rows_(map_rows(tiles, map)), channels_(channels), samples_(map.width) {}
  void row(int row, float* out) override {
    rows_->row(row, samples_.data());
    for (float v : samples_) {
      out[0] = out[1] = out[2] = v;
      if (channels_ == 4) out[3] = 1.0f;
      out += channels_;
    }
  }

 private:
  std::unique_ptr<MapRows> rows_;
  int channels_;
  std::vector<float> samples_;
};

}  // namespace

int blend_channels(std::span<const BlendLayer> layers) {
  for (const BlendLayer& l : layers) {
    if (l.texture && (l.texture->channels() == 2 || l.texture->channels() == 4)) return 4;
  }
  return 3;
}

LayerBlendRows::LayerBlendRows(WeightRows& weights, std::span<const BlendLayer> layers)
    : weights_(weights),
      channels_(blend_channels(layers)),
      weight_row_(static_cast<size_t>(weights.map().width) * weights.layers()),
      layer_row_(static_cast<size_t>(weights.map().width) * channels_) {
  for (const BlendLayer& l : layers) {
    if (l.texture) {
      sources_.push_back(std::make_unique<TextureSource>(*l.texture, channels_, weights.map()));
    } else {
      sources_.push_back(std::make_unique<TileSource>(l.tile, channels_, weights.map()));
    }
  }
}

LayerBlendRows::~LayerBlendRows() = default;

void LayerBlendRows::row(int row, float* out) {
  weights_.row(row, weight_row_.data());
  const int width = weights_.map().width, n = weights_.layers(), c = channels_;
  for (int i = 0; i < n; ++i) {
    sources_[i]->row(row, layer_row_.data());
    const float* p = layer_row_.data();
    const float* w = weight_row_.data() + i;
    float* o = out;
    // Layer 0 first, then each added: with two layers a·(1 − w) + b·w, as blend_row computes it.
    if (i == 0) {
      for (int x = 0; x < width; ++x, w += n)
        for (int k = 0; k < c; ++k, ++o, ++p) *o = *p * *w;
    } else {
      for (int x = 0; x < width; ++x, w += n)
        for (int k = 0; k < c; ++k, ++o, ++p) *o += *p * *w;
    }
  }
}

SplatRows::SplatRows(WeightRows& weights, const SplatSelection& selection, uint32_t scale)
    : weights_(weights),
      selection_(selection),
      scale_(scale),
      weight_row_(static_cast<size_t>(weights.map().width) * weights.layers()) {}

void SplatRows::row(int row, float* out) {
  weights_.row(row, weight_row_.data());
  splat_row(weight_row_.data(), weights_.map().width, weights_.layers(), selection_, scale_, out);
}

uint32_t splat_scale(bool float_format, int bits) {
  if (float_format) return 0;
  return bits == 16 ? 65535 : 255;
}

}  // namespace blendtile
