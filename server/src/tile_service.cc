#include "blendtile/server/tile_service.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "blendtile/map_encode.h"
#include "blendtile/plane_decode.h"
#include "blendtile/tile_memory.h"

namespace blendtile::server {
namespace {

using nlohmann::json;

constexpr char kTextures[] = "textures";
// The resident memory beside generations and caches: code, libraries, thread stacks, allocator
// slack, the records of connections (docs/design.md §4.2).
constexpr size_t kMemoryMarginBytes = size_t{96} << 20;
constexpr char kTiles[] = "tiles";

size_t bytes_of(const TileSet& t, const MapSamples& samples) {
  size_t n = t.source.size();
  for (const Plane& p : t.variants) n += p.size();
  for (const Plane& p : t.colour_sources) n += p.size();
  for (const auto& planes : t.colour_variants) {
    for (const Plane& p : planes) n += p.size();
  }
  return n * sizeof(float) + sizeof(TileSet) + samples.bytes() + sizeof(MapSamples);
}

size_t bytes_of(const GaussianTiles& g) {
  size_t n = g.table().size();
  for (int v = 0; v < g.count(); ++v) n += g.gaussian(v).size();
  return n * sizeof(float) + sizeof(GaussianTiles) + g.count() * sizeof(Plane);
}

size_t processed_size(const std::variant<CachedTiles, Image, GaussianTiles, Plane>& v) {
  if (const auto* t = std::get_if<CachedTiles>(&v)) return bytes_of(t->tiles, t->map_samples);
  if (const auto* g = std::get_if<GaussianTiles>(&v)) return bytes_of(*g);
  if (const auto* p = std::get_if<Plane>(&v)) return p->size() * sizeof(float) + sizeof(Plane);
  const Image& i = std::get<Image>(v);
  return static_cast<size_t>(i.width()) * i.height() * i.channels() * sizeof(float) + sizeof(Image);
}

Bytes to_bytes(const std::string& s) { return Bytes(s.begin(), s.end()); }

// A vector of the one plane, moved in: a braced list would copy it (its elements are const).
std::vector<Plane> one_plane(Plane plane) {
  std::vector<Plane> planes;
  planes.push_back(std::move(plane));
  return planes;
}

// The plane of a texture's luma taken out of the processed cache: moved where the caller is its
// only owner (put_texture makes it non-const for this), else copied.
template <class Processed>
Plane luma_of_taken(std::shared_ptr<const Processed> v) {
  if (v.use_count() == 1) {
    // The other owners' last reads happen before their release of it; the fence orders those
    // before the move (use_count is a relaxed read).
    std::atomic_thread_fence(std::memory_order_acquire);
    return std::move(const_cast<Plane&>(std::get<Plane>(*v)));
  }
  return std::get<Plane>(*v);
}

// The processed cache's key of an uploaded texture's luma plane.
std::string luma_key(const std::string& texture_id) {
  std::string key = "texture-luma/";  // appended, not `+`: GCC 12's -Wrestrict misfires on that
  return key.append(texture_id);
}

// Heap bytes of a string's characters: none while they fit in the string itself (libstdc++ keeps
// up to 15), else the capacity, its NUL and malloc's header.
size_t string_heap_bytes(const std::string& s) { return s.size() < 16 ? 0 : s.capacity() + 17; }

// Heap bytes of a JSON value's own allocations (std::map nodes, strings), close to what malloc
// hands out, so that a cache of small records is bounded in memory, not in payload.
size_t json_heap_bytes(const json& j) {
  constexpr size_t kNode = 32 + sizeof(std::string) + sizeof(json) + 16;  // rb node + malloc
  switch (j.type()) {
    case json::value_t::object: {
      size_t n = 64;  // the map itself
      for (const auto& [key, value] : j.items()) {
        n += kNode + string_heap_bytes(key) + json_heap_bytes(value);
      }
      return n;
    }
    case json::value_t::array: {
      size_t n = 48 + j.size() * sizeof(json);
      for (const json& value : j) n += json_heap_bytes(value);
      return n;
    }
    case json::value_t::string:
      return sizeof(std::string) + 16 + string_heap_bytes(j.get_ref<const std::string&>());
    default:
      return 0;
  }
}

// What one entry of an LruCache holds beside its value: the list node and the index node, each
// with a copy of the key, and the value's shared_ptr control block.
constexpr size_t kCacheEntryBytes = 2 * (sizeof(std::string) + 48) + 128;

Result<json> parse_stored_json(const Bytes& bytes) {
  json j = json::parse(bytes.begin(), bytes.end(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return Status::Internal("a stored record is not JSON");
  return j;
}

// The planes a tile's set holds, from its metadata: each variant and the source, in luma and,
// for a colour tile, in each channel too; and its 8-bit map samples.
size_t tile_set_bytes(const api::TileInfo& info) {
  const size_t pixels = static_cast<size_t>(info.width) * info.height;
  const size_t variants = info.recipe.value("variants", 1);
  const std::string channel = info.recipe.value("channel", "luma");
  const size_t channels = channel == "rgb" ? 3 : channel == "rgba" ? 4 : 0;
  return pixels * (variants + 1) * (channels + 1) * sizeof(float) + pixels * variants;
}

}  // namespace

size_t decode_bytes(const ImageHeader& t) {
  const size_t samples = static_cast<size_t>(t.width) * t.height * t.channels;
  return samples * (sizeof(float) + (t.bits > 8 ? 2 : 1));
}

size_t generation_bytes(const api::Recipe& recipe, const ImageHeader* texture) {
  const TileRecipe& r = recipe.tile;
  const bool has_texture = texture != nullptr && r.source == SourceKind::kTexture;
  const size_t planes =
      has_texture ? peak_tile_bytes(r, texture->width, texture->height) : peak_tile_bytes(r, 0, 0);
  const size_t samples = static_cast<size_t>(r.width) * r.height * r.variants;
  return (has_texture ? decode_bytes(*texture) : 0) + planes + samples;
}

size_t generation_bound_bytes(int64_t max_source_pixels) {
  const int side = static_cast<int>(std::sqrt(static_cast<double>(max_source_pixels)));
  const ImageHeader largest{side, side, 4, 16, "png"};
  api::Recipe recipe;
  recipe.tile.source = SourceKind::kTexture;
  recipe.tile.width = recipe.tile.height = side - side % 2;
  return generation_bytes(recipe, &largest);
}

TileService::TileService(Store& store, const ServiceOptions& options,
                         const RequestMetrics* requests)
    : store_(store),
      options_(options),
      requests_(requests),
      generation_budget_(options.generation_budget_bytes > 0
                             ? options.generation_budget_bytes
                             : options.generation_workers *
                                   generation_bound_bytes(options.max_source_pixels)),
      gate_(options.generation_workers, options.generation_queue, generation_budget_),
      processed_(options.processed_cache_bytes, processed_size),
      // capacity, not size: an encoder's buffer grows by doubling.
      responses_(options.response_cache_bytes,
                 [](const Bytes& b) { return b.capacity() + sizeof(Bytes) + kCacheEntryBytes; }),
      texture_infos_(options.info_cache_bytes / 5,
                     [](const api::TextureInfo& t) { return cached_bytes(t); }),
      tile_infos_(options.info_cache_bytes - options.info_cache_bytes / 5,
                  [](const api::TileInfo& t) { return cached_bytes(t); }) {}

size_t cached_bytes(const api::TextureInfo& t) {
  return sizeof(t) + string_heap_bytes(t.id) + string_heap_bytes(t.header.format) +
         kCacheEntryBytes;
}

size_t cached_bytes(const api::TileInfo& t) {
  return sizeof(t) + string_heap_bytes(t.id) + json_heap_bytes(t.recipe) + kCacheEntryBytes;
}

Status TileService::busy() const {
  return Status::Unavailable(
      "all " + std::to_string(options_.generation_workers) + " generation workers are busy and " +
      std::to_string(options_.generation_queue) + " requests wait already; try again shortly");
}

Result<api::Stored<api::TextureInfo>> TileService::put_texture(
    std::span<const unsigned char> bytes) {
  const std::string id = api::sha256_hex(bytes);
  if (Result<api::TextureInfo> known = texture_info(id); known.ok())
    return api::Stored<api::TextureInfo>{*known, false};

  BLENDTILE_ASSIGN_OR_RETURN(ImageHeader header, read_header(bytes));
  const int64_t pixels = static_cast<int64_t>(header.width) * header.height;
  if (pixels > options_.max_source_pixels) {
    return Status::TooLarge("image", "the image is " + std::to_string(header.width) + "x" +
                                         std::to_string(header.height) + "; the limit is " +
                                         std::to_string(options_.max_source_pixels) + " pixels");
  }
  // A full decode proves the bytes are a whole image before anything is acknowledged. It decodes
  // the luma alone, which most tiles are made of, and keeps it for the tile that usually follows:
  // a quarter of the whole image in floats (an RGBA one), and no second decode for that tile.
  std::optional<GenerationGate::Ticket> ticket = gate_.enter(decode_bytes(header));
  if (!ticket) {
    ++rejected_;
    return busy();
  }
  DecodeOptions decode;
  decode.max_pixels = options_.max_source_pixels;
  BLENDTILE_ASSIGN_OR_RETURN(std::vector<Plane> luma,
                             decode_planes(bytes, Channel::kLuma, std::nullopt, decode));
  ticket.reset();
  // Made non-const, so that the tile of the texture's own size may take it over (luma_of_taken).
  processed_.put(luma_key(id), std::make_shared<Processed>(std::move(luma[0])));

  api::TextureInfo info{id, header, bytes.size()};
  const json meta = {{"width", header.width},       {"height", header.height},
                     {"channels", header.channels}, {"bits", header.bits},
                     {"format", header.format},     {"bytes", bytes.size()}};
  BLENDTILE_RETURN_IF_ERROR(store_.put(kTextures, id, bytes));
  BLENDTILE_RETURN_IF_ERROR(store_.put(kTextures, id + ".json", to_bytes(meta.dump())));
  texture_infos_.put(id, std::make_shared<const api::TextureInfo>(info));
  return api::Stored<api::TextureInfo>{info, true};
}

Result<api::TextureInfo> TileService::texture_info(const std::string& id) {
  if (auto cached = texture_infos_.get(id)) return *cached;
  Result<Bytes> raw = store_.get(kTextures, id + ".json");
  if (!raw.ok()) {
    if (raw.status().code() == StatusCode::kNotFound) {
      return Status::NotFound("texture '" + id + "' was not uploaded");
    }
    return raw.status();
  }
  BLENDTILE_ASSIGN_OR_RETURN(json meta, parse_stored_json(*raw));
  api::TextureInfo info;
  info.id = id;
  info.header = {meta.value("width", 0), meta.value("height", 0), meta.value("channels", 0),
                 meta.value("bits", 0), meta.value("format", std::string())};
  info.bytes = meta.value("bytes", size_t{0});
  texture_infos_.put(id, std::make_shared<const api::TextureInfo>(info));
  return info;
}

Result<api::Body> TileService::texture_bytes(const std::string& id) {
  BLENDTILE_RETURN_IF_ERROR(texture_info(id).status());
  return responses_.get_or_compute("texture/" + id, [&]() -> Result<api::Body> {
    BLENDTILE_ASSIGN_OR_RETURN(Bytes bytes, store_.get(kTextures, id));
    return std::make_shared<const Bytes>(std::move(bytes));
  });
}

Result<std::shared_ptr<const Image>> TileService::decoded_admitted(const std::string& id) {
  BLENDTILE_ASSIGN_OR_RETURN(
      auto v,
      processed_.get_or_compute("texture/" + id, [&]() -> Result<LruCache<Processed>::Value> {
        Result<Bytes> bytes = store_.get(kTextures, id);
        if (!bytes.ok()) {
          if (bytes.status().code() == StatusCode::kNotFound)
            return Status::NotFound("texture '" + id + "' was not uploaded");
          return bytes.status();
        }
        DecodeOptions decode;
        decode.max_pixels = options_.max_source_pixels;
        BLENDTILE_ASSIGN_OR_RETURN(Image image, decode_image(*bytes, decode));
        return std::make_shared<const Processed>(std::move(image));
      }));
  return std::shared_ptr<const Image>(v, &std::get<Image>(*v));
}

Result<std::shared_ptr<const Image>> TileService::decoded_texture(const std::string& id) {
  if (auto v = processed_.get("texture/" + id))
    return std::shared_ptr<const Image>(v, &std::get<Image>(*v));
  BLENDTILE_ASSIGN_OR_RETURN(api::TextureInfo info, texture_info(id));
  std::optional<GenerationGate::Ticket> ticket = gate_.enter(decode_bytes(info.header));
  if (!ticket) {
    ++rejected_;
    return busy();
  }
  return decoded_admitted(id);
}

// The texture planes make_tiles needs for `recipe` (none for Perlin noise): from the decoded
// image where the cache holds it, else decoded from the stored bytes straight into the planes,
// cropped where the recipe crops, without the whole image in floats; the caller holds a ticket.
Result<std::vector<Plane>> TileService::texture_planes_admitted(const api::Recipe& recipe) {
  const TileRecipe& t = recipe.tile;
  if (t.source != SourceKind::kTexture) return std::vector<Plane>();
  if (auto v = processed_.get("texture/" + recipe.texture))
    return extract_planes(std::get<Image>(*v), t.channel);
  if (t.channel == Channel::kLuma) {
    const std::string key = luma_key(recipe.texture);
    bool whole = false;
    if (auto v = processed_.get(key)) {
      const Plane& luma = std::get<Plane>(*v);
      whole = luma.width() == t.width && luma.height() == t.height;
      if (!whole && crops_centre_only(t)) {
        BLENDTILE_ASSIGN_OR_RETURN(Plane window, fit_to_size(luma, t.width, t.height, Fit::kCrop));
        return one_plane(std::move(window));
      }
      if (!whole) return one_plane(luma);
    }
    // The luma is the tile's source as it is: taken from the cache, so that the generation does
    // not hold it twice (the cache's and its own), and moved where no other request holds it.
    if (whole) {
      if (auto v = processed_.take(key)) return one_plane(luma_of_taken(std::move(v)));
    }
  }
  Result<Bytes> bytes = store_.get(kTextures, recipe.texture);
  if (!bytes.ok()) {
    if (bytes.status().code() == StatusCode::kNotFound)
      return Status::NotFound("texture '" + recipe.texture + "' was not uploaded");
    return bytes.status();
  }
  DecodeOptions decode;
  decode.max_pixels = options_.max_source_pixels;
  std::optional<CentreCrop> crop;
  if (crops_centre_only(t)) crop = CentreCrop{t.width, t.height};
  return decode_planes(*bytes, t.channel, crop, decode);
}

// The planes of a tile and its map samples, made now; the caller holds a generation ticket. The
// recipe comes from the store unless the caller has it already.
Result<CachedTiles> TileService::make_cached_tiles(const std::string& tile_id,
                                                   const api::Recipe* given) {
  api::Recipe recipe;
  if (given) {
    recipe = *given;
  } else {
    BLENDTILE_ASSIGN_OR_RETURN(api::TileInfo info, tile_info(tile_id));
    BLENDTILE_ASSIGN_OR_RETURN(recipe, api::recipe_from_json(info.recipe));
    BLENDTILE_RETURN_IF_ERROR(api::resolve(recipe, info.width, info.height));
  }
  BLENDTILE_ASSIGN_OR_RETURN(std::vector<Plane> planes, texture_planes_admitted(recipe));
  BLENDTILE_ASSIGN_OR_RETURN(TileSet tiles, make_tiles(recipe.tile, std::move(planes)));
  // Maps are 8-bit unless asked otherwise: their samples are made once, here.
  MapSamples samples = store_map_samples(tiles.variants, 8);
  return CachedTiles{std::move(tiles), std::move(samples)};
}

// The planes of a tile, from the cache or made now (the caller holds a generation ticket).
// A set too large for the processed cache is kept without its sources where the rest then fits
// (a 4096² one at --cache-mb 256): its image and maps are served from it, and only a render of
// its sources (render_source) makes the set again, as every render of it would otherwise.
Result<std::shared_ptr<const CachedTiles>> TileService::tiles_admitted(const std::string& tile_id,
                                                                       const api::Recipe* given,
                                                                       bool needs_sources) {
  const std::string key = "tiles/" + tile_id;
  BLENDTILE_ASSIGN_OR_RETURN(
      auto v, processed_.get_or_compute(key, [&]() -> Result<LruCache<Processed>::Value> {
        BLENDTILE_ASSIGN_OR_RETURN(CachedTiles made, make_cached_tiles(tile_id, given));
        const size_t capacity = processed_.stats().capacity;
        const size_t room = capacity - std::min(capacity, key.size());  // the entry keeps its key
        if (!needs_sources && bytes_of(made.tiles, made.map_samples) > room) {
          made.tiles.source = Plane();
          made.tiles.colour_sources.clear();
        }
        return std::make_shared<const Processed>(std::move(made));
      }));
  std::shared_ptr<const CachedTiles> tiles(v, &std::get<CachedTiles>(*v));
  if (needs_sources && tiles->tiles.source.empty()) {
    v.reset();
    tiles.reset();
    BLENDTILE_ASSIGN_OR_RETURN(CachedTiles made, make_cached_tiles(tile_id, given));
    return std::make_shared<const CachedTiles>(std::move(made));
  }
  return tiles;
}

// The tile's variants Gaussianized for stochastic maps, from the cache or made now (a sort of
// all their samples), once however many maps ask; the caller holds a generation ticket.
std::shared_ptr<const GaussianTiles> TileService::gaussian_admitted(const std::string& tile_id,
                                                                    const TileSet& tiles) {
  // Kept only beside the tile set it comes from: where the two do not fit in the cache together,
  // each would evict the other and every map would make both again.
  size_t tile_bytes = 0;
  for (const Plane& p : tiles.variants) tile_bytes += p.size() * sizeof(float);
  if (2 * (2 * tile_bytes) > processed_.stats().capacity) {
    return std::make_shared<const GaussianTiles>(std::span<const Plane>(tiles.variants));
  }
  Result<LruCache<Processed>::Value> v =
      processed_.get_or_compute("gaussian/" + tile_id, [&]() -> Result<LruCache<Processed>::Value> {
        return std::make_shared<const Processed>(std::in_place_type<GaussianTiles>,
                                                 std::span<const Plane>(tiles.variants));
      });
  if (!v.ok()) return nullptr;  // the renderer makes its own
  return std::shared_ptr<const GaussianTiles>(*v, &std::get<GaussianTiles>(**v));
}

Result<api::Stored<api::TileInfo>> TileService::put_tile(const api::Recipe& recipe) {
  const std::string id = api::recipe_id(recipe);
  if (has_tile(id)) {
    BLENDTILE_ASSIGN_OR_RETURN(api::TileInfo info, tile_info(id));
    return api::Stored<api::TileInfo>{info, false};
  }
  std::optional<ImageHeader> texture;
  if (recipe.tile.source == SourceKind::kTexture) {
    BLENDTILE_ASSIGN_OR_RETURN(api::TextureInfo t, texture_info(recipe.texture));
    texture = t.header;
  }
  const size_t bytes = generation_bytes(recipe, texture ? &*texture : nullptr);
  if (bytes > generation_budget_) {
    return Status::TooLarge("recipe", "making this tile needs " + std::to_string(bytes >> 20) +
                                          " MiB; the server's generations may hold " +
                                          std::to_string(generation_budget_ >> 20) +
                                          " MiB together");
  }
  std::optional<GenerationGate::Ticket> ticket = gate_.enter(bytes);
  if (!ticket) {
    ++rejected_;
    return busy();
  }
  BLENDTILE_ASSIGN_OR_RETURN(auto tiles, tiles_admitted(id, &recipe));
  ticket.reset();
  api::TileInfo info{id, api::to_json(recipe), recipe.tile.width, recipe.tile.height,
                     tiles->tiles.metrics};
  const json record = {{"recipe", info.recipe},
                       {"width", info.width},
                       {"height", info.height},
                       {"metrics", api::metrics_json(info.metrics)}};
  BLENDTILE_RETURN_IF_ERROR(store_.put(kTiles, id + ".json", to_bytes(record.dump())));
  tile_infos_.put(id, std::make_shared<const api::TileInfo>(info));
  return api::Stored<api::TileInfo>{info, true};
}

bool TileService::has_tile(const std::string& id) {
  return tile_infos_.get(id) != nullptr || store_.exists(kTiles, id + ".json");
}

Result<api::TileInfo> TileService::tile_info(const std::string& id) {
  if (auto cached = tile_infos_.get(id)) return *cached;
  Result<Bytes> raw = store_.get(kTiles, id + ".json");
  if (!raw.ok()) {
    if (raw.status().code() == StatusCode::kNotFound)
      return Status::NotFound("no tile '" + id + "'");
    return raw.status();
  }
  BLENDTILE_ASSIGN_OR_RETURN(json record, parse_stored_json(*raw));
  api::TileInfo info;
  info.id = id;
  info.recipe = record.value("recipe", json::object());
  info.width = record.value("width", 0);
  info.height = record.value("height", 0);
  info.metrics = api::metrics_from_json(record.value("metrics", json::object()));
  tile_infos_.put(id, std::make_shared<const api::TileInfo>(info));
  return info;
}

Result<api::Rendered> TileService::render(const std::string& key, const std::string& tile_id,
                                          const Renderer& render) {
  return render_tiles(key, {tile_id},
                      [&](std::span<const api::RenderInputs> inputs) { return render(inputs[0]); });
}

Result<api::Rendered> TileService::render_source(const std::string& key, const std::string& tile_id,
                                                 const Renderer& render) {
  return render_sets(
      key, {tile_id}, [&](std::span<const api::RenderInputs> inputs) { return render(inputs[0]); },
      /*needs_sources=*/true);
}

Result<api::Rendered> TileService::render_tiles(const std::string& key,
                                                const std::vector<std::string>& tile_ids,
                                                const TilesRenderer& render) {
  return render_sets(key, tile_ids, render, /*needs_sources=*/false);
}

Result<api::Rendered> TileService::render_sets(const std::string& key,
                                               const std::vector<std::string>& tile_ids,
                                               const TilesRenderer& render, bool needs_sources) {
  // A render keeps every tile set it names alive until it ends, outside the cache's bound: the
  // sets of several tiles must fit in the processed cache together (one tile alone always may).
  std::set<std::string_view> distinct(tile_ids.begin(), tile_ids.end());
  if (distinct.size() > 1) {
    size_t bytes = 0;
    for (std::string_view id : distinct) {
      BLENDTILE_ASSIGN_OR_RETURN(api::TileInfo info, tile_info(std::string(id)));
      bytes += tile_set_bytes(info);
    }
    const size_t capacity = processed_.stats().capacity;
    if (bytes > capacity) {
      return Status::InvalidArgument(
          "tiles", "the " + std::to_string(distinct.size()) +
                       " tiles named (as tiles or tile layers) need " +
                       std::to_string(bytes >> 20) + " MiB of planes together; at most " +
                       std::to_string(capacity >> 20) +
                       " MiB (the processed cache, --cache-mb x 15/32) fit");
    }
  }
  bool hit = false;
  BLENDTILE_ASSIGN_OR_RETURN(
      api::Body body,
      responses_.get_or_compute(
          key,
          [&]() -> Result<api::Body> {
            // A render counts as one generation's bound: it may make the tile sets it names.
            std::optional<GenerationGate::Ticket> ticket =
                gate_.enter(generation_budget_ / std::max(1, options_.generation_workers));
            if (!ticket) {
              ++rejected_;
              return busy();
            }
            // One ticket for every tile: making a tile set takes none of its own, so waiting for
            // another request's tile never waits for a slot this request holds.
            std::vector<std::shared_ptr<const CachedTiles>> tiles;
            for (const std::string& id : tile_ids) {
              BLENDTILE_ASSIGN_OR_RETURN(auto t, tiles_admitted(id, nullptr, needs_sources));
              tiles.push_back(std::move(t));
            }
            std::vector<api::RenderInputs> inputs;
            inputs.reserve(tiles.size());
            for (size_t i = 0; i < tiles.size(); ++i) {
              const TileSet& set = tiles[i]->tiles;
              inputs.push_back({set, &tiles[i]->map_samples, [this, &id = tile_ids[i], &set] {
                                  return gaussian_admitted(id, set);
                                }});
            }
            BLENDTILE_ASSIGN_OR_RETURN(Bytes bytes, render(inputs));
            return std::make_shared<const Bytes>(std::move(bytes));
          },
          &hit));
  return api::Rendered{std::move(body), hit};
}

std::string TileService::metrics_text() {
  std::ostringstream out;
  if (requests_) out << requests_->render();
  const std::pair<const char*, CacheStats> caches[] = {{"processed", processed_.stats()},
                                                       {"responses", responses_.stats()}};
  auto family = [&](const char* name, const char* type, const char* help, auto field) {
    out << "# HELP blendtile_cache_" << name << " " << help << "\n# TYPE blendtile_cache_" << name
        << " " << type << "\n";
    for (const auto& [cache, s] : caches) {
      out << "blendtile_cache_" << name << "{cache=\"" << cache << "\"} " << field(s) << "\n";
    }
  };
  family("hits_total", "counter", "Lookups answered from the cache.",
         [](const CacheStats& s) { return s.hits; });
  family("misses_total", "counter", "Lookups not in the cache.",
         [](const CacheStats& s) { return s.misses; });
  family("evictions_total", "counter", "Entries evicted to stay within the byte bound.",
         [](const CacheStats& s) { return s.evictions; });
  family("bytes", "gauge", "Bytes held.", [](const CacheStats& s) { return s.bytes; });
  family("capacity_bytes", "gauge", "The byte bound.",
         [](const CacheStats& s) { return s.capacity; });
  family("entries", "gauge", "Entries held.", [](const CacheStats& s) { return s.entries; });
  out << "# HELP blendtile_generations_in_flight Generations running now.\n"
      << "# TYPE blendtile_generations_in_flight gauge\n"
      << "blendtile_generations_in_flight " << gate_.running() << "\n"
      << "# HELP blendtile_generations_queued Generations waiting for a worker.\n"
      << "# TYPE blendtile_generations_queued gauge\n"
      << "blendtile_generations_queued " << gate_.waiting() << "\n"
      << "# HELP blendtile_generation_bytes Bytes the running generations may hold at their peak.\n"
      << "# TYPE blendtile_generation_bytes gauge\n"
      << "blendtile_generation_bytes " << gate_.bytes_in_flight() << "\n"
      << "# HELP blendtile_generation_budget_bytes Bytes the generations may hold together.\n"
      << "# TYPE blendtile_generation_budget_bytes gauge\n"
      << "blendtile_generation_budget_bytes " << generation_budget_ << "\n"
      << "# HELP blendtile_memory_ceiling_bytes The documented resident-memory ceiling: generation "
         "budget, caches, a fixed margin.\n"
      << "# TYPE blendtile_memory_ceiling_bytes gauge\n"
      << "blendtile_memory_ceiling_bytes "
      << generation_budget_ + options_.processed_cache_bytes + options_.response_cache_bytes +
             options_.info_cache_bytes + kMemoryMarginBytes
      << "\n"
      << "# HELP blendtile_generations_rejected_total Generations refused with 503 (queue full).\n"
      << "# TYPE blendtile_generations_rejected_total counter\n"
      << "blendtile_generations_rejected_total " << rejected_.load() << "\n";
  return out.str();
}

}  // namespace blendtile::server
