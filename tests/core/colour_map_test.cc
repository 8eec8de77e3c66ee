// Colour maps: cells are each channel's one-channel map; the stochastic arrangement's principal
// axes against a plain covariance, a colour set that is one plane in disguise against that plane's
// one-channel stochastic map, each channel's histogram against the tile's, and the same bytes for
// any thread count.
#include "blendtile/colour_map.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "blendtile/colour_encode.h"
#include "blendtile/parallel.h"
#include "blendtile/tile.h"
#include "test_util.h"

namespace blendtile {
namespace {

TileSet colour_tiles(const std::string& name, Channel channel, int size, int variants) {
  Image image = test::load_test_image(name);
  if (channel == Channel::kRgba) {  // an alpha of its own: a ramp with some of the red in it
    Image rgba(image.width(), image.height(), 4);
    for (int y = 0; y < image.height(); ++y) {
      for (int x = 0; x < image.width(); ++x) {
        std::copy_n(image.pixel(x, y), 3, rgba.pixel(x, y));
        rgba.pixel(x, y)[3] = 0.5f * image.pixel(x, y)[0] + 0.5f * y / image.height();
      }
    }
    image = rgba;
  }
  TileRecipe r;
  r.source = SourceKind::kTexture;
  r.channel = channel;
  r.width = r.height = size;
  r.variants = variants;
  r.border = size / 8;
  Result<TileSet> set = make_tiles(r, &image);
  EXPECT_TRUE(set.ok()) << set.status().ToString();
  return set.ok() ? *set : TileSet();
}

// Channel c of rows of interleaved pixels.
Plane channel_of(const ImageRows& rows, int c) {
  Plane out(rows.width, rows.height);
  std::vector<float> row(static_cast<size_t>(rows.width) * rows.channels);
  for (int y = 0; y < rows.height; ++y) {
    rows.rows(y, row.data());
    for (int x = 0; x < rows.width; ++x) out.at(x, y) = row[x * rows.channels + c];
  }
  return out;
}

TEST(ColourMap, CellsAreEachChannelsMap) {
  const TileSet set = colour_tiles("coffee.png", Channel::kRgba, 128, 3);
  const MapOptions o{300, 200, -77, 45, 9};
  const ImageRows rows = colour_map_rows(set, o);
  ASSERT_EQ(rows.channels, 4);
  for (int c = 0; c < 4; ++c) EXPECT_EQ(channel_of(rows, c), render_map(set.variants_of(c), o));
}

TEST(ColourMap, AxesAreTheCovariancesEigenvectors) {
  const TileSet set = colour_tiles("astronaut.png", Channel::kRgb, 128, 2);
  const ColourAxes axes = colour_axes(set.variants_of(0), set.variants_of(1), set.variants_of(2));
  // The covariance, plainly: two passes over every sample.
  double mean[3] = {0, 0, 0}, cov[3][3] = {}, n = 0;
  for (int c = 0; c < 3; ++c) {
    n = 0;
    for (const Plane& p : set.variants_of(c)) {
      for (float v : p.samples()) mean[c] += v, ++n;
    }
    mean[c] /= n;
    EXPECT_NEAR(axes.mean[c], mean[c], 1e-9);
  }
  for (size_t k = 0; k < set.variants.size(); ++k) {
    for (size_t i = 0; i < set.variants[k].size(); ++i) {
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) {
          cov[a][b] += (set.variants_of(a)[k].data()[i] - mean[a]) *
                       (set.variants_of(b)[k].data()[i] - mean[b]) / n;
        }
      }
    }
  }
  for (int j = 0; j < 3; ++j) {
    const double* e = axes.axis[j];
    double norm = 0;
    for (int c = 0; c < 3; ++c) norm += e[c] * e[c];
    EXPECT_NEAR(norm, 1.0, 1e-12);
    for (int c = 0; c < 3; ++c) {  // C e = λ e
      const double ce = cov[c][0] * e[0] + cov[c][1] * e[1] + cov[c][2] * e[2];
      EXPECT_NEAR(ce, axes.variance[j] * e[c], 1e-9);
    }
    for (int i = 0; i < j; ++i) {
      EXPECT_NEAR(e[0] * axes.axis[i][0] + e[1] * axes.axis[i][1] + e[2] * axes.axis[i][2], 0,
                  1e-12);
    }
    if (j > 0) EXPECT_GE(axes.variance[j - 1], axes.variance[j]);
    const int largest = static_cast<int>(
        std::max_element(e, e + 3, [](double a, double b) { return std::abs(a) < std::abs(b); }) -
        e);
    EXPECT_GT(e[largest], 0);
  }
}

