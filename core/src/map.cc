#include "blendtile/map.h"

#include <string>

#include "blendtile/hash.h"
#include "blendtile/map_layout.h"
#include "blendtile/parallel.h"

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
  const int64_t pixels = static_cast<int64_t>(o.width) * o.height;
  if (pixels > max_pixels) {
    return Status::TooLarge("width", "the map would have " + std::to_string(pixels) +
                                         " pixels; the limit is " + std::to_string(max_pixels));
  }
  return Status::Ok();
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

Plane render_map(std::span<const Plane> variants, const MapOptions& o) {
  Plane map(o.width, o.height);
  parallel_for(o.height, 64, [&](int begin, int end) {
    for (int y = begin; y < end; ++y) render_map_row(variants, o, y, map.row(y));
  });
  return map;
}

}  // namespace blendtile
