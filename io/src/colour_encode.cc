#include "blendtile/colour_encode.h"

#include <algorithm>
#include <vector>

#include "blendtile/colour_map.h"
#include "blendtile/parallel.h"
#include "cells_png.h"
#include "png_codec.h"

namespace blendtile {
namespace {

ImageRows interleaved(std::vector<const Plane*> planes) {
  ImageRows out;
  out.width = planes[0]->width();
  out.height = planes[0]->height();
  out.channels = static_cast<int>(planes.size());
  out.rows = [planes = std::move(planes)](int y, float* row) {
    const size_t c_count = planes.size();
    for (size_t c = 0; c < c_count; ++c) {
      const float* in = planes[c]->row(y);
      for (int x = 0; x < planes[c]->width(); ++x) row[x * c_count + c] = in[x];
    }
  };
  return out;
}

constexpr int kBandRows = 32;

bool cells_apply(const TileSet& set, const MapOptions& map, const EncodeOptions& e) {
  return cells_png_applies(set.variants_of(0)[0].width(), set.channels(), map, e);
}

// Each variant's channels interleaved, quantized and filtered as the map's fast path keeps them.
Status encode_cells(const TileSet& set, const MapOptions& map, const EncodeOptions& e,
                    const ByteSink& sink) {
  BLENDTILE_RETURN_IF_ERROR(validate(e, set.channels()));
  const int channels = set.channels();
  const int w = set.variants_of(0)[0].width(), h = set.variants_of(0)[0].height();
  const size_t k = set.variants_of(0).size(), pixels = static_cast<size_t>(w) * h;
  std::vector<float> interleaved(pixels * channels * k);
  std::vector<const float*> tiles;
  for (size_t v = 0; v < k; ++v) {
    float* tile = interleaved.data() + pixels * channels * v;
    for (int c = 0; c < channels; ++c) {
      const float* plane = set.variants_of(c)[v].data();
      for (size_t i = 0; i < pixels; ++i) tile[i * channels + c] = plane[i];
    }
    tiles.push_back(tile);
  }
  const MapSamples samples = store_cell_samples(tiles, w, h, channels, e.bits);
  return encode_cells_png(samples, w, h, channels, map, e, sink);
}

}  // namespace

ImageRows tile_image_rows(const TileSet& set, int variant) {
  std::vector<const Plane*> planes;
  for (int c = 0; c < set.channels(); ++c) planes.push_back(&set.variants_of(c)[variant]);
  return interleaved(std::move(planes));
}

ImageRows tile_source_rows(const TileSet& set) {
  std::vector<const Plane*> planes;
  for (int c = 0; c < set.channels(); ++c) planes.push_back(&set.source_of(c));
  return interleaved(std::move(planes));
}

ImageRows colour_map_rows(const TileSet& set, const MapOptions& map) {
  auto rows = std::make_shared<const ColourMapRows>(set, map);
  ImageRows out;
  out.width = map.width;
  out.height = map.height;
  out.channels = rows->channels();
  const size_t row_floats = static_cast<size_t>(map.width) * out.channels;
  auto band = std::make_shared<std::vector<float>>();
  out.rows = [rows, band, row_floats](int y, float* row) {
    const int height = rows->options().height;
    if (y % kBandRows == 0) {
      const int n = std::min(kBandRows, height - y);
      band->resize(row_floats * n);
      parallel_for(n, 1, [&](int begin, int end) {
        for (int i = begin; i < end; ++i) rows->row(y + i, band->data() + row_floats * i);
      });
    }
    std::copy_n(band->data() + row_floats * (y % kBandRows), row_floats, row);
  };
  return out;
}

Result<Bytes> encode_colour_map(const TileSet& set, const MapOptions& map,
                                const EncodeOptions& options) {
  if (!cells_apply(set, map, options)) {
    return encode_image_rows(colour_map_rows(set, map), options);
  }
  Bytes out;
  BLENDTILE_RETURN_IF_ERROR(encode_cells(set, map, options, append_to(out)));
  return out;
}

Status encode_colour_map_to_file(const std::string& path, const TileSet& set, const MapOptions& map,
                                 const EncodeOptions& options) {
  if (!cells_apply(set, map, options)) {
    return encode_image_rows_to_file(path, colour_map_rows(set, map), options);
  }
  return write_streamed(
      path, [&](const ByteSink& sink) { return encode_cells(set, map, options, sink); });
}

Result<Bytes> encode_image_rows(const ImageRows& image, const EncodeOptions& options) {
  return encode_rows(image.width, image.height, image.channels, image.rows, options);
}

Status encode_image_rows_to_file(const std::string& path, const ImageRows& image,
                                 const EncodeOptions& options) {
  BLENDTILE_ASSIGN_OR_RETURN(Bytes bytes, encode_image_rows(image, options));
  return write_file(path, bytes);
}

}  // namespace blendtile
