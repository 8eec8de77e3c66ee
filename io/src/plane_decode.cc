#include "blendtile/plane_decode.h"

#include <algorithm>
#include <memory>

#include "codec_internal.h"
#include "page_populator.h"

namespace blendtile {
namespace {

constexpr int kLuma = -1;  // a plane's source: the luma, or the sample at this offset of a pixel

// Each plane's source, in extract_planes' order, for an image of `channels` channels.
std::vector<int> plane_sources(Channel channel, int channels) {
  const bool gray = channels < 3;
  auto offset = [&](Channel c) {
    switch (c) {
      case Channel::kLuma:
        return gray ? 0 : kLuma;
      case Channel::kG:
        return gray ? 0 : 1;
      case Channel::kB:
        return gray ? 0 : 2;
      case Channel::kA:
        return channels - 1;
      default:
        return 0;  // kR
    }
  };
  if (channel_count(channel) == 1) return {offset(channel)};
  std::vector<int> sources = {offset(Channel::kR), offset(Channel::kG), offset(Channel::kB)};
  if (channel == Channel::kRgba) sources.push_back(offset(Channel::kA));
  return sources;
}

// One row of a plane from `width` pixels of `channels` interleaved samples, as extract_channel
// computes it.
void convert_row(const float* in, int width, int channels, int source, float* out) {
  if (source == kLuma) {
    for (int x = 0; x < width; ++x, in += channels) {
      out[x] = 0.2126f * in[0] + 0.7152f * in[1] + 0.0722f * in[2];
    }
    return;
  }
  in += source;
  for (int x = 0; x < width; ++x, in += channels) out[x] = *in;
}

}  // namespace

Result<std::vector<Plane>> decode_planes(std::span<const unsigned char> bytes, Channel channel,
                                         std::optional<CentreCrop> crop,
                                         const DecodeOptions& options) {
  std::vector<Plane> planes;
  // Joined after the decode, before the planes go.
  std::unique_ptr<PagePopulator> populator;
  std::vector<int> sources;
  int channels = 0;
  RowWindow window;
  RowRequest request;
  request.start = [&](int width, int height, int c) -> Result<RowWindow> {
    BLENDTILE_RETURN_IF_ERROR(check_channel(c, channel));
    window = {0, width, 0, height};
    if (crop && (crop->width != width || crop->height != height)) {
      BLENDTILE_RETURN_IF_ERROR(check_crop(width, height, crop->width, crop->height));
      window.x0 = (width - crop->width) / 2;
      window.y0 = (height - crop->height) / 2;
      window.x1 = window.x0 + crop->width;
      window.y1 = window.y0 + crop->height;
    }
    channels = c;
    sources = plane_sources(channel, c);
    for (size_t i = 0; i < sources.size(); ++i) {
      // Every row of the window is written before the planes are returned; a failed decode
      // returns none of them.
      planes.push_back(Plane::uninitialized(window.x1 - window.x0, window.y1 - window.y0));
    }
    std::vector<std::span<float>> buffers;
    for (Plane& p : planes) buffers.emplace_back(p.data(), p.size());
    populator = std::make_unique<PagePopulator>(buffers);
    return window;
  };
  request.row = [&](int y, const float* samples) {
    for (size_t i = 0; i < planes.size(); ++i) {
      convert_row(samples, planes[i].width(), channels, sources[i], planes[i].row(y - window.y0));
    }
  };
  BLENDTILE_RETURN_IF_ERROR(decode_rows(bytes, options, request));
  populator.reset();
  return planes;
}

}  // namespace blendtile
