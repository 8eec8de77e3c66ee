// Stochastic maps and blends over HTTP, end to end: the CLI's bytes, ETags that tell the
// arrangements and their parameters apart while cells URLs keep theirs, a problem naming each bad
// parameter, and pieces at any offset (negative, far out) that join into the whole.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "blendtile/api/output_contract.h"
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

class StochasticMaps : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    data = new test::TempDir;
    server = new ServerProcess({"--data-dir", data->path()});
  }
  static void TearDownTestSuite() {
    delete server;
    delete data;
  }

  static std::string upload(const std::string& file) {
    httplib::Result r = server->client().Post("/v1/textures", file_text(file), "image/png");
    EXPECT_TRUE(r && (r->status == 201 || r->status == 200)) << (r ? r->body : "no response");
    return json::parse(r->body)["id"];
  }
  static std::string make_tile(const std::string& recipe) {
    httplib::Result r = server->client().Post("/v1/tiles", recipe, "application/json");
    EXPECT_TRUE(r && (r->status == 201 || r->status == 200)) << (r ? r->body : "no response");
    return json::parse(r->body)["id"];
  }
  // A 200 answer to `target`, or a failed test.
  static httplib::Response get(const std::string& target) {
    httplib::Result r = server->client().Get(target);
    EXPECT_TRUE(r) << target;
    if (!r) return {};
    EXPECT_EQ(r->status, 200) << target << ": " << r->body;
    return r.value();
  }

  static test::TempDir* data;
  static ServerProcess* server;
};
test::TempDir* StochasticMaps::data = nullptr;
ServerProcess* StochasticMaps::server = nullptr;

TEST_F(StochasticMaps, ServeTheCliOutputByteForByte) {
  test::TempDir out;
  const std::string gravel = test::testdata_dir() + "/gravel.png";
  const std::string a = test::testdata_dir() + "/brick.png";
  const std::string b = test::testdata_dir() + "/coffee.png";
  const std::string gravel_id = upload(gravel), a_id = upload(a), b_id = upload(b);
  const std::string texture_tile = make_tile(R"({"source":"texture","texture":")" + gravel_id +
                                             R"(","width":128,"height":128,"variants":2})");
  const std::string perlin_tile =
      make_tile(R"({"source":"perlin","seed":5,"width":96,"height":64})");
  struct Case {
    std::vector<std::string> cli;
    std::string target;
  };
  const std::vector<Case> cases = {
      {{"map", "--texture",     gravel, "--size",        "128",        "--variants",
        "2",   "--width",       "300",  "--height",      "200",        "--x",
        "-77", "--y",           "5",    "--arrangement", "stochastic", "--arrangement-seed",
        "3",   "--compression", "1"},
       "/v1/tiles/" + texture_tile +
           "/map?width=300&height=200&x=-77&y=5&arrangement=stochastic&seed=3&compression=1"},
      {{"map",   "--texture",   gravel, "--size",        "128",        "--variants",
        "2",     "--width",     "257",  "--height",      "90",         "--x",
        "-1000", "--y",         "-33",  "--arrangement", "stochastic", "--patch",
        "24",    "--sharpness", "2.5",  "--bits",        "16"},
       "/v1/tiles/" + texture_tile +
           "/map?width=257&height=90&x=-1000&y=-33&arrangement=stochastic&patch=24&sharpness=2.5"
           "&bits=16"},
      {{"blend", "--perlin", "--seed",        "5",          "--width", "200", "--height", "120",
        "--x",   "-9",       "--arrangement", "stochastic", "--patch", "30",  "--a",      a,
        "--b",   b,          "--softness",    "0.4"},
       "/v1/tiles/" + perlin_tile + "/blend?a=" + a_id + "&b=" + b_id +
           "&width=200&height=120&x=-9&arrangement=stochastic&patch=30&softness=0.4"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::string path = out.file("cli" + std::to_string(i) + ".png");
    std::string cmd = std::string(BLENDTILE_CLI_PATH);
    for (const auto& arg : cases[i].cli) cmd += " '" + arg + "'";
    if (cases[i].cli[0] == "blend") cmd += " --size 96x64";
    cmd += " -o '" + path + "'";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const httplib::Response r = get(cases[i].target);
    EXPECT_EQ(r.body, file_text(path)) << cases[i].target;
  }
}

