// The layer routes: splat maps of one map (thresholds) or of several tiles (heights), and blends
// of N layers, each a texture or a tile (http_support.h).
#include <nlohmann/json.hpp>

#include "blendtile/api/recipe_codec.h"
#include "blendtile/colour_map.h"
#include "blendtile/layers.h"
#include "blendtile/splat.h"
#include "http_support.h"

namespace blendtile::api::http_support {
namespace {

using httplib::Request;
using httplib::Response;
using nlohmann::json;

const char* const kMapParams[] = {"width", "height",      "x",     "y",
                                  "seed",  "arrangement", "patch", "sharpness"};

std::set<std::string, std::less<>> allowed(std::initializer_list<const char*> names) {
  std::set<std::string, std::less<>> s = kOutputParams;
  for (const char* n : kMapParams) s.insert(n);
  for (const char* n : names) s.insert(n);
  return s;
}

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> parts;
  size_t pos = 0;
  while (true) {
    const size_t comma = text.find(',', pos);
    parts.push_back(text.substr(pos, comma - pos));
    if (comma == std::string::npos) return parts;
    pos = comma + 1;
  }
}

std::string joined(const std::vector<std::string>& parts) {
  std::string s;
  for (const std::string& p : parts) s += (s.empty() ? "" : ",") + p;
  return s;
}

// A comma-separated list of 2 … 8 entries.
Result<std::vector<std::string>> list_param(const Query& q, const char* name) {
  if (!q.has(name)) return Status::Malformed(Field(std::string_view(name)), "is required");
  std::vector<std::string> parts = split(q.text(name, ""));
  if (parts.size() < kMinLayers || parts.size() > kMaxLayers) {
    return Status::InvalidArgument(
        Field(std::string_view(name)),
        "must list from 2 to 8 comma-separated ids, not " + std::to_string(parts.size()));
  }
  return parts;
}

Result<std::vector<double>> thresholds_param(const Query& q) {
  if (!q.has("thresholds")) return std::vector<double>{};  // evenly spaced
  return parse_thresholds(q.text("thresholds", ""));
}

std::string thresholds_key(const LayerOptions& o) {
  std::string s;
  for (double t : o.thresholds) s += (s.empty() ? "" : ",") + json(t).dump();
  return s;
}

Result<LayerOptions> layer_options_of(const Query& q, int layers) {
  LayerOptions o;
  o.layers = layers;
  BLENDTILE_ASSIGN_OR_RETURN(o.thresholds, thresholds_param(q));
  BLENDTILE_ASSIGN_OR_RETURN(o.softness, q.number("softness", 0.2, 0.0, 1.0));
  BLENDTILE_RETURN_IF_ERROR(resolve(o));
  return o;
}

// What a splat image holds and how it is written.
struct SplatOutput {
  SplatSelection selection;
  Output out;
  uint32_t scale = 0;
  std::string key;
};

Result<SplatOutput> splat_output_of(const Query& q, int layers, const MapOptions& map) {
  SplatOutput s;
  BLENDTILE_ASSIGN_OR_RETURN(int64_t part, q.integer("part", 1, 1, 2));
  BLENDTILE_ASSIGN_OR_RETURN(int64_t layer, q.integer("layer", 0, 1, kMaxLayers));
  if (q.has("part") && q.has("layer")) {
    return Status::InvalidArgument("layer", "give part (four layers in RGBA) or layer, not both");
  }
  s.selection = {static_cast<int>(part), static_cast<int>(layer)};
  BLENDTILE_RETURN_IF_ERROR(validate(s.selection, layers));
  BLENDTILE_ASSIGN_OR_RETURN(s.out, output_of(q, 32));
  if (s.out.encode.format == Format::kJpeg) {
    return Status::InvalidArgument("format", "splat maps are png, tiff, exr or raw: jpeg is lossy");
  }
  if (s.out.encode.format == Format::kExr && s.out.encode.bits != 32) {
    return Status::InvalidArgument("bits", kSplatExrBits);
  }
  BLENDTILE_RETURN_IF_ERROR(validate(s.out.encode, s.selection.channels()));
  BLENDTILE_RETURN_IF_ERROR(check_encodable(s.out.encode, map.width, map.height));
  const Format f = s.out.encode.format;
  s.scale = splat_scale(f == Format::kExr || f == Format::kRaw || s.out.encode.bits == 32,
                        s.out.encode.bits);
  s.key = (layer > 0 ? "&layer=" + std::to_string(layer) : "&part=" + std::to_string(part)) + "&" +
          s.out.key;
  return s;
}

Result<Bytes> encode_splat(WeightRows& weights, const SplatOutput& s, const MapOptions& map) {
  SplatRows rows(weights, s.selection, s.scale);
  return encode_rows(
      map.width, map.height, rows.channels(), [&](int y, float* row) { rows.row(y, row); },
      s.out.encode);
}

MapTiles map_tiles(const RenderInputs& in, const MapOptions& map) {
  return {in.tiles.variants, gaussian_of(in, map), &in.tiles};
}

// The shape every layer route ends with: 304 on a matching ETag, else the backend's cached or
// fresh rendering from the tiles named.
void finish(const Request& req, Response& res, Backend& backend, const std::string& key,
            const std::vector<std::string>& tile_ids, Format format,
            const Backend::TilesRenderer& render) {
  if (answered_not_modified(req, res, etag_of(key))) return;
  Result<Rendered> r = backend.render_tiles(key, tile_ids, render);
  if (!r.ok()) {
    res.headers.erase("ETag");
    res.headers.erase("Cache-Control");
    return send_status(res, r.status());
  }
  res.set_header("X-Cache", r->cache_hit ? "hit" : "miss");
  send_body(res, r->body, content_type(format));
}

Result<TileInfo> tile_of(Backend& backend, const std::string& id, const char* param) {
  if (!is_hex_id(id, 32)) {
    return Status::InvalidArgument(
        Field(std::string_view(param)),
        "must list tile ids: 32 lowercase hex digits, not '" + id.substr(0, 40) + "'");
  }
  Result<TileInfo> info = backend.tile_info(id);
  if (!info.ok() && info.status().code() == StatusCode::kNotFound) {
    return Status::NotFound("no tile '" + id + "' (parameter " + param + ")");
  }
  return info;
}

// A stochastic map's patch, when left out, follows each tile's own size: an output of several
// tiles keys the patch of each beyond the first, so that a patch given as the first tile's
// default and one left out never share a key.
std::string patch_key(const MapOptions& map, const TileInfo& tile) {
  if (map.arrangement != Arrangement::kStochastic) return "";
  return "&patch_of=" + std::to_string(effective_patch(map, tile.width, tile.height));
}

// A blend layer named by id: an uploaded texture (64 hex digits) or a tile (32). A tile layer is
// rendered from the tile's planes, so it is kept as its index among the render's tile ids.
struct LayerRef {
  std::shared_ptr<const Image> texture;
  int tile_input = -1;
  int tile_channels = 1;  // 3 or 4: a colour tile, whose layer is its colour map
};

struct Layers {
  std::vector<LayerRef> refs;
  std::string key;
};

// `params` names each id's parameter (one for all, or one each).
Result<Layers> layers_of(Backend& backend, const std::vector<std::string>& ids,
                         const std::vector<const char*>& params, const Query& q,
                         int64_t max_map_pixels, std::vector<std::string>& tile_ids) {
  Layers out;
  for (size_t i = 0; i < ids.size(); ++i) {
    const std::string& id = ids[i];
    const char* param = params[params.size() == 1 ? 0 : i];
    LayerRef ref;
    if (is_hex_id(id, 64)) {
      Result<std::shared_ptr<const Image>> image = backend.decoded_texture(id);
      if (!image.ok() && image.status().code() == StatusCode::kNotFound) {
        return Status::NotFound("texture '" + id + "' (parameter " + param + ") was not uploaded");
      }
      BLENDTILE_ASSIGN_OR_RETURN(ref.texture, std::move(image));
    } else if (is_hex_id(id, 32)) {
      if (!backend.has_tile(id)) {
        return Status::NotFound("no tile '" + id + "' (parameter " + param + ")");
      }
      BLENDTILE_ASSIGN_OR_RETURN(TileInfo info, tile_of(backend, id, param));
      std::string unused;
      BLENDTILE_ASSIGN_OR_RETURN(MapOptions map, map_options_of(q, info, max_map_pixels, unused));
      ref.tile_channels = channels_of(info);
      if (ref.tile_channels > 1 && map.arrangement == Arrangement::kStochastic) {
        BLENDTILE_RETURN_IF_ERROR(check_colour_stochastic_tiles(
            info.width, info.height, info.recipe.value("variants", 1), ref.tile_channels));
      }
      out.key += patch_key(map, info);
      ref.tile_input = static_cast<int>(tile_ids.size());
      tile_ids.push_back(id);
    } else {
      return Status::InvalidArgument(Field(std::string_view(param)),
                                     "must be a texture id (64 lowercase hex digits) or a tile id "
                                     "(32), not '" +
                                         id.substr(0, 70) + "'");
    }
    out.refs.push_back(std::move(ref));
  }
  return out;
}

int layer_channels(const std::vector<LayerRef>& refs) {
  for (const LayerRef& r : refs) {
    if (r.tile_channels == 4) return 4;
  }
  std::vector<BlendLayer> layers;
  for (const LayerRef& r : refs) {
    if (r.texture) layers.push_back({r.texture.get(), {}});
  }
  return blend_channels(layers);
}

// The blend of `refs` with `weights`, its tile layers from `inputs`.
Result<Bytes> encode_blend(WeightRows& weights, const std::vector<LayerRef>& refs,
                           std::span<const RenderInputs> inputs, const MapOptions& map,
                           const EncodeOptions& encode) {
  std::vector<BlendLayer> layers;
  for (const LayerRef& r : refs) {
    if (r.texture) {
      layers.push_back({r.texture.get(), {}});
    } else {
      layers.push_back({nullptr, map_tiles(inputs[r.tile_input], map)});
    }
  }
  LayerBlendRows rows(weights, layers);
  return encode_rows(
      map.width, map.height, rows.channels(), [&](int y, float* row) { rows.row(y, row); }, encode);
}

// The tiles of a height splat or blend, their map, and depth: the key's start.
struct HeightSource {
  std::vector<std::string> tiles;
  MapOptions map;
  double depth = 0.2;
  std::string key;
};

Result<HeightSource> height_source_of(const Query& q, Backend& backend, int64_t max_map_pixels) {
  HeightSource h;
  BLENDTILE_ASSIGN_OR_RETURN(h.tiles, list_param(q, "tiles"));
  h.key = "tiles=" + joined(h.tiles) + "&";
  for (size_t i = 0; i < h.tiles.size(); ++i) {
    BLENDTILE_ASSIGN_OR_RETURN(TileInfo info, tile_of(backend, h.tiles[i], "tiles"));
    // Each tile's own checks (a stochastic map's size); the key needs the map once, since the
    // tile ids fix every tile's size and so each default patch.
    std::string key;
    BLENDTILE_ASSIGN_OR_RETURN(MapOptions map, map_options_of(q, info, max_map_pixels, key));
    if (i == 0) {
      h.map = map;
      h.key += key;
    } else {
      h.key += patch_key(map, info);
    }
  }
  BLENDTILE_ASSIGN_OR_RETURN(h.depth, q.number("depth", 0.2, 0.0, 1.0));
  BLENDTILE_RETURN_IF_ERROR(validate_depth(h.depth));
  h.key += "&depth=" + json(h.depth).dump();
  return h;
}

std::vector<MapTiles> heights_of(std::span<const RenderInputs> inputs, size_t n,
                                 const MapOptions& map) {
  std::vector<MapTiles> heights;
  for (size_t i = 0; i < n; ++i) heights.push_back(map_tiles(inputs[i], map));
  return heights;
}

// What a route on one tile reads first: the tile id checked, the query against `allowed`, and
// the map options of the tile's record, with the cache key begun as "<kind>/<id>?" and the
// map's part of it.
struct TileRequest {
  std::string id;
  Query query;
  std::string key;
  MapOptions map;
};

Result<TileRequest> tile_request(const Request& req,
                                 const std::set<std::string, std::less<>>& allowed,
                                 const char* kind, Backend& backend, int64_t max_map_pixels) {
  TileRequest r;
  r.id = req.matches[1];
  BLENDTILE_RETURN_IF_ERROR(check_tile_id(r.id));
  BLENDTILE_ASSIGN_OR_RETURN(r.query, Query::from(params_of(req), allowed));
  BLENDTILE_ASSIGN_OR_RETURN(TileInfo tile, backend.tile_info(r.id));
  r.key = std::string(kind) + "/" + r.id + "?";
  BLENDTILE_ASSIGN_OR_RETURN(r.map, map_options_of(r.query, tile, max_map_pixels, r.key));
  return r;
}

}  // namespace

