// End-to-end tests of blendtile-server: the real binary on port 0 with a temporary data
// directory, driven over loopback by a real HTTP client.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "blendtile/api/http_api.h"
#include "blendtile/api/recipe_codec.h"
#include "blendtile/codec.h"
#include "server_process.h"
#include "test_util.h"

namespace blendtile {
namespace {

using nlohmann::json;
using test::decode_body;
using test::file_text;
using test::ServerProcess;

class Server : public ::testing::Test {
 protected:
  test::TempDir data;
  std::unique_ptr<ServerProcess> server;
  void SetUp() override {
    server = std::make_unique<ServerProcess>(std::vector<std::string>{"--data-dir", data.path()});
  }

  httplib::Result post_json(const std::string& path, const std::string& body) {
    return server->client().Post(path, body, "application/json");
  }
  std::string upload(const std::string& file) {
    httplib::Result r = server->client().Post("/v1/textures", file_text(file), "image/png");
    EXPECT_TRUE(r && (r->status == 201 || r->status == 200)) << (r ? r->body : "no response");
    return json::parse(r->body)["id"];
  }
  std::string make_tile(const std::string& recipe) {
    httplib::Result r = post_json("/v1/tiles", recipe);
    EXPECT_TRUE(r && (r->status == 201 || r->status == 200)) << (r ? r->body : "no response");
    return json::parse(r->body)["id"];
  }
};

TEST_F(Server, HealthReadinessMetricsAndContract) {
  auto c = server->client();
  EXPECT_EQ(c.Get("/healthz")->status, 200);
  EXPECT_EQ(c.Get("/readyz")->status, 200);
  auto openapi = c.Get("/openapi.yaml");
  EXPECT_EQ(openapi->status, 200);
  EXPECT_NE(openapi->body.find("/v1/tiles/{id}/map"), std::string::npos);
  auto metrics = c.Get("/metrics");
  ASSERT_EQ(metrics->status, 200);
  for (const char* name : {"blendtile_http_requests_total{route=\"/healthz\",status=\"200\"} 1",
                           "blendtile_http_request_duration_seconds_bucket",
                           "blendtile_cache_hits_total", "blendtile_cache_bytes",
                           "blendtile_generations_in_flight", "blendtile_generations_queued"}) {
    EXPECT_NE(metrics->body.find(name), std::string::npos) << name;
  }
}

TEST_F(Server, StartsWithTheListeningLineAndLogsEachRequest) {
  auto c = server->client();
  ASSERT_EQ(c.Get("/healthz?x=1")->status, 200);
  // The access line is written once the response has gone out: give it a moment.
  std::string out;
  for (int i = 0; i < 200 && out.find("/healthz?x=1") == std::string::npos; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    out = server->output();
  }
  EXPECT_EQ(out.rfind("listening on http://127.0.0.1:" + std::to_string(server->port()) + "\n", 0),
            0u)
      << out;
  EXPECT_NE(out.find("GET /healthz?x=1 200 3 bytes"), std::string::npos) << out;
}

TEST_F(Server, ServesThePlaygroundFromTheBinary) {
  auto c = server->client();
  auto page = c.Get("/");
  ASSERT_EQ(page->status, 200);
  EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_NE(page->get_header_value("Content-Security-Policy").find("default-src 'self'"),
            std::string::npos);
  EXPECT_EQ(page->body, std::string(api::playground_html()));
  auto script = c.Get("/playground.js");
  ASSERT_EQ(script->status, 200);
  EXPECT_EQ(script->get_header_value("Content-Type"), "text/javascript; charset=utf-8");
  EXPECT_EQ(script->body, std::string(api::playground_js()));
  EXPECT_EQ(c.Get("/playground.css")->get_header_value("Content-Type"), "text/css; charset=utf-8");
  // Everything the page loads is its own: no address of another host in any of the files.
  for (const std::string& text : {page->body, script->body, c.Get("/playground.css")->body}) {
    EXPECT_EQ(text.find("http://"), std::string::npos);
    EXPECT_EQ(text.find("https://"), std::string::npos);
    EXPECT_EQ(text.find("//cdn"), std::string::npos);
  }
  EXPECT_EQ(c.Post("/", "x", "text/plain")->status, 405);
}

TEST_F(Server, EveryResponseCarriesARequestId) {
  auto c = server->client();
  auto made = c.Get("/healthz");
  const std::string id = made->get_header_value("X-Request-Id");
  EXPECT_EQ(id.size(), 32u) << id;
  EXPECT_NE(c.Get("/healthz")->get_header_value("X-Request-Id"), id);
  // Errors carry one too, and an id a proxy passed in is kept, a hostile one replaced.
  EXPECT_EQ(c.Get("/no/such/route")->get_header_value("X-Request-Id").size(), 32u);
  auto given = c.Get("/healthz", {{"X-Request-Id", "nginx-0123abcd"}});
  EXPECT_EQ(given->get_header_value("X-Request-Id"), "nginx-0123abcd");
  auto hostile = c.Get("/healthz", {{"X-Request-Id", "a b\"c"}});
  EXPECT_EQ(hostile->get_header_value("X-Request-Id").size(), 32u);
}

TEST_F(Server, TexturesRoundTrip) {
  const std::string path = test::testdata_dir() + "/coffee.png";
  auto c = server->client();
  auto first = c.Post("/v1/textures", file_text(path), "image/png");
  ASSERT_EQ(first->status, 201) << first->body;
  const json info = json::parse(first->body);
  EXPECT_EQ(info["id"], api::sha256_hex(*read_file(path)));
  EXPECT_EQ(info["width"], 600);
  EXPECT_EQ(info["height"], 400);
  EXPECT_EQ(info["channels"], 3);
  EXPECT_EQ(info["format"], "png");
  EXPECT_EQ(first->get_header_value("Location"), "/v1/textures/" + info["id"].get<std::string>());
  auto again = c.Post("/v1/textures", file_text(path), "image/png");
  EXPECT_EQ(again->status, 200);
  EXPECT_EQ(json::parse(again->body)["id"], info["id"]);

  auto got = c.Get(first->get_header_value("Location"));
  ASSERT_EQ(got->status, 200);
  EXPECT_EQ(got->body, file_text(path));
  EXPECT_EQ(got->get_header_value("Content-Type"), "image/png");
  EXPECT_EQ(got->get_header_value("Cache-Control"), "public, max-age=31536000, immutable");
  auto head = c.Head(first->get_header_value("Location"));
  EXPECT_EQ(head->status, 200);
  EXPECT_TRUE(head->body.empty());
  EXPECT_EQ(head->get_header_value("ETag"), got->get_header_value("ETag"));
  auto cached = c.Get(first->get_header_value("Location"),
                      {{"If-None-Match", got->get_header_value("ETag")}});
  EXPECT_EQ(cached->status, 304);
}

TEST_F(Server, TilesAndEveryOutput) {
  auto c = server->client();
  auto created = post_json(
      "/v1/tiles",
      R"({"source":"perlin","seed":4,"width":128,"height":128,"variants":3,"border":16})");
  ASSERT_EQ(created->status, 201) << created->body;
  const json tile = json::parse(created->body);
  const std::string id = tile["id"];
  EXPECT_EQ(tile["recipe"]["octaves"], 5);  // defaults filled in
  EXPECT_LE(tile["metrics"]["seam_score"].get<double>(), 1.3);
  EXPECT_EQ(tile["links"]["map"], "/v1/tiles/" + id + "/map");
  EXPECT_EQ(
      post_json("/v1/tiles",
                R"({"seed":4,"source":"perlin","width":128,"height":128,"variants":3,"border":16})")
          ->status,
      200);
  auto meta = c.Get("/v1/tiles/" + id);
  ASSERT_EQ(meta->status, 200);
  EXPECT_EQ(json::parse(meta->body)["recipe"], tile["recipe"]);
  EXPECT_EQ(c.Get("/v1/tiles/" + id, {{"If-None-Match", meta->get_header_value("ETag")}})->status,
            304);

  struct Case {
    std::string query;
    std::string type;
    int width, height, channels;
  };
  for (const Case& k : std::vector<Case>{
           {"/image", "image/png", 128, 128, 1},
           {"/image?variant=2&bits=16", "image/png", 128, 128, 1},
           {"/image?format=tiff&bits=32", "image/tiff", 128, 128, 1},
           {"/image?format=exr", "image/x-exr", 128, 128, 1},
           {"/image?format=jpeg", "image/jpeg", 128, 128, 1},
           {"/source?format=png&bits=16", "image/png", 128, 128, 1},
           {"/map?width=300&height=200&x=-50&y=7&seed=3&compression=1", "image/png", 300, 200, 1},
       }) {
    auto r = c.Get("/v1/tiles/" + id + k.query);
    ASSERT_EQ(r->status, 200) << k.query << ": " << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), k.type) << k.query;
    const Image img = decode_body(r->body);
    EXPECT_EQ(img.width(), k.width) << k.query;
    EXPECT_EQ(img.height(), k.height) << k.query;
    EXPECT_EQ(img.channels(), k.channels) << k.query;
    EXPECT_FALSE(r->get_header_value("ETag").empty());
    EXPECT_EQ(r->get_header_value("X-Cache"), "miss") << k.query;
    auto again = c.Get("/v1/tiles/" + id + k.query);
    EXPECT_EQ(again->get_header_value("X-Cache"), "hit") << k.query;
    EXPECT_EQ(again->body, r->body);
    EXPECT_EQ(c.Get("/v1/tiles/" + id + k.query, {{"If-None-Match", r->get_header_value("ETag")}})
                  ->status,
              304);
    auto head = c.Head("/v1/tiles/" + id + k.query);
    EXPECT_EQ(head->status, 200);
    EXPECT_EQ(head->get_header_value("Content-Length"), std::to_string(r->body.size()));
  }
  auto raw = c.Get("/v1/tiles/" + id + "/image?format=raw");
  ASSERT_EQ(raw->status, 200);
  EXPECT_EQ(raw->body.size(), 128u * 128u * 4u);
  EXPECT_EQ(raw->get_header_value("Content-Type"), "application/octet-stream");
}

