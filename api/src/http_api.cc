#include "blendtile/api/http_api.h"

#include <httplib.h>

#include <charconv>
#include <memory>
#include <mutex>
#include <set>
#include <shared_mutex>
#include <unordered_map>

#include "blendtile/api/output_contract.h"
#include "blendtile/api/problem.h"
#include "blendtile/api/query.h"
#include "blendtile/api/shade_query.h"
#include "blendtile/blend.h"
#include "blendtile/colour_encode.h"
#include "blendtile/colour_map.h"
#include "blendtile/map.h"
#include "blendtile/map_encode.h"
#include "blendtile/shade_encode.h"
#include "http_support.h"

namespace blendtile::api {
// Shared with the routes of other files (http_support.h).
namespace http_support {

using httplib::ContentReader;
using httplib::Request;
using httplib::Response;
using nlohmann::json;

namespace {

constexpr char kImmutable[] = "public, max-age=31536000, immutable";

void send_problem(Response& res, const Problem& p) {
  res.status = p.status;
  if (p.status == 503) res.set_header("Retry-After", "1");
  res.set_content(problem_json(p), "application/problem+json");
}

}  // namespace

void send_status(Response& res, const Status& s) { send_problem(res, problem_from_status(s)); }

namespace {

// A body refused part-way leaves unread bytes on the connection, so it cannot carry another
// request. httplib closes a connection when a content provider reports failure; this one writes
// the whole problem first, then reports it, so the client gets the answer and then the close.
void send_body_problem(Response& res, const Status& s) {
  const Problem p = problem_from_status(s);
  res.status = p.status;
  res.set_header("Connection", "close");
  auto body = std::make_shared<const std::string>(problem_json(p));
  res.set_content_provider(body->size(), "application/problem+json",
                           [body](size_t offset, size_t length, httplib::DataSink& sink) {
                             sink.write(body->data() + offset, length);
                             return false;  // done: close the connection
                           });
}

// A file built into the binary: no copy, and revalidated on every use (it changes with the build).
void send_static(Response& res, std::string_view text, const char* content_type) {
  res.set_header("Cache-Control", "no-cache");
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_content_provider(text.size(), content_type,
                           [text](size_t offset, size_t length, httplib::DataSink& sink) {
                             return sink.write(text.data() + offset, length);
                           });
}

// httplib answers 400 by itself both for a request line it cannot parse and for headers it
// cannot read (a line over its 8 KiB limit, or the connection cut before the blank line). When
// the request line parsed (its path and version are known) and no body was announced, it was the
// headers.
bool headers_were_unreadable(const Request& req) {
  return !req.path.empty() && (req.version == "HTTP/1.1" || req.version == "HTTP/1.0") &&
         !req.has_header("Content-Length") && !req.has_header("Transfer-Encoding");
}

void send_json(Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(), "application/json");
}

}  // namespace

// Sends a shared body without copying it: the response holds a reference until it is written.
void send_body(Response& res, Body body, std::string_view content_type) {
  const size_t size = body->size();
  res.set_content_provider(
      size, std::string(content_type),
      [body = std::move(body)](size_t offset, size_t length, httplib::DataSink& sink) {
        if (!sink.is_writable()) return false;
        return sink.write(reinterpret_cast<const char*>(body->data()) + offset, length);
      });
}

// Every response's ETag: its complete key under the output contract's version, so a version
// bump gives every URL a new ETag and a cache that revalidates gets the new bytes.
std::string etag_of(std::string_view key) {
  const std::string versioned =
      "v" + std::to_string(kOutputContractVersion) + "/" + std::string(key);
  return "\"" + sha256_hex(versioned).substr(0, 32) + "\"";
}

namespace {

// True when If-None-Match names `etag` (weak comparison, as RFC 9110 asks for GET) or is "*".
bool not_modified(const Request& req, const std::string& etag) {
  if (!req.has_header("If-None-Match")) return false;
  const std::string header = req.get_header_value("If-None-Match");
  size_t pos = 0;
  while (pos < header.size()) {
    size_t end = header.find(',', pos);
    if (end == std::string::npos) end = header.size();
    std::string tag = header.substr(pos, end - pos);
    tag.erase(0, tag.find_first_not_of(" \t"));
    tag.erase(tag.find_last_not_of(" \t") + 1);
    if (tag.rfind("W/", 0) == 0) tag.erase(0, 2);
    if (tag == "*" || tag == etag) return true;
    pos = end + 1;
  }
  return false;
}

void set_cache_headers(Response& res, const std::string& etag) {
  res.set_header("ETag", etag);
  res.set_header("Cache-Control", kImmutable);
}

}  // namespace

// Sets the headers of an immutable response; answers 304 and returns true when the client has it.
bool answered_not_modified(const Request& req, Response& res, const std::string& etag) {
  set_cache_headers(res, etag);
  if (!not_modified(req, etag)) return false;
  res.status = 304;
  return true;
}

std::multimap<std::string, std::string> params_of(const Request& req) {
  return {req.params.begin(), req.params.end()};
}

namespace {

Status body_too_large(size_t limit) {
  return Status::TooLarge(
      "body", "the request body is over the limit of " + std::to_string(limit) + " bytes");
}

// Why a body could not be read: over the limit (declared or counted), or cut off.
Status unreadable_body(const Request& req, size_t limit, bool counted_too_large) {
  if (counted_too_large) return body_too_large(limit);
  const std::string declared = req.get_header_value("Content-Length");
  if (!declared.empty() && std::strtoull(declared.c_str(), nullptr, 10) > limit) {
    return body_too_large(limit);
  }
  return Status::Malformed("body", "the request body could not be read whole");
}

// Reads a whole request body, chunked or not, refusing it past `limit` before it is all read.
Result<std::string> read_body(const Request& req, const ContentReader& reader, size_t limit) {
  std::string body;
  bool too_large = false;
  const bool ok = reader([&](const char* data, size_t n) {
    if (body.size() + n > limit) {
      too_large = true;
      return false;
    }
    body.append(data, n);
    return true;
  });
  if (!ok || too_large) return unreadable_body(req, limit, too_large);
  return body;
}

struct Part {
  std::string content_type;
  std::string data;
};

Result<std::map<std::string, Part>> read_multipart(const Request& req, const ContentReader& reader,
                                                   size_t limit) {
  std::map<std::string, Part> parts;
  std::string current;
  size_t total = 0;
  bool too_large = false;
  const bool ok = reader(
      [&](const httplib::MultipartFormData& file) {
        current = file.name;
        parts[current].content_type = file.content_type;
        return true;
      },
      [&](const char* data, size_t n) {
        total += n;
        if (total > limit) {
          too_large = true;
          return false;
        }
        parts[current].data.append(data, n);
        return true;
      });
  if (!ok || too_large) return unreadable_body(req, limit, too_large);
  return parts;
}

std::string mime_of(const ImageHeader& h) {
  static const std::map<std::string, std::string> kTypes = {{"png", "image/png"},
                                                            {"jpeg", "image/jpeg"},
                                                            {"tiff", "image/tiff"},
                                                            {"openexr", "image/x-exr"}};
  auto it = kTypes.find(h.format);
  return it == kTypes.end() ? "application/octet-stream" : it->second;
}

json texture_json(const TextureInfo& t) {
  return {{"id", t.id},
          {"width", t.header.width},
          {"height", t.header.height},
          {"channels", t.header.channels},
          {"bits", t.header.bits},
          {"format", t.header.format},
          {"bytes", t.bytes}};
}

json tile_json(const TileInfo& t) {
  const std::string self = "/v1/tiles/" + t.id;
  return {{"id", t.id},
          {"recipe", t.recipe},
          {"width", t.width},
          {"height", t.height},
          {"metrics", metrics_json(t.metrics)},
          {"links",
           {{"self", self},
            {"image", self + "/image"},
            {"source", self + "/source"},
            {"map", self + "/map"},
            {"blend", self + "/blend"}}}};
}

}  // namespace

Status check_tile_id(const std::string& id) {
  if (!is_hex_id(id, 32)) {
    return Status::NotFound("no tile '" + id.substr(0, 40) +
                            "': tile ids are 32 lowercase hex digits");
  }
  return Status::Ok();
}

namespace {

bool is_image_type(const std::string& content_type) {
  return content_type.rfind("image/", 0) == 0 || content_type == "application/octet-stream";
}

bool is_json_type(const std::string& content_type) {
  return content_type.rfind("application/json", 0) == 0;
}

}  // namespace

Result<Output> output_of(const Query& q, int exr_bits) {
  Output out;
  BLENDTILE_ASSIGN_OR_RETURN(out.encode.format, format_from_name(q.text("format", "png")));
  const int default_bits = out.encode.format == Format::kExr   ? exr_bits
                           : out.encode.format == Format::kRaw ? 32
                                                               : 8;
  BLENDTILE_ASSIGN_OR_RETURN(int64_t bits, q.integer("bits", default_bits, 1, 64));
  BLENDTILE_ASSIGN_OR_RETURN(int64_t compression, q.integer("compression", 6, 0, 9));
  out.encode.bits = static_cast<int>(bits);
  out.encode.compression = static_cast<int>(compression);
  out.key = "format=" + std::string(format_name(out.encode.format)) +
            "&bits=" + std::to_string(bits) + "&compression=" + std::to_string(compression);
  return out;
}

// The channels of a tile's images and maps: 3 or 4 for a colour recipe, else 1.
int channels_of(const TileInfo& tile) {
  const std::string channel = tile.recipe.value("channel", "luma");
  return channel == "rgb" ? 3 : channel == "rgba" ? 4 : 1;
}

// The largest side each format is written at: libjpeg stops past 65500 pixels (and ends the
// process doing so), and libpng's writer and readers refuse over 1000000 by default.
Status check_encodable(const EncodeOptions& e, int64_t width, int64_t height) {
  const int64_t limit = e.format == Format::kJpeg ? 65500 : e.format == Format::kPng ? 1000000 : 0;
  if (limit == 0 || (width <= limit && height <= limit)) return Status::Ok();
  return Status::InvalidArgument(width > limit ? Field("width") : Field("height"),
                                 std::string(format_name(e.format)) + " images are at most " +
                                     std::to_string(limit) + " pixels on a side");
}

// The backend's Gaussianized tiles when a stochastic map can use them; null otherwise (a
// stochastic map then makes its own).
std::shared_ptr<const GaussianTiles> gaussian_of(const RenderInputs& in, const MapOptions& map) {
  if (map.arrangement != Arrangement::kStochastic || !in.gaussian) return nullptr;
  return in.gaussian();
}

namespace {

// A float in the shortest form that reads back as the same float ("2.5", "0.3"): one text per
// value.
std::string shortest(float value) {
  char text[32];
  const auto [end, ec] = std::to_chars(text, text + sizeof text, value);
  return std::string(text, ec == std::errc() ? end : text);
}

// The arrangement and its parameters; patch and sharpness belong to stochastic only (with
// cells they would be silently ignored, so they are refused).
Status arrangement_of(const Query& q, MapOptions& m) {
  const std::string name = q.text("arrangement", "cells");
  if (!arrangement_from_name(name, &m.arrangement)) {
    std::string detail = "must be cells or stochastic, not '";
    detail.append(name, 0, 40).append("'");
    return Status::InvalidArgument("arrangement", detail);
  }
  if (m.arrangement == Arrangement::kCells) {
    for (const char* param : {"patch", "sharpness"}) {
      if (q.has(param)) {
        return Status::InvalidArgument(Field(std::string_view(param)),
                                       "applies to arrangement=stochastic only");
      }
    }
    return Status::Ok();
  }
  BLENDTILE_ASSIGN_OR_RETURN(int64_t patch, q.integer("patch", 0, kMinPatch, kMaxPatch));
  BLENDTILE_ASSIGN_OR_RETURN(double sharpness,
                             q.number("sharpness", 1.0, kMinSharpness, kMaxSharpness));
  m.patch = static_cast<int>(patch);
  m.sharpness = static_cast<float>(sharpness);
  return Status::Ok();
}

}  // namespace

Result<MapOptions> map_options_of(const Query& q, const TileInfo& tile, int64_t max_map_pixels,
                                  std::string& key) {
  MapOptions m;
  BLENDTILE_ASSIGN_OR_RETURN(int64_t w, q.integer("width", 1024, 1, 1 << 20));
  BLENDTILE_ASSIGN_OR_RETURN(int64_t h, q.integer("height", 1024, 1, 1 << 20));
  BLENDTILE_ASSIGN_OR_RETURN(m.x, q.integer("x", 0, -(int64_t{1} << 40), int64_t{1} << 40));
  BLENDTILE_ASSIGN_OR_RETURN(m.y, q.integer("y", 0, -(int64_t{1} << 40), int64_t{1} << 40));
  BLENDTILE_ASSIGN_OR_RETURN(m.seed, q.unsigned_integer("seed", 0));
  m.width = static_cast<int>(w);
  m.height = static_cast<int>(h);
  BLENDTILE_RETURN_IF_ERROR(arrangement_of(q, m));
  BLENDTILE_RETURN_IF_ERROR(validate(m, max_map_pixels));
  if (m.arrangement == Arrangement::kStochastic) {
    BLENDTILE_RETURN_IF_ERROR(
        check_stochastic_tiles(tile.width, tile.height, tile.recipe.value("variants", 1)));
  }
  key += "width=" + std::to_string(m.width) + "&height=" + std::to_string(m.height) +
         "&x=" + std::to_string(m.x) + "&y=" + std::to_string(m.y) +
         "&seed=" + std::to_string(m.seed);
  // Cells keys stay as they were before there was another arrangement: their URLs keep their
  // ETags. The patch is keyed as rendered, so leaving it out and giving its default agree.
  if (m.arrangement == Arrangement::kStochastic) {
    key += "&arrangement=stochastic&patch=" +
           std::to_string(effective_patch(m, tile.width, tile.height)) +
           "&sharpness=" + shortest(m.sharpness);
  }
  return m;
}

const std::set<std::string, std::less<>> kOutputParams = {"format", "bits", "compression"};

std::set<std::string, std::less<>> with_output(std::initializer_list<const char*> names) {
  std::set<std::string, std::less<>> s = kOutputParams;
  for (const char* n : names) s.insert(n);
  return s;
}

namespace {

class Routes {
 public:
  Routes(Backend& backend, const ApiOptions& limits) : backend_(backend), limits_(limits) {}