void get_tile_splat(const Request& req, Response& res, Backend& backend, const ApiOptions& limits) {
  static const auto kAllowed = allowed({"layers", "thresholds", "softness", "part", "layer"});
  Result<TileRequest> r = tile_request(req, kAllowed, "splat", backend, limits.max_map_pixels);
  if (!r.ok()) return send_status(res, r.status());
  const std::string& id = r->id;
  const Query* q = &r->query;
  std::string& key = r->key;
  const MapOptions* map = &r->map;
  Result<int64_t> n = q->integer("layers", 4, kMinLayers, kMaxLayers);
  if (!n.ok()) return send_status(res, n.status());
  Result<LayerOptions> layers = layer_options_of(*q, static_cast<int>(*n));
  if (!layers.ok()) return send_status(res, layers.status());
  Result<SplatOutput> out = splat_output_of(*q, layers->layers, *map);
  if (!out.ok()) return send_status(res, out.status());
  key += "&layers=" + std::to_string(layers->layers) + "&thresholds=" + thresholds_key(*layers) +
         "&softness=" + json(layers->softness).dump() + out->key;
  finish(req, res, backend, key, {id}, out->out.encode.format,
         [map = *map, layers = *layers, out = *out](std::span<const RenderInputs> in) {
           WeightRows weights(map_tiles(in[0], map), map, layers);
           return encode_splat(weights, out, map);
         });
}

