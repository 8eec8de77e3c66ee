// The service behind the HTTP API: textures and tiles in the store, processed planes and encoded
// responses in two byte-bounded LRU caches, generations behind the admission gate. Thread-safe.
#pragma once

#include <variant>

#include "blendtile/api/backend.h"
#include "blendtile/gaussian.h"
#include "blendtile/map_encode.h"
#include "blendtile/server/generation_gate.h"
#include "blendtile/server/lru_cache.h"
#include "blendtile/server/request_metrics.h"
#include "blendtile/server/store.h"

namespace blendtile::server {

// The memory a cached record holds (its own heap allocations and the cache entry around it), so
// the record caches are bounded in memory; a test compares it with malloc's own count.
size_t cached_bytes(const api::TextureInfo& info);
size_t cached_bytes(const api::TileInfo& info);

// A tile's planes as the processed cache keeps them, with the samples its 8-bit PNG maps store:
// made once per tile, they spare each map a fifth of its encoding.
struct CachedTiles {
  TileSet tiles;
  MapSamples map_samples;
};

// The bytes a decode of this texture holds at its peak: its float image and the decoder's rows.
size_t decode_bytes(const ImageHeader& texture);

// The most bytes one generation of a resolved recipe holds at its peak (docs/design.md §4.2): the
// texture decoded (null for Perlin), the pipeline's planes (peak_tile_bytes) and the 8-bit map
// samples kept beside them.
size_t generation_bytes(const api::Recipe& recipe, const ImageHeader* texture);

// The bound of one generation the gate counts against: that of the default recipe (luma, its own
// size) on the largest upload, a square 4-channel 16-bit image of `max_source_pixels`.
size_t generation_bound_bytes(int64_t max_source_pixels);

struct ServiceOptions {
  size_t processed_cache_bytes = size_t{128} << 20;  // tiles' float planes, decoded textures
  size_t response_cache_bytes = size_t{128} << 20;   // encoded bodies
  size_t info_cache_bytes = size_t{20} << 20;        // tiles' and textures' records, 4 : 1
  int64_t max_source_pixels = int64_t{16} << 20;     // uploaded textures, read from the header
  int generation_workers = 2;
  int generation_queue = 64;
  // Bytes the gate lets generations hold together; 0: generation_workers × the bound of
  // generation_bound_bytes(max_source_pixels). A generation needing more is refused (413).
  size_t generation_budget_bytes = 0;
};

class TileService : public api::Backend {
 public:
  // `store` and `requests` (may be null) must outlive the service.
  TileService(Store& store, const ServiceOptions& options, const RequestMetrics* requests);

  Result<api::Stored<api::TextureInfo>> put_texture(std::span<const unsigned char> bytes) override;
  Result<api::TextureInfo> texture_info(const std::string& id) override;
  Result<api::Body> texture_bytes(const std::string& id) override;
  Result<std::shared_ptr<const Image>> decoded_texture(const std::string& id) override;

  Result<api::Stored<api::TileInfo>> put_tile(const api::Recipe& recipe) override;
  Result<api::TileInfo> tile_info(const std::string& id) override;
  bool has_tile(const std::string& id) override;

  Result<api::Rendered> render(const std::string& key, const std::string& tile_id,
                               const Renderer& render) override;
  Result<api::Rendered> render_tiles(const std::string& key,
                                     const std::vector<std::string>& tile_ids,
                                     const TilesRenderer& render) override;
  Result<api::Rendered> render_source(const std::string& key, const std::string& tile_id,
                                      const Renderer& render) override;
  api::Body cached_response(const std::string& key) override {
    return responses_.get_if_present(key);
  }

  Status ready() override { return store_.check(); }
  std::string metrics_text() override;

  CacheStats processed_stats() const { return processed_.stats(); }
  size_t generation_budget() const { return generation_budget_; }
  CacheStats response_stats() const { return responses_.stats(); }

 private:
  using Processed = std::variant<CachedTiles, Image, GaussianTiles, Plane>;

  Result<std::shared_ptr<const CachedTiles>> tiles_admitted(const std::string& tile_id,
                                                            const api::Recipe* recipe,
                                                            bool needs_sources = false);
  Result<CachedTiles> make_cached_tiles(const std::string& tile_id, const api::Recipe* recipe);
  Result<api::Rendered> render_sets(const std::string& key,
                                    const std::vector<std::string>& tile_ids,
                                    const TilesRenderer& render, bool needs_sources);
  Result<std::shared_ptr<const Image>> decoded_admitted(const std::string& id);
  Result<std::vector<Plane>> texture_planes_admitted(const api::Recipe& recipe);
  std::shared_ptr<const GaussianTiles> gaussian_admitted(const std::string& tile_id,
                                                         const TileSet& tiles);
  Status busy() const;

  Store& store_;
  const ServiceOptions options_;
  const RequestMetrics* requests_;
  const size_t generation_budget_;
  GenerationGate gate_;
  LruCache<Processed> processed_;
  LruCache<Bytes> responses_;
  LruCache<api::TextureInfo> texture_infos_;
  LruCache<api::TileInfo> tile_infos_;
  std::atomic<uint64_t> rejected_{0};
};

}  // namespace blendtile::server
