// Security basics: ids are checked before any use, nothing of the data directory is reachable
// by path, no CORS headers, and error answers carry no internals.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "server_process.h"
#include "test_util.h"

namespace blendtile {
namespace {

TEST(Security, NothingOfTheDataDirectoryIsReachableByPath) {
  test::TempDir data;
  test::ServerProcess server({"--data-dir", data.path()});
  httplib::Client c = server.client();
  const Bytes png = *encode_plane(test::random_plane(16, 16, 3), EncodeOptions{});
  auto up = c.Post("/v1/textures", std::string(png.begin(), png.end()), "image/png");
  ASSERT_EQ(up->status, 201);
  const std::string texture = nlohmann::json::parse(up->body)["id"];
  // Every file the store wrote, asked for under its own relative path and a few disguises.
  std::vector<std::string> targets = {
      "/textures/" + texture,
      "/textures/" + texture + ".json",
      "/v1/textures/" + texture + ".json",
      "/v1/textures/../textures/" + texture,
      "/v1/textures/%2e%2e%2ftextures%2f" + texture,
      "/v1/textures/..%2f..%2f..%2fetc%2fpasswd",
      "/v1/tiles/%2e%2e/%2e%2e/etc/passwd",
      "/v1/textures/" + texture.substr(0, 63) + "/",
      "/v1/textures/" + std::string(64, 'G'),
      "/v1/tiles/" + std::string(31, 'a') + "%00",
      "/../../../../etc/passwd",
      "/data/textures/" + texture,
      "/playground.js/../textures/" + texture,
  };
  for (const auto& e : std::filesystem::recursive_directory_iterator(data.path())) {
    if (e.is_regular_file()) {
      targets.push_back("/" + std::filesystem::relative(e.path(), data.path()).string());
    }
  }
  for (const std::string& target : targets) {
    auto r = c.Get(target);
    ASSERT_TRUE(r) << target;
    EXPECT_TRUE(r->status == 400 || r->status == 404) << target << ": " << r->status;
    EXPECT_EQ(r->body.find("root:"), std::string::npos) << target;
    EXPECT_EQ(r->body.find(std::string(png.begin(), png.begin() + 8)), std::string::npos) << target;
    EXPECT_EQ(r->body.find(data.path()), std::string::npos) << target << " names the directory";
  }
  // The real route still serves it.
  EXPECT_EQ(c.Get("/v1/textures/" + texture)->status, 200);
}

TEST(Security, NoCorsHeadersAreSent) {
  test::TempDir data;
  test::ServerProcess server({"--data-dir", data.path()});
  httplib::Client c = server.client();
  const httplib::Headers from_elsewhere = {{"Origin", "https://elsewhere.example"},
                                           {"Access-Control-Request-Method", "POST"}};
  for (const char* path : {"/healthz", "/openapi.yaml", "/", "/v1/tiles"}) {
    for (const bool preflight : {false, true}) {
      auto r = preflight ? c.Options(path, from_elsewhere) : c.Get(path, from_elsewhere);
      ASSERT_TRUE(r) << path;
      for (const auto& [name, value] : r->headers) {
        EXPECT_NE(name.rfind("Access-Control-", 0), 0u) << path << ": " << name << ": " << value;
      }
    }
  }
}

}  // namespace
}  // namespace blendtile