void get_height_splat(const Request& req, Response& res, Backend& backend,
                      const ApiOptions& limits) {
  static const auto kAllowed = allowed({"tiles", "depth", "part", "layer"});
  Result<Query> q = Query::from(params_of(req), kAllowed);
  if (!q.ok()) return send_status(res, q.status());
  Result<HeightSource> h = height_source_of(*q, backend, limits.max_map_pixels);
  if (!h.ok()) return send_status(res, h.status());
  Result<SplatOutput> out = splat_output_of(*q, static_cast<int>(h->tiles.size()), h->map);
  if (!out.ok()) return send_status(res, out.status());
  const std::string key = "splat?" + h->key + out->key;
  finish(req, res, backend, key, h->tiles, out->out.encode.format,
         [h = *h, out = *out](std::span<const RenderInputs> in) {
           const std::vector<MapTiles> heights = heights_of(in, h.tiles.size(), h.map);
           WeightRows weights(heights, h.map, h.depth);
           return encode_splat(weights, out, h.map);
         });
}

void get_height_blend(const Request& req, Response& res, Backend& backend,
                      const ApiOptions& limits) {
  static const auto kAllowed = allowed({"tiles", "depth", "layers"});
  Result<Query> q = Query::from(params_of(req), kAllowed);
  if (!q.ok()) return send_status(res, q.status());
  Result<HeightSource> h = height_source_of(*q, backend, limits.max_map_pixels);
  if (!h.ok()) return send_status(res, h.status());
  Result<std::vector<std::string>> ids = list_param(*q, "layers");
  if (!ids.ok()) return send_status(res, ids.status());
  if (ids->size() != h->tiles.size()) {
    return send_status(
        res, Status::InvalidArgument(
                 "layers", "needs one layer per tile: " + std::to_string(h->tiles.size()) +
                               " tiles, " + std::to_string(ids->size()) + " layers"));
  }
  std::vector<std::string> tile_ids = h->tiles;
  Result<Layers> layers = layers_of(backend, *ids, {"layers"}, *q, limits.max_map_pixels, tile_ids);
  if (!layers.ok()) return send_status(res, layers.status());
  Result<Output> out = output_of(*q);
  if (!out.ok()) return send_status(res, out.status());
  const int channels = layer_channels(layers->refs);
  for (Status s : {validate(out->encode, channels),
                   check_encodable(out->encode, h->map.width, h->map.height)}) {
    if (!s.ok()) return send_status(res, s);
  }
  const std::string key =
      "blend?" + h->key + "&layers=" + joined(*ids) + layers->key + "&" + out->key;
  finish(req, res, backend, key, tile_ids, out->encode.format,
         [h = *h, refs = layers->refs, encode = out->encode](std::span<const RenderInputs> in) {
           const std::vector<MapTiles> heights = heights_of(in, h.tiles.size(), h.map);
           WeightRows weights(heights, h.map, h.depth);
           return encode_blend(weights, refs, in, h.map, encode);
         });
}

