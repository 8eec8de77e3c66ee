#include "blendtile/tile.h"

#include <string>

#include "blendtile/hash.h"
#include "blendtile/metrics.h"
#include "blendtile/periodic_component.h"
#include "blendtile/variants.h"
#include "tile_steps.h"

namespace blendtile {
namespace {

uint64_t variant_seed(uint64_t seed, int k) {
  return hash_values({0x76617269616e74ULL /* "variant" */, seed, static_cast<uint64_t>(k)});
}

// Steps 2 and 3 of the pipeline on one source tile: periodic component, then the filter.
Result<Plane> filter_source(const TileRecipe& r, const Plane& source) {
  const Plane periodic = r.periodize ? periodic_component(source) : source;
  BLENDTILE_ASSIGN_OR_RETURN(Plane low, lowpass(periodic, r.basis, r.levels));
  if (r.mode == Mode::kLowpass) return low;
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

namespace detail {

Result<ChannelTiles> channel_tiles(const TileRecipe& r, const Plane* full) {
  ChannelTiles out;
  bool larger = false;  // other crops of the texture exist
  if (full == nullptr) {
    BLENDTILE_ASSIGN_OR_RETURN(out.source, perlin_source(r, r.seed));
  } else {
    BLENDTILE_ASSIGN_OR_RETURN(out.source, fit_to_size(*full, r.width, r.height, r.fit));
    larger = r.fit == Fit::kCrop && (full->width() > r.width || full->height() > r.height);
  }

  BLENDTILE_ASSIGN_OR_RETURN(Plane tile, filter_source(r, out.source));
  out.variants.push_back(tile);
  if (r.variants > 1) {
    const Plane window = variant_window(r.width, r.height, r.border);
    for (int k = 1; k < r.variants; ++k) {
      const uint64_t vs = variant_seed(r.seed, k);
      Plane other;
      if (full == nullptr) {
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

Result<TileSet> make_tiles(const TileRecipe& r, const Image* texture) {
  BLENDTILE_RETURN_IF_ERROR(validate(r));
  if (r.source == SourceKind::kPerlin) return make_tiles(r, std::vector<Plane>());
  if (texture == nullptr || texture->empty()) {
    return Status::InvalidArgument("texture", "a texture source needs a texture");
  }
  BLENDTILE_ASSIGN_OR_RETURN(std::vector<Plane> planes, extract_planes(*texture, r.channel));
  return make_tiles(r, std::move(planes));
}

Result<TileSet> make_tiles(const TileRecipe& r, std::vector<Plane> texture_planes) {
  BLENDTILE_RETURN_IF_ERROR(validate(r));
  const bool perlin = r.source == SourceKind::kPerlin;
  if (!perlin && (texture_planes.size() != static_cast<size_t>(channel_count(r.channel)) ||
                  texture_planes[0].empty())) {
    return Status::InvalidArgument("texture", "a texture source needs a texture");
  }
  if (!perlin && channel_count(r.channel) > 1) {
    return detail::make_colour_tiles(r, texture_planes);
  }
  TileSet set;
  BLENDTILE_ASSIGN_OR_RETURN(detail::ChannelTiles made,
                             detail::channel_tiles(r, perlin ? nullptr : &texture_planes[0]));
  set.source = std::move(made.source);
  set.variants = std::move(made.variants);
  if (perlin) set.source = range_normalized(std::move(set.source));
  normalize_shared(set.variants, r.normalize, set.source);

  set.metrics.seam_score_source = seam_score(set.source);
  set.metrics.seam_score = seam_score(set.variants[0]);
  set.metrics.source_correlation = pearson_correlation(set.variants[0], set.source);
  return set;
}

}  // namespace blendtile
