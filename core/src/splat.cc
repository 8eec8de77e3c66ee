#include "blendtile/splat.h"

#include <algorithm>
#include <optional>

#include "blendtile/blend.h"
#include "blendtile/colour_map.h"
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
    : map_(map),
      layers_(layers.layers),
      by_height_(false),
      thresholds_(layers),
      samples_(map.width),
      above_(static_cast<size_t>(map.width) * (layers.layers - 1)) {
  maps_.push_back(map_rows(tiles, map));
}

WeightRows::WeightRows(std::span<const MapTiles> heights, const MapOptions& map, double depth)
    : map_(map),
      layers_(static_cast<int>(heights.size())),
      by_height_(true),
      depth_(static_cast<float>(depth)),
      samples_(static_cast<size_t>(map.width) * heights.size()) {
  for (const MapTiles& t : heights) maps_.push_back(map_rows(t, map));
}

WeightRows::~WeightRows() = default;

void WeightRows::row(int row, float* out) {
  const int width = map_.width;
  if (!by_height_) {
    maps_[0]->row(row, samples_.data());
    // layer_weights over the row, threshold by threshold so that each pass vectorizes: the same
    // float operations, so the same weights.
    const int n = layers_;
    const float s = static_cast<float>(thresholds_.softness);
    for (int i = 0; i + 1 < n; ++i) {
      float* above = above_.data() + static_cast<size_t>(i) * width;
      const float t = static_cast<float>(thresholds_.thresholds[i]);
      if (thresholds_.softness == 0.0) {  // as blend_weight decides it
        for (int x = 0; x < width; ++x) above[x] = samples_[x] >= t ? 1.0f : 0.0f;
        continue;
      }
      const float e0 = t - 0.5f * s;
      for (int x = 0; x < width; ++x) {
        const float u = std::clamp((samples_[x] - e0) / s, 0.0f, 1.0f);
        above[x] = u * u * (3.0f - 2.0f * u);
      }
    }
    for (int x = 0; x < width; ++x) {
      float* w = out + static_cast<size_t>(x) * n;
      float previous = 1.0f;
      for (int i = 0; i + 1 < n; ++i) {
        const float above = std::min(previous, above_[static_cast<size_t>(i) * width + x]);
        w[i] = (i == 0 ? 1.0f - above : previous - above);
        previous = above;
      }
      w[n - 1] = previous;
    }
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
// Layer i's part of row `row`: out = p · w (the first layer) or out += p · w, w each pixel's
// weight (every `stride`-th float). Layer 0 first, then each added: with two layers
// a·(1 − w) + b·w, as blend_row computes it.
struct LayerBlendRows::Source {
  virtual ~Source() = default;
  virtual void add(int row, const float* w, int stride, bool first, float* out) = 0;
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
  void add(int row, const float* w, int stride, bool first, float* out) override {
    const Image& t = *image_;
    const int c = t.channels(), tw = t.width();
    const float* line = t.row(periodic_index(map_.y + row, t.height()));
    int tx = periodic_index(map_.x, tw);
    for (int i = 0; i < map_.width; ++i, out += c, w += stride) {
      const float* p = line + static_cast<size_t>(tx) * c;
      if (first) {
        for (int k = 0; k < c; ++k) out[k] = p[k] * *w;
      } else {
        for (int k = 0; k < c; ++k) out[k] += p[k] * *w;
      }
      if (++tx == tw) tx = 0;
    }
  }

 private:
  MapOptions map_;
  std::optional<Image> converted_;
  const Image* image_;
};

// A tile: its own map with the blend's options, in colour for a colour tile (its colour map),
// else gray; opaque unless the tile has alpha. The one place a tile becomes a layer's pixels.
class TileSource : public LayerBlendRows::Source {
 public:
  TileSource(const MapTiles& tiles, int channels, const MapOptions& map)
      : channels_(channels), width_(map.width) {
    if (tiles.colour && tiles.colour->channels() > 1) {
      colour_ = std::make_unique<ColourMapRows>(*tiles.colour, map);
      tile_channels_ = colour_->channels();
    } else {
      rows_ = map_rows(tiles, map);
    }
    samples_.resize(static_cast<size_t>(width_) * tile_channels_);
  }
  void add(int row, const float* w, int stride, bool first, float* out) override {
    if (colour_) {
      colour_->row(row, samples_.data());
    } else {
      rows_->row(row, samples_.data());
    }
    const float* s = samples_.data();
    for (int x = 0; x < width_; ++x, s += tile_channels_) {
      const float pixel[4] = {s[0], tile_channels_ > 1 ? s[1] : s[0],
                              tile_channels_ > 1 ? s[2] : s[0], tile_channels_ == 4 ? s[3] : 1.0f};
      if (first) {
        for (int k = 0; k < channels_; ++k) out[k] = pixel[k] * *w;
      } else {
        for (int k = 0; k < channels_; ++k) out[k] += pixel[k] * *w;
      }
      out += channels_;
      w += stride;
    }
  }

 private:
  std::unique_ptr<MapRows> rows_;          // a one-channel tile
  std::unique_ptr<ColourMapRows> colour_;  // a colour tile
  int channels_, width_, tile_channels_ = 1;
  std::vector<float> samples_;
};

}  // namespace

int blend_channels(std::span<const BlendLayer> layers) {
  for (const BlendLayer& l : layers) {
    if (l.texture && (l.texture->channels() == 2 || l.texture->channels() == 4)) return 4;
    if (!l.texture && l.tile.colour && l.tile.colour->channels() == 4) return 4;
  }
  return 3;
}

LayerBlendRows::LayerBlendRows(WeightRows& weights, std::span<const BlendLayer> layers)
    : weights_(weights),
      channels_(blend_channels(layers)),
      weight_row_(static_cast<size_t>(weights.map().width) * weights.layers()) {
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
  const int n = weights_.layers();
  for (int i = 0; i < n; ++i) sources_[i]->add(row, weight_row_.data() + i, n, i == 0, out);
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
