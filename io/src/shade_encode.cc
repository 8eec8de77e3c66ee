#include "blendtile/shade_encode.h"

#include <algorithm>
#include <vector>

#include "blendtile/parallel.h"
#include "cells_png.h"
#include "png_bands.h"
#include "png_codec.h"
#include "shade_palette.h"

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

// A normal map at 8 bits comes in bytes (ShadeRows::rows_u8 computes them with no floats between);
// the rest in floats.
Status encode_bands(const ShadeRows& rows, const ShadeOptions& shade, const EncodeOptions& e,
                    const ByteSink& sink) {
  const MapOptions& map = rows.map();
  if (shade.function == ShadeFunction::kNormal && e.bits == 8) {
    return png_encode_row_stream(
        map.width, map.height, kShadeChannels,
        [&rows](int begin, int end, const RowBytesAt& at) { rows.rows_u8(begin, end, at); }, e,
        sink);
  }
  return png_encode_row_stream(
      map.width, map.height, kShadeChannels,
      [&rows](int begin, int end, const RowPut& put) { rows.rows(begin, end, put); }, e, sink);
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

// Whether the PNG may be indexed (ShadePalette), the colours permitting.
bool indexed_wanted(const ShadeOptions& shade, const EncodeOptions& e) {
  return shade.function != ShadeFunction::kNormal && e.format == Format::kPng &&
         !e.png_via_openimageio && e.compression >= 1 && e.bits == 8;
}

// An indexed cells map: the variants' u stored as indices and filtered once, rows copied as a
// grey map's are.
Status encode_indexed_cells(const ShadeRows& rows, const ShadePalette& palette,
                            const EncodeOptions& e, const ByteSink& sink) {
  const int tw = rows.tile_width(), th = rows.tile_height();
  const int variants = rows.variant_count();
  MapSamples t;
  t.bits = 8;
  t.pixel_bytes = 1;
  t.row_bytes = static_cast<size_t>(tw);
  t.raw.assign(variants, std::vector<uint8_t>(t.row_bytes * th));
  parallel_for(variants * th, kGrainRows, [&](int begin, int end) {
    std::vector<float> u(tw);
    for (int r = begin; r < end; ++r) {
      rows.tile_values(r / th, r % th, u.data());
      palette.store(u.data(), u.size(), t.raw[r / th].data() + t.row_bytes * (r % th));
    }
  });
  filter_cell_samples(t, th);
  return encode_cells_png_indexed(t, tw, th, palette.rgb(), rows.map(), e, sink);
}

Status encode_indexed_bands(const ShadeRows& rows, const ShadePalette& palette,
                            const EncodeOptions& e, const ByteSink& sink) {
  const PngPalette png{palette.rgb(), [&palette](const float* u, size_t n, uint8_t* out) {
                         palette.store(u, n, out);
                       }};
  return png_encode_bands(
      rows.map().width, rows.map().height, png,
      [&rows](int begin, int end, float* out) { rows.values(begin, end, out); }, e, sink);
}

}  // namespace

// Encoded by the first writer that takes the options: indexed (ShadePalette), then the cells
// fast path, then the band writer, each streamed through `streamed` (collect_streamed or
// write_streamed); else bands of rows shaded in parallel go to `in_order` one after another.
template <class Streamed, class InOrder>
auto encode_shade_with(std::span<const Plane> variants, const MapOptions& map,
                       const ShadeOptions& shade, const EncodeOptions& e,
                       std::shared_ptr<const GaussianTiles> gaussian, const Streamed& streamed,
                       const InOrder& in_order) {
  if (indexed_wanted(shade, e)) {
    const ShadePalette palette{ShadeColours(shade)};
    if (palette.fits()) {
      // Its cells are indices made here: no shaded variants.
      const ShadeRows rows(variants, map, shade, std::move(gaussian), 0);
      const int64_t tile_set =
          int64_t{rows.tile_width()} * rows.tile_height() * rows.variant_count();
      const bool cells =
          shades_from_tiles(map, tile_set) && cells_png_applies(rows.tile_width(), 1, map, e);
      return streamed([&](const ByteSink& sink) {
        return cells ? encode_indexed_cells(rows, palette, e, sink)
                     : encode_indexed_bands(rows, palette, e, sink);
      });
    }
  }
  const ShadeRows rows(variants, map, shade, std::move(gaussian));
  if (cells_apply(rows, e)) {
    return streamed([&](const ByteSink& sink) { return encode_cells(rows, e, sink); });
  }
  if (bands_apply(e)) {
    return streamed([&](const ByteSink& sink) { return encode_bands(rows, shade, e, sink); });
  }
  BandedRows bands(rows);
  return in_order([&](int y, float* out) { bands.row(y, out); });
}

Result<Bytes> encode_shade(std::span<const Plane> variants, const MapOptions& map,
                           const ShadeOptions& shade, const EncodeOptions& encode,
                           std::shared_ptr<const GaussianTiles> gaussian) {
  return encode_shade_with(
      variants, map, shade, encode, std::move(gaussian),
      [](const auto& write) { return collect_streamed(write); },
      [&](const RowSource& rows) {
        return encode_rows(map.width, map.height, kShadeChannels, rows, encode);
      });
}

Status encode_shade_to_file(const std::string& path, std::span<const Plane> variants,
                            const MapOptions& map, const ShadeOptions& shade,
                            const EncodeOptions& encode) {
  return encode_shade_with(
      variants, map, shade, encode, nullptr,
      [&](const auto& write) { return write_streamed(path, write); },
      [&](const RowSource& rows) {
        return encode_rows_to_file(path, map.width, map.height, kShadeChannels, rows, encode);
      });
}

}  // namespace blendtile
