// The stochastic arrangement against the plain double-precision reference (stochastic_reference.h):
// the triangle layout exactly, near the origin and at ±2^31 and ±2^40; the vertex hash; the
// Gaussianized tiles and their inverse table; whole maps within a float-rounding tolerance; and the
// map contract: pieces join exactly, the same bytes for any thread count.
#include "blendtile/stochastic.h"

#include <gtest/gtest.h>

#include <cstring>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "blendtile/gaussian.h"
#include "blendtile/map.h"
#include "blendtile/parallel.h"
#include "blendtile/tile.h"
#include "stochastic_reference.h"
#include "test_util.h"

namespace blendtile {
namespace {

using test::RefGaussian;
using test::RefGrid;
using test::RefTriangle;

constexpr int64_t k2p31 = int64_t{1} << 31;
constexpr int64_t k2p40 = int64_t{1} << 40;

MapOptions stochastic(int width, int height, int64_t x, int64_t y, uint64_t seed, int patch = 0,
                      float sharpness = 1.0f) {
  MapOptions o{width, height, x, y, seed};
  o.arrangement = Arrangement::kStochastic;
  o.patch = patch;
  o.sharpness = sharpness;
  return o;
}

std::vector<Plane> perlin_variants(int size, int variants) {
  TileRecipe r;
  r.width = r.height = size;
  r.variants = variants;
  r.border = default_border(size, size);
  return make_tiles(r, nullptr)->variants;
}

std::vector<Plane> gravel_variants(int size, int variants) {
  const Image image = test::load_test_image("gravel.png");
  if (image.empty()) return {};
  TileRecipe r;
  r.source = SourceKind::kTexture;
  r.width = r.height = size;
  r.variants = variants;
  r.border = default_border(size, size);
  return make_tiles(r, &image)->variants;
}

bool same_bits(const Plane& a, const Plane& b) {
  return a.width() == b.width() && a.height() == b.height() &&
         std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// The reference itself, from the grid's definition: the weights are non-negative, sum to 1, and
// put the pixel where its vertices' positions say.
TEST(StochasticReference, TheTriangleHoldsThePixel) {
  for (int patch : {4, 5, 37, 64, 129}) {
    const RefGrid g(patch);
    for (int64_t y = -3 * g.row_height; y < 3 * g.row_height; ++y) {
      for (int64_t x = -2 * patch; x < 2 * patch; ++x) {
        const RefTriangle t = test::ref_triangle(g, x, y);
        double px = 0, py = 0, sum = 0;
        for (int k = 0; k < 3; ++k) {
          ASSERT_GE(t.w[k], 0.0);
          sum += t.w[k];
          px += t.w[k] * (t.c[k] * patch + t.r[k] * patch / 2.0);
          py += t.w[k] * static_cast<double>(t.r[k] * g.row_height);
        }
        ASSERT_NEAR(sum, 1.0, 1e-12);
        ASSERT_NEAR(px, static_cast<double>(x), 1e-9) << patch << " " << x << "," << y;
        ASSERT_NEAR(py, static_cast<double>(y), 1e-9) << patch << " " << x << "," << y;
      }
    }
  }
}

// Every pixel of a row as for_each_triangle_run gives it: its triangle, vertices and the integer
// numerators of u and v.
struct LayoutPixel {
  bool upper;
  int64_t c[3], r[3];
  int64_t a, b;
};

std::vector<LayoutPixel> layout_row(const MapOptions& o, const TriangleGrid& g, int row) {
  std::vector<LayoutPixel> px(o.width);
  int covered = 0;
  for_each_triangle_run(o, g, row, [&](const TriangleRun& run) {
    EXPECT_EQ(run.map_x, covered);
    EXPECT_GE(run.length, 1);
    EXPECT_EQ(run.period, 2 * int64_t{g.row_height} * g.patch);
    for (int i = 0; i < run.length; ++i) {
      LayoutPixel& p = px[run.map_x + i];
      p.upper = run.upper;
      for (int k = 0; k < 3; ++k) p.c[k] = run.vertex_c[k], p.r[k] = run.vertex_r[k];
      p.a = run.a0 + i * run.a_step;
      p.b = run.b;
    }
    covered += run.length;
  });
  EXPECT_EQ(covered, o.width);
  return px;
}

void expect_layout_matches_reference(int patch, int64_t x0, int64_t y0) {
  const TriangleGrid g = triangle_grid(patch);
  const RefGrid ref(patch);
  ASSERT_EQ(g.row_height, ref.row_height) << patch;
  const MapOptions o = stochastic(3 * patch + 7, 1, x0, y0, 0, patch);
  for (int row = 0; row < 2 * g.row_height + 3; ++row) {
    const std::vector<LayoutPixel> px = layout_row(o, g, row);
    for (int x = 0; x < o.width; ++x) {
      const RefTriangle t = test::ref_triangle(ref, x0 + x, y0 + row);
      const LayoutPixel& p = px[x];
      ASSERT_EQ(p.upper, t.upper) << patch << " at " << x0 + x << "," << y0 + row;
      ASSERT_EQ(p.a, t.u_numerator) << patch << " at " << x0 + x << "," << y0 + row;
      ASSERT_EQ(p.b, t.v_numerator) << patch << " at " << x0 + x << "," << y0 + row;
      for (int k = 0; k < 3; ++k) {
        ASSERT_EQ(p.c[k], t.c[k]) << patch << " at " << x0 + x << "," << y0 + row;
        ASSERT_EQ(p.r[k], t.r[k]) << patch << " at " << x0 + x << "," << y0 + row;
      }
    }
  }
}

TEST(Stochastic, TriangleRunsFollowTheGridsDefinition) {
  for (int patch : {4, 5, 37, 64, 201}) {
    for (int64_t x0 :
         {int64_t{0}, int64_t{-1}, int64_t{-977}, k2p31 - 50, -k2p31 - 3, k2p40 - 3000, -k2p40}) {
      for (int64_t y0 :
           {int64_t{0}, int64_t{-1}, int64_t{-555}, k2p31 - 9, -k2p31, k2p40 - 2100, -k2p40}) {
        expect_layout_matches_reference(patch, x0, y0);
      }
    }
  }
}

// A shift by a lattice vector (k·P, 2m·Hr) far from the origin gives exactly the origin's
// triangles and weights, the vertices shifted by (k − m, 2m): no drift at ±2^40.
TEST(Stochastic, TheLayoutFarAwayIsTheOriginsShifted) {
  for (int patch : {5, 64, 99}) {
    const TriangleGrid g = triangle_grid(patch);
    const int64_t lattice_y = 2 * int64_t{g.row_height};
    for (int64_t target : {k2p31, -k2p31, k2p40 - 5000, -k2p40 + 10}) {
      const int64_t k = target / patch, m = target / lattice_y;
      const MapOptions near = stochastic(4 * patch, 1, -patch, -g.row_height, 0, patch);
      MapOptions far = near;
      far.x += k * patch;
      far.y += m * lattice_y;
      for (int row = 0; row < 2 * g.row_height + 2; ++row) {
        const std::vector<LayoutPixel> a = layout_row(near, g, row), b = layout_row(far, g, row);
        for (int x = 0; x < near.width; ++x) {
          ASSERT_EQ(a[x].upper, b[x].upper);
          ASSERT_EQ(a[x].a, b[x].a) << patch << " " << target << " " << x << "," << row;
          ASSERT_EQ(a[x].b, b[x].b);
          for (int v = 0; v < 3; ++v) {
            ASSERT_EQ(b[x].c[v], a[x].c[v] + k - m);
            ASSERT_EQ(b[x].r[v], a[x].r[v] + 2 * m);
          }
        }
      }
    }
  }
}

TEST(Stochastic, TheVertexHashIsItsDefinition) {
  for (auto [w, h, k] : {std::tuple{128, 128, 1}, {128, 128, 4}, {100, 37, 7}, {4096, 2, 64}}) {
    for (uint64_t seed : {uint64_t{0}, uint64_t{1}, ~uint64_t{0}}) {
      for (int64_t c : {int64_t{0}, int64_t{-1}, int64_t{12345}, k2p40 / 3, -k2p40 / 5}) {
        for (int64_t r = -40; r < 40; ++r) {
          const StochasticVertex v = stochastic_vertex(seed, c + r, r * 977, w, h, k);
          const test::RefVertex e = test::ref_vertex(seed, c + r, r * 977, w, h, k);
          ASSERT_EQ(v.variant, e.variant);
          ASSERT_EQ(v.offset_x, e.offset_x);
          ASSERT_EQ(v.offset_y, e.offset_y);
        }
      }
    }
  }
}

TEST(Stochastic, GaussianizedTilesAreTheReferences) {
  std::vector<Plane> variants = perlin_variants(64, 3);
  // Ties: a quantized plane, whose equal values must take increasing ranks by position.
  Plane steps(64, 64);
  for (size_t i = 0; i < steps.size(); ++i) steps.data()[i] = static_cast<float>((i * 7919) % 5);
  for (const std::vector<Plane>& set : {variants, std::vector<Plane>{steps}}) {
    const GaussianTiles tiles(set);
    const RefGaussian ref(set);
    double worst = 0;
    for (int v = 0; v < tiles.count(); ++v) {
      for (size_t i = 0; i < set[v].size(); ++i) {
        worst = std::max(worst, std::fabs(tiles.gaussian(v).data()[i] - ref.gaussian[v][i]));
      }
    }
    EXPECT_LT(worst, 1e-6) << "Gaussianized samples";
    double table = 0;
    for (int i = 0; i < GaussianTiles::kTableSize; ++i) {
      table = std::max(table, std::fabs(tiles.table()[i] - ref.table[i]));
    }
    EXPECT_LT(table, 1e-6) << "inverse table";
    std::cout << "Gaussianized samples within " << worst << ", table within " << table << "\n";
  }
}

struct MapCase {
  std::string name;
  bool gravel;
  int variants;
  MapOptions options;
};

// The implementation computes in float: Gaussian samples and weights to 2^-24 relative, the
// blended g to a few of its ulps, and the table position (g + 5)·409.5 to some 6e-4 of a node
// step. Measured: under 1e-6 of the value range. 1e-5 leaves room for another order of float
// operations; a wrong vertex, weight, offset or table index misses by orders of magnitude more.
TEST(Stochastic, MapsMatchTheReference) {
  const std::vector<MapCase> cases = {
      {"perlin, one variant, default patch", false, 1, stochastic(300, 200, 0, 0, 1)},
      {"perlin, 4 variants, negative offset", false, 4, stochastic(257, 131, -1000, -77, 2)},
      {"perlin, sharpness 4, odd patch", false, 1, stochastic(200, 120, -31, 15, 3, 23, 4.0f)},
      {"perlin, sharpness 0.5", false, 3, stochastic(150, 90, 7, -300, 4, 0, 0.5f)},
      {"gravel, 4 variants, patch 37", true, 4, stochastic(300, 200, -12345, -678, 5, 37)},
      {"gravel, sharpness 2.5, at +2^31", true, 2,
       stochastic(200, 100, k2p31 - 100, k2p31 - 50, 6, 0, 2.5f)},
      {"gravel, at -2^31", true, 1, stochastic(200, 100, -k2p31 - 100, -k2p31, 7, 33)},
      {"perlin, 3 variants, at +2^40", false, 3,
       stochastic(200, 100, k2p40 - 200, k2p40 - 100, 8, 17)},
      {"perlin, at -2^40", false, 1, stochastic(200, 100, -k2p40, -k2p40, 9, 0, 1.5f)},
  };
  for (const MapCase& c : cases) {
    const std::vector<Plane> variants =
        c.gravel ? gravel_variants(128, c.variants) : perlin_variants(64, c.variants);
    ASSERT_FALSE(variants.empty());
    ASSERT_TRUE(validate(c.options, int64_t{1} << 30).ok()) << c.name;
    const Plane map = render_map(variants, c.options);
    const RefGaussian ref(variants);
    const RefGrid grid(effective_patch(c.options, ref.width, ref.height));
    const double range = ref.pooled.back() - ref.pooled.front();
    double worst = 0;
    for (int y = 0; y < c.options.height; ++y) {
      for (int x = 0; x < c.options.width; ++x) {
        const double want = test::ref_pixel(ref, grid, c.options.seed, c.options.sharpness,
                                            c.options.x + x, c.options.y + y);
        worst = std::max(worst, std::fabs(map.at(x, y) - want));
      }
    }
    std::cout << c.name << ": max |map − reference| = " << worst << " (" << worst / range
              << " of the range)\n";
    EXPECT_LE(worst, 1e-5 * range) << c.name;
  }
}

TEST(Stochastic, PiecesJoinIntoTheWhole) {
  const std::vector<Plane> variants = perlin_variants(64, 3);
  const MapOptions whole = stochastic(333, 222, -1234, -4321, 11, 29, 2.0f);
  const Plane full = render_map(variants, whole);
  const int sx = 101, sy = 150;
  for (auto [x0, y0, w, h] : {std::tuple{0, 0, sx, sy},
                              {sx, 0, whole.width - sx, sy},
                              {0, sy, sx, whole.height - sy},
                              {sx, sy, whole.width - sx, whole.height - sy},
                              {17, 33, 1, 1}}) {
    MapOptions o = whole;
    o.width = w, o.height = h, o.x += x0, o.y += y0;
    const Plane piece = render_map(variants, o);
    for (int y = 0; y < h; ++y) {
      ASSERT_EQ(std::memcmp(piece.row(y), full.row(y0 + y) + x0, w * sizeof(float)), 0)
          << "piece at " << x0 << "," << y0 << " row " << y;
    }
  }
}

TEST(Stochastic, SameBytesForAnyThreadCountAndRun) {
  const std::vector<Plane> variants = gravel_variants(128, 4);
  ASSERT_FALSE(variants.empty());
  const MapOptions o = stochastic(700, 530, -99, 12, 13, 0, 3.0f);
  set_thread_count(1);
  const Plane one = render_map(variants, o);
  for (int threads : {1, 2, 8}) {
    set_thread_count(threads);
    EXPECT_TRUE(same_bits(render_map(variants, o), one)) << threads << " threads";
  }
  set_thread_count(0);
  // Rows from a MapRows given the Gaussianized tiles made already are the same too.
  const MapRows rows(variants, o, std::make_shared<const GaussianTiles>(variants));
  Plane again(o.width, o.height);
  for (int y = 0; y < o.height; ++y) rows.row(y, again.row(y));
  EXPECT_TRUE(same_bits(again, one));
}

}  // namespace
}  // namespace blendtile
