// Splat maps and N-layer blends end to end: exact sums over whole maps, the blend as the splat's
// weights times its layers (plain per-pixel compositions written here), the CLI's bytes, caching,
// single flight, pieces that join, and bad parameters named.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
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

class Splat : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    data_ = new test::TempDir;
    server_ = new ServerProcess({"--data-dir", data_->path()});
  }
  static void TearDownTestSuite() {
    delete server_;
    delete data_;
  }
  static test::TempDir* data_;
  static ServerProcess* server_;

  httplib::Client client() { return server_->client(); }
  std::string upload(const std::string& name) {
    httplib::Result r =
        client().Post("/v1/textures", file_text(test::testdata_dir() + "/" + name), "image/png");
    EXPECT_TRUE(r && (r->status == 201 || r->status == 200)) << (r ? r->body : "no response");
    return json::parse(r->body)["id"];
  }
  std::string make_tile(const std::string& recipe) {
    httplib::Result r = client().Post("/v1/tiles", recipe, "application/json");
    EXPECT_TRUE(r && (r->status == 201 || r->status == 200)) << (r ? r->body : "no response");
    return json::parse(r->body)["id"];
  }
  // GET that must answer 200; the decoded image.
  Image get_image(const std::string& target, std::string* body = nullptr) {
    httplib::Result r = client().Get(target);
    EXPECT_TRUE(r && r->status == 200) << target << ": " << (r ? r->body : "no response");
    if (!r || r->status != 200) return Image();
    if (body) *body = r->body;
    return decode_body(r->body);
  }
};

test::TempDir* Splat::data_ = nullptr;
ServerProcess* Splat::server_ = nullptr;

constexpr char kPerlin[] = R"({"source":"perlin","seed":3,"width":64,"height":64,"variants":2})";

// Integer channel values of a decoded 8- or 16-bit image.
long level(float v, long scale) { return std::lround(v * scale); }

// Every pixel's channels over parts (or raw float weights) sum to scale exactly.
void expect_exact_sums(const std::vector<Image>& parts, long scale) {
  ASSERT_FALSE(parts.empty());
  const Image& first = parts[0];
  for (int y = 0; y < first.height(); ++y) {
    for (int x = 0; x < first.width(); ++x) {
      long sum = 0;
      for (const Image& p : parts) {
        for (int c = 0; c < p.channels(); ++c) sum += level(p.pixel(x, y)[c], scale);
      }
      ASSERT_EQ(sum, scale) << x << "," << y;
    }
  }
}

TEST_F(Splat, SumsAreExactOverWholeMapsInEveryPart) {
  const std::string tile = "/v1/tiles/" + make_tile(kPerlin);
  const std::string q = "width=300&height=170&x=-17&y=9&seed=5&softness=0.3";
  for (const char* layers : {"3", "6", "8"}) {
    for (auto [format, scale] : {std::pair{"format=png&bits=8", 255L},
                                 {"format=png&bits=16", 65535L},
                                 {"format=tiff&bits=16", 65535L}}) {
      const std::string base = tile + "/splat?" + q + "&layers=" + layers + "&" + format;
      std::vector<Image> parts = {get_image(base + "&part=1")};
      if (std::string(layers) != "3") parts.push_back(get_image(base + "&part=2"));
      ASSERT_EQ(parts[0].channels(), 4);
      expect_exact_sums(parts, scale);
      // layer=i is channel i of its part.
      const int n = std::stoi(layers);
      for (int i = 1; i <= n; ++i) {
        const Image one = get_image(base + "&layer=" + std::to_string(i));
        ASSERT_EQ(one.channels(), 1);
        const Image& part = parts[(i - 1) / 4];
        for (int y = 0; y < one.height(); y += 7)
          for (int x = 0; x < one.width(); ++x)
            ASSERT_EQ(one.pixel(x, y)[0], part.pixel(x, y)[(i - 1) % 4]) << i;
      }
      if (n < 8) {  // unused channels are 0
        const Image& last = parts.back();
        for (int y = 0; y < last.height(); ++y)
          for (int x = 0; x < last.width(); ++x)
            for (int c = (n - 1) % 4 + 1; c < 4; ++c) ASSERT_EQ(last.pixel(x, y)[c], 0.0f);
      }
    }
    for (const char* format :
         {"format=raw", "format=exr", "format=exr&bits=32", "format=tiff&bits=32"}) {
      const std::string base = tile + "/splat?" + q + "&layers=" + layers + "&" + format;
      std::vector<Image> parts;
      for (const char* part : {"1", "2"}) {
        if (std::string(part) == "2" && std::string(layers) == "3") continue;
        const std::string target = base + "&part=" + part;
        Image img;
        if (std::string(format) == "format=raw") {
          httplib::Result r = client().Get(target);
          ASSERT_TRUE(r && r->status == 200) << target;
          img = *decode_raw(
              std::span(reinterpret_cast<const unsigned char*>(r->body.data()), r->body.size()),
              300, 170, 4);
        } else {
          img = get_image(target);
        }
        parts.push_back(img);
      }
      for (int y = 0; y < 170; ++y) {
        for (int x = 0; x < 300; ++x) {
          double sum = 0;
          for (const Image& p : parts)
            for (int c = 0; c < 4; ++c) sum += p.pixel(x, y)[c];
          ASSERT_NEAR(sum, 1.0, 1e-6) << format << " " << x << "," << y;
        }
      }
    }
  }
}

