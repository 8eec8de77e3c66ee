// render_stochastic_row (the fast path) against render_stochastic_row_plain (the definition),
// float for float, over tile sizes, patches, sharpness, offsets far from the origin and widths
// that leave every kind of tail.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "blendtile/gaussian.h"
#include "blendtile/map.h"
#include "blendtile/parallel.h"
#include "blendtile/stochastic.h"

namespace blendtile {
namespace {

Plane noise_plane(int w, int h, uint32_t seed) {
  Plane p(w, h);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> dist(0.0f, 1.0f);
  for (float& s : p.samples()) s = dist(rng);
  return p;
}

// Smooth and periodic: large regions of high and of low ranks, where three vertices blended
// together leave the table's range [−5, 5] and its clamps are taken.
Plane smooth_plane(int w, int h) {
  Plane p(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      p.at(x, y) = static_cast<float>(0.5 + 0.25 * std::sin(2 * M_PI * x / w) +
                                      0.25 * std::cos(2 * M_PI * y / h));
    }
  }
  return p;
}

uint32_t bits_of(float f) {
  uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b;
}

// Every row of the map from both paths; returns how many samples are the table's end values.
int expect_same_rows(const GaussianTiles& tiles, const MapOptions& m) {
  std::vector<float> fast(m.width), plain(m.width);
  int at_ends = 0;
  for (int y = 0; y < m.height; ++y) {
    render_stochastic_row(tiles, m, y, fast.data());
    render_stochastic_row_plain(tiles, m, y, plain.data());
    for (int x = 0; x < m.width; ++x) {
      if (bits_of(fast[x]) != bits_of(plain[x])) {
        ADD_FAILURE() << "x " << x << " y " << y << " of a " << m.width << "x" << m.height
                      << " map at (" << m.x << ", " << m.y << "), patch " << m.patch
                      << ", sharpness " << m.sharpness << ": " << fast[x] << " against "
                      << plain[x];
        return at_ends;
      }
      if (plain[x] == tiles.table().front() || plain[x] == tiles.table().back()) ++at_ends;
    }
  }
  return at_ends;
}

MapOptions stochastic(int w, int h, int64_t x, int64_t y, int patch, float sharpness,
                      uint64_t seed) {
  MapOptions m;
  m.width = w, m.height = h, m.x = x, m.y = y, m.seed = seed;
  m.arrangement = Arrangement::kStochastic;
  m.patch = patch, m.sharpness = sharpness;
  return m;
}

TEST(StochasticKernel, FastPathGivesThePlainFloats) {
  struct Case {
    int tile_w, tile_h, variants;
  };
  for (const Case c : {Case{128, 128, 1}, Case{37, 29, 3}, Case{5, 7, 1}, Case{200, 64, 2}}) {
    std::vector<Plane> variants;
    for (int v = 0; v < c.variants; ++v) variants.push_back(noise_plane(c.tile_w, c.tile_h, v));
    const GaussianTiles tiles(variants);
    for (const int patch : {0, 4, 5, 13, 64, 301}) {
      for (const float sharpness : {1.0f, 0.5f, 2.7f}) {
        for (const int64_t x : {int64_t{0}, int64_t{-77}, int64_t{1} << 40, -(int64_t{1} << 31)}) {
          const int64_t y = x == 0 ? 0 : -x / 3 + 11;
          for (const int w : {1, 3, 7, 8, 131}) {
            expect_same_rows(tiles, stochastic(w, 9, x, y, patch, sharpness, 42 + w));
            if (HasFailure()) return;
          }
        }
      }
    }
  }
}

TEST(StochasticKernel, FastPathGivesThePlainFloatsAtTheTableEnds) {
  const std::vector<Plane> variants = {smooth_plane(96, 96)};
  const GaussianTiles tiles(variants);
  int at_ends = 0;
  for (const float sharpness : {1.0f, 3.0f}) {
    at_ends += expect_same_rows(tiles, stochastic(300, 300, -1234, 999, 40, sharpness, 7));
    if (HasFailure()) return;
  }
  EXPECT_GT(at_ends, 0) << "no sample reached the clamps: the case tests less than it says";
}

TEST(StochasticKernel, MapIsTheSameForAnyThreadCount) {
  std::vector<Plane> variants = {noise_plane(64, 48, 1), noise_plane(64, 48, 2)};
  const MapOptions m = stochastic(333, 257, -5000, 12345, 0, 1.0f, 3);
  set_thread_count(1);
  const Plane one = render_map(variants, m);
  set_thread_count(2);
  const Plane two = render_map(variants, m);
  set_thread_count(0);
  EXPECT_TRUE(one == two);
}

}  // namespace
}  // namespace blendtile
