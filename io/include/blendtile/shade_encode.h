// Encoding a shaded map (shade.h) without it ever existing whole. A PNG at zlib levels 1–9 of a
// cells map whose rows are the shaded variants' (ShadeRows::cell_tiles) takes the map's fast path
// (io/src/cells_png.h: the shaded variants quantized and filtered once, rows copied, deflate told
// where the cells repeat); other PNGs at levels 1–9 go through the band writer stochastic maps
// use (rows shaded, Paeth-filtered and deflated on every thread); other formats and level 0 take
// bands of rows shaded in parallel and streamed to encode_rows in order. The same decoded pixels
// on every path, the same bytes for any thread count. Rules as codec.h; thread-safe.
#pragma once

#include <memory>
#include <span>
#include <string>

#include "blendtile/codec.h"
#include "blendtile/map.h"
#include "blendtile/shade.h"

namespace blendtile {

// The shaded map of `variants` that `map` describes, 3 channels, encoded as `encode` says;
// `gaussian` as MapRows takes it (null: made here when the map is stochastic).
Result<Bytes> encode_shade(std::span<const Plane> variants, const MapOptions& map,
                           const ShadeOptions& shade, const EncodeOptions& encode,
                           std::shared_ptr<const GaussianTiles> gaussian = nullptr);
Status encode_shade_to_file(const std::string& path, std::span<const Plane> variants,
                            const MapOptions& map, const ShadeOptions& shade,
                            const EncodeOptions& encode);

}  // namespace blendtile