TEST_F(Splat, HeightSplatSumsAreExactAndFollowTheHeights) {
  const std::vector<std::string> ids = {
      make_tile(R"({"source":"perlin","seed":1,"width":64,"height":64})"),
      make_tile(R"({"source":"perlin","seed":2,"width":32,"height":32,"variants":3,"border":4})"),
      make_tile(R"({"source":"perlin","seed":3,"width":64,"height":32})"),
      make_tile(R"({"source":"perlin","seed":4,"width":64,"height":64})"),
      make_tile(R"({"source":"perlin","seed":5,"width":64,"height":64})")};
  std::string list;
  for (const auto& id : ids) list += (list.empty() ? "" : ",") + id;
  const std::string q =
      "/v1/splat?tiles=" + list + "&width=200&height=120&x=5&y=-40&seed=2&depth=0.3";
  const Image p1 = get_image(q + "&bits=16"), p2 = get_image(q + "&bits=16&part=2");
  expect_exact_sums({p1, p2}, 65535);
  expect_exact_sums({get_image(q), get_image(q + "&part=2")}, 255);
  // The weights of the plain height blend of each tile's own map, within the rounding.
  std::vector<Image> maps;
  for (const auto& id : ids) {
    maps.push_back(get_image("/v1/tiles/" + id +
                             "/map?width=200&height=120&x=5&y=-40&seed=2&format=tiff&bits=32"));
  }
  for (int y = 0; y < 120; ++y) {
    for (int x = 0; x < 200; ++x) {
      double top = 0, b[5], sum = 0;
      for (int i = 0; i < 5; ++i) top = std::max(top, double(maps[i].pixel(x, y)[0]));
      for (int i = 0; i < 5; ++i) sum += b[i] = std::max(maps[i].pixel(x, y)[0] - top + 0.3, 0.0);
      for (int i = 0; i < 5; ++i) {
        const float got = i < 4 ? p1.pixel(x, y)[i] : p2.pixel(x, y)[i - 4];
        ASSERT_NEAR(got, b[i] / sum, 1.01 / 65535) << x << "," << y << " layer " << i;
      }
    }
  }
}

// A layer's pixel as the blend sees it: a texture sampled periodically, gray spread to RGB.
float texel(const Image& t, int64_t x, int64_t y, int c) {
  auto wrap = [](int64_t i, int n) { return static_cast<int>(((i % n) + n) % n); };
  const float* p = t.pixel(wrap(x, t.width()), wrap(y, t.height()));
  return t.channels() < 3 ? p[0] : p[c];
}

