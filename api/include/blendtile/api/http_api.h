// The HTTP API: REST routes under /v1 on a cpp-httplib server, request parsing and validation,
// calls into core through a Backend, and the shape of responses and problems (api/openapi.yaml is
// the contract). Knows nothing of sockets, processes or the disk. Handlers are thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "blendtile/api/backend.h"

namespace httplib {
class Server;
struct Request;
struct Response;
}  // namespace httplib

namespace blendtile::api {

struct ApiOptions {
  size_t max_body_bytes = size_t{32} << 20;           // request bodies, declared or chunked
  int max_tile_side = 4096;                           // width and height of a tile
  int64_t max_map_pixels = int64_t{64} << 20;         // width × height of a map or blend
  std::function<void(const std::string&)> log_error;  // where unexpected failures are told
};

// Registers every route, the 404/405 problems, the error and exception handlers. The Backend must
// outlive the server.
//
// Returns the hit path, for a pre-routing handler: it answers a GET or HEAD whose target (path and
// query, byte for byte) an earlier request answered from an image route, while the backend still
// holds that response, with the same headers and bytes as the route would, but without routing,
// parsing or hashing again. False when it does not answer.
using HitPath = std::function<bool(const httplib::Request&, httplib::Response&)>;
HitPath register_routes(httplib::Server& server, Backend& backend, const ApiOptions& options);

// The route pattern a path belongs to ("/v1/tiles/{id}/map", …, or "other"): a bounded label for
// metrics and logs.
std::string route_of(std::string_view path);

// Every route as the OpenAPI document names its path ("/v1/tiles/{id}/map") and the methods it
// answers ("GET, HEAD"): what the document's paths are checked against.
struct RouteInfo {
  std::string path;
  std::string methods;
};
std::vector<RouteInfo> route_table();

// The OpenAPI document and the playground's files (GET /), built into the binary.
std::string_view openapi_yaml();
std::string_view playground_html();
std::string_view playground_js();
std::string_view playground_css();

}  // namespace blendtile::api