TEST_F(Server, BlendsAndMultipartCreation) {
  auto c = server->client();
  const std::string a = upload(test::testdata_dir() + "/brick.png");
  const std::string b = upload(test::testdata_dir() + "/coffee.png");
  httplib::MultipartFormDataItems items = {
      {"image", file_text(test::testdata_dir() + "/gravel.png"), "gravel.png", "image/png"},
      {"recipe", R"({"width":256,"height":256,"variants":2})", "", "application/json"}};
  auto created = c.Post("/v1/tiles", items);
  ASSERT_EQ(created->status, 201) << created->body;
  const json tile = json::parse(created->body);
  EXPECT_EQ(tile["recipe"]["source"], "texture");
  EXPECT_EQ(tile["recipe"]["texture"],
            api::sha256_hex(*read_file(test::testdata_dir() + "/gravel.png")));
  EXPECT_LE(tile["metrics"]["seam_score"].get<double>(), 1.3);
  EXPECT_GT(tile["metrics"]["seam_score_source"].get<double>(), 1.5);
  const std::string id = tile["id"];
  for (const char* format : {"png", "jpeg"}) {
    auto r = c.Get("/v1/tiles/" + id + "/blend?a=" + a + "&b=" + b +
                   "&width=320&height=160&format=" + format);
    ASSERT_EQ(r->status, 200) << r->body;
    const Image img = decode_body(r->body);
    EXPECT_EQ(img.width(), 320);
    EXPECT_EQ(img.channels(), 3);
  }
  // The texture was stored by the multipart call: a JSON recipe can now name it.
  EXPECT_EQ(post_json("/v1/tiles", R"({"source":"texture","width":128,"height":128,"texture":")" +
                                       tile["recipe"]["texture"].get<std::string>() + "\"}")
                ->status,
            201);
}

