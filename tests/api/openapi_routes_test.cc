// The OpenAPI document's paths and methods are the server's route table, both ways: a route
// added without documenting it, or a path documented that no route answers, fails here.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <sstream>
#include <string>

#include "blendtile/api/http_api.h"

namespace blendtile {
namespace {

using Methods = std::set<std::string>;

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

// The `paths` of the document as written in api/openapi.yaml's block style: each path a key
// indented by two spaces under `paths:`, each operation a method key indented by four. HEAD is
// implied by GET (the document says so; OPTIONS is answered everywhere and left out).
std::map<std::string, Methods> documented_paths(std::string_view yaml) {
  static const Methods kMethods = {"get", "put", "post", "delete", "patch", "head", "trace"};
  std::map<std::string, Methods> paths;
  std::istringstream lines{std::string(yaml)};
  bool in_paths = false;
  std::string current;
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line[0] == '#') continue;
    if (line[0] != ' ') {
      in_paths = line == "paths:";
      continue;
    }
    if (!in_paths || line.back() != ':') continue;
    if (line.rfind("  /", 0) == 0) {
      current = line.substr(2, line.size() - 3);
      paths[current];
    } else if (line.rfind("    ", 0) == 0 && line[4] != ' ') {
      const std::string key = line.substr(4, line.size() - 5);
      if (kMethods.count(key)) {
        paths[current].insert(upper(key));
        if (key == "get") paths[current].insert("HEAD");
      }
    }
  }
  return paths;
}

std::map<std::string, Methods> route_paths() {
  std::map<std::string, Methods> paths;
  for (const api::RouteInfo& r : api::route_table()) {
    std::istringstream methods(r.methods);
    for (std::string m; std::getline(methods, m, ',');) {
      m.erase(0, m.find_first_not_of(' '));
      paths[r.path].insert(m);
    }
  }
  return paths;
}

TEST(OpenApiRoutes, ReadsThePathsOfADocument) {
  const auto paths = documented_paths(
      "openapi: 3.1.0\npaths:\n  /a/{id}:\n    parameters: []\n    get:\n      summary: x\n"
      "  /b:\n    post:\n      responses:\n        \"200\": {description: OK}\n"
      "components:\n  schemas:\n    get:\n");
  const std::map<std::string, Methods> expected = {{"/a/{id}", {"GET", "HEAD"}}, {"/b", {"POST"}}};
  EXPECT_EQ(paths, expected);
}

TEST(OpenApiRoutes, TheDocumentsPathsAreTheRouteTable) {
  const auto documented = documented_paths(api::openapi_yaml());
  const auto routes = route_paths();
  ASSERT_GE(routes.size(), 10u);
  for (const auto& [path, methods] : routes) {
    auto it = documented.find(path);
    if (it == documented.end()) {
      ADD_FAILURE() << "the server answers " << path << " but the document has no such path";
      continue;
    }
    EXPECT_EQ(it->second, methods) << path << ": documented methods against the route's";
  }
  for (const auto& [path, methods] : documented) {
    EXPECT_TRUE(routes.count(path)) << "the document has " << path << " but no route answers it";
  }
}

}  // namespace
}  // namespace blendtile
