// Blend maps: windows of the infinite plane made of a tile's variants, in one of two arrangements.
// `cells` (docs/design.md §2.3): the cell (cx, cy) shows variant hash(seed, cx, cy) mod K.
// `stochastic` (§2.8): a triangle grid whose vertices each show the tile at a hashed offset,
// blended so that the map keeps the tile's histogram and never repeats. Either way a map fetched in
// pieces at offsets joins exactly into the whole. Rows are rendered one at a time, for encoders
// that stream. Thread-safe.
// Rules: MapRows, render_map_row and render_map take options that passed validate() and variants
// of one size, and never fail; render_map is MapRows::row for every row, the same samples for any
// thread count.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string_view>

#include "blendtile/plane.h"
#include "blendtile/status.h"

namespace blendtile {

enum class Arrangement { kCells, kStochastic };

struct MapOptions {
  int width = 0;   // pixels, ≥ 1
  int height = 0;  // pixels, ≥ 1
  int64_t x = 0;   // the plane coordinate of the map's top-left pixel (may be negative)
  int64_t y = 0;
  uint64_t seed = 0;  // the arrangement seed
  Arrangement arrangement = Arrangement::kCells;
  // Stochastic only: the triangles' side in pixels (kMinPatch … kMaxPatch), 0 for min(W, H) / 2 of
  // the tile; and the exponent of the barycentric weights (kMinSharpness … kMaxSharpness; 1 is
  // plain barycentric, larger shows each vertex's patch over more of its triangles).
  int patch = 0;
  float sharpness = 1.0f;
};

inline constexpr int kMinPatch = 4;
inline constexpr int kMaxPatch = 16384;
inline constexpr float kMinSharpness = 0.5f;
inline constexpr float kMaxSharpness = 16.0f;

// The arrangement's name in recipes and URLs ("cells", "stochastic"), and back (false if unknown).
const char* arrangement_name(Arrangement arrangement);
bool arrangement_from_name(std::string_view name, Arrangement* arrangement);

// Ok, or the first offending field ("width", "height", "x", "y", "patch", "sharpness") named;
// width × height must stay at most max_pixels (kTooLarge). A patch or sharpness other than the
// defaults with arrangement cells is an error too: they would be silently ignored.
Status validate(const MapOptions& options, int64_t max_pixels);

// A stochastic map Gaussianizes every sample of its tile set, a sort and two copies of them: at
// most kMaxStochasticSamples (width × height × variants: 4096² × 1, 2048² × 4, 1024² × 16) keeps
// that to seconds and a few hundred MB. Ok, or kInvalidArgument naming "arrangement".
inline constexpr int64_t kMaxStochasticSamples = int64_t{1} << 24;
Status check_stochastic_tiles(int tile_width, int tile_height, int variants);

// The stochastic triangles' side for a tile of tile_width × tile_height: options.patch, or its
// default.
int effective_patch(const MapOptions& options, int tile_width, int tile_height);

// The variant of cell (cx, cy) among `variants` (≥ 1).
int cell_variant(uint64_t seed, int64_t cx, int64_t cy, int variants);

class GaussianTiles;

// The rows of a map of either arrangement. A stochastic map Gaussianizes the variants once, when
// the object is made, unless given them made already (null: make them). `variants` must outlive
// the object; row() is const and may run on many threads at once.
class MapRows {
 public:
  MapRows(std::span<const Plane> variants, const MapOptions& options);
  MapRows(std::span<const Plane> variants, const MapOptions& options,
          std::shared_ptr<const GaussianTiles> gaussian);
  ~MapRows();
  const MapOptions& options() const { return options_; }
  // Writes row `row` (0 ≤ row < height) of the map: options.width samples.
  void row(int row, float* out) const;

 private:
  std::span<const Plane> variants_;
  MapOptions options_;
  std::shared_ptr<const GaussianTiles> gaussian_;  // stochastic only
};

// Row `row` of a cells map (options.arrangement must be kCells): options.width samples. All
// variants share one size.
void render_map_row(std::span<const Plane> variants, const MapOptions& options, int row,
                    float* out);

Plane render_map(std::span<const Plane> variants, const MapOptions& options);

}  // namespace blendtile