TEST_F(Splat, TheBlendIsTheSplatsWeightsTimesItsLayers) {
  const std::string tile_id = make_tile(kPerlin);
  const std::string layer_tile =
      make_tile(R"({"source":"perlin","seed":9,"width":32,"height":32})");
  const std::vector<std::string> files = {"brick.png", "coffee.png", "", "chelsea.png"};
  std::vector<std::string> ids;
  std::vector<Image> textures;
  for (const auto& f : files) {
    ids.push_back(f.empty() ? layer_tile : upload(f));
    textures.push_back(f.empty() ? Image() : test::load_test_image(f));
  }
  const std::string map = "width=257&height=190&x=-31&y=77&seed=4";
  const Image tile_layer =
      get_image("/v1/tiles/" + layer_tile + "/map?" + map + "&format=tiff&bits=32");
  const std::string layers = ids[0] + "," + ids[1] + "," + ids[2] + "," + ids[3];
  const std::string tile = "/v1/tiles/" + tile_id;
  const std::string weights = "&thresholds=0.3,0.45,0.7&softness=0.15";
  struct Form {
    std::string splat, blend;
    long scale;
  };
  for (const Form& form :
       std::vector<Form>{{tile + "/splat?" + map + "&layers=4" + weights + "&bits=8",
                          tile + "/blend?" + map + "&layers=" + layers + weights, 255},
                         {tile + "/splat?" + map + "&layers=4" + weights + "&bits=16",
                          tile + "/blend?" + map + "&layers=" + layers + weights, 65535},
                         {"/v1/splat?tiles=" + tile_id + "," + layer_tile + "," + tile_id + "," +
                              layer_tile + "&" + map + "&depth=0.25&bits=16",
                          "/v1/blend?tiles=" + tile_id + "," + layer_tile + "," + tile_id + "," +
                              layer_tile + "&" + map + "&depth=0.25&layers=" + layers,
                          65535}}) {
    const Image splat = get_image(form.splat), blend = get_image(form.blend);
    ASSERT_EQ(blend.channels(), 3);
    double worst = 0;
    for (int y = 0; y < blend.height(); ++y) {
      for (int x = 0; x < blend.width(); ++x) {
        for (int c = 0; c < 3; ++c) {
          double expect = 0;
          for (int i = 0; i < 4; ++i) {
            const double w = level(splat.pixel(x, y)[i], form.scale) / double(form.scale);
            const double v =
                i == 2 ? tile_layer.pixel(x, y)[0] : texel(textures[i], -31 + x, 77 + y, c);
            expect += w * v;
          }
          worst = std::max(worst, std::abs(blend.pixel(x, y)[c] - expect));
        }
      }
    }
    EXPECT_LE(worst, 2.5 / 255) << form.blend;
  }
}

// A colour tile's layer is its colour map, arranged like the request's map: each form of blend
// with one is the plain composition of the splat's weights with that map and the textures.
TEST_F(Splat, ColourTileLayersAreTheirColourMaps) {
  const std::string tile_id = make_tile(kPerlin);
  const std::string coffee = upload("coffee.png"), brick = upload("brick.png");
  const std::string colour = make_tile(R"({"source":"texture","texture":")" + coffee +
                                       R"(","width":64,"height":48,"variants":2,"channel":"rgb"})");
  const Image brick_image = test::load_test_image("brick.png");
  const std::string tile = "/v1/tiles/" + tile_id;
  const std::string weights = "&thresholds=0.45&softness=0.3";
  for (const std::string map : {"width=150&height=90&x=-7&y=40&seed=4",
                                "width=150&height=90&x=5&y=-3&seed=2&arrangement=stochastic"}) {
    const Image colour_map =
        get_image("/v1/tiles/" + colour + "/map?" + map + "&format=tiff&bits=32");
    ASSERT_EQ(colour_map.channels(), 3);
    struct Form {
      std::string splat, blend;
      bool colour_first;  // the colour tile is layer 1, else layer 2
    };
    for (const Form& form : std::vector<Form>{
             {tile + "/splat?" + map + "&layers=2" + weights + "&bits=16",
              tile + "/blend?" + map + "&layers=" + colour + "," + brick + weights, true},
             {tile + "/splat?" + map + "&layers=2" + weights + "&bits=16",
              tile + "/blend?" + map + "&a=" + brick + "&b=" + colour + "&threshold=0.45" +
                  "&softness=0.3",
              false},
             {"/v1/splat?tiles=" + tile_id + "," + colour + "&" + map + "&depth=0.3&bits=16",
              "/v1/blend?tiles=" + tile_id + "," + colour + "&" + map +
                  "&depth=0.3&layers=" + brick + "," + colour,
              false}}) {
      const Image splat = get_image(form.splat), blend = get_image(form.blend);
      ASSERT_EQ(blend.channels(), 3) << form.blend;
      const int64_t x0 = std::stoi(map.substr(map.find("x=") + 2));
      const int64_t y0 = std::stoi(map.substr(map.find("y=") + 2));
      double worst = 0;
      for (int y = 0; y < blend.height(); ++y) {
        for (int x = 0; x < blend.width(); ++x) {
          const double w1 = level(splat.pixel(x, y)[0], 65535) / 65535.0;
          const double w2 = level(splat.pixel(x, y)[1], 65535) / 65535.0;
          for (int c = 0; c < 3; ++c) {
            const double tex = texel(brick_image, x0 + x, y0 + y, c);
            const double col = colour_map.pixel(x, y)[c];
            const double expect = form.colour_first ? w1 * col + w2 * tex : w1 * tex + w2 * col;
            worst = std::max(worst, std::abs(blend.pixel(x, y)[c] - expect));
          }
        }
      }
      EXPECT_LE(worst, 2.5 / 255) << form.blend;
    }
  }
}