  void post_texture(const Request& req, Response& res, const ContentReader& reader) {
    const std::string type = req.get_header_value("Content-Type");
    if (!is_image_type(type)) {
      return send_problem(res, make_problem(415,
                                            "send the image bytes with an image content type, e.g. "
                                            "-H 'Content-Type: image/png'; got '" +
                                                type.substr(0, 80) + "'",
                                            "Content-Type"));
    }
    Result<std::string> body = read_body(req, reader, limits_.max_body_bytes);
    if (!body.ok()) return send_body_problem(res, body.status());
    if (body->empty())
      return send_problem(res, make_problem(400, "the request body is empty", "body"));
    const auto* data = reinterpret_cast<const unsigned char*>(body->data());
    Result<Stored<TextureInfo>> stored = backend_.put_texture({data, body->size()});
    if (!stored.ok()) return send_status(res, stored.status());
    res.set_header("Location", "/v1/textures/" + stored->info.id);
    send_json(res, stored->created ? 201 : 200, texture_json(stored->info));
  }

  void get_texture(const Request& req, Response& res) {
    const std::string id = req.matches[1];
    if (!is_hex_id(id, 64)) {
      return send_problem(res, make_problem(404,
                                            "texture ids are 64 lowercase hex digits (the "
                                            "SHA-256 of the bytes)",
                                            "id"));
    }
    Result<Query> q = Query::from(params_of(req), {});
    if (!q.ok()) return send_status(res, q.status());
    Result<TextureInfo> info = backend_.texture_info(id);
    if (!info.ok()) return send_status(res, info.status());
    if (answered_not_modified(req, res, etag_of("texture/" + id))) return;
    Result<Body> bytes = backend_.texture_bytes(id);
    if (!bytes.ok()) return send_status(res, bytes.status());
    send_body(res, *bytes, mime_of(info->header));
  }

