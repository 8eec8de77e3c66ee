// `blendtile blend --seamless`: two ordinary photographs, sampled periodically as blend layers,
// show a seam at each one's period; made repeatable first (colour, periodic component, no
// low-pass) they show none.
#include <gtest/gtest.h>

#include <cmath>

#include "blendtile/codec.h"
#include "blendtile/seamless_layer.h"
#include "test_util.h"

namespace blendtile {
namespace {

// (mean |Δ| over the neighbour pairs that straddle a multiple of the period, across x and y) /
// (mean |Δ| over all pairs) on the image's luma: about 1 when the period's edges look like any
// other pair of neighbours.
double period_seam_score(const Plane& p, int period_x, int period_y) {
  double seam = 0, all = 0;
  int64_t seam_n = 0, all_n = 0;
  for (int y = 0; y < p.height(); ++y) {
    for (int x = 1; x < p.width(); ++x) {
      const double d = std::abs(p.at(x, y) - p.at(x - 1, y));
      all += d, ++all_n;
      if (x % period_x == 0) seam += d, ++seam_n;
    }
  }
  double seam_y = 0, all_y = 0;
  int64_t seam_yn = 0, all_yn = 0;
  for (int y = 1; y < p.height(); ++y) {
    for (int x = 0; x < p.width(); ++x) {
      const double d = std::abs(p.at(x, y) - p.at(x, y - 1));
      all_y += d, ++all_yn;
      if (y % period_y == 0) seam_y += d, ++seam_yn;
    }
  }
  return (seam / seam_n + seam_y / seam_yn) / (all / all_n + all_y / all_yn);
}

int run_cli(const std::vector<std::string>& args) {
  std::string cmd = BLENDTILE_CLI_PATH;
  for (const auto& a : args) cmd += " '" + a + "'";
  return std::system((cmd + " >/dev/null").c_str());
}

TEST(SeamlessBlend, NoSeamAtTheLayersPeriods) {
  test::TempDir dir;
  const std::string a = test::testdata_dir() + "/coffee.png";   // 600 x 400
  const std::string b = test::testdata_dir() + "/chelsea.png";  // 451 x 300: odd, cropped to 450
  const std::vector<std::string> common = {
      "blend", "--perlin", "--size", "128", "--width",     "1400", "--height",   "1000",
      "--a",   a,          "--b",    b,     "--threshold", "0.5",  "--softness", "1"};
  double score[2][2];  // [seamless][layer]
  for (int seamless = 0; seamless < 2; ++seamless) {
    std::vector<std::string> args = common;
    if (seamless) args.push_back("--seamless");
    const std::string out = dir.file("blend" + std::to_string(seamless) + ".png");
    args.insert(args.end(), {"-o", out});
    ASSERT_EQ(run_cli(args), 0);
    const Plane luma = *extract_channel(*decode_image(*read_file(out)), Channel::kLuma);
    score[seamless][0] = period_seam_score(luma, 600, 400);
    score[seamless][1] = period_seam_score(luma, seamless ? 450 : 451, 300);
    std::printf("%s: seam at coffee's period %.2f, at chelsea's %.2f\n",
                seamless ? "--seamless" : "plain", score[seamless][0], score[seamless][1]);
  }
  for (int layer = 0; layer < 2; ++layer) {
    EXPECT_GT(score[0][layer], 1.5) << "layer " << layer << ": a plain photograph shows its seam";
    EXPECT_LE(score[1][layer], 1.3) << "layer " << layer;
  }
}

TEST(SeamlessBlend, LayerIsTheColourPeriodicComponent) {
  const Image image = test::load_test_image("chelsea.png");
  const TileRecipe r = seamless_layer_recipe(image);
  EXPECT_EQ(r.channel, Channel::kRgb);
  EXPECT_EQ(r.width, 450);
  EXPECT_EQ(r.height, 300);
  EXPECT_EQ(r.levels, 0);
  EXPECT_EQ(r.normalize, Normalize::kNone);
  Result<Image> layer = seamless_layer(image);
  ASSERT_TRUE(layer.ok());
  ASSERT_EQ(layer->channels(), 3);
  // The periodic component keeps the picture: values stay close to the centre crop's.
  double diff = 0;
  for (int y = 0; y < 300; ++y) {
    for (int x = 0; x < 450; ++x) {
      for (int c = 0; c < 3; ++c) diff += std::abs(layer->pixel(x, y)[c] - image.pixel(x, y)[c]);
    }
  }
  EXPECT_LT(diff / (450.0 * 300 * 3), 0.05);
}

}  // namespace
}  // namespace blendtile
