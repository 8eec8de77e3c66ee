// The repeatable tile pipeline (docs/design.md §2.2, §2.3): source tile R → periodic component →
// low-pass (or band-pass) in a refinable basis → variants sharing T's border band → one shared
// normalization. A TileRecipe with every field set describes a tile completely; the same recipe
// and source give byte-identical tiles on every run and thread count. Thread-safe.
#pragma once

#include <vector>

#include "blendtile/filters.h"
#include "blendtile/normalize.h"
#include "blendtile/perlin.h"
#include "blendtile/plane.h"
#include "blendtile/status.h"
#include "blendtile/texture.h"

namespace blendtile {

enum class SourceKind { kPerlin, kTexture };

enum class Mode {
  kLowpass,   // R_n = up^L(down^L(R)): the paper's tile
  kBandpass,  // R − R_n: Cook & DeRose's band-limited wavelet-noise tile
};

struct TileRecipe {
  SourceKind source = SourceKind::kPerlin;
  PerlinOptions perlin;              // kPerlin only
  Channel channel = Channel::kLuma;  // kTexture only; rgb and rgba make colour tiles
  Fit fit = Fit::kCrop;              // kTexture only
  uint64_t seed = 0;                 // Perlin gradients, and how variants are derived
  int width = 256;                   // even, 2 … 65536, a multiple of 2^levels
  int height = 256;
  bool periodize = true;  // remove the smooth component first (Moisan)
  Basis basis = Basis::kBSpline2;
  int levels = 1;  // 0: the source alone, unfiltered
  Mode mode = Mode::kLowpass;
  Normalize normalize = Normalize::kRange;
  int variants = 1;  // K ≥ 1 tiles: T and K − 1 variants
  int border = 32;   // the shared band; ≥ 1 and at most min(W, H)/4 when K > 1
};

// The default shared band of a width × height tile: min(W, H)/8, at least 1.
int default_border(int width, int height);

// Ok, or the first offending field named. Does not check the texture (make_tiles does).
Status validate(const TileRecipe& recipe);

// Of a colour tile, the worst channel's: the largest seam scores, the smallest correlation.
struct TileMetrics {
  double seam_score_source = 0;   // seam_score of the source tile R
  double seam_score = 0;          // seam_score of the tile T
  double source_correlation = 0;  // Pearson correlation of T with R
};

struct TileSet {
  // The unprocessed source tile R. For Perlin, range-normalized to [0, 1] (noise has no range of
  // its own); for a texture, the channel's values as decoded.
  Plane source;
  std::vector<Plane> variants;  // variants[0] is the tile T; all share T's border band
  TileMetrics metrics;
  // Colour tiles (channel rgb or rgba) only, else empty: channel c's (R, G, B, A) source and
  // variants, each channel made as a one-channel tile would be (docs/design.md §2.9). `source`
  // and `variants` then hold the Rec. 709 luma of the normalized channels, the scalar map a
  // blend of a colour tile goes by.
  std::vector<Plane> colour_sources;
  std::vector<std::vector<Plane>> colour_variants;

  int channels() const {
    return colour_variants.empty() ? 1 : static_cast<int>(colour_variants.size());
  }
  // Channel c's source and variants (c = 0 for a one-channel tile).
  const Plane& source_of(int c) const {
    return colour_sources.empty() ? source : colour_sources[c];
  }
  const std::vector<Plane>& variants_of(int c) const {
    return colour_variants.empty() ? variants : colour_variants[c];
  }
};

// What make_tiles computes beside the tiles.
struct MakeTilesOptions {
  // TileSet::metrics, three passes over whole planes (tile_metrics); without, they are 0.
  bool metrics = true;
};

// Runs the pipeline. `texture` must be given for SourceKind::kTexture and is ignored otherwise.
Result<TileSet> make_tiles(const TileRecipe& recipe, const Image* texture,
                           const MakeTilesOptions& options = {});

// The same from the texture's planes of recipe.channel, extract_planes(texture, channel) (empty
// for Perlin noise). Where crops_centre_only(recipe), fit_to_size's centre crop of them gives the
// same tiles as they do, so they may be decoded cropped (plane_decode.h).
Result<TileSet> make_tiles(const TileRecipe& recipe, std::vector<Plane> texture_planes,
                           const MakeTilesOptions& options = {});

// The set's metrics, as make_tiles computes them: of a colour tile, the worst channel's. `set`
// is one make_tiles made (a source and at least one variant, per channel for colour).
TileMetrics tile_metrics(const TileSet& set);

// True when the recipe uses only the centre crop of its texture's size: it crops, and has no
// variants that would crop elsewhere.
bool crops_centre_only(const TileRecipe& recipe);

}  // namespace blendtile