  void post_tile(const Request& req, Response& res, const ContentReader& reader) {
    const std::string type = req.get_header_value("Content-Type");
    Result<Recipe> recipe = Status::Malformed("body", "empty");
    if (req.is_multipart_form_data()) {
      Result<std::map<std::string, Part>> parts =
          read_multipart(req, reader, limits_.max_body_bytes);
      if (!parts.ok()) return send_body_problem(res, parts.status());
      recipe = recipe_from_parts(*parts);
    } else if (is_json_type(type)) {
      Result<std::string> body = read_body(req, reader, limits_.max_body_bytes);
      if (!body.ok()) return send_body_problem(res, body.status());
      recipe = parse_recipe(*body);
    } else {
      return send_problem(res, make_problem(415,
                                            "send a JSON recipe (Content-Type: application/json) "
                                            "or multipart/form-data with an image part; got '" +
                                                type.substr(0, 80) + "'",
                                            "Content-Type"));
    }
    if (!recipe.ok()) return send_status(res, recipe.status());
    if (Status s = resolve_recipe(*recipe); !s.ok()) return send_status(res, s);
    Result<Stored<TileInfo>> stored = backend_.put_tile(*recipe);
    if (!stored.ok()) return send_status(res, stored.status());
    res.set_header("Location", "/v1/tiles/" + stored->info.id);
    send_json(res, stored->created ? 201 : 200, tile_json(stored->info));
  }

