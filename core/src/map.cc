#include "blendtile/map.h"

#include <algorithm>
#include <string>

#include "blendtile/gaussian.h"
#include "blendtile/hash.h"
#include "blendtile/map_layout.h"
#include "blendtile/parallel.h"
#include "blendtile/stochastic.h"

namespace blendtile {

namespace {
constexpr int64_t kMaxOffset = int64_t{1} << 40;
}  // namespace

Status validate(const MapOptions& o, int64_t max_pixels) {
  if (o.width < 1) return Status::InvalidArgument("width", "must be at least 1");
  if (o.height < 1) return Status::InvalidArgument("height", "must be at least 1");
  if (o.x < -kMaxOffset || o.x > kMaxOffset) {
    return Status::InvalidArgument("x", "must be within ±2^40");
  }
  if (o.y < -kMaxOffset || o.y > kMaxOffset) {
    return Status::InvalidArgument("y", "must be within ±2^40");
  }
  if (o.arrangement == Arrangement::kCells) {
    if (o.patch != 0)
      return Status::InvalidArgument("patch", "applies to arrangement stochastic only");
    if (o.sharpness != 1.0f) {
      return Status::InvalidArgument("sharpness", "applies to arrangement stochastic only");
    }
  } else {
    if (o.patch != 0 && (o.patch < kMinPatch || o.patch > kMaxPatch)) {
      return Status::InvalidArgument("patch", "must be between " + std::to_string(kMinPatch) +
                                                  " and " + std::to_string(kMaxPatch) + " pixels");
    }
    if (!(o.sharpness >= kMinSharpness && o.sharpness <= kMaxSharpness)) {
      return Status::InvalidArgument("sharpness", "must be between 0.5 and 16");
    }
  }
  const int64_t pixels = static_cast<int64_t>(o.width) * o.height;
  if (pixels > max_pixels) {
    return Status::TooLarge("width", "the map would have " + std::to_string(pixels) +
                                         " pixels; the limit is " + std::to_string(max_pixels));
  }
  return Status::Ok();
}

const char* arrangement_name(Arrangement a) {
  return a == Arrangement::kStochastic ? "stochastic" : "cells";
}

bool arrangement_from_name(std::string_view name, Arrangement* a) {
  if (name == "cells") {
    *a = Arrangement::kCells;
  } else if (name == "stochastic") {
    *a = Arrangement::kStochastic;
  } else {
    return false;
  }
  return true;
}

Status check_stochastic_tiles(int tile_width, int tile_height, int variants) {
  const int64_t samples = int64_t{tile_width} * tile_height * variants;
  if (samples <= kMaxStochasticSamples) return Status::Ok();
  return Status::InvalidArgument(
      "arrangement",
      "stochastic maps take tile sets of at most 2^24 samples (width x height x "
      "variants); this one has " +
          std::to_string(samples));
}

int effective_patch(const MapOptions& o, int tile_width, int tile_height) {
  if (o.patch != 0) return o.patch;
  return std::max(kMinPatch, std::min(tile_width, tile_height) / 2);
}

int cell_variant(uint64_t seed, int64_t cx, int64_t cy, int variants) {
  if (variants <= 1) return 0;
  const uint64_t h = hash_values(
      {0x6d6170ULL /* "map" */, seed, static_cast<uint64_t>(cx), static_cast<uint64_t>(cy)});
  return static_cast<int>(h % static_cast<uint64_t>(variants));
}

void render_map_row(std::span<const Plane> variants, const MapOptions& o, int row, float* out) {
  const int tw = variants[0].width(), th = variants[0].height();
  const int ty = map_tile_row(o, th, row);
  for_each_cell_run(o, tw, th, static_cast<int>(variants.size()), row,
                    [&](int variant, int tx, int length, int x) {
                      std::copy_n(variants[variant].row(ty) + tx, length, out + x);
                    });
}

MapRows::MapRows(std::span<const Plane> variants, const MapOptions& o)
    : MapRows(variants, o, nullptr) {}

MapRows::MapRows(std::span<const Plane> variants, const MapOptions& o,
                 std::shared_ptr<const GaussianTiles> gaussian)
    : variants_(variants), options_(o), gaussian_(std::move(gaussian)) {
  if (options_.arrangement == Arrangement::kStochastic && gaussian_ == nullptr) {
    gaussian_ = std::make_shared<const GaussianTiles>(variants);
  }
}

MapRows::~MapRows() = default;

void MapRows::row(int row, float* out) const {
  if (options_.arrangement == Arrangement::kStochastic) {
    render_stochastic_row(*gaussian_, options_, row, out);
  } else {
    render_map_row(variants_, options_, row, out);
  }
}

Plane render_map(std::span<const Plane> variants, const MapOptions& o) {
  const MapRows rows(variants, o);
  Plane map = Plane::uninitialized(o.width, o.height);  // each row written whole
  parallel_for(o.height, 64, [&](int begin, int end) {
    for (int y = begin; y < end; ++y) rows.row(y, map.row(y));
  });
  return map;
}

}  // namespace blendtile
