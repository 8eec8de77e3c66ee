// The same recipe gives byte-identical output on every run and thread count (docs/design.md §3).
#include <gtest/gtest.h>

#include "blendtile/codec.h"
#include "blendtile/map.h"
#include "blendtile/parallel.h"
#include "blendtile/tile.h"
#include "test_util.h"

namespace blendtile {
namespace {

// Encoded bytes of every variant and a map, for one recipe, at a given thread count.
std::vector<Bytes> outputs(const TileRecipe& r, const Image* texture, int threads) {
  set_thread_count(threads);
  const TileSet set = *make_tiles(r, texture);
  std::vector<Bytes> out;
  EncodeOptions o;
  o.format = Format::kRaw;
  o.bits = 32;
  for (const Plane& v : set.variants) out.push_back(*encode_plane(v, o));
  out.push_back(*encode_plane(set.source, o));
  out.push_back(*encode_plane(render_map(set.variants, {1000, 700, -50, 20, 4}), o));
  set_thread_count(0);
  return out;
}

TEST(Determinism, SameBytesForAnyThreadCountAndRun) {
  const Image image = test::load_test_image("astronaut.png");
  ASSERT_FALSE(image.empty());
  TileRecipe perlin;
  perlin.variants = 3;
  TileRecipe texture;
  texture.source = SourceKind::kTexture;
  texture.width = 512;  // large enough that every pass splits into several ranges
  texture.height = 256;
  texture.variants = 3;
  TileRecipe sinc = texture;
  sinc.basis = Basis::kSinc;
  sinc.normalize = Normalize::kHistogram;
  for (const TileRecipe& r : {perlin, texture, sinc}) {
    const std::vector<Bytes> one = outputs(r, &image, 1);
    EXPECT_EQ(outputs(r, &image, 1), one) << "second run";
    EXPECT_EQ(outputs(r, &image, 2), one) << "2 threads";
    EXPECT_EQ(outputs(r, &image, 7), one) << "7 threads";
  }
}

TEST(Determinism, ParallelForCoversEveryIndexOnce) {
  for (int threads : {1, 2, 5}) {
    set_thread_count(threads);
    std::vector<int> hits(1001, 0);
    parallel_for(1001, 10, [&](int b, int e) {
      for (int i = b; i < e; ++i) ++hits[i];
    });
    EXPECT_EQ(std::count(hits.begin(), hits.end(), 1), 1001) << threads;
  }
  set_thread_count(0);
}

}  // namespace
}  // namespace blendtile