// ETags are the keys' hashes: cells keys are what they were before stochastic maps existed, so
// every cells URL keeps its ETag; a stochastic key holds the arrangement and its parameters as
// rendered (a patch left out is the tile's default one).
TEST_F(StochasticMaps, EtagsCoverTheArrangementAndItsParameters) {
  const std::string id =
      make_tile(R"({"source":"perlin","seed":2,"width":64,"height":64,"variants":2})");
  const std::string map = "/v1/tiles/" + id + "/map?width=64&height=40&x=-5";
  auto etag = [](const httplib::Response& r) { return r.get_header_value("ETag"); };

  const httplib::Response cells = get(map);
  const std::string cells_key =
      "v" + std::to_string(api::kOutputContractVersion) + "/map/" + id +
      "?width=64&height=40&x=-5&y=0&seed=0&format=png&bits=8&compression=6";
  EXPECT_EQ(etag(cells), "\"" + api::sha256_hex(cells_key).substr(0, 32) + "\"");
  const httplib::Response explicit_cells = get(map + "&arrangement=cells");
  EXPECT_EQ(etag(explicit_cells), etag(cells));
  EXPECT_EQ(explicit_cells.body, cells.body);

  const httplib::Response stochastic = get(map + "&arrangement=stochastic");
  EXPECT_NE(etag(stochastic), etag(cells));
  EXPECT_NE(stochastic.body, cells.body);
  const httplib::Response default_patch = get(map + "&arrangement=stochastic&patch=32&sharpness=1");
  EXPECT_EQ(etag(default_patch), etag(stochastic));
  EXPECT_EQ(default_patch.body, stochastic.body);
  EXPECT_EQ(default_patch.get_header_value("X-Cache"), "hit");  // the same key: one rendering

  std::set<std::string> etags = {etag(cells), etag(stochastic)};
  for (const char* other : {"&patch=16", "&patch=17", "&sharpness=2", "&sharpness=2.5", "&seed=1",
                            "&patch=16&sharpness=2"}) {
    const httplib::Response r = get(map + "&arrangement=stochastic" + other);
    EXPECT_TRUE(etags.insert(etag(r)).second) << other << " shares an ETag";
    EXPECT_NE(r.body, stochastic.body) << other;
  }
  EXPECT_EQ(server->client()
                .Get(map + "&arrangement=stochastic", {{"If-None-Match", etag(stochastic)}})
                ->status,
            304);

  const std::string tex = upload(test::testdata_dir() + "/brick.png");
  const std::string blend =
      "/v1/tiles/" + id + "/blend?a=" + tex + "&b=" + tex + "&width=32&height=32";
  const httplib::Response cells_blend = get(blend),
                          explicit_cells_blend = get(blend + "&arrangement=cells");
  EXPECT_EQ(etag(explicit_cells_blend), etag(cells_blend));
  const std::string stochastic_blend = etag(get(blend + "&arrangement=stochastic"));
  EXPECT_NE(stochastic_blend, etag(cells_blend));
  EXPECT_NE(etag(get(blend + "&arrangement=stochastic&patch=8")), stochastic_blend);
}

