#include "blendtile/tile.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "blendtile/metrics.h"
#include "blendtile/periodic_component.h"
#include "reference.h"
#include "test_util.h"

namespace blendtile {
namespace {

using test::load_test_image;
using test::max_abs_diff;

TileRecipe texture_recipe(int size) {
  TileRecipe r;
  r.source = SourceKind::kTexture;
  r.width = r.height = size;
  r.border = default_border(size, size);
  return r;
}

// The paper's method (no periodic component, one level, raw values), written independently.
Plane paper_reference(const Plane& r) {
  return test::reference_upsample(test::reference_downsample(r));
}

class RealImage : public ::testing::TestWithParam<std::string> {};

// The seam score a default tile must reach. One known hard case is held to a looser bound: the
// 256² centre crop of rocket.jpg cuts the launch tower's lattice at its left edge while the rest of
// the crop is flat sky, so the wrap-around pairs stay busier than the average interior pair even
// after the mismatch is removed (source 15.1 → about 1.8).
double seam_bound(const std::string& image, int size) {
  return image == "rocket.jpg" && size == 256 ? 2.0 : 1.3;
}

TEST_P(RealImage, DefaultTileHasNoSeam) {
  const Image image = load_test_image(GetParam());
  ASSERT_FALSE(image.empty());
  for (int size : {256, 128}) {
    Result<TileSet> set = make_tiles(texture_recipe(size), &image);
    ASSERT_TRUE(set.ok()) << set.status().ToString();
    const TileMetrics& m = set->metrics;
    std::printf(
        "  %-14s %dx%d  seam_score_source %6.2f  seam_score %.3f  source_correlation %.3f\n",
        GetParam().c_str(), size, size, m.seam_score_source, m.seam_score, m.source_correlation);
    EXPECT_GT(m.seam_score_source, 1.5) << "the crop should have a visible edge mismatch";
    EXPECT_LE(m.seam_score, seam_bound(GetParam(), size));
    EXPECT_NEAR(m.seam_score, seam_score(set->variants[0]), 1e-12);
    EXPECT_GT(m.source_correlation, 0.6) << "the tile should keep the source's features";
  }
}

TEST_P(RealImage, SincBasisHasNoSeamEither) {
  const Image image = load_test_image(GetParam());
  ASSERT_FALSE(image.empty());
  TileRecipe r = texture_recipe(256);
  r.basis = Basis::kSinc;
  Result<TileSet> set = make_tiles(r, &image);
  ASSERT_TRUE(set.ok());
  EXPECT_LE(set->metrics.seam_score, seam_bound(GetParam(), 256));
}

TEST_P(RealImage, PaperModeMatchesIndependentImplementation) {
  const Image image = load_test_image(GetParam());
  ASSERT_FALSE(image.empty());
  TileRecipe r = texture_recipe(64);
  r.periodize = false;
  r.normalize = Normalize::kNone;
  r.levels = 1;
  Result<TileSet> set = make_tiles(r, &image);
  ASSERT_TRUE(set.ok());
  EXPECT_LT(max_abs_diff(set->variants[0], paper_reference(set->source)), 1e-4);
}

INSTANTIATE_TEST_SUITE_P(Images, RealImage, ::testing::ValuesIn(test::real_images()),
                         [](const auto& info) {
                           return info.param.substr(0, info.param.find('.'));
                         });

TEST(Tile, BandpassIsPeriodicPartMinusLowpass) {
  const Image image = load_test_image("gravel.png");
  ASSERT_FALSE(image.empty());
  TileRecipe r = texture_recipe(128);
  r.normalize = Normalize::kNone;
  const TileSet low = *make_tiles(r, &image);
  r.mode = Mode::kBandpass;
  const TileSet band = *make_tiles(r, &image);
  Plane sum = low.variants[0];
  for (size_t i = 0; i < sum.size(); ++i) sum.data()[i] += band.variants[0].data()[i];
  EXPECT_LT(max_abs_diff(sum, periodic_component(low.source)), 1e-5);
}

TEST(Tile, LevelsZeroWithoutPeriodizeIsTheSource) {
  const Image image = load_test_image("coffee.png");
  ASSERT_FALSE(image.empty());
  TileRecipe r = texture_recipe(128);
  r.levels = 0;
  r.periodize = false;
  r.normalize = Normalize::kNone;
  const TileSet set = *make_tiles(r, &image);
  EXPECT_EQ(set.variants[0], set.source);
  // The source is the centre crop of the luma.
  const Plane luma = *extract_channel(image, Channel::kLuma);
  EXPECT_EQ(set.source, crop(luma, (600 - 128) / 2, (400 - 128) / 2, 128, 128));
}

TEST(Tile, MetricsAreLeftOutOnlyWhenAskedAndMadeLaterAlike) {
  const Image image = load_test_image("astronaut.png");
  ASSERT_FALSE(image.empty());
  for (Channel channel : {Channel::kLuma, Channel::kRgb}) {
    TileRecipe r = texture_recipe(128);
    r.channel = channel;
    r.variants = 2;
    const TileSet with = *make_tiles(r, &image);
    const TileSet without = *make_tiles(r, &image, {.metrics = false});
    EXPECT_GT(with.metrics.seam_score_source, 0.0);
    EXPECT_GT(with.metrics.source_correlation, 0.0);
    EXPECT_EQ(without.metrics.seam_score, 0.0);
    EXPECT_EQ(without.metrics.seam_score_source, 0.0);
    EXPECT_EQ(without.variants, with.variants);  // the tiles are the same either way
    EXPECT_EQ(without.colour_variants, with.colour_variants);
    const TileMetrics later = tile_metrics(without);
    EXPECT_EQ(later.seam_score_source, with.metrics.seam_score_source);
    EXPECT_EQ(later.seam_score, with.metrics.seam_score);
    EXPECT_EQ(later.source_correlation, with.metrics.source_correlation);
    // And they are what the metrics' own functions say of the planes (of luma: one channel).
    if (channel == Channel::kLuma) {
      EXPECT_EQ(later.seam_score, seam_score(with.variants[0]));
      EXPECT_EQ(later.source_correlation, pearson_correlation(with.variants[0], with.source));
    }
  }
}

TEST(Tile, RangeNormalizationSpansZeroToOne) {
  const TileSet set = *make_tiles(TileRecipe(), nullptr);
  const auto [lo, hi] =
      std::minmax_element(set.variants[0].samples().begin(), set.variants[0].samples().end());
  EXPECT_EQ(*lo, 0.0f);
  EXPECT_EQ(*hi, 1.0f);
}

TEST(Tile, HistogramNormalizationMatchesTheSourceDistribution) {
  const Image image = load_test_image("brick.png");
  ASSERT_FALSE(image.empty());
  TileRecipe r = texture_recipe(128);
  r.normalize = Normalize::kHistogram;
  const TileSet set = *make_tiles(r, &image);
  Samples<float> a = set.variants[0].samples(), b = set.source.samples();
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  double mean_diff = 0;
  for (size_t i = 0; i < a.size(); ++i) mean_diff += std::fabs(a[i] - b[i]);
  mean_diff /= a.size();
  EXPECT_LT(mean_diff, 2.0 / 255.0);
  // The share of pixels over a threshold is kept: that is what histogram matching is for.
  auto above = [](const Samples<float>& v) {
    return std::count_if(v.begin(), v.end(), [](float x) { return x > 0.5f; }) / double(v.size());
  };
  EXPECT_NEAR(above(a), above(b), 0.01);
}

TEST(Tile, PerlinSourceIsNormalizedForViewing) {
  const TileSet set = *make_tiles(TileRecipe(), nullptr);
  const auto [lo, hi] =
      std::minmax_element(set.source.samples().begin(), set.source.samples().end());
  EXPECT_EQ(*lo, 0.0f);
  EXPECT_EQ(*hi, 1.0f);
  EXPECT_LT(set.metrics.seam_score_source, 1.3);  // Perlin noise is periodic to begin with
}

TEST(Tile, RejectsBadRecipesWithTheFieldNamed) {
  auto field_of = [](TileRecipe r) { return validate(r).field(); };
  TileRecipe r;
  r.width = 255;
  EXPECT_EQ(field_of(r), "width");
  r = {};
  r.height = 0;
  EXPECT_EQ(field_of(r), "height");
  r = {};
  r.width = 100;  // 100 is not a multiple of 2^3
  r.levels = 3;
  EXPECT_EQ(field_of(r), "levels");
  r = {};
  r.variants = 0;
  EXPECT_EQ(field_of(r), "variants");
  r = {};
  r.variants = 2;
  r.border = 65;
  EXPECT_EQ(field_of(r), "border");
  r = {};
  r.perlin.octaves = 0;
  EXPECT_EQ(field_of(r), "octaves");
  r = texture_recipe(64);
  EXPECT_EQ(make_tiles(r, nullptr).status().field(), "texture");
}

TEST(Tile, CropOfASmallerTextureFails) {
  const Image image = load_test_image("chelsea.png");  // 451x300
  ASSERT_FALSE(image.empty());
  Result<TileSet> set = make_tiles(texture_recipe(512), &image);
  ASSERT_FALSE(set.ok());
  EXPECT_EQ(set.status().field(), "fit");
  TileRecipe r = texture_recipe(512);
  r.fit = Fit::kResize;
  Result<TileSet> resized = make_tiles(r, &image);
  ASSERT_TRUE(resized.ok());
  EXPECT_EQ(resized->source.width(), 512);
  EXPECT_LE(resized->metrics.seam_score, 1.3);
}

TEST(Tile, ChannelsAreTheImagesOwn) {
  Image rgba(4, 2, 4);
  for (int x = 0; x < 4; ++x) {
    float* p = rgba.pixel(x, 0);
    p[0] = 0.1f, p[1] = 0.2f, p[2] = 0.3f, p[3] = 0.4f;
  }
  EXPECT_FLOAT_EQ(extract_channel(rgba, Channel::kG)->at(1, 0), 0.2f);
  EXPECT_FLOAT_EQ(extract_channel(rgba, Channel::kA)->at(1, 0), 0.4f);
  EXPECT_FLOAT_EQ(extract_channel(rgba, Channel::kLuma)->at(1, 0),
                  0.2126f * 0.1f + 0.7152f * 0.2f + 0.0722f * 0.3f);
  EXPECT_EQ(extract_channel(Image(4, 2, 3), Channel::kA).status().field(), "channel");
}

}  // namespace
}  // namespace blendtile
