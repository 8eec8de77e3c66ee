#include "blendtile/tile.h"

#include <algorithm>
#include <cassert>
#include <string>

#include "blendtile/hash.h"
#include "blendtile/metrics.h"
#include "blendtile/parallel.h"
#include "blendtile/periodic_component.h"
#include "blendtile/tile_memory.h"
#include "blendtile/variants.h"
#include "tile_steps.h"

namespace blendtile {
namespace {

uint64_t variant_seed(uint64_t seed, int k) {
  return hash_values({0x76617269616e74ULL /* "variant" */, seed, static_cast<uint64_t>(k)});
}

// Steps 2 and 3 of the pipeline on one source tile: periodic component, then the filter. Holds
// the source, the periodic component and the filter's scratch (docs/design.md §2.10); the
// periodic component goes into the low-pass by move, so it is freed once downsampled.
Result<Plane> filter_source(const TileRecipe& r, const Plane& source) {
  if (!r.periodize && r.mode == Mode::kLowpass) return lowpass(source, r.basis, r.levels);
  Plane periodic = r.periodize ? periodic_component(source) : source;
  if (r.mode == Mode::kLowpass) return lowpass(std::move(periodic), r.basis, r.levels);
  BLENDTILE_ASSIGN_OR_RETURN(Plane low, lowpass(periodic, r.basis, r.levels));
  for (size_t i = 0; i < low.size(); ++i) low.data()[i] = periodic.data()[i] - low.data()[i];
  return low;
}

Result<Plane> perlin_source(const TileRecipe& r, uint64_t seed) {
  PerlinOptions o = r.perlin;
  o.seed = seed;
  return perlin_fbm(o, r.width, r.height);
}

Plane range_normalized(Plane p) {
  std::vector<Plane> one{std::move(p)};
  normalize_shared(one, Normalize::kRange, Plane());
  return std::move(one[0]);
}

}  // namespace

int default_border(int width, int height) { return std::max(1, std::min(width, height) / 8); }

Status validate(const TileRecipe& r) {
  if (r.width < 2 || r.width > 65536 || r.width % 2 != 0) {
    return Status::InvalidArgument(
        "width", "must be an even number from 2 to 65536, got " + std::to_string(r.width));
  }
  if (r.height < 2 || r.height > 65536 || r.height % 2 != 0) {
    return Status::InvalidArgument(
        "height", "must be an even number from 2 to 65536, got " + std::to_string(r.height));
  }
  if (r.levels < 0 || r.levels > 12) {
    return Status::InvalidArgument("levels", "must be from 0 to 12");
  }
  const int step = 1 << r.levels;
  if (r.width % step != 0 || r.height % step != 0) {
    return Status::InvalidArgument(
        "levels", "with " + std::to_string(r.levels) + " levels both sides must be multiples of " +
                      std::to_string(step) + ", got " + std::to_string(r.width) + "x" +
                      std::to_string(r.height));
  }
  if (r.variants < 1 || r.variants > 64) {
    return Status::InvalidArgument("variants", "must be from 1 to 64");
  }
  if (r.border < 1) return Status::InvalidArgument("border", "must be at least 1");
  if (r.variants > 1 && 4 * r.border > std::min(r.width, r.height)) {
    return Status::InvalidArgument("border",
                                   "with variants, at most a quarter of the tile's "
                                   "shorter side (" +
                                       std::to_string(std::min(r.width, r.height) / 4) + ")");
  }
  if (r.source == SourceKind::kPerlin) {
    if (channel_count(r.channel) > 1) {
      return Status::InvalidArgument("channel",
                                     "Perlin noise is one channel; rgb and rgba need a texture");
    }
    return validate(r.perlin);
  }
  return Status::Ok();
}

namespace {

// Planes of the tile's size that filter_source holds beside its source (docs/design.md §2.12).
double filter_planes(const TileRecipe& r) {
  // The low-pass of a plane it was given keeps every plane of the way down for the way up: the
  // input, a half and a quarter plane at one level, 1 + 1/2 + 1/4 + … < 2 planes at more; the
  // sinc basis holds a complex double spectrum (4 planes) and then the output.
  const double pyramid = r.levels == 1 ? 1.75 : 2.0;
  const double low = r.levels == 0 ? 1.0 : r.basis == Basis::kSinc ? 5.0 : pyramid;
  // The bandpass keeps the periodic component (or a copy of the source) beside its low-pass.
  return r.mode == Mode::kBandpass ? 1.0 + low : low;
}

// Planes one channel holds at its peak: the source, the filter, and with variants the ones made,
// the window and the next one's crop and filter; a histogram match copies and sorts them all.
double channel_planes(const TileRecipe& r) {
  const double k = r.variants;
  double peak = 1.0 + filter_planes(r);
  if (r.variants > 1) peak = std::max(peak, 1.0 + k + 2.0 + filter_planes(r));
  if (r.normalize == Normalize::kHistogram) peak = std::max(peak, 1.0 + k + 1.0 + 3.0 * k);
  return peak;
}

}  // namespace

size_t peak_tile_bytes(const TileRecipe& r, int source_width, int source_height) {
  const double plane = static_cast<double>(r.width) * r.height * sizeof(float);
  const bool perlin = r.source == SourceKind::kPerlin;
  const double texture_plane =
      perlin ? 0.0 : static_cast<double>(source_width) * source_height * sizeof(float);
  const bool same_size = !perlin && source_width == r.width && source_height == r.height;
  // A texture plane of another size stays beside the channel's tiles (crops, resampling); one of
  // the tile's size becomes the source.
  const double kept_texture = perlin || same_size ? 0.0 : texture_plane;
  const double resample_rows =
      r.fit == Fit::kResize && !perlin ? static_cast<double>(r.width) * source_height * 4.0 : 0.0;
  const double channel = std::max(channel_planes(r) * plane, plane + resample_rows) + kept_texture;
  const double tiles = (r.variants + 1.0) * plane;  // one channel's result: source and variants
  const int colours = channel_count(r.channel);
  if (colours == 1) return static_cast<size_t>(channel);
  // Colour: every channel's texture plane is extracted first and freed once its channel is made;
  // the channels' results, then their luma, stay.
  double peak = 0;
  for (int c = 0; c < colours; ++c) {
    const double pending = (colours - c - 1) * texture_plane;
    peak = std::max(peak, pending + c * tiles + channel);
  }
  const double result = (colours + 1) * tiles;
  if (r.normalize == Normalize::kHistogram) {
    peak = std::max(peak, colours * tiles + (1.0 + 3.0 * r.variants) * plane);
  }
  return static_cast<size_t>(std::max(peak, result));
}

namespace detail {

Result<ChannelTiles> channel_tiles(const TileRecipe& r, Plane* full) {
  ChannelTiles out;
  const bool perlin = full == nullptr;
  bool larger = false;  // other crops of the texture exist
  if (perlin) {
    BLENDTILE_ASSIGN_OR_RETURN(out.source, perlin_source(r, r.seed));
  } else if (full->width() == r.width && full->height() == r.height) {
    out.source = std::move(*full);  // the texture is the source tile: no copy
  } else {
    BLENDTILE_ASSIGN_OR_RETURN(out.source, fit_to_size(*full, r.width, r.height, r.fit));
    larger = r.fit == Fit::kCrop && (full->width() > r.width || full->height() > r.height);
  }

  out.variants.reserve(r.variants);
  BLENDTILE_ASSIGN_OR_RETURN(Plane made, filter_source(r, out.source));
  out.variants.push_back(std::move(made));
  if (r.variants > 1) {
    const Plane& tile = out.variants[0];
    const Plane window = variant_window(r.width, r.height, r.border);
    for (int k = 1; k < r.variants; ++k) {
      const uint64_t vs = variant_seed(r.seed, k);
      Plane other;
      if (perlin) {
        BLENDTILE_ASSIGN_OR_RETURN(Plane s, perlin_source(r, vs));
        BLENDTILE_ASSIGN_OR_RETURN(other, filter_source(r, s));
      } else if (larger) {
        const int x0 = static_cast<int>(vs % static_cast<uint64_t>(full->width() - r.width + 1));
        const int y0 =
            static_cast<int>((vs >> 32) % static_cast<uint64_t>(full->height() - r.height + 1));
        BLENDTILE_ASSIGN_OR_RETURN(other, filter_source(r, crop(*full, x0, y0, r.width, r.height)));
      } else {
        other = circular_shift(tile, static_cast<int>(vs % static_cast<uint64_t>(r.width)),
                               static_cast<int>((vs >> 32) % static_cast<uint64_t>(r.height)));
      }
      out.variants.push_back(mix_variant(tile, other, window));
    }
  }
  return out;
}

}  // namespace detail

bool crops_centre_only(const TileRecipe& r) {
  return r.source == SourceKind::kTexture && r.fit == Fit::kCrop && r.variants == 1;
}

Result<TileSet> make_tiles(const TileRecipe& r, const Image* texture,
                           const MakeTilesOptions& options) {
  BLENDTILE_RETURN_IF_ERROR(validate(r));
  if (r.source == SourceKind::kPerlin) return make_tiles(r, std::vector<Plane>(), options);
  if (texture == nullptr || texture->empty()) {
    return Status::InvalidArgument("texture", "a texture source needs a texture");
  }
  BLENDTILE_ASSIGN_OR_RETURN(std::vector<Plane> planes, extract_planes(*texture, r.channel));
  return make_tiles(r, std::move(planes), options);
}

Result<TileSet> make_tiles(const TileRecipe& r, std::vector<Plane> texture_planes,
                           const MakeTilesOptions& options) {
  BLENDTILE_RETURN_IF_ERROR(validate(r));
  const bool perlin = r.source == SourceKind::kPerlin;
  if (!perlin && (texture_planes.size() != static_cast<size_t>(channel_count(r.channel)) ||
                  texture_planes[0].empty())) {
    return Status::InvalidArgument("texture", "a texture source needs a texture");
  }
  if (!perlin && channel_count(r.channel) > 1) {
    BLENDTILE_ASSIGN_OR_RETURN(TileSet set,
                               detail::make_colour_tiles(r, std::move(texture_planes)));
    if (options.metrics) set.metrics = tile_metrics(set);
    return set;
  }
  TileSet set;
  BLENDTILE_ASSIGN_OR_RETURN(detail::ChannelTiles made,
                             detail::channel_tiles(r, perlin ? nullptr : &texture_planes[0]));
  texture_planes.clear();  // freed as soon as the tiles are made
  set.source = std::move(made.source);
  set.variants = std::move(made.variants);
  if (perlin) set.source = range_normalized(std::move(set.source));
  normalize_shared(set.variants, r.normalize, set.source);

  if (options.metrics) set.metrics = tile_metrics(set);
  return set;
}

TileMetrics tile_metrics(const TileSet& set) {
  assert(!set.variants.empty() && set.source.size() == set.variants[0].size());
  if (set.channels() > 1) return detail::colour_tile_metrics(set);
  // Three serial passes over whole planes, independent of each other: one task each.
  TileMetrics m;
  parallel_for(3, 1, [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      if (i == 0) m.seam_score_source = seam_score(set.source);
      if (i == 1) m.seam_score = seam_score(set.variants[0]);
      if (i == 2) m.source_correlation = pearson_correlation(set.variants[0], set.source);
    }
  });
  return m;
}

}  // namespace blendtile
