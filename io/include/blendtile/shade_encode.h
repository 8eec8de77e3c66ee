// Encoding a shaded map (shade.h) without it ever existing whole. An 8-bit PNG at zlib levels
// 1–9 of ramp, marble, wood or clouds is indexed where the ramp's colours fit a palette
// (io/src/shade_palette.h: one byte a pixel, each within two levels of the RGB PNG's), a cells
// map's through the map's fast path (io/src/cells_png.h: the variants' indices stored and
// filtered once, rows copied, deflate told where the cells repeat), a stochastic map's through the
// band writer (io/src/png_bands.h: rows of values, indexed, Paeth-filtered and deflated on every
// thread). Other PNGs at levels 1–9 take the same two paths in RGB (of a cells map whose rows are
// the shaded variants', ShadeRows::cell_tiles, the shaded variants quantized and filtered once);
// other formats and level 0 take bands of rows shaded in parallel and streamed to encode_rows in
// order. The same decoded pixels on every RGB path, the same bytes for any thread count. Rules as
// codec.h; thread-safe.
#pragma once

#include <memory>
#include <span>
#include <string>

#include "blendtile/codec.h"
#include "blendtile/map.h"
#include "blendtile/shade.h"

namespace blendtile {

// The shaded map of `variants` that `map` describes, 3 channels (or indexed), encoded as `encode`
// says;
// `gaussian` as MapRows takes it (null: made here when the map is stochastic).
Result<Bytes> encode_shade(std::span<const Plane> variants, const MapOptions& map,
                           const ShadeOptions& shade, const EncodeOptions& encode,
                           std::shared_ptr<const GaussianTiles> gaussian = nullptr);
Status encode_shade_to_file(const std::string& path, std::span<const Plane> variants,
                            const MapOptions& map, const ShadeOptions& shade,
                            const EncodeOptions& encode);

}  // namespace blendtile
