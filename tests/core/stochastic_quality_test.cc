// How well stochastic maps hide the tile (issue's measures, docs/design.md §2.8): on 128² tiles of
// real textures and of Perlin noise, a 1024² map against its tile. Prints every figure (a table for
// the README) and holds the thresholds:
// - repetition: the largest normalized autocorrelation at a shift of length ≥ W/4 with both
//   components within a quarter of the map; cells with one variant score ≈ 1 (checked: it
//   validates the measure). ≤ 0.10 on photographs, ≤ 0.25 on Perlin;
// - Kolmogorov–Smirnov distance of the map's values to the tile's ≤ 0.02, standard deviation within
//   5 %, mean |gradient| within 0.85–1.2 of the tile's;
// - no visible grid: mean |gradient| within 2 px of a triangle edge over that elsewhere, 0.9–1.1.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "blendtile/map.h"
#include "blendtile/tile.h"
#include "fft.h"
#include "stochastic_reference.h"
#include "test_util.h"

namespace blendtile {
namespace {

constexpr int kTile = 128;
constexpr int kMap = 1024;

double mean_of(std::span<const float> v) {
  double s = 0;
  for (float x : v) s += x;
  return s / v.size();
}

double deviation_of(std::span<const float> v) {
  const double m = mean_of(v);
  double s = 0;
  for (float x : v) s += (x - m) * (x - m);
  return std::sqrt(s / v.size());
}

// The largest normalized autocorrelation C(d) = Σ (m(p) − μ)(m(p + d) − μ) / (n_d σ²) over the
// n_d pixel pairs the map holds (the overlap, not a wrap-around: the map is not periodic), at
// shifts |d| ≥ min_shift with |dx|, |dy| ≤ max_shift. By FFT, zero-padded so that no shift up to
// max_shift wraps.
double repetition_score(const Plane& map, int min_shift, int max_shift) {
  const int w = map.width(), h = map.height();
  const int pw = w + max_shift, ph = h + max_shift;
  const double mu = mean_of(map.samples()), sigma = deviation_of(map.samples());
  Plane padded(pw, ph, 0.0f);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) padded.at(x, y) = static_cast<float>(map.at(x, y) - mu);
  }
  internal::Spectrum s = internal::forward_dft(padded);
  for (auto& bin : s.bins) bin = std::norm(bin);
  const Plane correlation = internal::inverse_dft_real(std::move(s));
  double best = -1;
  for (int dy = -max_shift; dy <= max_shift; ++dy) {
    for (int dx = -max_shift; dx <= max_shift; ++dx) {
      if (dx * dx + dy * dy < min_shift * min_shift) continue;
      const double pairs = static_cast<double>(w - std::abs(dx)) * (h - std::abs(dy));
      best = std::max(best, correlation.at_periodic(dx, dy) / (pairs * sigma * sigma));
    }
  }
  return best;
}

// |∇| by forward differences at (x, y); periodic for a tile, inside the map for a map.
double gradient_at(const Plane& p, int x, int y) {
  const double gx = p.at_periodic(x + 1, y) - p.at(x, y);
  const double gy = p.at_periodic(x, y + 1) - p.at(x, y);
  return std::sqrt(gx * gx + gy * gy);
}

double tile_gradient(const std::vector<Plane>& variants) {
  double s = 0, n = 0;
  for (const Plane& t : variants) {
    for (int y = 0; y < t.height(); ++y) {
      for (int x = 0; x < t.width(); ++x) s += gradient_at(t, x, y), ++n;
    }
  }
  return s / n;
}

// Mean |∇| of the map overall, near triangle edges (within 2 px, from the reference's integer
// grid: vertex k's weight times the altitude from k is the distance to the edge opposite) and
// elsewhere.
struct Gradients {
  double all = 0, near_edges = 0, elsewhere = 0;
};

Gradients map_gradients(const Plane& map, const MapOptions& o, int patch) {
  const test::RefGrid grid(patch);
  const double slant = std::hypot(grid.patch / 2.0, static_cast<double>(grid.row_height));
  const double altitude[3] = {grid.patch * grid.row_height / slant,
                              grid.patch * grid.row_height / slant,
                              static_cast<double>(grid.row_height)};
  double all = 0, near = 0, far = 0, n_near = 0, n_far = 0;
  for (int y = 0; y + 1 < map.height(); ++y) {
    for (int x = 0; x + 1 < map.width(); ++x) {
      const double g = gradient_at(map, x, y);
      const test::RefTriangle t = test::ref_triangle(grid, o.x + x, o.y + y);
      double distance = 1e9;
      for (int k = 0; k < 3; ++k) distance = std::min(distance, t.w[k] * altitude[k]);
      all += g;
      (distance <= 2.0 ? near : far) += g;
      ++(distance <= 2.0 ? n_near : n_far);
    }
  }
  return {all / (n_near + n_far), near / n_near, far / n_far};
}

