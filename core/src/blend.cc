#include "blendtile/blend.h"

#include <algorithm>

#include "blendtile/periodic.h"

namespace blendtile {

Status validate(const BlendOptions& o) {
  if (!(o.threshold >= 0.0 && o.threshold <= 1.0)) {
    return Status::InvalidArgument("threshold", "must be a number in [0, 1]");
  }
  if (!(o.softness >= 0.0 && o.softness <= 1.0)) {
    return Status::InvalidArgument("softness", "must be a number in [0, 1]");
  }
  return Status::Ok();
}

float blend_weight(float m, const BlendOptions& o) {
  const float t = static_cast<float>(o.threshold);
  if (o.softness == 0.0) return m >= t ? 1.0f : 0.0f;
  const float s = static_cast<float>(o.softness);
  const float e0 = t - 0.5f * s;
  const float u = std::clamp((m - e0) / s, 0.0f, 1.0f);
  return u * u * (3.0f - 2.0f * u);
}

int blend_channels(const Image& a, const Image& b) {
  const bool alpha =
      a.channels() == 2 || a.channels() == 4 || b.channels() == 2 || b.channels() == 4;
  return alpha ? 4 : 3;
}

Image to_channels(const Image& image, int channels) {
  if (image.channels() == channels) return image;
  Image out(image.width(), image.height(), channels, 1.0f);
  const int c = image.channels();
  const bool gray = c < 3;
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      const float* in = image.pixel(x, y);
      float* o = out.pixel(x, y);
      for (int k = 0; k < 3; ++k) o[k] = gray ? in[0] : in[k];
      if (channels == 4 && (c == 2 || c == 4)) o[3] = in[c - 1];
    }
  }
  return out;
}

void blend_row(const Image& a, const Image& b, const float* map_row, int width, int64_t x0,
               int64_t y, const BlendOptions& o, float* out) {
  const int c = a.channels();
  const int ya = periodic_index(y, a.height()), yb = periodic_index(y, b.height());
  for (int i = 0; i < width; ++i, out += c) {
    const float w = blend_weight(map_row[i], o);
    const float* pa = a.pixel(periodic_index(x0 + i, a.width()), ya);
    const float* pb = b.pixel(periodic_index(x0 + i, b.width()), yb);
    for (int k = 0; k < c; ++k) out[k] = pa[k] * (1.0f - w) + pb[k] * w;
  }
}

BlendRows::BlendRows(std::span<const Plane> variants, const MapOptions& map, const Image& a,
                     const Image& b, const BlendOptions& options)
    : BlendRows(variants, map, a, b, options, nullptr) {}

BlendRows::BlendRows(std::span<const Plane> variants, const MapOptions& map, const Image& a,
                     const Image& b, const BlendOptions& options,
                     std::shared_ptr<const GaussianTiles> gaussian)
    : map_(gaussian ? MapRows(variants, map, std::move(gaussian)) : MapRows(variants, map)),
      options_(options),
      channels_(blend_channels(a, b)),
      a_(&a),
      b_(&b),
      map_row_(map.width) {
  if (a.channels() != channels_) a_ = &a_converted_.emplace(to_channels(a, channels_));
  if (b.channels() != channels_) b_ = &b_converted_.emplace(to_channels(b, channels_));
}

void BlendRows::row(int row, float* out) {
  map_.row(row, map_row_.data());
  const MapOptions& m = map_.options();
  blend_row(*a_, *b_, map_row_.data(), m.width, m.x, m.y + row, options_, out);
}

}  // namespace blendtile
