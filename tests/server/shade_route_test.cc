// The shade route end to end: the CLI's bytes for every function and arrangement, one rendering
// for many requests (cached and single-flight), defaults and their explicit values sharing a key,
// pieces that join, and a problem naming each bad parameter.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "blendtile/codec.h"
#include "server_process.h"
#include "test_util.h"

namespace blendtile {
namespace {

using nlohmann::json;
using test::decode_body;
using test::file_text;
using test::ServerProcess;

class ShadeRoute : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    data = new test::TempDir;
    server = new ServerProcess({"--data-dir", data->path()});
    httplib::Client c = server->client();
    tile =
        test::post_tile(c, R"({"source":"perlin","seed":5,"width":96,"height":64,"variants":2})");
  }
  static void TearDownTestSuite() {
    delete server;
    delete data;
  }
  static httplib::Response get(const std::string& target) {
    httplib::Result r = server->client().Get(target);
    EXPECT_TRUE(r) << target;
    if (!r) return {};
    EXPECT_EQ(r->status, 200) << target << ": " << r->body;
    return r.value();
  }
  static std::string shade(const std::string& query) { return tile + "/shade?" + query; }

  static test::TempDir* data;
  static ServerProcess* server;
  static std::string tile;
};
test::TempDir* ShadeRoute::data = nullptr;
ServerProcess* ShadeRoute::server = nullptr;
std::string ShadeRoute::tile;

