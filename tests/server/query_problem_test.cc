#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <regex>
#include <string>

#include "blendtile/api/http_api.h"
#include "blendtile/api/problem.h"
#include "blendtile/api/query.h"

namespace blendtile::api {
namespace {

// The route of `path` by std::regex_match, as httplib matches its patterns, on the routes the
// README lists with "{id}" as any one segment: the plain reference route_of is held to.
std::string route_by_regex(std::string_view path) {
  static const char* const kRoutes[] = {"/v1/textures",
                                        "/v1/textures/{id}",
                                        "/v1/tiles",
                                        "/v1/tiles/{id}",
                                        "/v1/tiles/{id}/image",
                                        "/v1/tiles/{id}/source",
                                        "/v1/tiles/{id}/map",
                                        "/v1/tiles/{id}/blend",
                                        "/healthz",
                                        "/readyz",
                                        "/metrics",
                                        "/openapi.yaml",
                                        "/",
                                        "/playground.js",
                                        "/playground.css"};
  for (const char* route : kRoutes) {
    std::string pattern;
    for (std::string_view rest = route; !rest.empty();) {
      if (rest.starts_with("{id}")) {
        pattern += "[^/]*";
        rest.remove_prefix(4);
      } else {
        if (rest[0] == '.') pattern += '\\';
        pattern += rest[0];
        rest.remove_prefix(1);
      }
    }
    if (std::regex_match(path.begin(), path.end(), std::regex(pattern))) return route;
  }
  return "other";
}

Result<Query> query(std::multimap<std::string, std::string> params) {
  return Query::from(params, {"width", "x", "t", "seed", "format"});
}

TEST(Query, ParsesWholeNumbersOnly) {
  const Query q =
      *query({{"width", "512"}, {"x", "-33"}, {"t", "0.25"}, {"seed", "18446744073709551615"}});
  EXPECT_EQ(*q.integer("width", 1, 1, 1000), 512);
  EXPECT_EQ(*q.integer("x", 0, -100, 100), -33);
  EXPECT_EQ(*q.number("t", 0.5, 0, 1), 0.25);
  EXPECT_EQ(*q.unsigned_integer("seed", 0), 18446744073709551615ull);
  EXPECT_EQ(*q.integer("missing", 7, 0, 10), 7);
  EXPECT_EQ(q.text("format", "png"), "png");
}

TEST(Query, RefusesWhatIsNotANumberOrOutOfRange) {
  for (const char* bad : {"", "12px", "0x10", " 5", "5 ", "1e3", "+-1", "abc"}) {
    const Query q = *query({{"width", bad}});
    EXPECT_EQ(q.integer("width", 1, 1, 1000).status().code(), StatusCode::kMalformed) << bad;
  }
  EXPECT_EQ(query({{"width", "1001"}})->integer("width", 1, 1, 1000).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(
      query({{"width", "99999999999999999999"}})->integer("width", 1, 1, 1000).status().code(),
      StatusCode::kInvalidArgument);
  EXPECT_EQ(query({{"t", "nan"}})->number("t", 0.5, 0, 1).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(query({{"t", "2"}})->number("t", 0.5, 0, 1).status().field(), "t");
  EXPECT_EQ(query({{"seed", "-1"}})->unsigned_integer("seed", 0).status().code(),
            StatusCode::kMalformed);
}

TEST(Query, RefusesUnknownAndRepeatedParameters) {
  EXPECT_EQ(query({{"colour", "red"}}).status().field(), "colour");
  EXPECT_EQ(query({{"width", "1"}, {"width", "2"}}).status().code(), StatusCode::kMalformed);
}

TEST(Problem, MapsEveryStatusCodeInOnePlace) {
  EXPECT_EQ(problem_from_status(Status::Malformed("f", "m")).status, 400);
  EXPECT_EQ(problem_from_status(Status::InvalidArgument("f", "m")).status, 422);
  EXPECT_EQ(problem_from_status(Status::CorruptData("m")).status, 422);
  EXPECT_EQ(problem_from_status(Status::NotFound("m")).status, 404);
  EXPECT_EQ(problem_from_status(Status::Unsupported("m")).status, 415);
  EXPECT_EQ(problem_from_status(Status::TooLarge("m")).status, 413);
  EXPECT_EQ(problem_from_status(Status::Unavailable("m")).status, 503);
  EXPECT_EQ(problem_from_status(Status::IoError("/secret/path: EIO")).status, 503);
  EXPECT_EQ(problem_from_status(Status::IoError("/secret/path: EIO")).detail.find("/secret"),
            std::string::npos);
  EXPECT_EQ(problem_from_status(Status::NoSpace("/secret/path: ENOSPC")).status, 507);
  EXPECT_EQ(problem_from_status(Status::NoSpace("/secret/path: ENOSPC")).detail.find("/secret"),
            std::string::npos);
  const Problem internal = problem_from_status(Status::Internal("std::bad_alloc at foo.cc:12"));
  EXPECT_EQ(internal.status, 500);
  EXPECT_EQ(internal.detail.find("foo.cc"), std::string::npos);  // internals never leak
}

TEST(Problem, JsonHasTheRfc9457Members) {
  const auto j = nlohmann::json::parse(
      problem_json(problem_from_status(Status::InvalidArgument("width", "odd"))));
  EXPECT_EQ(j["status"], 422);
  EXPECT_EQ(j["title"], "Unprocessable Content");
  EXPECT_EQ(j["detail"], "odd");
  EXPECT_EQ(j["field"], "width");
  EXPECT_EQ(j["type"], "tag:blendtile,2026:invalid-value");
}

TEST(Routes, LabelsAreBounded) {
  EXPECT_EQ(route_of("/v1/tiles/0123/map"), "/v1/tiles/{id}/map");
  EXPECT_EQ(route_of("/v1/tiles/abc"), "/v1/tiles/{id}");
  EXPECT_EQ(route_of("/v1/textures"), "/v1/textures");
  EXPECT_EQ(route_of("/nope/../x"), "other");
  for (const char* path : {"/",
                           "",
                           "/v1",
                           "/v1/",
                           "/v1/tiles",
                           "/v1/tiles/",
                           "/v1/tiles//map",
                           "/v1/tiles/a/map/",
                           "/v1/tiles/a/b/map",
                           "/v1/tiles/abc/image",
                           "/v1/tiles/abc/imagex",
                           "/v1/textures/",
                           "/v1/textures/x/y",
                           "/healthz",
                           "/healthz/",
                           "/metrics",
                           "/playground.js",
                           "/playground.jsx",
                           "/openapi.yaml",
                           "//",
                           "/v1/tiles/abc/blend",
                           "/v1/tiles/abc/source",
                           "/readyz",
                           "/v1/texturesx",
                           "/v1/tiles/abc/map?x=1"}) {
    EXPECT_EQ(route_of(path), route_by_regex(path)) << path;
  }
  EXPECT_NE(openapi_yaml().find("openapi: 3.1.0"), std::string_view::npos);
}

}  // namespace
}  // namespace blendtile::api
