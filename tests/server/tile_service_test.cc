#include "blendtile/server/tile_service.h"

#include <gtest/gtest.h>
#include <malloc.h>

#include <atomic>
#include <latch>
#include <mutex>
#include <set>
#include <thread>

#include "blendtile/tile_memory.h"
#include "test_util.h"

namespace blendtile::server {
namespace {

api::Recipe perlin_recipe(uint64_t seed) {
  api::Recipe r = *api::parse_recipe(R"({"source":"perlin","width":64,"height":64,"seed":)" +
                                     std::to_string(seed) + "}");
  EXPECT_TRUE(api::resolve(r).ok());
  return r;
}

Bytes png_bytes() { return *read_file(test::testdata_dir() + "/gravel.png"); }

class TileServiceTest : public ::testing::Test {
 protected:
  MemoryStore store;
  ServiceOptions options;
  std::unique_ptr<TileService> service;
  void SetUp() override { start(); }
  void start() { service = std::make_unique<TileService>(store, options, nullptr); }
};

TEST_F(TileServiceTest, TexturesAreStoredOnceUnderTheirHash) {
  const Bytes png = png_bytes();
  Result<api::Stored<api::TextureInfo>> first = service->put_texture(png);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  EXPECT_TRUE(first->created);
  EXPECT_EQ(first->info.id, api::sha256_hex(png));
  EXPECT_EQ(first->info.header.width, 512);
  EXPECT_EQ(first->info.bytes, png.size());
  Result<api::Stored<api::TextureInfo>> again = service->put_texture(png);
  ASSERT_TRUE(again.ok());
  EXPECT_FALSE(again->created);
  EXPECT_EQ(**service->texture_bytes(first->info.id), png);
  // A fresh service on the same store knows it too.
  start();
  EXPECT_EQ(service->texture_info(first->info.id)->header.height, 512);
}

// A generation counts its decoded texture, its planes and its map samples; one over the whole
// budget is refused before anything is made, one within it is made.
TEST_F(TileServiceTest, GenerationsAreCountedAgainstTheByteBudget) {
  const api::Recipe r = perlin_recipe(9);
  const size_t pixels = 64 * 64;
  EXPECT_EQ(generation_bytes(r, nullptr), peak_tile_bytes(r.tile, 0, 0) + pixels);
  const ImageHeader texture{512, 512, 3, 8, "png"};
  api::Recipe textured;
  textured.tile.source = SourceKind::kTexture;
  textured.tile.width = textured.tile.height = 128;
  EXPECT_EQ(generation_bytes(textured, &texture),
            512 * 512 * 3 * 5 + peak_tile_bytes(textured.tile, 512, 512) + 128 * 128);
  // The default budget: two workers, each the bound of the largest upload's default tile.
  EXPECT_EQ(service->generation_budget(), 2 * generation_bound_bytes(options.max_source_pixels));

  options.generation_budget_bytes = generation_bytes(r, nullptr) - 1;
  start();
  const Result<api::Stored<api::TileInfo>> refused = service->put_tile(r);
  EXPECT_EQ(refused.status().code(), StatusCode::kTooLarge);
  EXPECT_FALSE(service->has_tile(api::recipe_id(r)));
  options.generation_budget_bytes = generation_bytes(r, nullptr);
  start();
  EXPECT_TRUE(service->put_tile(r).ok());
}

TEST_F(TileServiceTest, BadTexturesAreRefusedAndNothingIsStored) {
  const Bytes garbage = {'n', 'o', 'p', 'e'};
  EXPECT_EQ(service->put_texture(garbage).status().code(), StatusCode::kUnsupported);
  Bytes truncated = png_bytes();
  truncated.resize(truncated.size() / 2);
  EXPECT_EQ(service->put_texture(truncated).status().code(), StatusCode::kCorruptData);
  EXPECT_FALSE(store.exists("textures", api::sha256_hex(truncated)));
  options.max_source_pixels = 1000;
  start();
  EXPECT_EQ(service->put_texture(png_bytes()).status().code(), StatusCode::kTooLarge);
}

TEST_F(TileServiceTest, TilesAreMadeOnceAndServedFromTheCache) {
  const api::Recipe r = perlin_recipe(1);
  Result<api::Stored<api::TileInfo>> made = service->put_tile(r);
  ASSERT_TRUE(made.ok()) << made.status().ToString();
  EXPECT_TRUE(made->created);
  EXPECT_EQ(made->info.id, api::recipe_id(r));
  EXPECT_FALSE(service->put_tile(r)->created);
  EXPECT_TRUE(service->has_tile(made->info.id));

  int renders = 0;
  auto renderer = [&](const api::RenderInputs& in) {
    ++renders;
    return encode_plane(in.tiles.variants[0], EncodeOptions{});
  };
  Result<api::Rendered> a = service->render("image/x", made->info.id, renderer);
  Result<api::Rendered> b = service->render("image/x", made->info.id, renderer);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_FALSE(a->cache_hit);
  EXPECT_TRUE(b->cache_hit);
  EXPECT_EQ(a->body.get(), b->body.get());  // the same bytes, not a copy
  EXPECT_EQ(renders, 1);
  // After a restart (empty caches) the tile is made again from the stored recipe, identically.
  start();
  Result<api::Rendered> c = service->render("image/x", made->info.id, renderer);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(*c->body, *a->body);
}

// The cache entry keeps the tiles' 8-bit PNG map samples and hands them to renderers: the map
// made from them is the one the variants alone give.
TEST_F(TileServiceTest, RenderersGetTheTilesStoredMapSamples) {
  api::Recipe r = perlin_recipe(4);
  r.tile.variants = 3;
  r.tile.border = 8;
  const std::string id = service->put_tile(r)->info.id;
  const MapOptions map{300, 130, -20, 7, 9};
  Bytes from_variants;
  Result<api::Rendered> rendered =
      service->render("map/samples", id, [&](const api::RenderInputs& in) {
        EXPECT_NE(in.map_samples, nullptr);
        if (in.map_samples != nullptr) {
          EXPECT_EQ(in.map_samples->bits, 8);
          EXPECT_EQ(in.map_samples->raw.size(), in.tiles.variants.size());
        }
        from_variants = *encode_map(in.tiles.variants, map, EncodeOptions{});
        return encode_map(in.tiles.variants, in.map_samples, map, EncodeOptions{});
      });
  ASSERT_TRUE(rendered.ok()) << rendered.status().ToString();
  EXPECT_TRUE(*rendered->body == from_variants);
}

// Stochastic maps of one tile share its Gaussianized variants: made once however many maps ask
// at the same time, held in the processed cache and counted in its bytes, and giving the bytes a
// map that makes its own gives.
TEST_F(TileServiceTest, StochasticMapsShareTheTilesGaussianizedVariants) {
  api::Recipe r = perlin_recipe(6);
  r.tile.variants = 3;
  r.tile.border = 8;
  const std::string id = service->put_tile(r)->info.id;
  MapOptions map{200, 90, -31, 5, 4};
  map.arrangement = Arrangement::kStochastic;
  map.patch = 20;
  const CacheStats before = service->processed_stats();
  std::mutex mutex;
  std::set<const GaussianTiles*> made;
  std::vector<Bytes> own(8), shared(8);
  std::vector<std::thread> threads;
  for (int i = 0; i < 8; ++i) {
    threads.emplace_back([&, i] {
      MapOptions m = map;
      m.x += 13 * i;
      Result<api::Rendered> rendered = service->render(
          "map/stochastic/" + std::to_string(i), id,
          [&](const api::RenderInputs& in) -> Result<Bytes> {
            std::shared_ptr<const GaussianTiles> g = in.gaussian();
            EXPECT_NE(g, nullptr);
            {
              std::lock_guard lock(mutex);
              made.insert(g.get());
            }
            own[i] = *encode_map(in.tiles.variants, m, EncodeOptions{});
            return encode_map(in.tiles.variants, in.map_samples, m, EncodeOptions{}, g);
          });
      ASSERT_TRUE(rendered.ok()) << rendered.status().ToString();
      shared[i] = *rendered->body;
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(made.size(), 1u);
  for (int i = 0; i < 8; ++i) EXPECT_TRUE(shared[i] == own[i]) << i;
  const CacheStats after = service->processed_stats();
  EXPECT_EQ(after.entries, before.entries + 1);
  EXPECT_GE(after.bytes - before.bytes, 3u * 64 * 64 * sizeof(float));
}

TEST_F(TileServiceTest, ConcurrentMissesRenderOnce) {
  const std::string id = service->put_tile(perlin_recipe(2))->info.id;
  std::atomic<int> renders{0};
  std::vector<std::thread> threads;
  for (int i = 0; i < 8; ++i) {
    threads.emplace_back([&] {
      Result<api::Rendered> r = service->render("map/y", id, [&](const api::RenderInputs& in) {
        ++renders;
        std::this_thread::sleep_for(std::chrono::milliseconds(30));
        return encode_plane(in.tiles.variants[0], EncodeOptions{});
      });
      EXPECT_TRUE(r.ok());
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(renders.load(), 1);
}

// Several tiles for one output: each input is its own tile's planes, in the order asked, all made
// under the request's one admission (one worker, none made yet, orders crossing: no deadlock),
// and concurrent misses of one key still render once.
TEST_F(TileServiceTest, RendersFromSeveralTilesAreAdmittedOnceAndSingleFlight) {
  std::vector<std::string> ids;
  std::vector<Plane> planes;
  for (uint64_t seed : {11, 12, 13}) {
    const api::Recipe r = perlin_recipe(seed);
    ids.push_back(service->put_tile(r)->info.id);
    planes.push_back(make_tiles(r.tile, nullptr)->variants[0]);
  }
  options.generation_workers = 1;
  options.generation_queue = 16;
  start();  // the same store, nothing cached
  const std::vector<std::vector<int>> orders = {{0, 1, 2}, {2, 1, 0}, {1, 1, 0}, {2, 0, 1}};
  std::atomic<int> renders{0}, same_key_renders{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 12; ++t) {
    threads.emplace_back([&, t] {
      const bool same = t >= 4;
      const std::vector<int>& order = orders[same ? 0 : t];
      std::vector<std::string> asked;
      for (int i : order) asked.push_back(ids[i]);
      Result<api::Rendered> r = service->render_tiles(
          same ? "several/same" : "several/" + std::to_string(t), asked,
          [&](std::span<const api::RenderInputs> in) -> Result<Bytes> {
            ++(same ? same_key_renders : renders);
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
            EXPECT_EQ(in.size(), order.size());
            for (size_t k = 0; k < in.size(); ++k) {
              EXPECT_TRUE(in[k].tiles.variants[0] == planes[order[k]]) << t << " input " << k;
              EXPECT_NE(in[k].gaussian(), nullptr);
            }
            return encode_plane(in[0].tiles.variants[0], EncodeOptions{});
          });
      ASSERT_TRUE(r.ok()) << r.status().ToString();
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(renders.load(), 4);
  EXPECT_EQ(same_key_renders.load(), 1);
  Result<api::Rendered> again =
      service->render_tiles("several/same", ids, [](std::span<const api::RenderInputs>) {
        return Result<Bytes>(Status::Internal("must not render again"));
      });
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(again->cache_hit);
}

TEST_F(TileServiceTest, AFullQueueIsRefusedAtOnceButHitsStillServe) {
  options.generation_workers = 1;
  options.generation_queue = 0;
  start();
  const std::string id = service->put_tile(perlin_recipe(3))->info.id;
  auto plain = [](const api::RenderInputs& in) {
    return encode_plane(in.tiles.variants[0], EncodeOptions{});
  };
  ASSERT_TRUE(service->render("cached", id, plain).ok());

  std::latch started(1), release(1);
  std::thread slow([&] {
    EXPECT_TRUE(service
                    ->render("slow", id,
                             [&](const api::RenderInputs& in) {
                               started.count_down();
                               release.wait();
                               return encode_plane(in.tiles.variants[0], EncodeOptions{});
                             })
                    .ok());
  });
  started.wait();
  Result<api::Rendered> refused = service->render("other", id, plain);
  EXPECT_EQ(refused.status().code(), StatusCode::kUnavailable);
  Result<api::Rendered> hit = service->render("cached", id, plain);
  EXPECT_TRUE(hit.ok() && hit->cache_hit);
  release.count_down();
  slow.join();
  EXPECT_NE(service->metrics_text().find("blendtile_generations_rejected_total 1"),
            std::string::npos);
}

TEST_F(TileServiceTest, ABrokenStoreIsAnIoError) {
  store.set_failing(true);
  EXPECT_EQ(service->put_tile(perlin_recipe(4)).status().code(), StatusCode::kIoError);
  EXPECT_FALSE(service->ready().ok());
}

// A texture's tile of its own size, made from the luma its upload left in the cache: the luma
// is taken out (the generation holds one copy, not the cache's and its own), and the tile is the
// one a service that decodes the stored bytes again makes.
TEST_F(TileServiceTest, AWholeTextureTileTakesTheUploadsLumaFromTheCache) {
  const Bytes png = png_bytes();
  const std::string texture = service->put_texture(png)->info.id;
  EXPECT_EQ(service->processed_stats().entries, 1u);  // its luma
  api::Recipe r = *api::parse_recipe(R"({"source":"texture","texture":")" + texture + R"("})");
  ASSERT_TRUE(api::resolve(r, 512, 512).ok());
  Result<api::Stored<api::TileInfo>> made = service->put_tile(r);
  ASSERT_TRUE(made.ok()) << made.status().ToString();
  EXPECT_EQ(service->processed_stats().entries, 1u);  // the tile set alone
  auto image = [](const api::RenderInputs& in) {
    return encode_plane(in.tiles.variants[0], EncodeOptions{.format = Format::kRaw, .bits = 32});
  };
  const Bytes taken = *service->render("image/raw", made->info.id, image)->body;
  start();  // empty caches: the tile is made from the stored bytes
  const Bytes decoded = *service->render("image/raw", made->info.id, image)->body;
  EXPECT_TRUE(taken == decoded);
}

// A tile set too large for the processed cache is kept without its source where the rest fits:
// the image and maps that follow are served from it, not made again each, and its source,
// asked for through render_source, is the one the whole set holds.
TEST_F(TileServiceTest, ASetTooLargeToKeepWholeIsKeptWithoutItsSource) {
  const Bytes png = png_bytes();  // 512 x 512: a plane is 1 MiB
  const api::Recipe reference_recipe = [&] {
    api::Recipe r =
        *api::parse_recipe(R"({"source":"texture","texture":")" + api::sha256_hex(png) + R"("})");
    EXPECT_TRUE(api::resolve(r, 512, 512).ok());
    return r;
  }();
  auto raw = [](const Plane& p) {
    return encode_plane(p, EncodeOptions{.format = Format::kRaw, .bits = 32});
  };
  // The whole set's bytes, from a service whose cache holds it.
  ASSERT_TRUE(service->put_texture(png).ok());
  const std::string id = service->put_tile(reference_recipe)->info.id;
  Bytes whole_image, whole_source;
  ASSERT_TRUE(service
                  ->render("both", id,
                           [&](const api::RenderInputs& in) {
                             whole_image = *raw(in.tiles.variants[0]);
                             whole_source = *raw(in.tiles.source);
                             return raw(in.tiles.variants[0]);
                           })
                  .ok());

  // Variant, source and 8-bit samples: 2.25 MiB; without the source 1.25 MiB.
  options.processed_cache_bytes = size_t{2} << 20;
  MemoryStore fresh_store;
  service = std::make_unique<TileService>(fresh_store, options, nullptr);
  ASSERT_TRUE(service->put_texture(png).ok());
  ASSERT_TRUE(service->put_tile(reference_recipe).ok());
  const CacheStats made = service->processed_stats();
  bool source_kept = true;
  Result<api::Rendered> image = service->render("image", id, [&](const api::RenderInputs& in) {
    source_kept = !in.tiles.source.empty();
    return raw(in.tiles.variants[0]);
  });
  ASSERT_TRUE(image.ok()) << image.status().ToString();
  EXPECT_TRUE(*image->body == whole_image);
  EXPECT_FALSE(source_kept);
  EXPECT_EQ(service->processed_stats().misses, made.misses);  // served from the kept set
  EXPECT_LE(service->processed_stats().bytes, options.processed_cache_bytes);

  Result<api::Rendered> source = service->render_source(
      "source", id, [&](const api::RenderInputs& in) { return raw(in.tiles.source); });
  ASSERT_TRUE(source.ok()) << source.status().ToString();
  EXPECT_TRUE(*source->body == whole_source);
  // The kept set is still the one without the source, and the maps still use it.
  EXPECT_TRUE(service
                  ->render("map", id,
                           [&](const api::RenderInputs& in) {
                             source_kept = !in.tiles.source.empty();
                             return raw(in.tiles.variants[0]);
                           })
                  .ok());
  EXPECT_FALSE(source_kept);
}

TEST_F(TileServiceTest, CachesStayWithinTheirBounds) {
  options.response_cache_bytes = 100000;
  start();
  const std::string id = service->put_tile(perlin_recipe(5))->info.id;
  for (int i = 0; i < 40; ++i) {
    ASSERT_TRUE(service
                    ->render("k" + std::to_string(i), id,
                             [](const api::RenderInputs& in) {
                               return encode_plane(
                                   in.tiles.variants[0],
                                   EncodeOptions{.format = Format::kRaw, .bits = 32});
                             })
                    .ok());
  }
  const CacheStats s = service->response_stats();
  EXPECT_LE(s.bytes, 100000u);
  EXPECT_GT(s.evictions, 0u);
}

// The record caches count what their entries really cost: a thousand tile records in an
// LruCache take no more from malloc than the cache says it holds, nor under half of it.
TEST(CachedBytes, CoverWhatMallocHandsOut) {
  if (test::kSanitized) GTEST_SKIP() << "a sanitizer's allocator keeps no mallinfo2 counts";
  LruCache<api::TileInfo> cache(size_t{1} << 30,
                                [](const api::TileInfo& t) { return cached_bytes(t); });
  std::vector<api::TileInfo> infos;
  for (int i = 0; i < 1000; ++i) {
    const api::Recipe r = perlin_recipe(static_cast<uint64_t>(i));
    infos.push_back({api::recipe_id(r), api::to_json(r), 64, 64, {}});
  }
  const size_t before = mallinfo2().uordblks;
  for (const api::TileInfo& info : infos) {
    cache.put(info.id, std::make_shared<const api::TileInfo>(info));
  }
  const size_t from_malloc = mallinfo2().uordblks - before;
  const size_t counted = cache.stats().bytes;
  std::printf("  1000 tile records: malloc %zu bytes, the cache counts %zu\n", from_malloc,
              counted);
  EXPECT_GE(counted, from_malloc);
  EXPECT_LE(counted, 2 * from_malloc);
}

}  // namespace
}  // namespace blendtile::server
