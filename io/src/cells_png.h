// The PNG of a cells map (docs/design.md §2.3) of tiles of 1–4 interleaved channels, built from
// the layout: each tile quantized and Paeth-filtered once, rows copied from tile rows, and
// deflate told at what distances the cells repeat (hinted_deflate.h), every match checked byte
// for byte. Used by grey maps (map_encode.h), colour maps (colour_encode.h) and shaded maps
// (shade_encode.h); the same decoded pixels as encoding the rendered rows. Thread-safe.
#pragma once

#include <span>

#include "blendtile/codec.h"
#include "blendtile/map.h"
#include "blendtile/map_encode.h"
#include "blendtile/status.h"
#include "png_codec.h"

namespace blendtile {

// The samples of tiles of width × height pixels of `channels` interleaved floats, as
// store_map_samples keeps a grey tile's (pixel_bytes = channels × bits / 8); `tiles` point at
// each tile's first sample. Empty unless bits is 8 or 16.
MapSamples store_cell_samples(std::span<const float* const> tiles, int width, int height,
                              int channels, int bits);

// Fills tiles.filtered with the Paeth-filtered rows of tiles.raw (each tile `height` rows of
// tiles.row_bytes, pixels of tiles.pixel_bytes), on every thread.
void filter_cell_samples(MapSamples& tiles, int height);

// Whether encode_cells_png takes a map of these options: PNG at zlib levels 1–9 and 8 or 16
// bits, cells, a tile row within deflate's window and the map at least two tiles wide.
bool cells_png_applies(int tile_width, int channels, const MapOptions& map,
                       const EncodeOptions& options);

// Filtered bytes of a map of 2–4 channels deflated as one stream, stretches of rows deflated on
// every thread and joined on byte boundaries (grey maps are one stream: their bytes predate it).
inline constexpr size_t kCellsStretchBytes = size_t{1} << 20;

// The PNG of the cells map `map` of the tiles whose samples (at options.bits) `tiles` holds,
// each tile_width × tile_height of `channels`. options passed validate(). The bytes depend on
// stretch_bytes (tests make it small), never on the thread count.
Status encode_cells_png(const MapSamples& tiles, int tile_width, int tile_height, int channels,
                        const MapOptions& map, const EncodeOptions& options, const ByteSink& sink,
                        size_t stretch_bytes = kCellsStretchBytes);

// The same of an indexed-colour PNG (colour type 3, options.bits 8): `tiles` hold one index a
// pixel into `palette`, 1–256 RGB colours of 3 bytes.
Status encode_cells_png_indexed(const MapSamples& tiles, int tile_width, int tile_height,
                                std::span<const uint8_t> palette, const MapOptions& map,
                                const EncodeOptions& options, const ByteSink& sink,
                                size_t stretch_bytes = kCellsStretchBytes);

}  // namespace blendtile
