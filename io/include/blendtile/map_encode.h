// Encoding a blend map (map.h) straight from its tiles. A map is its tiles' rows over and over,
// and the layout says where each repeat is; a generic encoder searches for what is known. For PNG
// at zlib levels 1–9 the fast path quantizes each variant once, builds each row by copying tile
// rows (Paeth-filtered), and deflates it with matches at the distances the cells give, each checked
// byte for byte (hinted_deflate.h): its cost follows the tile's pixels more than the map's. Other
// formats, level 0, maps narrower than two tiles and tiles wider than deflate's window take the
// plain path, encode_rows over render_map_row, which a test holds the fast path to (the same
// decoded pixels). Stochastic maps never repeat: their PNGs at levels 1–9 are rendered, filtered
// and deflated in parallel bands instead (png_bands.h: Huffman codes alone, and from level 2
// libdeflate's search where it does better), the same decoded pixels as the plain path and the
// same bytes for any thread count. Rules as codec.h; thread-safe.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "blendtile/codec.h"
#include "blendtile/map.h"
#include "blendtile/plane.h"
#include "blendtile/status.h"

namespace blendtile {

// The map of `variants` (≥ 1, one size) that `map` describes, encoded as `options` say.
Result<Bytes> encode_map(std::span<const Plane> variants, const MapOptions& map,
                         const EncodeOptions& options);
Status encode_map_to_file(const std::string& path, std::span<const Plane> variants,
                          const MapOptions& map, const EncodeOptions& options);

// The variants' samples as the fast path stores them in a PNG map of `bits` (8 or 16): quantized,
// big-endian, and each tile row Paeth-filtered within its tile (right for every pixel whose
// neighbours are in its own cell). Made once per tile set and depth, they spare each map of it
// that work: a fifth of a 512² map of a 256² tile.
struct MapSamples {
  int bits = 8;
  size_t pixel_bytes = 1;
  size_t row_bytes = 0;
  std::vector<std::vector<uint8_t>> raw, filtered;  // one per variant, row after row

  size_t bytes() const;  // what the rows hold
};
// Empty (no rows, which no map uses) unless bits is 8 or 16 and the variants are one size.
MapSamples store_map_samples(std::span<const Plane> variants, int bits);

// encode_map of `variants` with `stored` samples of them (store_map_samples; a server keeps them
// with its tiles), used when they are of options.bits and ignored when null or not: the same
// bytes either way.
Result<Bytes> encode_map(std::span<const Plane> variants, const MapSamples* stored,
                         const MapOptions& map, const EncodeOptions& options);

// encode_map with the variants Gaussianized already (a server keeps them with its tiles), used by
// a stochastic map and ignored when null: the same bytes either way.
Result<Bytes> encode_map(std::span<const Plane> variants, const MapSamples* stored,
                         const MapOptions& map, const EncodeOptions& options,
                         std::shared_ptr<const GaussianTiles> gaussian);

// Whether encode_map takes the fast path for these arguments.
bool map_fast_path_applies(std::span<const Plane> variants, const MapOptions& map,
                           const EncodeOptions& options);

}  // namespace blendtile