TEST_F(ShadeRoute, ServesTheCliOutputByteForByte) {
  test::TempDir out;
  struct Case {
    std::string cli;  // after the tile's flags
    std::string query;
    std::string ext = ".png";
  };
  const std::vector<Case> cases = {
      {"--fn ramp --width 200 --height 90 --x -77 --y 5", "fn=ramp&width=200&height=90&x=-77&y=5"},
      {"--fn ramp --stops 0:102030,0.3:ff8800,1:ffffff --width 50 --height 40 --bits 16",
       "fn=ramp&stops=0:102030,0.3:ff8800,1:ffffff&width=50&height=40&bits=16"},
      {"--fn marble --fn-frequency 3 --strength 2.5 --width 130 --height 70 --arrangement-seed 4",
       "fn=marble&frequency=3&strength=2.5&width=130&height=70&seed=4"},
      {"--fn wood --width 100 --height 100 --x 1000 --arrangement stochastic --patch 20",
       "fn=wood&width=100&height=100&x=1000&arrangement=stochastic&patch=20"},
      {"--fn clouds --cover 0.3 --softness 0.1 --width 64 --height 64 --compression 1",
       "fn=clouds&cover=0.3&softness=0.1&width=64&height=64&compression=1"},
      {"--fn normal --strength 20 --convention directx --width 97 --height 33 --x -1 --y -1",
       "fn=normal&strength=20&convention=directx&width=97&height=33&x=-1&y=-1"},
      {"--fn normal --width 40 --height 30", "fn=normal&width=40&height=30&format=raw", ".f32"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::string path = out.file("cli" + std::to_string(i) + cases[i].ext);
    const std::string cmd = std::string(BLENDTILE_CLI_PATH) +
                            " shade --perlin --seed 5 --size 96x64 --variants 2 " + cases[i].cli +
                            " -o '" + path + "'";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const httplib::Response r = get(shade(cases[i].query));
    EXPECT_EQ(r.body, file_text(path)) << cases[i].query;
    if (cases[i].ext == ".png") {
      const Image image = decode_body(r.body);
      EXPECT_EQ(image.channels(), 3) << cases[i].query;
    }
  }
}

TEST_F(ShadeRoute, CachedAndSingleFlight) {
  const std::string target = shade("fn=marble&width=700&height=500&seed=77");
  std::vector<std::string> caches(6), bodies(6);
  std::vector<std::thread> threads;
  for (int i = 0; i < 6; ++i) {
    threads.emplace_back([&, i] {
      httplib::Client c = server->client();
      httplib::Result r = c.Get(target);
      if (!r || r->status != 200) return;
      caches[i] = r->get_header_value("X-Cache");
      bodies[i] = r->body;
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(std::count(caches.begin(), caches.end(), "miss"), 1);  // one rendering for all
  EXPECT_EQ(std::count(caches.begin(), caches.end(), "hit"), 5);
  for (const auto& b : bodies) EXPECT_EQ(b, bodies[0]);
  EXPECT_EQ(get(target).get_header_value("X-Cache"), "hit");
}

TEST_F(ShadeRoute, DefaultsShareTheKeyAndOtherValuesDoNot) {
  auto etag = [](const httplib::Response& r) { return r.get_header_value("ETag"); };
  const std::string size = "&width=40&height=30";
  const std::pair<const char*, const char*> same[] = {
      {"fn=ramp", "fn=ramp&stops=0:000000,1:FFFFFF"},
      {"fn=marble",
       "fn=marble&frequency=4&strength=1&stops=0:2a2a33,0.15:7a7680,0.4:dcd8d0,1:f7f5f0"},
      {"fn=wood", "fn=wood&frequency=8&strength=0.5"},
      {"fn=clouds", "fn=clouds&cover=0.5&softness=0.5&stops=0:3d78d8,1:ffffff"},
      {"fn=normal", "fn=normal&strength=4&convention=opengl"},
  };
  std::set<std::string> etags;
  for (auto [left_out, given] : same) {
    const httplib::Response a = get(shade(left_out + size)), b = get(shade(given + size));
    EXPECT_EQ(etag(a), etag(b)) << given;
    EXPECT_EQ(a.body, b.body) << given;
    EXPECT_EQ(b.get_header_value("X-Cache"), "hit") << given;
    EXPECT_TRUE(etags.insert(etag(a)).second) << left_out;
  }
  for (const char* other :
       {"fn=marble&frequency=5", "fn=marble&strength=3", "fn=wood&frequency=7",
        "fn=clouds&cover=0.4", "fn=clouds&softness=0.2", "fn=normal&convention=directx",
        "fn=normal&strength=9", "fn=ramp&stops=0:000000,1:fffffe"}) {
    const httplib::Response r = get(shade(other + size));
    EXPECT_TRUE(etags.insert(etag(r)).second) << other << " shares an ETag";
  }
  // The map's own parameters are in the key too.
  EXPECT_TRUE(etags.insert(etag(get(shade("fn=ramp&width=40&height=30&seed=1")))).second);
  EXPECT_TRUE(etags.insert(etag(get(shade("fn=ramp&width=40&height=30&x=1")))).second);
}

// Pieces fetched at offsets are the whole's pixels, for a normal map (its edges read the plane)
// of a stochastic map.
TEST_F(ShadeRoute, PiecesJoinIntoTheWhole) {
  const std::string common = "fn=normal&arrangement=stochastic&format=raw";
  const int64_t x0 = -50, y0 = 20;
  const int w = 120, h = 60;
  const httplib::Response whole = get(shade(common + "&x=-50&y=20&width=120&height=60"));
  ASSERT_EQ(whole.body.size(), size_t(w) * h * 3 * 4);
  const float* all = reinterpret_cast<const float*>(whole.body.data());
  for (auto [px, py, pw, ph] :
       {std::array<int, 4>{0, 0, 60, 30}, {60, 30, 60, 30}, {59, 0, 1, 60}}) {
    const httplib::Response part =
        get(shade(common + "&x=" + std::to_string(x0 + px) + "&y=" + std::to_string(y0 + py) +
                  "&width=" + std::to_string(pw) + "&height=" + std::to_string(ph)));
    ASSERT_EQ(part.body.size(), size_t(pw) * ph * 3 * 4);
    const float* p = reinterpret_cast<const float*>(part.body.data());
    for (int y = 0; y < ph; ++y) {
      for (int x = 0; x < pw * 3; ++x) {
        ASSERT_EQ(p[y * pw * 3 + x], all[(py + y) * w * 3 + px * 3 + x]) << px << "," << py;
      }
    }
  }
}

TEST_F(ShadeRoute, BadParametersAreProblemsNamingThem) {
  struct Bad {
    std::string query;
    int status;
    std::string field;
  };
  const std::vector<Bad> cases = {
      {"seed=0", 400, "fn"},
      {"fn=granite", 422, "fn"},
      {"fn=", 422, "fn"},
      {"fn=ramp&stops=", 422, "stops"},
      {"fn=ramp&stops=0:00000g", 422, "stops"},
      {"fn=ramp&stops=0.5:000000,0.4:ffffff", 422, "stops"},
      {"fn=ramp&stops=2:000000", 422, "stops"},
      {"fn=normal&stops=0:000000", 422, "stops"},
      {"fn=marble&frequency=0", 422, "frequency"},
      {"fn=marble&frequency=257", 422, "frequency"},
      {"fn=marble&frequency=2.5", 400, "frequency"},
      {"fn=ramp&frequency=2", 422, "frequency"},
      {"fn=wood&strength=-1", 422, "strength"},
      {"fn=wood&strength=abc", 400, "strength"},
      {"fn=clouds&strength=1", 422, "strength"},
      {"fn=clouds&cover=1.5", 422, "cover"},
      {"fn=marble&cover=0.5", 422, "cover"},
      {"fn=clouds&softness=-0.5", 422, "softness"},
      {"fn=normal&convention=metal", 422, "convention"},
      {"fn=clouds&convention=opengl", 422, "convention"},
      {"fn=ramp&format=jpeg&bits=16", 422, "bits"},
      {"fn=ramp&arrangement=cells&patch=8", 422, "patch"},
      {"fn=ramp&turbulence=1", 400, "turbulence"},
      {"fn=ramp&fn=wood", 400, "fn"},
  };
  for (const Bad& c : cases) {
    httplib::Result r = server->client().Get(shade(c.query + "&width=8&height=8"));
    ASSERT_TRUE(r) << c.query;
    EXPECT_EQ(r->status, c.status) << c.query << ": " << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json") << c.query;
    const json body = json::parse(r->body, nullptr, false);
    EXPECT_EQ(body.value("field", ""), c.field) << c.query << ": " << r->body;
  }
}

}  // namespace
}  // namespace blendtile
