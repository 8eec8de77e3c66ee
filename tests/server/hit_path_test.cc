// The hit path (api::HitPath): a target answered before is answered again from the response
// cache without routing. What it sends must be what the full route sends for the same hit.
#include <gtest/gtest.h>

#include <string>

#include "server_process.h"
#include "test_util.h"

namespace blendtile {
namespace {

// The status line's code, every header but the per-request id, and the body.
std::string answer_of(const httplib::Result& r) {
  std::string all = std::to_string(r->status) + "\n";
  for (const auto& [name, value] : r->headers) {
    if (name != "X-Request-Id") all += name + ": " + value + "\n";
  }
  return all + "\n" + r->body;
}

TEST(HitPath, AnswersAsTheFullRouteDoes) {
  test::TempDir data;
  test::ServerProcess server({"--data-dir", data.path()});
  httplib::Client c = server.client();
  const std::string tile = test::post_tile(c, R"({"source":"perlin","width":64,"height":64})");
  ASSERT_FALSE(tile.empty());
  auto made = c.Get(tile + "/map?width=96&height=80");
  ASSERT_EQ(made->status, 200);
  EXPECT_EQ(made->get_header_value("X-Cache"), "miss");
  // The same map under another target (its parameters in another order): the full route's hit,
  // then the hit path's for that target.
  const std::string other = tile + "/map?height=80&width=96";
  for (const char* method : {"GET", "HEAD"}) {
    httplib::Request req;
    req.method = method;
    req.path = other + (std::string(method) == "HEAD" ? "&y=0" : "");
    const std::string full = answer_of(c.send(req));
    const std::string again = answer_of(c.send(req));
    EXPECT_NE(full.find("X-Cache: hit"), std::string::npos) << full;
    EXPECT_EQ(full, again) << method;
    if (std::string(method) == "GET") EXPECT_EQ(c.Get(other)->body, made->body);
    if (std::string(method) == "HEAD") EXPECT_NE(full.find("Content-Length: "), std::string::npos);
  }
  // A conditional request: 304 with the same headers both ways.
  const std::string etag = made->get_header_value("ETag");
  const std::string third = tile + "/map?width=96&height=80&x=0";
  const std::string full = answer_of(c.Get(third, {{"If-None-Match", etag}}));
  EXPECT_EQ(full.substr(0, 4), "304\n");
  c.Get(third);  // remembered now
  EXPECT_EQ(answer_of(c.Get(third, {{"If-None-Match", etag}})), full);
  // A target the hit path does not know, and other methods, still take the route.
  EXPECT_EQ(c.Get(tile + "/map?width=96&height=80&bogus=1")->status, 400);
  EXPECT_EQ(c.Post(other, "", "text/plain")->status, 405);
}

}  // namespace
}  // namespace blendtile
