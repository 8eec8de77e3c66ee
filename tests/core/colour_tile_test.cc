// Colour tiles against the one-channel pipeline as an independent per-channel reference: each
// colour channel is the tile of that channel alone, under the one shared range map where the
// recipe asks for it; real photographs come out seamless on every channel.
#include <gtest/gtest.h>

#include <algorithm>

#include "blendtile/metrics.h"
#include "blendtile/tile.h"
#include "test_util.h"

namespace blendtile {
namespace {

TileRecipe colour_recipe(Channel channel, Normalize normalize, bool periodize) {
  TileRecipe r;
  r.source = SourceKind::kTexture;
  r.channel = channel;
  r.width = 128;
  r.height = 96;
  r.levels = 2;
  r.variants = 3;
  r.border = 12;
  r.seed = 11;
  r.periodize = periodize;
  r.normalize = normalize;
  return r;
}

TileSet one_channel(TileRecipe r, Channel channel, const Image& image) {
  r.channel = channel;
  Result<TileSet> set = make_tiles(r, &image);
  EXPECT_TRUE(set.ok()) << set.status().ToString();
  return set.ok() ? *set : TileSet();
}

const Channel kRgba[] = {Channel::kR, Channel::kG, Channel::kB, Channel::kA};

// The astronaut with an alpha channel of its own: a smooth ramp with some of the blue in it.
Image with_alpha(const Image& rgb) {
  Image out(rgb.width(), rgb.height(), 4);
  for (int y = 0; y < rgb.height(); ++y) {
    for (int x = 0; x < rgb.width(); ++x) {
      std::copy_n(rgb.pixel(x, y), 3, out.pixel(x, y));
      out.pixel(x, y)[3] = 0.5f * rgb.pixel(x, y)[2] + 0.5f * x / rgb.width();
    }
  }
  return out;
}

TEST(ColourTile, EachChannelIsItsOneChannelTile) {
  const Image rgb = test::load_test_image("astronaut.png");
  const Image rgba = with_alpha(rgb);
  for (bool periodize : {false, true}) {  // false: the paper's method
    for (Mode mode : {Mode::kLowpass, Mode::kBandpass}) {
      TileRecipe r = colour_recipe(Channel::kRgba, Normalize::kNone, periodize);
      r.mode = mode;
      Result<TileSet> colour = make_tiles(r, &rgba);
      ASSERT_TRUE(colour.ok()) << colour.status().ToString();
      ASSERT_EQ(colour->channels(), 4);
      for (int c = 0; c < 4; ++c) {
        const TileSet ref = one_channel(r, kRgba[c], rgba);
        EXPECT_LE(test::max_abs_diff(colour->source_of(c), ref.source), 1e-4);
        for (int k = 0; k < r.variants; ++k) {
          EXPECT_LE(test::max_abs_diff(colour->variants_of(c)[k], ref.variants[k]), 1e-4)
              << "channel " << c << " variant " << k << " periodize " << periodize;
        }
      }
    }
  }
}

TEST(ColourTile, RangeIsOneAffineMapOverAllChannels) {
  const Image image = test::load_test_image("chelsea.png");
  const TileRecipe r = colour_recipe(Channel::kRgb, Normalize::kRange, false);
  Result<TileSet> colour = make_tiles(r, &image);
  ASSERT_TRUE(colour.ok());
  TileRecipe none = r;
  none.normalize = Normalize::kNone;
  std::vector<TileSet> refs;
  double lo = 1e30, hi = -1e30;
  for (int c = 0; c < 3; ++c) {
    refs.push_back(one_channel(none, kRgba[c], image));
    for (const Plane& p : refs.back().variants) {
      for (float v : p.samples()) lo = std::min<double>(lo, v), hi = std::max<double>(hi, v);
    }
  }
  ASSERT_GT(hi, lo);
  double worst = 0;
  for (int c = 0; c < 3; ++c) {
    for (int k = 0; k < r.variants; ++k) {
      const Plane& got = colour->variants_of(c)[k];
      for (size_t i = 0; i < got.size(); ++i) {
        const double want = (refs[c].variants[k].data()[i] - lo) / (hi - lo);
        worst = std::max(worst, std::abs(got.data()[i] - want));
      }
    }
  }
  EXPECT_LE(worst, 1e-4);
  // One map for all: a channel on its own would reach both 0 and 1; together only one does each.
  int reaching_one = 0;
  for (int c = 0; c < 3; ++c) {
    float m = 0;
    for (const Plane& p : colour->variants_of(c)) {
      m = std::max(m, *std::max_element(p.samples().begin(), p.samples().end()));
    }
    reaching_one += m == 1.0f;
  }
  EXPECT_EQ(reaching_one, 1);
}

TEST(ColourTile, HistogramMatchesEachChannelToItsSource) {
  const Image image = test::load_test_image("coffee.png");
  const TileRecipe r = colour_recipe(Channel::kRgb, Normalize::kHistogram, true);
  Result<TileSet> colour = make_tiles(r, &image);
  ASSERT_TRUE(colour.ok());
  for (int c = 0; c < 3; ++c) {
    const TileSet ref = one_channel(r, kRgba[c], image);
    for (int k = 0; k < r.variants; ++k) {
      EXPECT_EQ(colour->variants_of(c)[k], ref.variants[k]) << "channel " << c;
    }
  }
}

TEST(ColourTile, LumaPlanesAreTheLumaOfTheChannels) {
  const Image image = test::load_test_image("astronaut.png");
  Result<TileSet> colour =
      make_tiles(colour_recipe(Channel::kRgb, Normalize::kRange, true), &image);
  ASSERT_TRUE(colour.ok());
  for (size_t k = 0; k < colour->variants.size(); ++k) {
    const Plane &r = colour->variants_of(0)[k], &g = colour->variants_of(1)[k],
                &b = colour->variants_of(2)[k];
    for (size_t i = 0; i < r.size(); ++i) {
      const double luma = 0.2126 * r.data()[i] + 0.7152 * g.data()[i] + 0.0722 * b.data()[i];
      ASSERT_NEAR(colour->variants[k].data()[i], luma, 1e-6);
    }
  }
}

// As tile_test.cc's bound for luma: the 256² centre crop of rocket.jpg cuts the launch tower's
// lattice at one edge and is flat sky elsewhere, and scores about 1.8 on every channel as on luma.
double seam_bound(const std::string& image, int size) {
  return image == "rocket.jpg" && size == 256 ? 2.0 : 1.3;
}

TEST(ColourTile, PhotographsAreSeamlessOnEveryChannel) {
  for (const std::string& name : test::real_images()) {
    for (int size : {256, 128}) {
      const Image image = test::load_test_image(name);
      TileRecipe r;
      r.source = SourceKind::kTexture;
      r.channel = Channel::kRgb;
      r.width = r.height = size;
      Result<TileSet> colour = make_tiles(r, &image);
      ASSERT_TRUE(colour.ok()) << name << ": " << colour.status().ToString();
      double worst = 0, worst_source = 0, least_correlation = 1;
      for (int c = 0; c < 3; ++c) {
        const double s = seam_score(colour->variants_of(c)[0]);
        std::printf("%-14s %d² channel %d: seam %.3f (source %.2f)\n", name.c_str(), size, c, s,
                    seam_score(colour->source_of(c)));
        EXPECT_LE(s, seam_bound(name, size)) << name << " channel " << c;
        worst = std::max(worst, s);
        worst_source = std::max(worst_source, seam_score(colour->source_of(c)));
        least_correlation =
            std::min(least_correlation,
                     pearson_correlation(colour->variants_of(c)[0], colour->source_of(c)));
      }
      EXPECT_DOUBLE_EQ(colour->metrics.seam_score, worst);
      EXPECT_DOUBLE_EQ(colour->metrics.seam_score_source, worst_source);
      EXPECT_DOUBLE_EQ(colour->metrics.source_correlation, least_correlation);
      EXPECT_GT(colour->metrics.seam_score_source, 1.5) << name << ": the source should show seams";
    }
  }
}

TEST(ColourTile, RefusesWhatHasNoColour) {
  TileRecipe perlin;
  perlin.channel = Channel::kRgb;
  EXPECT_EQ(validate(perlin).field(), "channel");
  TileRecipe rgba = colour_recipe(Channel::kRgba, Normalize::kRange, true);
  const Image rgb = test::load_test_image("astronaut.png");
  EXPECT_EQ(make_tiles(rgba, &rgb).status().field(), "channel");
  // A gray image's gray stands for each of R, G and B.
  const Image gray = test::load_test_image("camera.png");
  Result<TileSet> set = make_tiles(colour_recipe(Channel::kRgb, Normalize::kRange, true), &gray);
  ASSERT_TRUE(set.ok());
  EXPECT_EQ(set->variants_of(0), set->variants_of(2));
}

}  // namespace
}  // namespace blendtile
