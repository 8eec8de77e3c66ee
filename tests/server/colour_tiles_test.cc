// Colour tiles through the server and the CLI: the same bytes from both for tile images, sources
// and maps of either arrangement, in every format; images of 3 or 4 channels; colour refused
// where there is none, naming the field.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "blendtile/codec.h"
#include "blendtile/metrics.h"
#include "server_process.h"
#include "test_util.h"

namespace blendtile {
namespace {

using nlohmann::json;

// astronaut.png with an alpha channel of its own (a ramp with some of the green in it), as PNG.
std::string write_rgba_astronaut(const test::TempDir& dir) {
  const Image rgb = test::load_test_image("astronaut.png");
  Image rgba(rgb.width(), rgb.height(), 4);
  for (int y = 0; y < rgb.height(); ++y) {
    for (int x = 0; x < rgb.width(); ++x) {
      std::copy_n(rgb.pixel(x, y), 3, rgba.pixel(x, y));
      rgba.pixel(x, y)[3] = 0.6f * rgb.pixel(x, y)[1] + 0.4f * x / rgb.width();
    }
  }
  const std::string path = dir.file("astronaut-rgba.png");
  EXPECT_TRUE(write_file(path, *encode_image(rgba, EncodeOptions{})).ok());
  return path;
}

int run_cli(const std::vector<std::string>& args) {
  std::string cmd = BLENDTILE_CLI_PATH;
  for (const auto& a : args) cmd += " '" + a + "'";
  return std::system((cmd + " >/dev/null").c_str());
}

TEST(ColourTiles, ServerBytesAreCliBytes) {
  test::TempDir data, out;
  test::ServerProcess server({"--data-dir", data.path()});
  httplib::Client c = server.client();
  const std::string rgb_file = test::testdata_dir() + "/chelsea.png";
  const std::string rgba_file = write_rgba_astronaut(out);
  struct Layer {
    std::string file, channel, id;
  };
  std::vector<Layer> layers = {{rgb_file, "rgb", ""}, {rgba_file, "rgba", ""}};
  for (Layer& l : layers) {
    auto r = c.Post("/v1/textures", test::file_text(l.file), "image/png");
    ASSERT_TRUE(r && (r->status == 201 || r->status == 200));
    l.id = json::parse(r->body)["id"];
  }
  struct Output {
    std::string ext, query;
    std::vector<std::string> flags;
  };
  const std::vector<Output> outputs = {
      {"png", "format=png&bits=8", {}},
      {"png", "format=png&bits=16&compression=9", {"--bits", "16", "--compression", "9"}},
      {"tif", "format=tiff&bits=16", {"--bits", "16"}},
      {"tif", "format=tiff&bits=32", {"--bits", "32"}},
      {"exr", "format=exr&bits=16", {}},
      {"exr", "format=exr&bits=32", {"--bits", "32"}},
      {"jpg", "format=jpeg", {}},
      {"f32", "format=raw", {}},
  };
  int compared = 0;
  for (const Layer& l : layers) {
    const std::string recipe = R"({"source":"texture","texture":")" + l.id +
                               R"(","width":128,"height":96,"variants":3,"border":12,"channel":")" +
                               l.channel + "\"}";
    const std::string tile = test::post_tile(c, recipe);
    ASSERT_FALSE(tile.empty());
    const std::vector<std::string> base = {"--texture",  l.file,   "--size",   "128x96",
                                           "--variants", "3",      "--border", "12",
                                           "--channel",  l.channel};
    struct Route {
      std::string command, path;
      std::vector<std::string> flags;
    };
    const std::vector<Route> routes = {
        {"tile", "/image?variant=2&", {"--variant", "2"}},
        {"tile", "/source?", {}},
        {"map",
         "/map?width=300&height=200&x=-41&y=7&seed=3&",
         {"--width", "300", "--height", "200", "--x", "-41", "--y", "7", "--arrangement-seed",
          "3"}},
        {"map",
         "/map?width=300&height=200&x=-41&seed=3&arrangement=stochastic&patch=40&",
         {"--width", "300", "--height", "200", "--x", "-41", "--arrangement-seed", "3",
          "--arrangement", "stochastic", "--patch", "40"}},
    };
    for (const Route& route : routes) {
      for (const Output& o : outputs) {
        const std::string file = out.file("o" + std::to_string(compared++) + "." + o.ext);
        std::vector<std::string> args = {route.command};
        args.insert(args.end(), base.begin(), base.end());
        args.insert(args.end(), route.flags.begin(), route.flags.end());
        args.insert(args.end(), o.flags.begin(), o.flags.end());
        if (route.path == "/source?") args.insert(args.end(), {"--source-out", file});
        args.insert(args.end(),
                    {"-o", route.path == "/source?" ? out.file("ignored." + o.ext) : file});
        ASSERT_EQ(run_cli(args), 0) << route.path << o.query;
        auto r = c.Get(tile + route.path + o.query);
        ASSERT_TRUE(r && r->status == 200) << route.path << o.query << ": " << (r ? r->body : "");
        EXPECT_EQ(r->body, test::file_text(file)) << l.channel << " " << route.path << o.query;
        if (o.ext == "png") {
          const Image img = test::decode_body(r->body);
          EXPECT_EQ(img.channels(), l.channel == "rgb" ? 3 : 4) << route.path;
        }
      }
    }
  }
  EXPECT_EQ(compared, 64);
}

TEST(ColourTiles, TileIsSeamlessOnEveryChannelAndRefusesColourWhereThereIsNone) {
  test::TempDir data;
  test::ServerProcess server({"--data-dir", data.path()});
  httplib::Client c = server.client();
  auto r =
      c.Post("/v1/textures", test::file_text(test::testdata_dir() + "/coffee.png"), "image/png");
  ASSERT_TRUE(r && (r->status == 201 || r->status == 200));
  const std::string id = json::parse(r->body)["id"];
  const std::string tile = test::post_tile(c, R"({"source":"texture","texture":")" + id +
                                                  R"(","width":256,"height":256,"channel":"rgb"})");
  ASSERT_FALSE(tile.empty());
  auto info = c.Get(tile);
  const json metrics = json::parse(info->body)["metrics"];
  auto raw = c.Get(tile + "/image?format=raw");
  ASSERT_EQ(raw->status, 200);
  Result<Image> img = decode_raw(
      std::span(reinterpret_cast<const unsigned char*>(raw->body.data()), raw->body.size()), 256,
      256, 3);
  ASSERT_TRUE(img.ok());
  double worst = 0;
  for (int ch = 0; ch < 3; ++ch) {
    Plane p(256, 256);
    for (int y = 0; y < 256; ++y) {
      for (int x = 0; x < 256; ++x) p.at(x, y) = img->pixel(x, y)[ch];
    }
    EXPECT_LE(seam_score(p), 1.3) << "channel " << ch;
    worst = std::max(worst, seam_score(p));
  }
  EXPECT_NEAR(metrics["seam_score"].get<double>(), worst, 1e-9);

  // A blend goes by the luma of the colour tile's map: out = A (1 − w) + B w, w the smoothstep of
  // the map's Rec. 709 luma, checked on a cells map (where the luma map is the colour map's luma).
  auto b_up =
      c.Post("/v1/textures", test::file_text(test::testdata_dir() + "/chelsea.png"), "image/png");
  ASSERT_TRUE(b_up && (b_up->status == 201 || b_up->status == 200));
  const std::string b_id = json::parse(b_up->body)["id"];
  const std::string area = "width=300&height=200&x=-20&y=5&seed=4&format=raw";
  auto map = c.Get(tile + "/map?" + area);
  auto blend =
      c.Get(tile + "/blend?a=" + id + "&b=" + b_id + "&threshold=0.4&softness=0.5&" + area);
  ASSERT_TRUE(map && blend);
  ASSERT_EQ(blend->status, 200) << blend->body;
  ASSERT_EQ(map->body.size(), blend->body.size());
  const Image a_img = test::load_test_image("coffee.png"),
              b_img = test::load_test_image("chelsea.png");
  const auto* m = reinterpret_cast<const float*>(map->body.data());
  const auto* out = reinterpret_cast<const float*>(blend->body.data());
  double worst_blend = 0;
  for (int y = 0; y < 200; ++y) {
    for (int x = 0; x < 300; ++x) {
      const float* px = m + (static_cast<size_t>(y) * 300 + x) * 3;
      const double luma = 0.2126 * px[0] + 0.7152 * px[1] + 0.0722 * px[2];
      const double t = std::clamp((luma - (0.4 - 0.25)) / 0.5, 0.0, 1.0);
      const double w = t * t * (3 - 2 * t);
      const int64_t X = x - 20, Y = y + 5;
      const float* pa = a_img.pixel(periodic_index(X, 600), periodic_index(Y, 400));
      const float* pb = b_img.pixel(periodic_index(X, 451), periodic_index(Y, 300));
      for (int ch = 0; ch < 3; ++ch) {
        const double want = pa[ch] * (1 - w) + pb[ch] * w;
        worst_blend = std::max(worst_blend,
                               std::abs(out[(static_cast<size_t>(y) * 300 + x) * 3 + ch] - want));
      }
    }
  }
  EXPECT_LE(worst_blend, 1e-4);

  for (const auto& [recipe, field] : std::vector<std::pair<std::string, std::string>>{
           {R"({"source":"perlin","channel":"rgb"})", "channel"},
           {R"({"source":"texture","texture":")" + id + R"(","channel":"rgba"})", "channel"},
           {R"({"source":"texture","texture":")" + id + R"(","channel":"hsv"})", "channel"}}) {
    auto bad = c.Post("/v1/tiles", recipe, "application/json");
    ASSERT_TRUE(bad);
    EXPECT_EQ(bad->status, 422) << recipe << ": " << bad->body;
    EXPECT_NE(bad->body.find("\"" + field + "\""), std::string::npos) << bad->body;
  }
}

}  // namespace
}  // namespace blendtile
