// A catalogue of bad requests: each must get a 4xx application/problem+json answer that names the
// problem, and the server must stay healthy after every one.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "blendtile/api/recipe_codec.h"
#include "server_process.h"
#include "test_util.h"

namespace blendtile {
namespace {

using nlohmann::json;

struct BadRequest {
  std::string name;
  std::string method;
  std::string target;
  httplib::Headers headers;
  std::string body;
  std::string content_type;
  int expected;
  bool chunked = false;
};

std::string text_of(const std::string& path) {
  Bytes b = *read_file(path);
  return std::string(b.begin(), b.end());
}

std::string multipart(const std::vector<std::pair<std::string, std::string>>& parts) {
  std::string body;
  for (const auto& [name, data] : parts) {
    body += "--XyZ\r\nContent-Disposition: form-data; name=\"" + name +
            "\"; filename=\"f\"\r\n"
            "Content-Type: application/octet-stream\r\n\r\n" +
            data + "\r\n";
  }
  return body + "--XyZ--\r\n";
}

// A chunked POST over a raw socket that stops sending as soon as the server answers: the server
// refuses an oversized body before reading it all, and closes, which a client that insists on
// sending everything first would see only as a failed write.
std::unique_ptr<httplib::Response> raw_chunked_post(int port, const BadRequest& r) {
  const int fd = test::connect_loopback(port);
  if (fd < 0) return nullptr;
  const std::string head = "POST " + r.target +
                           " HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: " + r.content_type +
                           "\r\nTransfer-Encoding: chunked\r\n\r\n";
  ::send(fd, head.data(), head.size(), MSG_NOSIGNAL);
  pollfd answer{fd, POLLIN, 0};
  for (size_t sent = 0; sent < r.body.size() && poll(&answer, 1, 0) == 0;) {
    const size_t n = std::min<size_t>(16 * 1024, r.body.size() - sent);
    char size_line[32];
    std::snprintf(size_line, sizeof size_line, "%zx\r\n", n);
    const std::string chunk = size_line + r.body.substr(sent, n) + "\r\n";
    if (::send(fd, chunk.data(), chunk.size(), MSG_NOSIGNAL) < 0) break;
    sent += n;
  }
  std::string reply;
  char buf[4096];
  while (poll(&answer, 1, 5000) > 0) {
    const ssize_t n = recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    reply.append(buf, static_cast<size_t>(n));
  }
  close(fd);
  if (reply.rfind("HTTP/1.1 ", 0) != 0) return nullptr;
  auto res = std::make_unique<httplib::Response>();
  res->status = std::stoi(reply.substr(9, 3));
  const size_t body_at = reply.find("\r\n\r\n");
  std::istringstream header_lines(reply.substr(0, body_at));
  for (std::string line; std::getline(header_lines, line);) {
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string value = line.substr(colon + 1);
    value.erase(0, value.find_first_not_of(' '));
    if (!value.empty() && value.back() == '\r') value.pop_back();
    res->set_header(line.substr(0, colon), value);
  }
  res->body = body_at == std::string::npos ? "" : reply.substr(body_at + 4);
  return res;
}

// Sends a request as it is, or chunked over a raw socket.
std::unique_ptr<httplib::Response> send(httplib::Client& c, int port, const BadRequest& r) {
  if (r.chunked) return raw_chunked_post(port, r);
  httplib::Request req;
  req.method = r.method;
  req.path = r.target;
  req.headers = r.headers;
  req.body = r.body;
  if (!r.content_type.empty()) req.set_header("Content-Type", r.content_type);
  httplib::Result res = c.send(req);
  if (!res) return nullptr;
  return std::make_unique<httplib::Response>(res.value());
}

TEST(BadRequests, EachGetsA4xxProblemAndTheServerStaysHealthy) {
  test::TempDir data;
  test::ServerProcess server({"--data-dir", data.path(), "--max-body-mb", "1"});
  httplib::Client c = server.client();
  const std::string png = text_of(test::testdata_dir() + "/brick.png");
  auto uploaded = c.Post("/v1/textures", png, "image/png");
  ASSERT_EQ(uploaded->status, 201);
  const std::string tex = json::parse(uploaded->body)["id"];
  auto made =
      c.Post("/v1/tiles", R"({"source":"perlin","width":64,"height":64})", "application/json");
  ASSERT_EQ(made->status, 201);
  const std::string tile_id = json::parse(made->body)["id"];
  const std::string tile = "/v1/tiles/" + tile_id;
  std::string nine_layers = tex;
  for (int i = 1; i < 9; ++i) nine_layers += "," + tex;
  const std::string unknown_tile = "/v1/tiles/" + std::string(32, '0');
  const std::string unknown_tex = std::string(64, '0');
  const std::string bomb = [] {
    Bytes b = test::png_declaring(60000, 60000);
    return std::string(b.begin(), b.end());
  }();
  const std::string deep =
      R"({"source":"perlin","x":)" + std::string(5000, '[') + std::string(5000, ']') + "}";
  const std::string jpeg_half = [] {
    std::string j = text_of(test::testdata_dir() + "/rocket.jpg");
    return j.substr(0, j.size() / 3);
  }();
  const std::string json_type = "application/json";
  const httplib::Headers multipart_type = {{"Content-Type", "multipart/form-data; boundary=XyZ"}};

  const std::vector<BadRequest> catalogue = {
      // Recipes.
      {"malformed JSON", "POST", "/v1/tiles", {}, R"({"source":)", json_type, 400},
      {"deeply nested JSON", "POST", "/v1/tiles", {}, deep, json_type, 400},
      {"JSON array", "POST", "/v1/tiles", {}, "[1,2]", json_type, 400},
      {"empty recipe body", "POST", "/v1/tiles", {}, "", json_type, 400},
      {"wrong type",
       "POST",
       "/v1/tiles",
       {},
       R"({"source":"perlin","octaves":"5"})",
       json_type,
       422},
      {"unknown field",
       "POST",
       "/v1/tiles",
       {},
       R"({"source":"perlin","colour":1})",
       json_type,
       422},
      {"another output contract version",
       "POST",
       "/v1/tiles",
       {},
       R"({"source":"perlin","version":999})",
       json_type,
       422},
      {"odd size", "POST", "/v1/tiles", {}, R"({"source":"perlin","width":255})", json_type, 422},
      {"absurd size",
       "POST",
       "/v1/tiles",
       {},
       R"({"source":"perlin","width":100000000})",
       json_type,
       422},
      {"tile over the side limit",
       "POST",
       "/v1/tiles",
       {},
       R"({"source":"perlin","width":8192,"height":8192})",
       json_type,
       413},
      {"unknown source", "POST", "/v1/tiles", {}, R"({"source":"voronoi"})", json_type, 422},
      {"missing source", "POST", "/v1/tiles", {}, R"({"seed":1})", json_type, 422},
      {"unknown texture id",
       "POST",
       "/v1/tiles",
       {},
       R"({"source":"texture","texture":")" + unknown_tex + "\"}",
       json_type,
       404},
      {"path traversal in texture id",
       "POST",
       "/v1/tiles",
       {},
       R"({"source":"texture","texture":"../../../etc/passwd"})",
       json_type,
       422},
      {"zero gain", "POST", "/v1/tiles", {}, R"({"source":"perlin","gain":0})", json_type, 422},
      {"too many levels",
       "POST",
       "/v1/tiles",
       {},
       R"({"source":"perlin","levels":13})",
       json_type,
       422},
      {"too many variants",
       "POST",
       "/v1/tiles",
       {},
       R"({"source":"perlin","variants":100})",
       json_type,
       422},
      {"negative seed",
       "POST",
       "/v1/tiles",
       {},
       R"({"source":"perlin","seed":-1})",
       json_type,
       422},
      {"texture field on perlin",
       "POST",
       "/v1/tiles",
       {},
       R"({"source":"perlin","channel":"r"})",
       json_type,
       422},
      {"recipe as text/plain",
       "POST",
       "/v1/tiles",
       {},
       R"({"source":"perlin"})",
       "text/plain",
       415},
      {"recipe with no content type", "POST", "/v1/tiles", {}, R"({"source":"perlin"})", "", 415},
      {"recipe over 64 KiB",
       "POST",
       "/v1/tiles",
       {},
       R"({"source":"perlin","pad":")" + std::string(70000, 'x') + "\"}",
       json_type,
       413},
      // Uploads.
      {"garbage image", "POST", "/v1/textures", {}, "definitely not an image", "image/png", 415},
      {"GIF (not read: its reader allocates from the header)",
       "POST",
       "/v1/textures",
       {},
       std::string("GIF89a\x01\x00\x01\x00\x00\x00\x00;", 14),
       "image/gif",
       415},
      {"truncated PNG",
       "POST",
       "/v1/textures",
       {},
       png.substr(0, png.size() / 2),
       "image/png",
       422},
      {"PNG declaring 60000x60000", "POST", "/v1/textures", {}, bomb, "image/png", 413},
      {"truncated JPEG", "POST", "/v1/textures", {}, jpeg_half, "image/jpeg", 422},
      {"empty upload", "POST", "/v1/textures", {}, "", "image/png", 400},
      {"upload as JSON", "POST", "/v1/textures", {}, png, json_type, 415},
      {"upload as a form",
       "POST",
       "/v1/textures",
       {},
       png,
       "application/x-www-form-urlencoded",
       415},
      {"declared body over the limit",
       "POST",
       "/v1/textures",
       {},
       std::string(1500000, 'x'),
       "image/png",
       413},
      {"chunked body over the limit",
       "POST",
       "/v1/textures",
       {},
       std::string(3000000, 'x'),
       "image/png",
       413,
       true},
      // Multipart.
      {"multipart without image", "POST", "/v1/tiles", multipart_type,
       multipart({{"recipe", "{}"}}), "", 400},
      {"multipart unknown part", "POST", "/v1/tiles", multipart_type,
       multipart({{"image", png}, {"extra", "1"}}), "", 400},
      {"multipart perlin recipe", "POST", "/v1/tiles", multipart_type,
       multipart({{"image", png}, {"recipe", R"({"source":"perlin"})"}}), "", 422},
      {"multipart garbage image", "POST", "/v1/tiles", multipart_type,
       multipart({{"image", "garbage"}}), "", 415},
      {"multipart bad recipe JSON", "POST", "/v1/tiles", multipart_type,
       multipart({{"image", png}, {"recipe", "{"}}), "", 400},
      {"multipart over the limit", "POST", "/v1/tiles", multipart_type,
       multipart({{"image", std::string(1500000, 'x')}}), "", 413},
      {"broken multipart", "POST", "/v1/tiles", multipart_type, "--XyZ\r\nnot a part header", "",
       400},
      // Reads.
      {"unknown tile", "GET", unknown_tile, {}, "", "", 404},
      {"unknown tile image", "GET", unknown_tile + "/image", {}, "", "", 404},
      {"malformed tile id", "GET", "/v1/tiles/ZZZ/image", {}, "", "", 404},
      {"path traversal in tile id",
       "GET",
       "/v1/tiles/..%2F..%2Fetc%2Fpasswd/image",
       {},
       "",
       "",
       404},
      {"dot-dot path", "GET", "/v1/tiles/../../etc/passwd", {}, "", "", 404},
      {"malformed texture id", "GET", "/v1/textures/abc", {}, "", "", 404},
      {"unknown texture", "GET", "/v1/textures/" + unknown_tex, {}, "", "", 404},
      {"zero map width", "GET", tile + "/map?width=0", {}, "", "", 422},
      {"non-numeric width", "GET", tile + "/map?width=abc", {}, "", "", 400},
      {"float width", "GET", tile + "/map?width=12.5", {}, "", "", 400},
      {"huge offset", "GET", tile + "/map?x=1e99", {}, "", "", 400},
      {"map over the pixel limit",
       "GET",
       tile + "/map?width=100000&height=100000",
       {},
       "",
       "",
       413},
      {"unknown parameter", "GET", tile + "/map?colour=red", {}, "", "", 400},
      {"repeated parameter", "GET", tile + "/map?width=1&width=2", {}, "", "", 400},
      {"unknown format", "GET", tile + "/image?format=gif", {}, "", "", 422},
      {"bits the format lacks", "GET", tile + "/image?bits=12", {}, "", "", 422},
      {"32-bit PNG", "GET", tile + "/image?bits=32", {}, "", "", 422},
      {"variant out of range", "GET", tile + "/image?variant=5", {}, "", "", 422},
      {"compression 10", "GET", tile + "/map?compression=10", {}, "", "", 422},
      {"blend without a", "GET", tile + "/blend?b=" + tex, {}, "", "", 400},
      {"blend with an unknown texture",
       "GET",
       tile + "/blend?a=" + unknown_tex + "&b=" + tex,
       {},
       "",
       "",
       404},
      {"blend with a malformed texture id",
       "GET",
       tile + "/blend?a=../x&b=" + tex,
       {},
       "",
       "",
       422},
      {"blend threshold 2",
       "GET",
       tile + "/blend?a=" + tex + "&b=" + tex + "&threshold=2",
       {},
       "",
       "",
       422},
      {"nine layers", "GET", tile + "/blend?layers=" + nine_layers, {}, "", "", 422},
      {"descending thresholds",
       "GET",
       tile + "/splat?layers=3&thresholds=0.6,0.3",
       {},
       "",
       "",
       422},
      {"too few thresholds", "GET", tile + "/splat?layers=4&thresholds=0.3", {}, "", "", 422},
      {"a splat's part 2 of four layers", "GET", tile + "/splat?layers=4&part=2", {}, "", "", 422},
      {"an unknown tile as a layer",
       "GET",
       tile + "/blend?a=" + tex + "&b=" + std::string(32, '0'),
       {},
       "",
       "",
       404},
      {"a depth that is 0 as a float",
       "GET",
       "/v1/splat?tiles=" + tile_id + "," + tile_id + "&depth=1e-300",
       {},
       "",
       "",
       422},
      {"a splat exr at half precision", "GET", tile + "/splat?format=exr&bits=16", {}, "", "", 422},
      {"an unknown tile in a height splat",
       "GET",
       "/v1/splat?tiles=" + tile_id + "," + std::string(32, '0'),
       {},
       "",
       "",
       404},
      {"a layer id that is neither",
       "GET",
       tile + "/blend?layers=" + tex + ",xyz",
       {},
       "",
       "",
       422},
      {"a height blend with too few layers",
       "GET",
       "/v1/blend?tiles=" + tile_id + "," + tile_id + "&layers=" + tex,
       {},
       "",
       "",
       422},
      {"source takes no variant", "GET", tile + "/source?variant=1", {}, "", "", 400},
      // Routes and methods.
      {"unknown route", "GET", "/nope", {}, "", "", 404},
      {"unknown version", "GET", "/v2/tiles", {}, "", "", 404},
      {"DELETE a collection", "DELETE", "/v1/tiles", {}, "", "", 405},
      {"PUT a texture", "PUT", "/v1/textures/" + tex, {}, "x", "image/png", 405},
      {"POST to healthz", "POST", "/healthz", {}, "", "", 405},
      {"GET the upload route", "GET", "/v1/textures", {}, "", "", 405},
      {"PATCH a tile", "PATCH", tile, {}, "{}", json_type, 405},
      {"URI too long", "GET", tile + "/map?x=" + std::string(20000, '1'), {}, "", "", 414},
      {"header line over 8 KiB",
       "GET",
       tile,
       {{"X-Padding", std::string(20000, 'a')}},
       "",
       "",
       431},
  };
  ASSERT_GE(catalogue.size(), 40u);
  for (const BadRequest& r : catalogue) {
    std::unique_ptr<httplib::Response> res = send(c, server.port(), r);
    ASSERT_TRUE(res) << r.name << ": no response";
    EXPECT_EQ(res->status, r.expected) << r.name << ": " << res->body.substr(0, 300);
    EXPECT_GE(res->status, 400) << r.name;
    EXPECT_LT(res->status, 500) << r.name;
    EXPECT_EQ(res->get_header_value("Content-Type"), "application/problem+json") << r.name;
    const json problem = json::parse(res->body, nullptr, false);
    ASSERT_TRUE(problem.is_object()) << r.name << ": " << res->body.substr(0, 200);
    EXPECT_EQ(problem.value("status", 0), res->status) << r.name;
    EXPECT_FALSE(problem.value("detail", "").empty()) << r.name;
    EXPECT_EQ(problem.value("type", "").rfind("tag:blendtile,2026:", 0), 0u) << r.name;
    EXPECT_EQ(res->body.find(data.path()), std::string::npos) << r.name << " leaks a path";
    if (res->status == 405) {
      EXPECT_FALSE(res->get_header_value("Allow").empty()) << r.name;
    }
    httplib::Client fresh = server.client();
    auto health = fresh.Get("/healthz");
    ASSERT_TRUE(health && health->status == 200) << "unhealthy after " << r.name;
  }
  std::printf("  %zu bad requests, each a 4xx problem; server healthy after all\n",
              catalogue.size());
  // Nothing bad was stored: the one texture and the one tile, no partial files.
  size_t files = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(data.path())) {
    if (e.is_regular_file()) ++files;
  }
  EXPECT_EQ(files, 3u);  // texture bytes + its record + the tile's record
}

}  // namespace
}  // namespace blendtile