TEST_F(Splat, TwoLayersGiveTheTwoLayerBlendsBytes) {
  const std::string tile = "/v1/tiles/" + make_tile(kPerlin);
  const std::string a = upload("brick.png"), b = upload("coffee.png");
  std::string two, layered;
  get_image(
      tile + "/blend?width=200&height=100&x=3&a=" + a + "&b=" + b + "&threshold=0.4&softness=0.3",
      &two);
  get_image(tile + "/blend?width=200&height=100&x=3&layers=" + a + "," + b +
                "&thresholds=0.4&softness=0.3",
            &layered);
  EXPECT_TRUE(two == layered);
}

TEST_F(Splat, ServesTheCliBytes) {
  test::TempDir out;
  const std::string dir = out.path();
  const std::string r1 = dir + "/r1.json", r2 = dir + "/r2.json", r3 = dir + "/r3.json";
  const std::vector<std::pair<std::string, std::string>> recipes = {
      {r1, R"({"source":"perlin","seed":1,"width":64,"height":64,"variants":2})"},
      {r2, R"({"source":"perlin","seed":2,"width":32,"height":32})"},
      {r3, R"({"source":"perlin","seed":3,"width":64,"height":64})"}};
  std::vector<std::string> ids;
  for (const auto& [path, recipe] : recipes) {
    ASSERT_TRUE(
        write_file(path, {reinterpret_cast<const unsigned char*>(recipe.data()), recipe.size()})
            .ok());
    ids.push_back(make_tile(recipe));
  }
  const std::string brick = test::testdata_dir() + "/brick.png",
                    coffee = test::testdata_dir() + "/coffee.png",
                    grass = test::testdata_dir() + "/grass.png";
  const std::string t1 = upload("brick.png"), t2 = upload("coffee.png"), t3 = upload("grass.png");
  struct Case {
    std::string cli, target, file;
  };
  const std::string area = " --width 300 --height 140 --x -40 --y 11 --arrangement-seed 6";
  const std::string q = "width=300&height=140&x=-40&y=11&seed=6";
  const std::vector<Case> cases = {
      {"splat --recipe " + r1 + area +
           " --layers 6 --thresholds 0.2,0.3,0.5,0.6,0.8 --softness 0.1",
       "/v1/tiles/" + ids[0] + "/splat?" + q +
           "&layers=6&thresholds=0.2,0.3,0.5,0.6,0.8&softness=0.1",
       "a.png"},
      {"splat --recipe " + r1 + area + " --layers 6 --part 2 --bits 16",
       "/v1/tiles/" + ids[0] + "/splat?" + q + "&layers=6&part=2&bits=16", "b.png"},
      {"splat --recipe " + r1 + area + " --layers 3 --layer 2 --arrangement stochastic --patch 16",
       "/v1/tiles/" + ids[0] + "/splat?" + q + "&layers=3&layer=2&arrangement=stochastic&patch=16",
       "c.png"},
      {"splat --recipe " + r1 + area + " --layers 5 --bits 32",
       "/v1/tiles/" + ids[0] + "/splat?" + q + "&layers=5&format=tiff&bits=32", "d.tif"},
      {"blend --recipe " + r1 + area + " --layers " + brick + "," + coffee + "," + grass +
           " --thresholds 0.35,0.6 --softness 0.25",
       "/v1/tiles/" + ids[0] + "/blend?" + q + "&layers=" + t1 + "," + t2 + "," + t3 +
           "&thresholds=0.35,0.6&softness=0.25",
       "e.png"},
      {"splat --tiles " + r1 + "," + r2 + "," + r3 + area + " --depth 0.3",
       "/v1/splat?tiles=" + ids[0] + "," + ids[1] + "," + ids[2] + "&" + q + "&depth=0.3", "f.png"},
      {"splat --tiles " + r1 + "," + r2 + "," + r3 + area + " --arrangement stochastic --layer 3",
       "/v1/splat?tiles=" + ids[0] + "," + ids[1] + "," + ids[2] + "&" + q +
           "&arrangement=stochastic&layer=3",
       "g.png"},
      // The first tile's default patch given: the others (another size) take it too, so this is
      // another output than the one above, under another key.
      {"splat --tiles " + r1 + "," + r2 + "," + r3 + area +
           " --arrangement stochastic --patch 32 --layer 3",
       "/v1/splat?tiles=" + ids[0] + "," + ids[1] + "," + ids[2] + "&" + q +
           "&arrangement=stochastic&patch=32&layer=3",
       "h.png"},
      {"blend --recipe " + r1 + area + " --layers " + brick + "," + coffee +
           " --arrangement stochastic",
       "/v1/tiles/" + ids[0] + "/blend?" + q + "&layers=" + t1 + "," + t2 +
           "&arrangement=stochastic",
       "i.png"},
  };
  for (const Case& k : cases) {
    const std::string path = dir + "/" + k.file;
    const std::string cmd = std::string(BLENDTILE_CLI_PATH) + " " + k.cli + " -o " + path;
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    httplib::Result r = client().Get(k.target);
    ASSERT_TRUE(r && r->status == 200) << k.target << ": " << (r ? r->body : "");
    EXPECT_TRUE(r->body == file_text(path)) << k.cli << " vs " << k.target;
  }
}