TEST_F(Server, ServesTheCliOutputByteForByte) {
  test::TempDir out;
  auto c = server->client();
  const std::string texture = test::testdata_dir() + "/astronaut.png";
  const std::string tex_id = upload(texture);
  struct Case {
    std::vector<std::string> cli;
    std::string recipe;
    std::string query;
  };
  const std::vector<Case> cases = {
      {{"tile", "--perlin", "--seed", "5", "--size", "128"},
       R"({"source":"perlin","seed":5,"width":128,"height":128})",
       "/image"},
      {{"tile", "--texture", texture, "--size", "256", "--bits", "16"},
       R"({"source":"texture","texture":")" + tex_id + R"(","width":256,"height":256})",
       "/image?bits=16"},
      {{"map", "--perlin", "--variants", "3", "--width", "700", "--height", "300", "--x", "-9",
        "--arrangement-seed", "2", "--compression", "1"},
       R"({"source":"perlin","variants":3})",
       "/map?width=700&height=300&x=-9&seed=2&compression=1"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::string path = out.file("cli" + std::to_string(i) + ".png");
    std::string cmd = std::string(BLENDTILE_CLI_PATH);
    for (const auto& a : cases[i].cli) cmd += " '" + a + "'";
    cmd += " -o '" + path + "'";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const std::string id = make_tile(cases[i].recipe);
    auto r = c.Get("/v1/tiles/" + id + cases[i].query);
    ASSERT_EQ(r->status, 200) << r->body;
    EXPECT_EQ(r->body, file_text(path)) << cases[i].query;
  }
}

TEST_F(Server, AcknowledgedDataSurvivesKillNine) {
  auto c = server->client();
  const std::string texture_id = upload(test::testdata_dir() + "/brick.png");
  const std::string texture_bytes = c.Get("/v1/textures/" + texture_id)->body;
  std::vector<std::pair<std::string, std::string>> served;  // path, body
  for (int seed = 0; seed < 3; ++seed) {
    const std::string id = make_tile(R"({"source":"perlin","width":64,"height":64,"seed":)" +
                                     std::to_string(seed) + "}");
    served.push_back({"/v1/tiles/" + id + "/image", c.Get("/v1/tiles/" + id + "/image")->body});
  }
  const std::string tex_tile =
      make_tile(R"({"source":"texture","width":128,"height":128,"texture":")" + texture_id + "\"}");
  served.push_back({"/v1/tiles/" + tex_tile + "/map?width=300&height=300",
                    c.Get("/v1/tiles/" + tex_tile + "/map?width=300&height=300")->body});

  server->restart(SIGKILL);
  auto c2 = server->client();
  EXPECT_EQ(c2.Get("/v1/textures/" + texture_id)->body, texture_bytes);
  for (const auto& [path, body] : served) {
    auto r = c2.Get(path);
    ASSERT_EQ(r->status, 200) << path;
    EXPECT_EQ(r->get_header_value("X-Cache"), "miss");  // made again from the stored recipe…
    EXPECT_EQ(r->body, body) << path;                   // …to the same bytes
  }
  for (const auto& e : std::filesystem::recursive_directory_iterator(data.path())) {
    EXPECT_FALSE(e.path().filename().string().ends_with(".tmp")) << e.path();
  }
}

