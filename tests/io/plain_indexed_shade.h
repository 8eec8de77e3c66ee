// The plain path of an indexed shade's PNG (shade_palette.h), for tests to hold the encoders to.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <span>
#include <vector>

#include "blendtile/codec.h"
#include "blendtile/shade.h"
#include "shade_palette.h"

namespace blendtile {

// The plain path of an indexed PNG (shade_palette.h): each pixel's value, rounded to its step,
// coloured by the step's palette entry.
inline Bytes plain_indexed(std::span<const Plane> tiles, const MapOptions& map,
                           const ShadeOptions& o, const EncodeOptions& e) {
  const ShadeRows each_pixel(tiles, map, o, nullptr, 0);
  const ShadePalette palette(each_pixel.colours());
  EXPECT_TRUE(palette.fits());
  return *encode_rows(
      map.width, map.height, kShadeChannels,
      [&](int y, float* row) {
        std::vector<float> u(map.width);
        each_pixel.values(y, y + 1, u.data());
        for (int x = 0; x < map.width; ++x) {
          const double v = std::clamp(double{u[x]}, 0.0, 1.0);
          const int entry = palette.index(static_cast<int>(v * ShadePalette::kSteps + 0.5));
          for (int k = 0; k < 3; ++k) row[3 * x + k] = palette.rgb()[3 * entry + k] / 255.0f;
        }
      },
      e);
}

}  // namespace blendtile
