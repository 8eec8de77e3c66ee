#include "blendtile/map_encode.h"

#include <cstring>
#include <memory>
#include <vector>

#include "cells_png.h"
#include "png_bands.h"
#include "png_codec.h"

namespace blendtile {
size_t MapSamples::bytes() const {
  size_t n = 0;
  for (size_t v = 0; v < raw.size(); ++v) n += raw[v].size() + filtered[v].size();
  return n;
}

MapSamples store_map_samples(std::span<const Plane> variants, int bits) {
  MapSamples none;
  none.bits = bits;
  if (variants.empty()) return none;
  const int tw = variants[0].width(), th = variants[0].height();
  std::vector<const float*> tiles;
  for (const Plane& v : variants) {
    if (v.width() != tw || v.height() != th) return none;
    tiles.push_back(v.data());
  }
  return store_cell_samples(tiles, tw, th, 1, bits);
}

namespace {

// `stored` are the variants' samples at e.bits, or null to make them here.
Status encode_fast(std::span<const Plane> variants, const MapSamples* stored, const MapOptions& o,
                   const EncodeOptions& e, const ByteSink& sink) {
  MapSamples made;
  if (stored == nullptr) {
    made = store_map_samples(variants, e.bits);
    stored = &made;
  }
  return encode_cells_png(*stored, variants[0].width(), variants[0].height(), 1, o, e, sink);
}

// Whether `s` have the shape store_map_samples(variants, bits) gives.
bool samples_fit(const MapSamples& s, std::span<const Plane> variants, int bits) {
  if (variants.empty() || s.bits != bits || s.raw.size() != variants.size() ||
      s.filtered.size() != variants.size()) {
    return false;
  }
  const size_t tile_bytes =
      static_cast<size_t>(variants[0].width()) * variants[0].height() * (bits / 8);
  for (size_t v = 0; v < variants.size(); ++v) {
    if (s.raw[v].size() != tile_bytes || s.filtered[v].size() != tile_bytes) return false;
  }
  return s.row_bytes == static_cast<size_t>(variants[0].width()) * (bits / 8);
}

RowSource map_rows(std::span<const Plane> variants, const MapOptions& map,
                   std::shared_ptr<const GaussianTiles> gaussian = nullptr) {
  auto rows = std::make_shared<const MapRows>(variants, map, std::move(gaussian));
  return [rows](int y, float* row) { rows->row(y, row); };
}

// Stochastic maps never repeat, so no layout hints apply: their PNGs at levels 1–9 are rendered,
// filtered and deflated in parallel bands instead (png_bands.h).
bool bands_apply(const MapOptions& map, const EncodeOptions& e) {
  return map.arrangement == Arrangement::kStochastic && e.format == Format::kPng &&
         !e.png_via_openimageio && e.compression >= 1 && (e.bits == 8 || e.bits == 16);
}

Status encode_bands(const MapRows& rows, const EncodeOptions& e, const ByteSink& sink) {
  const MapOptions& map = rows.options();
  return png_encode_bands(
      map.width, map.height, 1, [&rows](int y, float* row) { rows.row(y, row); }, e, sink);
}

// encode_map: the fast path, with `stored` samples or without (null), or the plain one.
Result<Bytes> encode_to_bytes(std::span<const Plane> variants, const MapSamples* stored,
                              const MapOptions& map, const EncodeOptions& e,
                              std::shared_ptr<const GaussianTiles> gaussian = nullptr) {
  if (bands_apply(map, e)) {
    const MapRows rows(variants, map, std::move(gaussian));
    return collect_streamed([&](const ByteSink& sink) { return encode_bands(rows, e, sink); });
  }
  if (!map_fast_path_applies(variants, map, e)) {
    return encode_rows(map.width, map.height, 1, map_rows(variants, map, std::move(gaussian)), e);
  }
  BLENDTILE_RETURN_IF_ERROR(validate(e, 1));
  return collect_streamed(
      [&](const ByteSink& sink) { return encode_fast(variants, stored, map, e, sink); });
}

}  // namespace

bool map_fast_path_applies(std::span<const Plane> variants, const MapOptions& map,
                           const EncodeOptions& e) {
  return !variants.empty() && cells_png_applies(variants[0].width(), 1, map, e);
}

Result<Bytes> encode_map(std::span<const Plane> variants, const MapOptions& map,
                         const EncodeOptions& e) {
  return encode_to_bytes(variants, nullptr, map, e);
}

Result<Bytes> encode_map(std::span<const Plane> variants, const MapSamples* stored,
                         const MapOptions& map, const EncodeOptions& e) {
  if (stored != nullptr && !samples_fit(*stored, variants, e.bits)) stored = nullptr;
  return encode_to_bytes(variants, stored, map, e);
}

Result<Bytes> encode_map(std::span<const Plane> variants, const MapSamples* stored,
                         const MapOptions& map, const EncodeOptions& e,
                         std::shared_ptr<const GaussianTiles> gaussian) {
  if (stored != nullptr && !samples_fit(*stored, variants, e.bits)) stored = nullptr;
  return encode_to_bytes(variants, stored, map, e, std::move(gaussian));
}

Status encode_map_to_file(const std::string& path, std::span<const Plane> variants,
                          const MapOptions& map, const EncodeOptions& e) {
  if (bands_apply(map, e)) {
    return write_streamed(
        path, [&](const ByteSink& sink) { return encode_bands(MapRows(variants, map), e, sink); });
  }
  if (!map_fast_path_applies(variants, map, e)) {
    return encode_rows_to_file(path, map.width, map.height, 1, map_rows(variants, map), e);
  }
  BLENDTILE_RETURN_IF_ERROR(validate(e, 1));
  return write_streamed(
      path, [&](const ByteSink& sink) { return encode_fast(variants, nullptr, map, e, sink); });
}

}  // namespace blendtile