TEST_F(Splat, CachedAndRenderedOnceHoweverManyAsk) {
  const std::string a = make_tile(kPerlin);
  const std::string b = make_tile(R"({"source":"perlin","seed":8,"width":64,"height":64})");
  const std::string tex = upload("brick.png");
  for (const std::string& target :
       {"/v1/tiles/" + a + "/splat?width=500&height=300&layers=5&part=2",
        "/v1/tiles/" + a + "/blend?width=500&height=300&layers=" + b + "," + tex + "," + a,
        "/v1/tiles/" + a + "/blend?width=500&height=300&a=" + b + "&b=" + tex,
        "/v1/splat?tiles=" + a + "," + b + "&width=500&height=300",
        "/v1/blend?tiles=" + a + "," + b + "&width=500&height=300&layers=" + tex + "," + b}) {
    std::vector<std::thread> threads;
    std::vector<std::string> cache(8), bodies(8);
    for (int i = 0; i < 8; ++i) {
      threads.emplace_back([&, i] {
        httplib::Result r = client().Get(target);
        ASSERT_TRUE(r && r->status == 200) << target << ": " << (r ? r->body : "");
        cache[i] = r->get_header_value("X-Cache");
        bodies[i] = r->body;
      });
    }
    for (auto& t : threads) t.join();
    EXPECT_EQ(std::count(cache.begin(), cache.end(), "miss"), 1) << target;
    for (const auto& body : bodies) EXPECT_TRUE(body == bodies[0]);
    httplib::Result again = client().Get(target);
    EXPECT_EQ(again->get_header_value("X-Cache"), "hit");
    EXPECT_EQ(client().Get(target, {{"If-None-Match", again->get_header_value("ETag")}})->status,
              304);
  }
}

