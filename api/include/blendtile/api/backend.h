// What the HTTP API needs from the service behind it: stored textures and tiles, and cached,
// admission-controlled rendering. The server implements it with its store, caches and queue; tests
// may implement it in memory. Implementations must be thread-safe: handlers call them from many
// threads at once.
#pragma once

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "blendtile/api/recipe_codec.h"
#include "blendtile/codec.h"
#include "blendtile/gaussian.h"
#include "blendtile/map_encode.h"
#include "blendtile/status.h"
#include "blendtile/tile.h"

namespace blendtile::api {

// An encoded response body, shared between the cache and every response that sends it.
using Body = std::shared_ptr<const Bytes>;

struct TextureInfo {
  std::string id;      // SHA-256 hex of the bytes
  ImageHeader header;  // size, channels, bits, format
  size_t bytes = 0;
};

struct TileInfo {
  std::string id;
  nlohmann::json recipe;  // canonical
  int width = 0;
  int height = 0;
  TileMetrics metrics;
};

template <class T>
struct Stored {
  T info;
  bool created = false;  // false: it existed before (same id)
};

struct Rendered {
  Body body;
  bool cache_hit = false;
};

// What a renderer is given: a tile's planes and what a backend may keep made of them, so that
// the maps of one tile share that work.
struct RenderInputs {
  const TileSet& tiles;
  // The tiles' samples as a PNG map stores them (encode_map); may be null.
  const MapSamples* map_samples = nullptr;
  // The variants Gaussianized, for stochastic maps: made on first use and kept by a backend that
  // caches them. May be empty, or give null: the renderer then makes its own.
  std::function<std::shared_ptr<const GaussianTiles>()> gaussian;
};

class Backend {
 public:
  virtual ~Backend() = default;

  // Validates (header, pixel limit, a full decode) and stores the bytes under their SHA-256.
  virtual Result<Stored<TextureInfo>> put_texture(std::span<const unsigned char> bytes) = 0;
  virtual Result<TextureInfo> texture_info(const std::string& id) = 0;
  virtual Result<Body> texture_bytes(const std::string& id) = 0;
  virtual Result<std::shared_ptr<const Image>> decoded_texture(const std::string& id) = 0;

  // Makes the tiles of a resolved recipe and stores the recipe with their metrics.
  virtual Result<Stored<TileInfo>> put_tile(const Recipe& recipe) = 0;
  virtual Result<TileInfo> tile_info(const std::string& id) = 0;
  virtual bool has_tile(const std::string& id) = 0;

  // The response stored under `key` (which must describe the output completely), or renders it
  // with `render` from the tile's planes, once however many callers ask at the same time.
  using Renderer = std::function<Result<Bytes>(const RenderInputs& inputs)>;
  virtual Result<Rendered> render(const std::string& key, const std::string& tile_id,
                                  const Renderer& render) = 0;
  // As render, for a renderer that reads the tile's sources (TileSet::source, colour_sources),
  // which a backend may leave out of the tile sets it keeps (a set too large to keep whole).
  virtual Result<Rendered> render_source(const std::string& key, const std::string& tile_id,
                                         const Renderer& render) {
    return this->render(key, tile_id, render);
  }
  // The response stored under `key` if it is kept (a hit, as render's), else null: a backend
  // without a cache keeps nothing.
  virtual Body cached_response([[maybe_unused]] const std::string& key) { return nullptr; }

  // The same from several tiles' planes at once (a splat or blend whose layers are tiles): one
  // RenderInputs per id, in the order given (an id may repeat). All are loaded or made under one
  // admission, so a request never waits on a slot it holds itself.
  using TilesRenderer = std::function<Result<Bytes>(std::span<const RenderInputs> inputs)>;
  virtual Result<Rendered> render_tiles(const std::string& key,
                                        const std::vector<std::string>& tile_ids,
                                        const TilesRenderer& render) = 0;

  // Ok when the store can be read and written (readiness).
  virtual Status ready() = 0;
  // Prometheus text of the service's own metrics (caches, generations).
  virtual std::string metrics_text() = 0;
};

}  // namespace blendtile::api