TEST_F(Server, SigtermExitsZero) {
  // Right after the listening line: the signal may come before the accept loop has begun.
  EXPECT_EQ(server->stop(SIGTERM), 0) << server->output();
  EXPECT_NE(server->output().find("received SIGTERM, draining in-flight requests"),
            std::string::npos);
}

}  // namespace
}  // namespace blendtile

namespace blendtile {
namespace {

TEST(ServerOverload, AFullQueueAnswers503WithRetryAfter) {
  test::TempDir data;
  test::ServerProcess server(
      {"--data-dir", data.path(), "--generation-workers", "1", "--generation-queue", "0"});
  std::vector<int> statuses(8);
  std::vector<std::string> retry_after(8);
  std::vector<std::thread> clients;
  for (int i = 0; i < 8; ++i) {
    clients.emplace_back([&, i] {
      httplib::Client c = server.client();
      // Large new tiles, so that they overlap on the one worker.
      auto r = c.Post(
          "/v1/tiles",
          R"({"source":"perlin","width":2048,"height":2048,"seed":)" + std::to_string(i) + "}",
          "application/json");
      statuses[i] = r ? r->status : -1;
      if (r) retry_after[i] = r->get_header_value("Retry-After");
    });
  }
  for (auto& t : clients) t.join();
  int created = 0, refused = 0;
  for (int i = 0; i < 8; ++i) {
    if (statuses[i] == 201) ++created;
    if (statuses[i] == 503) {
      ++refused;
      EXPECT_EQ(retry_after[i], "1");
    }
  }
  EXPECT_EQ(created + refused, 8) << "only 201 and 503 are expected";
  EXPECT_GE(created, 1);
  EXPECT_GE(refused, 1);
  httplib::Client c = server.client();
  EXPECT_EQ(c.Get("/healthz")->status, 200);
  EXPECT_NE(c.Get("/metrics")
                ->body.find("blendtile_generations_rejected_total " + std::to_string(refused)),
            std::string::npos);
}

TEST(ServerLogs, JsonLinesCarryTheRequest) {
  test::TempDir data;
  test::ServerProcess server({"--data-dir", data.path(), "--log-format", "json"});
  httplib::Client c = server.client();
  auto missing = c.Get("/v1/tiles/" + std::string(32, 'a'));
  ASSERT_EQ(missing->status, 404);
  std::string out;
  for (int i = 0; i < 200 && out.find("\"status\":404") == std::string::npos; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    out = server.output();
  }
  EXPECT_EQ(out.rfind("listening on http://127.0.0.1:", 0), 0u);
  const std::string line = out.substr(out.find("\n{") + 1);
  const json access = json::parse(line.substr(0, line.find('\n')), nullptr, false);
  ASSERT_TRUE(access.is_object()) << out;
  EXPECT_EQ(access["method"], "GET");
  EXPECT_EQ(access["status"], 404);
  EXPECT_EQ(access["cache"], "-");
  EXPECT_TRUE(access.contains("ms"));
  EXPECT_TRUE(access.contains("ts"));
  EXPECT_EQ(access["request_id"], missing->get_header_value("X-Request-Id"));
}

}  // namespace
}  // namespace blendtile