TEST_F(StochasticMaps, EachBadParameterIsAProblemNamingIt) {
  const std::string tile =
      "/v1/tiles/" + make_tile(R"({"source":"perlin","width":64,"height":64})");
  const std::string tex = upload(test::testdata_dir() + "/brick.png");
  struct Bad {
    std::string query;
    std::string field;
    int status;
  };
  // Out of range or refused beside the others: 422. Not a number at all: 400, as for every
  // parameter.
  const std::vector<Bad> bad = {
      {"arrangement=hex", "arrangement", 422},
      {"arrangement=", "arrangement", 422},
      {"arrangement=Stochastic", "arrangement", 422},
      {"patch=16", "patch", 422},
      {"arrangement=cells&patch=16", "patch", 422},
      {"sharpness=1", "sharpness", 422},
      {"arrangement=stochastic&patch=3", "patch", 422},
      {"arrangement=stochastic&patch=16385", "patch", 422},
      {"arrangement=stochastic&patch=-8", "patch", 422},
      {"arrangement=stochastic&patch=99999999999999999999", "patch", 422},
      {"arrangement=stochastic&patch=abc", "patch", 400},
      {"arrangement=stochastic&patch=8.5", "patch", 400},
      {"arrangement=stochastic&sharpness=0.25", "sharpness", 422},
      {"arrangement=stochastic&sharpness=16.5", "sharpness", 422},
      {"arrangement=stochastic&sharpness=nan", "sharpness", 422},
      {"arrangement=stochastic&sharpness=soft", "sharpness", 400},
      {"arrangement=stochastic&arrangement=cells", "arrangement", 400},
  };
  for (const std::string& route :
       std::vector<std::string>{"/map?", "/blend?a=" + tex + "&b=" + tex + "&"}) {
    for (const Bad& b : bad) {
      const std::string target = tile + route + "width=16&height=16&" + b.query;
      httplib::Result r = server->client().Get(target);
      ASSERT_TRUE(r) << target;
      EXPECT_EQ(r->status, b.status) << target << ": " << r->body;
      EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json") << target;
      const json problem = json::parse(r->body, nullptr, false);
      EXPECT_EQ(problem.value("field", ""), b.field) << target << ": " << r->body;
      EXPECT_TRUE(r->get_header_value("ETag").empty()) << target;
    }
  }
  EXPECT_EQ(server->client().Get("/healthz")->status, 200);
}

// A stochastic map cut into pieces at offsets, fetched as 16-bit and as 8-bit PNGs: each piece is
// the whole's pixels at its place, exactly, also around x = −2^31 and far past it.
TEST_F(StochasticMaps, PiecesAtAnyOffsetJoinIntoTheWhole) {
  const std::string tile =
      "/v1/tiles/" +
      make_tile(R"({"source":"perlin","seed":9,"width":96,"height":64,"variants":3})");
  struct Window {
    int64_t x, y;
    int width, height;
  };
  auto fetch = [&](const Window& w, const std::string& params) {
    return decode_body(get(tile + "/map?width=" + std::to_string(w.width) +
                           "&height=" + std::to_string(w.height) + "&x=" + std::to_string(w.x) +
                           "&y=" + std::to_string(w.y) + params)
                           .body);
  };
  for (const int64_t x0 : {int64_t{-150}, -(int64_t{1} << 31) - 40, (int64_t{1} << 40) - 170}) {
    for (const char* params : {"&arrangement=stochastic&patch=20&sharpness=1.5&seed=7&bits=16",
                               "&arrangement=stochastic&seed=1"}) {
      const Window whole{x0, -90, 170, 110};
      const Image all = fetch(whole, params);
      ASSERT_EQ(all.width(), whole.width);
      ASSERT_EQ(all.height(), whole.height);
      const int cut_x = 73, cut_y = 41;
      int covered = 0;
      for (const Window& piece :
           {Window{x0, -90, cut_x, cut_y}, Window{x0 + cut_x, -90, whole.width - cut_x, cut_y},
            Window{x0, -90 + cut_y, cut_x, whole.height - cut_y},
            Window{x0 + cut_x, -90 + cut_y, whole.width - cut_x, whole.height - cut_y}}) {
        const Image part = fetch(piece, params);
        ASSERT_EQ(part.width(), piece.width);
        ASSERT_EQ(part.height(), piece.height);
        int mismatches = 0;
        for (int y = 0; y < piece.height; ++y) {
          for (int x = 0; x < piece.width; ++x) {
            const int wx = static_cast<int>(piece.x - whole.x) + x;
            const int wy = static_cast<int>(piece.y - whole.y) + y;
            mismatches += *part.pixel(x, y) != *all.pixel(wx, wy);
          }
        }
        EXPECT_EQ(mismatches, 0) << "x0 " << x0 << params << " piece at " << piece.x << ","
                                 << piece.y;
        covered += piece.width * piece.height;
      }
      EXPECT_EQ(covered, whole.width * whole.height);
    }
  }
}

}  // namespace
}  // namespace blendtile
