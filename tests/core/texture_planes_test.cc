// make_tiles from a texture's planes (what decode_planes gives) against make_tiles from the
// decoded image: the same tiles, bit for bit, whole or, where crops_centre_only says so, from the
// planes already cropped to the tile.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "blendtile/texture.h"
#include "blendtile/tile.h"

namespace blendtile {
namespace {

Image random_image(int w, int h, int channels, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  Image image(w, h, channels);
  for (size_t i = 0; i < static_cast<size_t>(w) * h * channels; ++i) image.data()[i] = unit(rng);
  return image;
}

bool same_bits(const Plane& a, const Plane& b) {
  return a.width() == b.width() && a.height() == b.height() &&
         std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

void expect_same_tiles(const TileSet& a, const TileSet& b, const std::string& what) {
  EXPECT_TRUE(same_bits(a.source, b.source)) << what;
  ASSERT_EQ(a.variants.size(), b.variants.size()) << what;
  for (size_t k = 0; k < a.variants.size(); ++k)
    EXPECT_TRUE(same_bits(a.variants[k], b.variants[k])) << what << " variant " << k;
  ASSERT_EQ(a.channels(), b.channels()) << what;
  for (int c = 0; c < a.channels(); ++c) {
    EXPECT_TRUE(same_bits(a.source_of(c), b.source_of(c))) << what << " channel " << c;
    for (size_t k = 0; k < a.variants_of(c).size(); ++k)
      EXPECT_TRUE(same_bits(a.variants_of(c)[k], b.variants_of(c)[k])) << what << " channel " << c;
  }
  EXPECT_EQ(a.metrics.seam_score, b.metrics.seam_score) << what;
  EXPECT_EQ(a.metrics.source_correlation, b.metrics.source_correlation) << what;
}

std::vector<Plane> centre_crops(const std::vector<Plane>& planes, int w, int h) {
  std::vector<Plane> out;
  for (const Plane& p : planes) out.push_back(*fit_to_size(p, w, h, Fit::kCrop));
  return out;
}

TEST(TexturePlanes, MakeTheImagesTilesWholeAndCentreCropped) {
  const Image image = random_image(70, 52, 4, 3);
  uint64_t seed = 1;
  for (Channel channel :
       {Channel::kLuma, Channel::kG, Channel::kA, Channel::kRgb, Channel::kRgba}) {
    for (Fit fit : {Fit::kCrop, Fit::kResize}) {
      for (int variants : {1, 3}) {
        TileRecipe r;
        r.source = SourceKind::kTexture;
        r.channel = channel;
        r.fit = fit;
        r.width = r.height = 32;
        r.border = 4;
        r.variants = variants;
        r.seed = seed++;
        const std::string what = "channel " + std::to_string(static_cast<int>(channel)) + " fit " +
                                 std::to_string(static_cast<int>(fit)) + " variants " +
                                 std::to_string(variants);
        Result<TileSet> want = make_tiles(r, &image);
        ASSERT_TRUE(want.ok()) << what << ": " << want.status().ToString();
        const std::vector<Plane> planes = *extract_planes(image, channel);
        Result<TileSet> whole = make_tiles(r, planes);
        ASSERT_TRUE(whole.ok()) << what << ": " << whole.status().ToString();
        expect_same_tiles(*whole, *want, what + " whole");
        EXPECT_EQ(crops_centre_only(r), fit == Fit::kCrop && variants == 1) << what;
        if (crops_centre_only(r)) {
          Result<TileSet> cropped = make_tiles(r, centre_crops(planes, r.width, r.height));
          ASSERT_TRUE(cropped.ok()) << what << ": " << cropped.status().ToString();
          expect_same_tiles(*cropped, *want, what + " cropped");
        }
      }
    }
  }
}

TEST(TexturePlanes, VariantsOfALargerTextureNeedTheWholePlane) {
  // Why crops_centre_only is false with variants: they crop elsewhere in the texture.
  const Image image = random_image(70, 52, 1, 4);
  TileRecipe r;
  r.source = SourceKind::kTexture;
  r.width = r.height = 32;
  r.border = 4;
  r.variants = 2;
  r.seed = 9;
  const std::vector<Plane> planes = *extract_planes(image, Channel::kLuma);
  Result<TileSet> whole = make_tiles(r, planes);
  Result<TileSet> cropped = make_tiles(r, centre_crops(planes, 32, 32));
  ASSERT_TRUE(whole.ok() && cropped.ok());
  // The same source tile; another second variant, and so (one shared normalization) other tiles.
  EXPECT_TRUE(same_bits(whole->source, cropped->source));
  EXPECT_FALSE(same_bits(whole->variants[1], cropped->variants[1]));
}

TEST(TexturePlanes, WrongPlanesAreRefused) {
  TileRecipe r;
  r.source = SourceKind::kTexture;
  r.channel = Channel::kRgb;
  r.width = r.height = 16;
  r.border = 2;
  EXPECT_EQ(make_tiles(r, std::vector<Plane>{Plane(16, 16)}).status().field(), "texture");
  EXPECT_EQ(make_tiles(r, std::vector<Plane>()).status().field(), "texture");
  r.source = SourceKind::kPerlin;
  r.channel = Channel::kLuma;
  EXPECT_TRUE(make_tiles(r, std::vector<Plane>()).ok());
}

}  // namespace
}  // namespace blendtile
