// The images of a tile set of any channel count as rows for the encoders (codec.h): a tile image
// or the source, channels interleaved, and maps of colour tiles. The server and the CLI both
// encode through these, so they give the same bytes. Thread-safe; the TileSet must outlive the
// rows.
#pragma once

#include <memory>

#include "blendtile/codec.h"
#include "blendtile/map.h"
#include "blendtile/tile.h"

namespace blendtile {

struct ImageRows {
  int width = 0;
  int height = 0;
  int channels = 1;
  RowSource rows;
};

// Variant `variant` of the tile, or the source, with set.channels() channels.
ImageRows tile_image_rows(const TileSet& set, int variant);
ImageRows tile_source_rows(const TileSet& set);

// The map of a colour tile set (colour_map.h): rows rendered in parallel bands ahead of the
// encoder, the same samples for any thread count.
ImageRows colour_map_rows(const TileSet& set, const MapOptions& map);

// The map of a colour tile set encoded: a cells map's PNG at zlib levels 1–9 through the map's
// fast path (each variant's pixels quantized and filtered once, rows copied, deflate told where
// the cells repeat), the rest as encode_image_rows(colour_map_rows(set, map)) encodes them; the
// same decoded pixels either way.
Result<Bytes> encode_colour_map(const TileSet& set, const MapOptions& map,
                                const EncodeOptions& options);
Status encode_colour_map_to_file(const std::string& path, const TileSet& set, const MapOptions& map,
                                 const EncodeOptions& options);

Result<Bytes> encode_image_rows(const ImageRows& image, const EncodeOptions& options);
// Encodes the whole image first, then writes it: the same bytes as encode_image_rows.
Status encode_image_rows_to_file(const std::string& path, const ImageRows& image,
                                 const EncodeOptions& options);

}  // namespace blendtile