  void get_tile(const Request& req, Response& res) {
    const std::string id = req.matches[1];
    if (Status s = check_tile_id(id); !s.ok()) return send_status(res, s);
    Result<Query> q = Query::from(params_of(req), {});
    if (!q.ok()) return send_status(res, q.status());
    Result<TileInfo> info = backend_.tile_info(id);
    if (!info.ok()) return send_status(res, info.status());
    if (answered_not_modified(req, res, etag_of("tile/" + id))) return;
    send_json(res, 200, tile_json(*info));
  }

  void get_image(const Request& req, Response& res) {
    static const auto kAllowed = with_output({"variant"});
    serve(req, res, "image", kAllowed,
          [&](const Query& q, const TileInfo& tile, std::string& key) -> Result<Backend::Renderer> {
            const int variants = tile.recipe.value("variants", 1);
            BLENDTILE_ASSIGN_OR_RETURN(int64_t variant, q.integer("variant", 0, 0, variants - 1));
            BLENDTILE_ASSIGN_OR_RETURN(Output out, output_of(q));
            BLENDTILE_RETURN_IF_ERROR(validate(out.encode, channels_of(tile)));
            BLENDTILE_RETURN_IF_ERROR(check_encodable(out.encode, tile.width, tile.height));
            key += out.key + "&variant=" + std::to_string(variant);
            return Backend::Renderer([variant, out](const RenderInputs& in) {
              if (in.tiles.channels() > 1) {
                return encode_image_rows(tile_image_rows(in.tiles, variant), out.encode);
              }
              return encode_plane(in.tiles.variants[variant], out.encode);
            });
          });
  }

  void get_source(const Request& req, Response& res) {
    serve(
        req, res, "source", kOutputParams,
        [&](const Query& q, const TileInfo& tile, std::string& key) -> Result<Backend::Renderer> {
          BLENDTILE_ASSIGN_OR_RETURN(Output out, output_of(q));
          BLENDTILE_RETURN_IF_ERROR(validate(out.encode, channels_of(tile)));
          BLENDTILE_RETURN_IF_ERROR(check_encodable(out.encode, tile.width, tile.height));
          key += out.key;
          return Backend::Renderer([out](const RenderInputs& in) {
            if (in.tiles.channels() > 1) {
              return encode_image_rows(tile_source_rows(in.tiles), out.encode);
            }
            return encode_plane(in.tiles.source, out.encode);
          });
        },
        /*reads_sources=*/true);
  }