// R = P, G = P/2 + 0.2, B = 0.9 − P: one plane in three channels. Its first axis is P scaled, the
// others carry nothing, so each channel of the stochastic colour map must be the same affine
// function of P's own one-channel stochastic map.
TEST(ColourMap, StochasticOfOnePlaneInColourIsThatPlanesMap) {
  const TileSet gray = colour_tiles("gravel.png", Channel::kRgb, 128, 2);
  TileSet set;
  set.colour_variants.resize(3);
  for (const Plane& p : gray.variants_of(0)) {
    Plane g = p, b = p;
    for (size_t i = 0; i < p.size(); ++i) {
      g.data()[i] = 0.5f * p.data()[i] + 0.2f;
      b.data()[i] = 0.9f - p.data()[i];
    }
    set.colour_variants[0].push_back(p);
    set.colour_variants[1].push_back(g);
    set.colour_variants[2].push_back(b);
  }
  MapOptions o{256, 192, 1000, -300, 4};
  o.arrangement = Arrangement::kStochastic;
  o.patch = 40;
  const Plane want = render_map(gray.variants_of(0), o);
  const ImageRows rows = colour_map_rows(set, o);
  const Plane r = channel_of(rows, 0), g = channel_of(rows, 1), b = channel_of(rows, 2);
  double worst = 0;
  for (size_t i = 0; i < want.size(); ++i) {
    const double p = want.data()[i];
    worst = std::max({worst, std::abs(r.data()[i] - p), std::abs(g.data()[i] - (0.5 * p + 0.2)),
                      std::abs(b.data()[i] - (0.9 - p))});
  }
  // g and b are affine in r, so two of the three colour axes hold rounding noise only: their
  // Gaussianization moves a sample by up to a few 1e-4 of the range, as the tile's last bits go.
  EXPECT_LE(worst, 1e-3);
}

// Values of pixels on one axis: e · (rgb − mean).
std::vector<float> projected(const Plane& r, const Plane& g, const Plane& b, const ColourAxes& a,
                             int j) {
  std::vector<float> out(r.size());
  for (size_t i = 0; i < r.size(); ++i) {
    out[i] = static_cast<float>(a.axis[j][0] * (r.data()[i] - a.mean[0]) +
                                a.axis[j][1] * (g.data()[i] - a.mean[1]) +
                                a.axis[j][2] * (b.data()[i] - a.mean[2]));
  }
  return out;
}

// Each principal axis (and alpha) keeps the tile's histogram as a one-channel map does (the
// method's promise, ≤ 0.02 as stochastic_quality_test.cc holds it). The channels R, G and B are
// mixes of the axes, which are decorrelated but not independent, so theirs drift more: measured
// 0.014-0.073 on these three photographs, held to ≤ 0.08.
TEST(ColourMap, StochasticKeepsEachChannelsHistogram) {
  for (const char* name : {"astronaut.png", "chelsea.png", "coffee.png"}) {
    const TileSet set = colour_tiles(name, Channel::kRgba, 128, 1);
    MapOptions o{1024, 1024, 0, 0, 1};
    o.arrangement = Arrangement::kStochastic;
    const ImageRows rows = colour_map_rows(set, o);
    Plane map[4];
    for (int c = 0; c < 4; ++c) {
      map[c] = channel_of(rows, c);
      const double ks = test::ks_distance(map[c].samples(), set.variants_of(c)[0].samples());
      std::printf("%-14s channel %d: KS distance %.4f\n", name, c, ks);
      EXPECT_LE(ks, c == 3 ? 0.02 : 0.08) << name << " channel " << c;
    }
    const auto& v = set.colour_variants;
    const ColourAxes axes = colour_axes(v[0], v[1], v[2]);
    for (int j = 0; j < 3; ++j) {
      const double ks = test::ks_distance(projected(map[0], map[1], map[2], axes, j),
                                          projected(v[0][0], v[1][0], v[2][0], axes, j));
      std::printf("%-14s axis %d: KS distance %.4f\n", name, j, ks);
      EXPECT_LE(ks, 0.02) << name << " axis " << j;
    }
  }
}

TEST(ColourMap, SameSamplesForAnyThreadCount) {
  const TileSet set = colour_tiles("chelsea.png", Channel::kRgb, 128, 2);
  for (Arrangement a : {Arrangement::kCells, Arrangement::kStochastic}) {
    MapOptions o{333, 257, -5, 7, 3};
    o.arrangement = a;
    EncodeOptions raw;
    raw.format = Format::kRaw;
    raw.bits = 32;
    std::vector<Bytes> got;
    for (int threads : {1, 2, 5}) {
      set_thread_count(threads);
      got.push_back(*encode_image_rows(colour_map_rows(set, o), raw));
    }
    set_thread_count(0);
    EXPECT_EQ(got[0], got[1]);
    EXPECT_EQ(got[0], got[2]);
  }
}

}  // namespace
}  // namespace blendtile