TEST_F(Splat, PiecesAtOffsetsJoinExactly) {
  const std::string a = make_tile(kPerlin);
  const std::string b = make_tile(R"({"source":"perlin","seed":8,"width":32,"height":32})");
  const std::string tex = upload("coffee.png");
  for (const std::string& route :
       {"/v1/tiles/" + a + "/splat?layers=4&bits=16",
        "/v1/tiles/" + a + "/blend?layers=" + tex + "," + b + "," + tex,
        "/v1/splat?tiles=" + a + "," + b + "&arrangement=stochastic&patch=12",
        "/v1/blend?tiles=" + a + "," + b + "&layers=" + b + "," + tex}) {
    const Image whole = get_image(route + "&width=160&height=90&x=-50&y=-20");
    for (auto [dx, dy] : {std::pair{0, 0}, {33, 17}, {101, 60}}) {
      const Image piece = get_image(route + "&width=59&height=30&x=" + std::to_string(-50 + dx) +
                                    "&y=" + std::to_string(-20 + dy));
      ASSERT_EQ(piece.channels(), whole.channels());
      for (int y = 0; y < 30; ++y)
        for (int x = 0; x < 59; ++x)
          for (int c = 0; c < piece.channels(); ++c)
            ASSERT_EQ(piece.pixel(x, y)[c], whole.pixel(dx + x, dy + y)[c]) << route;
    }
  }
}

TEST_F(Splat, BadParametersAreNamed) {
  const std::string id = make_tile(kPerlin);
  const std::string tile = "/v1/tiles/" + id;
  const std::string tex = upload("brick.png");
  const std::string unknown_tile(32, 'a'), unknown_tex(64, 'b');
  std::string nine = tex;
  for (int i = 1; i < 9; ++i) nine += "," + tex;
  struct Bad {
    std::string target;
    int status;
    std::string field;  // empty: a 404, whose detail names the parameter
    std::string names;
  };
  const std::vector<Bad> cases = {
      {tile + "/splat?layers=9", 422, "layers", ""},
      {tile + "/splat?layers=1", 422, "layers", ""},
      {tile + "/splat?layers=3&thresholds=0.6,0.3", 422, "thresholds", ""},
      {tile + "/splat?layers=3&thresholds=0.3", 422, "thresholds", ""},
      {tile + "/splat?layers=3&thresholds=0.3,1", 422, "thresholds", ""},
      {tile + "/splat?layers=3&thresholds=0.3,x", 400, "thresholds", ""},
      {tile + "/splat?softness=2", 422, "softness", ""},
      {tile + "/splat?layers=4&part=2", 422, "part", ""},
      {tile + "/splat?layers=4&layer=5", 422, "layer", ""},
      {tile + "/splat?part=1&layer=1", 422, "layer", ""},
      {tile + "/splat?format=jpeg", 422, "format", ""},
      {tile + "/splat?format=exr&bits=16", 422, "bits", ""},
      {"/v1/splat?tiles=" + id + "," + id + "&format=exr&bits=16", 422, "bits", ""},
      {tile + "/blend?layers=" + tex, 422, "layers", ""},
      {tile + "/blend?layers=" + tex + ",x", 422, "layers", ""},
      {tile + "/blend?layers=" + tex + "," + unknown_tex, 404, "", "layers"},
      {tile + "/blend?layers=" + tex + "," + unknown_tile, 404, "", "layers"},
      {tile + "/blend?layers=" + nine, 422, "layers", ""},
      {tile + "/blend?layers=" + tex + "," + tex + "," + tex + "&thresholds=0.5", 422, "thresholds",
       ""},
      {tile + "/blend?layers=" + tex + "," + tex + "&a=" + tex, 422, "a", ""},
      {tile + "/blend?a=" + id + "&b=" + unknown_tile, 404, "", "b"},
      {tile + "/blend?a=" + id, 400, "b", ""},
      {"/v1/splat?tiles=" + id, 422, "tiles", ""},
      {"/v1/splat?width=8", 400, "tiles", ""},
      {"/v1/splat?tiles=" + id + "," + unknown_tile, 404, "", "tiles"},
      {"/v1/splat?tiles=" + id + "," + tex, 422, "tiles", ""},
      {"/v1/splat?tiles=" + id + "," + id + "&depth=0", 422, "depth", ""},
      {"/v1/splat?tiles=" + id + "," + id + "&depth=1.5", 422, "depth", ""},
      // Positive, but 0 or subnormal as the float the weights use.
      {"/v1/splat?tiles=" + id + "," + id + "&depth=1e-300", 422, "depth", ""},
      {"/v1/splat?tiles=" + id + "," + id + "&depth=1e-46", 422, "depth", ""},
      {"/v1/splat?tiles=" + id + "," + id + "&depth=1e-7", 422, "depth", ""},
      {"/v1/blend?tiles=" + id + "," + id + "&layers=" + tex + "," + tex + "&depth=1e-300", 422,
       "depth", ""},
      {"/v1/blend?tiles=" + id + "," + id + "&layers=" + tex, 422, "layers", ""},
      {"/v1/blend?tiles=" + id + "," + id + "&layers=" + tex + "," + tex + "," + tex, 422, "layers",
       ""},
      {"/v1/blend?tiles=" + id + "," + id, 400, "layers", ""},
  };
  for (const Bad& k : cases) {
    httplib::Result r = client().Get(k.target);
    ASSERT_TRUE(r) << k.target;
    EXPECT_EQ(r->status, k.status) << k.target << ": " << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json") << k.target;
    const json p = json::parse(r->body);
    if (!k.field.empty()) {
      EXPECT_EQ(p.value("field", ""), k.field) << k.target << ": " << r->body;
    }
    if (!k.names.empty()) {
      EXPECT_NE(p.value("detail", "").find("parameter " + k.names), std::string::npos) << r->body;
    }
  }
}

