#include "blendtile/shade_encode.h"

#include <algorithm>
#include <vector>

#include "blendtile/parallel.h"
#include "cells_png.h"
#include "png_bands.h"
#include "png_codec.h"

namespace blendtile {
namespace {

constexpr int kBandRows = 128;
constexpr int kGrainRows = 16;

// Hands encode_rows one row at a time from bands rendered ahead.
class BandedRows {
 public:
  explicit BandedRows(const ShadeRows& rows)
      : rows_(rows),
        row_floats_(static_cast<size_t>(rows.map().width) * kShadeChannels),
        band_(row_floats_ * std::min(kBandRows, rows.map().height)) {}

  void row(int y, float* out) {
    if (y < first_ || y >= first_ + kBandRows) {
      first_ = y - y % kBandRows;
      const int end = std::min(first_ + kBandRows, rows_.map().height);
      parallel_for(end - first_, kGrainRows, [&](int begin, int stop) {
        rows_.rows(first_ + begin, first_ + stop, band_.data() + row_floats_ * begin);
      });
    }
    const float* src = band_.data() + row_floats_ * (y - first_);
    std::copy(src, src + row_floats_, out);
  }

 private:
  const ShadeRows& rows_;
  size_t row_floats_;
  std::vector<float> band_;
  int first_ = -kBandRows;
};

// PNGs at zlib levels 1–9 go through the band writer (png_bands.h: rows rendered, filtered and
// deflated on every thread), as stochastic maps do; the rest stream to encode_rows.
bool bands_apply(const EncodeOptions& e) {
  return e.format == Format::kPng && !e.png_via_openimageio && e.compression >= 1 &&
         (e.bits == 8 || e.bits == 16);
}

Status encode_bands(const ShadeRows& rows, const EncodeOptions& e, const ByteSink& sink) {
  const MapOptions& map = rows.map();
  return png_encode_bands(
      map.width, map.height, kShadeChannels,
      [&rows](int begin, int end, float* out) { rows.rows(begin, end, out); }, e, sink);
}

// A cells map shaded from its shaded variants (ShadeRows::cell_tiles) is a cells map of those:
// its PNG at levels 1–9 takes the map's fast path.
bool cells_apply(const ShadeRows& rows, const EncodeOptions& e) {
  return !rows.cell_tiles().empty() &&
         cells_png_applies(rows.tile_width(), kShadeChannels, rows.map(), e);
}

Status encode_cells(const ShadeRows& rows, const EncodeOptions& e, const ByteSink& sink) {
  BLENDTILE_RETURN_IF_ERROR(validate(e, kShadeChannels));
  const std::span<const float> all = rows.cell_tiles();
  const size_t tile_floats = size_t(rows.tile_width()) * rows.tile_height() * kShadeChannels;
  std::vector<const float*> tiles;
  for (size_t at = 0; at < all.size(); at += tile_floats) tiles.push_back(all.data() + at);
  const MapSamples samples =
      store_cell_samples(tiles, rows.tile_width(), rows.tile_height(), kShadeChannels, e.bits);
  return encode_cells_png(samples, rows.tile_width(), rows.tile_height(), kShadeChannels,
                          rows.map(), e, sink);
}

}  // namespace

Result<Bytes> encode_shade(std::span<const Plane> variants, const MapOptions& map,
                           const ShadeOptions& shade, const EncodeOptions& encode,
                           std::shared_ptr<const GaussianTiles> gaussian) {
  const ShadeRows rows(variants, map, shade, std::move(gaussian));
  if (cells_apply(rows, encode)) {
    return collect_streamed([&](const ByteSink& sink) { return encode_cells(rows, encode, sink); });
  }
  if (bands_apply(encode)) {
    return collect_streamed([&](const ByteSink& sink) { return encode_bands(rows, encode, sink); });
  }
  BandedRows bands(rows);
  return encode_rows(
      map.width, map.height, kShadeChannels, [&](int y, float* out) { bands.row(y, out); }, encode);
}

Status encode_shade_to_file(const std::string& path, std::span<const Plane> variants,
                            const MapOptions& map, const ShadeOptions& shade,
                            const EncodeOptions& encode) {
  const ShadeRows rows(variants, map, shade);
  if (cells_apply(rows, encode)) {
    return write_streamed(path,
                          [&](const ByteSink& sink) { return encode_cells(rows, encode, sink); });
  }
  if (bands_apply(encode)) {
    return write_streamed(path,
                          [&](const ByteSink& sink) { return encode_bands(rows, encode, sink); });
  }
  BandedRows bands(rows);
  return encode_rows_to_file(
      path, map.width, map.height, kShadeChannels, [&](int y, float* out) { bands.row(y, out); },
      encode);
}

}  // namespace blendtile