  void get_map(const Request& req, Response& res) {
    static const auto kAllowed =
        with_output({"width", "height", "x", "y", "seed", "arrangement", "patch", "sharpness"});
    serve(req, res, "map", kAllowed,
          [&](const Query& q, const TileInfo& tile, std::string& key) -> Result<Backend::Renderer> {
            BLENDTILE_ASSIGN_OR_RETURN(MapOptions map, map_of(q, tile, key));
            BLENDTILE_ASSIGN_OR_RETURN(Output out, output_of(q));
            const int channels = channels_of(tile);
            BLENDTILE_RETURN_IF_ERROR(validate(out.encode, channels));
            BLENDTILE_RETURN_IF_ERROR(check_encodable(out.encode, map.width, map.height));
            key += "&" + out.key;
            if (channels > 1) {
              if (map.arrangement == Arrangement::kStochastic) {
                BLENDTILE_RETURN_IF_ERROR(check_colour_stochastic_tiles(
                    tile.width, tile.height, tile.recipe.value("variants", 1), channels));
              }
              return Backend::Renderer([map, out](const RenderInputs& in) {
                return encode_colour_map(in.tiles, map, out.encode);
              });
            }
            return Backend::Renderer([map, out](const RenderInputs& in) {
              return encode_map(in.tiles.variants, in.map_samples, map, out.encode,
                                gaussian_of(in, map));
            });
          });
  }

  void get_blend(const Request& req, Response& res) {
    if (wants_layer_blend(req)) return get_layer_blend(req, res, backend_, limits_);
    static const auto kAllowed =
        with_output({"a", "b", "threshold", "softness", "width", "height", "x", "y", "seed",
                     "arrangement", "patch", "sharpness"});
    serve(req, res, "blend", kAllowed,
          [&](const Query& q, const TileInfo& tile, std::string& key) -> Result<Backend::Renderer> {
            BLENDTILE_ASSIGN_OR_RETURN(MapOptions map, map_of(q, tile, key));
            BlendOptions blend;
            BLENDTILE_ASSIGN_OR_RETURN(blend.threshold, q.number("threshold", 0.5, 0.0, 1.0));
            BLENDTILE_ASSIGN_OR_RETURN(blend.softness, q.number("softness", 0.2, 0.0, 1.0));
            BLENDTILE_ASSIGN_OR_RETURN(auto a, texture_param(q, "a"));
            BLENDTILE_ASSIGN_OR_RETURN(auto b, texture_param(q, "b"));
            const int channels = blend_channels(*a, *b);
            BLENDTILE_ASSIGN_OR_RETURN(Output out, output_of(q));
            BLENDTILE_RETURN_IF_ERROR(validate(out.encode, channels));
            BLENDTILE_RETURN_IF_ERROR(check_encodable(out.encode, map.width, map.height));
            key += "&a=" + q.text("a", "") + "&b=" + q.text("b", "") +
                   "&threshold=" + json(blend.threshold).dump() +
                   "&softness=" + json(blend.softness).dump() + "&" + out.key;
            return Backend::Renderer([map, out, blend, a, b](const RenderInputs& in) {
              BlendRows rows(in.tiles.variants, map, *a, *b, blend, gaussian_of(in, map));
              return encode_rows(
                  map.width, map.height, rows.channels(),
                  [&](int y, float* row) { rows.row(y, row); }, out.encode);
            });
          });
  }

  void get_splat(const Request& req, Response& res) { get_tile_splat(req, res, backend_, limits_); }
  void get_splat_of_tiles(const Request& req, Response& res) {
    get_height_splat(req, res, backend_, limits_);
  }
  void get_blend_of_tiles(const Request& req, Response& res) {
    get_height_blend(req, res, backend_, limits_);
  }

  void get_shade(const Request& req, Response& res) {
    static const auto kAllowed = [] {
      auto allowed =
          with_output({"width", "height", "x", "y", "seed", "arrangement", "patch", "sharpness"});
      allowed.insert(shade_params().begin(), shade_params().end());
      return allowed;
    }();
    serve(req, res, "shade", kAllowed,
          [&](const Query& q, const TileInfo& tile, std::string& key) -> Result<Backend::Renderer> {
            BLENDTILE_ASSIGN_OR_RETURN(MapOptions map, map_of(q, tile, key));
            BLENDTILE_ASSIGN_OR_RETURN(ShadeOptions shade, shade_of(q, key));
            BLENDTILE_ASSIGN_OR_RETURN(Output out, output_of(q));
            BLENDTILE_RETURN_IF_ERROR(validate(out.encode, kShadeChannels));
            BLENDTILE_RETURN_IF_ERROR(check_encodable(out.encode, map.width, map.height));
            key += "&" + out.key;
            return Backend::Renderer([map, shade, out](const RenderInputs& in) {
              return encode_shade(in.tiles.variants, map, shade, out.encode, gaussian_of(in, map));
            });
          });
  }