bool wants_layer_blend(const Request& req) {
  if (req.has_param("layers")) return true;
  for (const char* p : {"a", "b"}) {
    if (req.get_param_value_count(p) == 1 && is_hex_id(req.get_param_value(p), 32)) return true;
  }
  return false;
}

void get_layer_blend(const Request& req, Response& res, Backend& backend,
                     const ApiOptions& limits) {
  static const auto kAllowed = allowed({"a", "b", "threshold", "layers", "thresholds", "softness"});
  Result<TileRequest> r = tile_request(req, kAllowed, "blend", backend, limits.max_map_pixels);
  if (!r.ok()) return send_status(res, r.status());
  const std::string& id = r->id;
  const Query* q = &r->query;
  std::string& key = r->key;
  const MapOptions* map = &r->map;

  std::vector<std::string> ids;
  LayerOptions options;
  const bool n_layers = q->has("layers");
  if (n_layers) {
    for (const char* p : {"a", "b", "threshold"}) {
      if (q->has(p)) {
        return send_status(res, Status::InvalidArgument(
                                    Field(std::string_view(p)),
                                    "belongs to the two-layer form; with layers= give thresholds"));
      }
    }
    Result<std::vector<std::string>> list = list_param(*q, "layers");
    if (!list.ok()) return send_status(res, list.status());
    ids = *list;
    Result<LayerOptions> o = layer_options_of(*q, static_cast<int>(ids.size()));
    if (!o.ok()) return send_status(res, o.status());
    options = *o;
  } else {
    if (q->has("thresholds")) {
      return send_status(res, Status::InvalidArgument("thresholds", "belongs to layers="));
    }
    for (const char* p : {"a", "b"}) {
      if (!q->has(p)) {
        return send_status(res, Status::Malformed(Field(std::string_view(p)),
                                                  "is required: a texture or tile id"));
      }
      ids.push_back(q->text(p, ""));
    }
    // The two-layer form: threshold in [0, 1] as it always was.
    Result<double> t = q->number("threshold", 0.5, 0.0, 1.0);
    if (!t.ok()) return send_status(res, t.status());
    Result<double> s = q->number("softness", 0.2, 0.0, 1.0);
    if (!s.ok()) return send_status(res, s.status());
    options.layers = 2;
    options.thresholds = {*t};
    options.softness = *s;
  }
  std::vector<std::string> tile_ids = {id};
  Result<Layers> layers =
      layers_of(backend, ids,
                n_layers ? std::vector<const char*>{"layers"} : std::vector<const char*>{"a", "b"},
                *q, limits.max_map_pixels, tile_ids);
  if (!layers.ok()) return send_status(res, layers.status());
  Result<Output> out = output_of(*q);
  if (!out.ok()) return send_status(res, out.status());
  const int channels = layer_channels(layers->refs);
  for (Status s :
       {validate(out->encode, channels), check_encodable(out->encode, map->width, map->height)}) {
    if (!s.ok()) return send_status(res, s);
  }
  // The two-layer form keys as it always has; a tile id (32 digits) cannot be read as a texture
  // id (64), so the key still names the output alone.
  if (n_layers) {
    key += "&layers=" + joined(ids) + "&thresholds=" + thresholds_key(options) +
           "&softness=" + json(options.softness).dump() + layers->key + "&" + out->key;
  } else {
    key += "&a=" + ids[0] + "&b=" + ids[1] + "&threshold=" + json(options.thresholds[0]).dump() +
           "&softness=" + json(options.softness).dump() + layers->key + "&" + out->key;
  }
  finish(req, res, backend, key, tile_ids, out->encode.format,
         [map = *map, options, refs = layers->refs,
          encode = out->encode](std::span<const RenderInputs> in) {
           WeightRows weights(map_tiles(in[0], map), map, options);
           return encode_blend(weights, refs, in, map, encode);
         });
}

}  // namespace blendtile::api::http_support