struct Figures {
  double repetition = 0, ks = 0, deviation = 0, gradient = 0, edges = 0;
};

Figures measure(const std::vector<Plane>& variants, const MapOptions& o) {
  const Plane map = render_map(variants, o);
  std::vector<float> tile;
  for (const Plane& v : variants) tile.insert(tile.end(), v.samples().begin(), v.samples().end());
  Figures f;
  f.repetition = repetition_score(map, kTile / 4, kMap / 4);
  f.ks = test::ks_distance(map.samples(), tile);
  f.deviation = deviation_of(map.samples()) / deviation_of(tile);
  if (o.arrangement == Arrangement::kStochastic) {
    const Gradients g = map_gradients(map, o, effective_patch(o, kTile, kTile));
    f.gradient = g.all / tile_gradient(variants);
    f.edges = g.near_edges / g.elsewhere;
  }
  return f;
}

std::vector<Plane> tiles_of(const std::string& source, int variants) {
  TileRecipe r;
  r.width = r.height = kTile;
  r.variants = variants;
  r.border = default_border(kTile, kTile);
  if (source == "perlin") return make_tiles(r, nullptr)->variants;
  const Image image = test::load_test_image(source + ".png");
  if (image.empty()) return {};
  r.source = SourceKind::kTexture;
  return make_tiles(r, &image)->variants;
}

MapOptions map_options(Arrangement arrangement) {
  MapOptions o{kMap, kMap, 0, 0, 1};
  o.arrangement = arrangement;
  return o;
}

class StochasticQuality : public ::testing::TestWithParam<const char*> {};

TEST_P(StochasticQuality, HidesTheTileAndKeepsItsHistogram) {
  const std::string source = GetParam();
  const double max_repetition = source == "perlin" ? 0.25 : 0.10;
  std::ostringstream table;
  table << std::fixed << std::setprecision(3);
  for (int variants : {1, 4}) {
    const std::vector<Plane> tiles = tiles_of(source, variants);
    ASSERT_FALSE(tiles.empty());
    const Figures cells = measure(tiles, map_options(Arrangement::kCells));
    if (variants == 1) {
      EXPECT_GT(cells.repetition, 0.99) << "plain tiling must score about 1: the measure is off";
    }
    const Figures s = measure(tiles, map_options(Arrangement::kStochastic));
    table << "| " << source << " | " << variants << " | " << cells.repetition << " | "
          << s.repetition << " | " << s.ks << " | " << s.deviation << " | " << s.gradient << " | "
          << s.edges << " |\n";
    const std::string key = source + "_k" + std::to_string(variants) + "_";
    RecordProperty(key + "cells_repetition", std::to_string(cells.repetition));
    RecordProperty(key + "repetition", std::to_string(s.repetition));
    RecordProperty(key + "ks", std::to_string(s.ks));
    RecordProperty(key + "deviation_ratio", std::to_string(s.deviation));
    RecordProperty(key + "gradient_ratio", std::to_string(s.gradient));
    RecordProperty(key + "edge_gradient_ratio", std::to_string(s.edges));
    EXPECT_LE(s.repetition, max_repetition) << variants << " variants";
    EXPECT_LE(s.ks, 0.02) << variants << " variants";
    EXPECT_NEAR(s.deviation, 1.0, 0.05) << variants << " variants";
    EXPECT_GE(s.gradient, 0.85) << variants << " variants";
    EXPECT_LE(s.gradient, 1.2) << variants << " variants";
    EXPECT_GE(s.edges, 0.9) << variants << " variants";
    EXPECT_LE(s.edges, 1.1) << variants << " variants";
  }
  std::cout << "| tile 128² | variants | cells repetition | stochastic repetition | KS | σ ratio | "
               "|∇| ratio | edge/rest |∇| |\n"
            << table.str();
}

INSTANTIATE_TEST_SUITE_P(RealAndPerlin, StochasticQuality,
                         ::testing::Values("gravel", "grass", "perlin"));

}  // namespace
}  // namespace blendtile