  void get_healthz(const Request&, Response& res) { res.set_content("ok\n", "text/plain"); }

  void get_readyz(const Request&, Response& res) {
    Status s = backend_.ready();
    if (!s.ok()) return send_status(res, s);
    res.set_content("ready\n", "text/plain");
  }

  void get_metrics(const Request&, Response& res) {
    res.set_content(backend_.metrics_text(), "text/plain; version=0.0.4");
  }

  void get_openapi(const Request&, Response& res) {
    res.set_content(std::string(openapi_yaml()), "application/yaml");
  }

  void get_playground(const Request&, Response& res) {
    // The page loads only its own script, style and the API's images: nothing from elsewhere.
    res.set_header("Content-Security-Policy",
                   "default-src 'self'; img-src 'self' blob: data:; frame-ancestors 'none'");
    send_static(res, playground_html(), "text/html; charset=utf-8");
  }
  void get_playground_js(const Request&, Response& res) {
    send_static(res, playground_js(), "text/javascript; charset=utf-8");
  }
  void get_playground_css(const Request&, Response& res) {
    send_static(res, playground_css(), "text/css; charset=utf-8");
  }

  // The hit path (HitPath in http_api.h): what serve() answers for a target it answered before,
  // from what it remembered of it. A target gives the same key whenever it is asked (ids are
  // content hashes, outputs immutable), so only the backend's cache can have changed.
  bool answer_from_cache(const Request& req, Response& res) {
    if (req.method != "GET" && req.method != "HEAD") return false;
    std::shared_ptr<const Answered> answered;
    {
      std::shared_lock lock(answered_mutex_);
      auto it = answered_.find(req.target);
      if (it == answered_.end()) return false;
      answered = it->second;
    }
    if (answered_not_modified(req, res, answered->etag)) return true;
    Body body = backend_.cached_response(answered->key);
    if (!body) {
      res.headers.erase("ETag");
      res.headers.erase("Cache-Control");
      return false;
    }
    res.set_header("X-Cache", "hit");
    send_body(res, std::move(body), answered->content_type);
    return true;
  }

 private:
  using Prepare =
      std::function<Result<Backend::Renderer>(const Query&, const TileInfo&, std::string& key)>;

  // The shared shape of the image routes: id and parameters checked, a complete cache key built,
  // 304 on a matching ETag, otherwise the backend's cached or fresh rendering.
  void serve(const Request& req, Response& res, const std::string& kind,
             const std::set<std::string, std::less<>>& allowed, const Prepare& prepare,
             bool reads_sources = false) {
    const std::string id = req.matches[1];
    if (Status s = check_tile_id(id); !s.ok()) return send_status(res, s);
    Result<Query> q = Query::from(params_of(req), allowed);
    if (!q.ok()) return send_status(res, q.status());
    Result<TileInfo> tile = backend_.tile_info(id);
    if (!tile.ok()) return send_status(res, tile.status());
    std::string key = kind + "/" + id + "?";
    Result<Backend::Renderer> renderer = prepare(*q, *tile, key);
    if (!renderer.ok()) return send_status(res, renderer.status());
    Result<Format> format = format_from_name(q->text("format", "png"));
    std::string etag = etag_of(key);
    if (answered_not_modified(req, res, etag)) return;
    Result<Rendered> r = reads_sources ? backend_.render_source(key, id, *renderer)
                                       : backend_.render(key, id, *renderer);
    if (!r.ok()) {
      res.headers.erase("ETag");
      res.headers.erase("Cache-Control");
      return send_status(res, r.status());
    }
    res.set_header("X-Cache", r->cache_hit ? "hit" : "miss");
    send_body(res, r->body, content_type(*format));
    remember(req.target, key, std::move(etag), content_type(*format));
  }

  Result<MapOptions> map_of(const Query& q, const TileInfo& tile, std::string& key) {
    return map_options_of(q, tile, limits_.max_map_pixels, key);
  }

  Result<std::shared_ptr<const Image>> texture_param(const Query& q, const char* name) {
    if (!q.has(name)) {
      return Status::Malformed(Field(std::string_view(name)), "is required: a texture or tile id");
    }
    const std::string id = q.text(name, "");
    if (!is_hex_id(id, 64)) {
      return Status::InvalidArgument(Field(std::string_view(name)),
                                     "must be a texture id (64 lowercase hex digits) or a tile id "
                                     "(32), not '" +
                                         id.substr(0, 70) + "'");
    }
    Result<std::shared_ptr<const Image>> image = backend_.decoded_texture(id);
    if (!image.ok() && image.status().code() == StatusCode::kNotFound) {
      return Status::NotFound("texture '" + id + "' (parameter " + name + ") was not uploaded");
    }
    return image;
  }

