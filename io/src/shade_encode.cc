#include "blendtile/shade_encode.h"

#include <algorithm>
#include <vector>

#include "blendtile/parallel.h"

namespace blendtile {
namespace {

constexpr int kBandRows = 128;
constexpr int kGrainRows = 16;

// Hands encode_rows one row at a time from bands rendered ahead.
class BandedRows {
 public:
  explicit BandedRows(const ShadeRows& rows)
      : rows_(rows),
        row_floats_(static_cast<size_t>(rows.map().width) * kShadeChannels),
        band_(row_floats_ * std::min(kBandRows, rows.map().height)) {}

  void row(int y, float* out) {
    if (y < first_ || y >= first_ + kBandRows) {
      first_ = y - y % kBandRows;
      const int end = std::min(first_ + kBandRows, rows_.map().height);
      parallel_for(end - first_, kGrainRows, [&](int begin, int stop) {
        rows_.rows(first_ + begin, first_ + stop, band_.data() + row_floats_ * begin);
      });
    }
    const float* src = band_.data() + row_floats_ * (y - first_);
    std::copy(src, src + row_floats_, out);
  }

 private:
  const ShadeRows& rows_;
  size_t row_floats_;
  std::vector<float> band_;
  int first_ = -kBandRows;
};

}  // namespace

Result<Bytes> encode_shade(std::span<const Plane> variants, const MapOptions& map,
                           const ShadeOptions& shade, const EncodeOptions& encode,
                           std::shared_ptr<const GaussianTiles> gaussian) {
  const ShadeRows rows(variants, map, shade, std::move(gaussian));
  BandedRows bands(rows);
  return encode_rows(
      map.width, map.height, kShadeChannels, [&](int y, float* out) { bands.row(y, out); }, encode);
}

Status encode_shade_to_file(const std::string& path, std::span<const Plane> variants,
                            const MapOptions& map, const ShadeOptions& shade,
                            const EncodeOptions& encode) {
  const ShadeRows rows(variants, map, shade);
  BandedRows bands(rows);
  return encode_rows_to_file(
      path, map.width, map.height, kShadeChannels, [&](int y, float* out) { bands.row(y, out); },
      encode);
}

}  // namespace blendtile