// A render keeps every tile set it names: several must fit in the processed cache together
// (15/32 of 1 MiB here), while one tile alone, or one tile named twice, always may.
TEST(SplatLimits, SeveralTilesMustFitThePlanesCacheTogether) {
  test::TempDir data;
  ServerProcess server({"--data-dir", data.path(), "--cache-mb", "1"});
  httplib::Client c = server.client();
  auto tile_of = [&](int seed, int side) {
    const std::string recipe = R"({"source":"perlin","seed":)" + std::to_string(seed) +
                               R"(,"width":)" + std::to_string(side) + R"(,"height":)" +
                               std::to_string(side) + "}";
    httplib::Result r = c.Post("/v1/tiles", recipe, "application/json");
    EXPECT_TRUE(r && (r->status == 201 || r->status == 200));
    return r ? json::parse(r->body).value("id", "") : "";
  };
  // 256² with its source: 2 planes of 256 KiB and the map samples, over 512 KiB together.
  const std::string big1 = tile_of(1, 256), big2 = tile_of(2, 256);
  const std::string small1 = tile_of(3, 64), small2 = tile_of(4, 64);
  const std::string q = "&width=32&height=32";
  for (auto [target, status] : std::vector<std::pair<std::string, int>>{
           {"/v1/tiles/" + big1 + "/splat?layers=3" + q, 200},
           {"/v1/splat?tiles=" + big1 + "," + big1 + q, 200},
           {"/v1/splat?tiles=" + small1 + "," + small2 + q, 200},
           {"/v1/splat?tiles=" + big1 + "," + big2 + q, 422},
           {"/v1/blend?tiles=" + small1 + "," + small2 + "&layers=" + small1 + "," + big2 + q, 422},
           {"/v1/tiles/" + big1 + "/blend?layers=" + small1 + "," + big2 + q, 422}}) {
    httplib::Result r = c.Get(target);
    ASSERT_TRUE(r) << target;
    EXPECT_EQ(r->status, status) << target << ": " << r->body;
    if (status == 422) {
      EXPECT_EQ(json::parse(r->body).value("field", ""), "tiles") << r->body;
    }
  }
}

}  // namespace
}  // namespace blendtile