  // Stores the image part as a texture and makes the recipe of a tile of it.
  Result<Recipe> recipe_from_parts(const std::map<std::string, Part>& parts) {
    auto image = parts.find("image");
    if (image == parts.end() || image->second.data.empty()) {
      return Status::Malformed("image", "a multipart request needs a non-empty 'image' part");
    }
    for (const auto& [name, part] : parts) {
      if (name != "image" && name != "recipe") {
        return Status::Malformed(Field(name), "unknown part; the parts are 'image' and 'recipe'");
      }
    }
    const auto* data = reinterpret_cast<const unsigned char*>(image->second.data.data());
    BLENDTILE_ASSIGN_OR_RETURN(Stored<TextureInfo> texture,
                               backend_.put_texture({data, image->second.data.size()}));
    json o = json::object();
    if (auto r = parts.find("recipe"); r != parts.end()) {
      BLENDTILE_ASSIGN_OR_RETURN(o, parse_json_object(r->second.data));
    }
    if (o.contains("source") && o["source"] != "texture") {
      return Status::InvalidArgument("source",
                                     "a multipart request makes a tile of its image: "
                                     "source must be 'texture' or left out");
    }
    if (o.contains("texture") && o["texture"] != texture.info.id) {
      return Status::InvalidArgument("texture", "names another texture than the uploaded image");
    }
    o["source"] = "texture";
    o["texture"] = texture.info.id;
    return recipe_from_json(o);
  }

  // Fills the size defaults (a texture's own size) and applies the service's tile size limit.
  Status resolve_recipe(Recipe& r) {
    int tw = 0, th = 0;
    if (r.tile.source == SourceKind::kTexture) {
      Result<TextureInfo> info = backend_.texture_info(r.texture);
      if (!info.ok()) {
        if (info.status().code() == StatusCode::kNotFound) {
          return Status::NotFound("texture '" + r.texture +
                                  "' was not uploaded; POST it to /v1/textures first");
        }
        return info.status();
      }
      tw = info->header.width;
      th = info->header.height;
    }
    BLENDTILE_RETURN_IF_ERROR(resolve(r, tw, th));
    const int side = std::max(r.tile.width, r.tile.height);
    if (side > limits_.max_tile_side) {
      return Status::TooLarge(
          r.tile.width >= r.tile.height ? Field("width") : Field("height"),
          "tiles are at most " + std::to_string(limits_.max_tile_side) + " pixels on a side here");
    }
    return Status::Ok();
  }

  struct Answered {
    std::string key;
    std::string etag;
    std::string content_type;
  };
  // Bounded apart from the backend's caches: some 300 bytes a target, forgotten all at once
  // when full.
  static constexpr size_t kAnsweredTargets = 4096;

  void remember(const std::string& target, const std::string& key, std::string etag,
                std::string_view type) {
    auto answered =
        std::make_shared<const Answered>(Answered{key, std::move(etag), std::string(type)});
    std::unique_lock lock(answered_mutex_);
    if (answered_.size() >= kAnsweredTargets) answered_.clear();
    answered_.insert_or_assign(target, std::move(answered));
  }

  Backend& backend_;
  ApiOptions limits_;
  std::shared_mutex answered_mutex_;
  std::unordered_map<std::string, std::shared_ptr<const Answered>> answered_;
};

using GetHandler = void (Routes::*)(const Request&, Response&);
using PostHandler = void (Routes::*)(const Request&, Response&, const ContentReader&);

// Every route: its pattern, its label for metrics, the methods it takes (for 405 answers) and its
// handler. The one place a route is written down.
struct RouteSpec {
  const char* pattern;
  const char* label;
  const char* allow;
  GetHandler get = nullptr;
  PostHandler post = nullptr;
};

const RouteSpec kRoutes[] = {
    {"/v1/textures", "/v1/textures", "POST", nullptr, &Routes::post_texture},
    {"/v1/textures/([^/]*)", "/v1/textures/{id}", "GET, HEAD", &Routes::get_texture},
    {"/v1/tiles", "/v1/tiles", "POST", nullptr, &Routes::post_tile},
    {"/v1/tiles/([^/]*)", "/v1/tiles/{id}", "GET, HEAD", &Routes::get_tile},
    {"/v1/tiles/([^/]*)/image", "/v1/tiles/{id}/image", "GET, HEAD", &Routes::get_image},
    {"/v1/tiles/([^/]*)/source", "/v1/tiles/{id}/source", "GET, HEAD", &Routes::get_source},
    {"/v1/tiles/([^/]*)/map", "/v1/tiles/{id}/map", "GET, HEAD", &Routes::get_map},
    {"/v1/tiles/([^/]*)/blend", "/v1/tiles/{id}/blend", "GET, HEAD", &Routes::get_blend},
    {"/v1/tiles/([^/]*)/splat", "/v1/tiles/{id}/splat", "GET, HEAD", &Routes::get_splat},
    {"/v1/splat", "/v1/splat", "GET, HEAD", &Routes::get_splat_of_tiles},
    {"/v1/blend", "/v1/blend", "GET, HEAD", &Routes::get_blend_of_tiles},
    {"/v1/tiles/([^/]*)/shade", "/v1/tiles/{id}/shade", "GET, HEAD", &Routes::get_shade},
    {"/healthz", "/healthz", "GET, HEAD", &Routes::get_healthz},
    {"/readyz", "/readyz", "GET, HEAD", &Routes::get_readyz},
    {"/metrics", "/metrics", "GET, HEAD", &Routes::get_metrics},
    {"/openapi.yaml", "/openapi.yaml", "GET, HEAD", &Routes::get_openapi},
    {"/", "/", "GET, HEAD", &Routes::get_playground},
    {"/playground.js", "/playground.js", "GET, HEAD", &Routes::get_playground_js},
    {"/playground.css", "/playground.css", "GET, HEAD", &Routes::get_playground_css},
};

// Whether `path` matches a route pattern: literal text, and "([^/]*)" for any one segment. What
// std::regex_match would answer for these patterns, as httplib matches them, without a regex on
// every request (Routes.LabelsAreBounded holds route_of to a regex of each route).
bool matches_route(std::string_view pattern, std::string_view path) {
  constexpr std::string_view kSegment = "([^/]*)";
  while (!pattern.empty()) {
    const size_t hole = pattern.find(kSegment);
    const std::string_view literal = pattern.substr(0, hole);
    if (path.substr(0, literal.size()) != literal) return false;
    path.remove_prefix(literal.size());
    if (hole == std::string_view::npos) return path.empty();
    pattern.remove_prefix(hole + kSegment.size());
    path.remove_prefix(std::min(path.find('/'), path.size()));
  }
  return path.empty();
}

}  // namespace

}  // namespace http_support

