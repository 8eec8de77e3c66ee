// What the route files share (defined in http_api.cc): problems, immutable responses and their
// validators, the output and map parameters, and the layer routes of splat_routes.cc.
#pragma once

#include <httplib.h>

#include <initializer_list>
#include <set>
#include <string>

#include "blendtile/api/backend.h"
#include "blendtile/api/http_api.h"
#include "blendtile/api/query.h"
#include "blendtile/map.h"

namespace blendtile::api::http_support {

void send_status(httplib::Response& res, const Status& s);
void send_body(httplib::Response& res, Body body, std::string_view content_type);
std::string etag_of(std::string_view key);
bool answered_not_modified(const httplib::Request& req, httplib::Response& res,
                           const std::string& etag);
std::multimap<std::string, std::string> params_of(const httplib::Request& req);
Status check_tile_id(const std::string& id);

// The output parameters every image route takes, with defaults filled in.
struct Output {
  EncodeOptions encode;
  std::string key;  // "format=…&bits=…&compression=…", part of the cache key
};
// exr_bits: the default bits of an exr (16, half; a splat's is 32).
Result<Output> output_of(const Query& q, int exr_bits = 16);
Status check_encodable(const EncodeOptions& e, int64_t width, int64_t height);
std::shared_ptr<const GaussianTiles> gaussian_of(const RenderInputs& in, const MapOptions& map);

// The channels of a tile's images and maps: 3 or 4 for a colour recipe, else 1.
int channels_of(const TileInfo& tile);

// The map parameters of a map of `tile`, checked, and their part of the cache key appended.
Result<MapOptions> map_options_of(const Query& q, const TileInfo& tile, int64_t max_map_pixels,
                                  std::string& key);

extern const std::set<std::string, std::less<>> kOutputParams;
std::set<std::string, std::less<>> with_output(std::initializer_list<const char*> names);

// splat_routes.cc: GET /v1/tiles/{id}/splat, /v1/splat, /v1/blend, and /v1/tiles/{id}/blend when
// it has N layers or a tile layer (wants_layer_blend).
void get_tile_splat(const httplib::Request& req, httplib::Response& res, Backend& backend,
                    const ApiOptions& limits);
void get_height_splat(const httplib::Request& req, httplib::Response& res, Backend& backend,
                      const ApiOptions& limits);
void get_height_blend(const httplib::Request& req, httplib::Response& res, Backend& backend,
                      const ApiOptions& limits);
bool wants_layer_blend(const httplib::Request& req);
void get_layer_blend(const httplib::Request& req, httplib::Response& res, Backend& backend,
                     const ApiOptions& limits);

}  // namespace blendtile::api::http_support