using namespace http_support;

std::string route_of(std::string_view path) {
  for (const RouteSpec& r : kRoutes) {
    if (matches_route(r.pattern, path)) return r.label;
  }
  return "other";
}

std::vector<RouteInfo> route_table() {
  std::vector<RouteInfo> table;
  for (const RouteSpec& r : kRoutes) table.push_back({r.label, r.allow});
  return table;
}

HitPath register_routes(httplib::Server& server, Backend& backend, const ApiOptions& limits) {
  auto routes = std::make_shared<Routes>(backend, limits);
  server.set_payload_max_length(limits.max_body_bytes);

  for (const RouteSpec& r : kRoutes) {
    if (r.get) {
      server.Get(r.pattern, [routes, get = r.get](const Request& req, Response& res) {
        ((*routes).*get)(req, res);
      });
    }
    if (r.post) {
      server.Post(r.pattern, [routes, post = r.post](const Request& req, Response& res,
                                                     const ContentReader& reader) {
        ((*routes).*post)(req, res, reader);
      });
    }
  }

  // 405 with Allow for every other method on a known path.
  for (const RouteSpec& r : kRoutes) {
    const std::string allow = r.allow;
    auto not_allowed = [allow](const Request& req, Response& res) {
      res.set_header("Allow", allow);
      send_problem(res, make_problem(405, req.method + " is not allowed here; use " + allow));
    };
    auto options = [allow](const Request&, Response& res) {
      res.set_header("Allow", allow + ", OPTIONS");
      res.status = 204;
    };
    if (!r.post) server.Post(r.pattern, not_allowed);
    if (!r.get) server.Get(r.pattern, not_allowed);
    server.Put(r.pattern, not_allowed);
    server.Patch(r.pattern, not_allowed);
    server.Delete(r.pattern, not_allowed);
    server.Options(r.pattern, options);
  }

  // Statuses httplib decides itself (404 route, 413 declared length, 414, 400) get a problem body.
  server.set_error_handler(
      httplib::Server::HandlerWithResponse([](const Request& req, Response& res) {
        if (!res.body.empty() || res.content_length_ > 0)
          return httplib::Server::HandlerResponse::Unhandled;
        if (res.status == 400 && headers_were_unreadable(req)) res.status = 431;
        std::string detail = reason_phrase(res.status);
        if (res.status == 431)
          detail = "a request header line is over 8 KiB, or the headers were cut off";
        if (res.status == 404)
          detail = "no route for " + req.method + " " + req.path.substr(0, 200);
        if (res.status == 413) detail = "the request body is over the limit";
        send_problem(res, make_problem(res.status, detail));
        return httplib::Server::HandlerResponse::Handled;
      }));
  server.set_exception_handler(
      [log = limits.log_error](const Request& req, Response& res, std::exception_ptr error) {
        std::string what = "unknown exception";
        try {
          if (error) std::rethrow_exception(error);
        } catch (const std::exception& e) {
          what = e.what();
        } catch (...) {
        }
        if (log) log(req.method + " " + req.path + ": " + what);
        send_problem(res, make_problem(500, "an internal error occurred; it has been logged"));
      });
  return
      [routes](const Request& req, Response& res) { return routes->answer_from_cache(req, res); };
}

}  // namespace blendtile::api
