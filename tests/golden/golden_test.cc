// The output contract pinned: SHA-256 of the ids and bytes the server gives for a handful of
// tiles, maps and blends in every format, against tests/golden/hashes.txt. Any change of a byte
// fails here; if it is meant, bump kOutputContractVersion (api/output_contract.h) and rewrite the
// file with BLENDTILE_REGENERATE_GOLDEN=1 ctest -R Golden.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "blendtile/api/output_contract.h"
#include "blendtile/api/recipe_codec.h"
#include "server/server_process.h"
#include "test_util.h"

namespace blendtile {
namespace {

using nlohmann::json;

std::string file_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// "name sha256" lines; '#' starts a comment.
std::map<std::string, std::string> read_hashes(const std::string& path) {
  std::map<std::string, std::string> out;
  std::ifstream f(path);
  for (std::string line; std::getline(f, line);) {
    if (line.empty() || line[0] == '#') continue;
    const size_t space = line.rfind(' ');
    out[line.substr(0, space)] = line.substr(space + 1);
  }
  return out;
}

void write_hashes(const std::string& path, const std::map<std::string, std::string>& hashes) {
  std::ofstream f(path, std::ios::trunc);
  f << "# Output contract version " << api::kOutputContractVersion
    << ": SHA-256 of what the server answers (tile ids: of the id itself).\n"
    << "# Written by BLENDTILE_REGENERATE_GOLDEN=1 ctest -R Golden; see "
       "tests/golden/golden_test.cc.\n";
  for (const auto& [name, hash] : hashes) f << name << ' ' << hash << '\n';
}

// Every format and depth the routes take, PNG at three levels.
const std::vector<std::string> kEncodings = {
    "format=png&bits=8&compression=1",
    "format=png&bits=8&compression=6",
    "format=png&bits=8&compression=9",
    "format=png&bits=16&compression=1",
    "format=png&bits=16&compression=9",
    "format=tiff&bits=8",
    "format=tiff&bits=16",
    "format=tiff&bits=32",
    "format=exr&bits=16",
    "format=exr&bits=32",
    "format=jpeg",
    "format=raw&bits=32",
};

TEST(Golden, OutputsMatchTheirContractVersion) {
  test::TempDir data;
  test::ServerProcess server({"--data-dir", data.path()});
  httplib::Client c = server.client();
  auto get = [&](const std::string& path) {
    auto r = c.Get(path);
    EXPECT_TRUE(r && r->status == 200) << path << ": " << (r ? r->body : "no answer");
    return r && r->status == 200 ? r->body : std::string();
  };
  auto upload = [&](const std::string& name) -> std::string {
    auto r = c.Post("/v1/textures", file_bytes(test::testdata_dir() + "/" + name), "image/png");
    EXPECT_TRUE(r && (r->status == 201 || r->status == 200)) << name;
    return r ? json::parse(r->body).value("id", "") : "";
  };
  const std::string astronaut = upload("astronaut.png"), brick = upload("brick.png"),
                    gravel = upload("gravel.png");
  ASSERT_FALSE(astronaut.empty() || brick.empty() || gravel.empty());

  // "texture-resize": brick (512²) shrunk by the library's resampler.
  const std::map<std::string, std::string> recipes = {
      {"perlin", R"({"source":"perlin","seed":7,"width":128,"height":128,"variants":3})"},
      {"perlin-sinc",
       R"({"source":"perlin","seed":3,"width":96,"height":64,"basis":"sinc","mode":"bandpass",)"
       R"("normalize":"histogram","levels":2,"variants":2,"frequency":3,"octaves":3})"},
      {"texture", R"({"source":"texture","texture":")" + astronaut +
                      R"(","width":128,"height":96,"channel":"g","variants":2})"},
      {"texture-rgb", R"({"source":"texture","texture":")" + astronaut +
                          R"(","width":128,"height":96,"channel":"rgb","variants":2})"},
      {"texture-resize", R"({"source":"texture","texture":")" + brick +
                             R"(","width":96,"height":64,"fit":"resize","variants":2})"},
  };
  std::map<std::string, std::string> got;
  for (const auto& [name, recipe] : recipes) {
    auto made = c.Post("/v1/tiles", recipe, "application/json");
    ASSERT_TRUE(made && made->status == 201) << (made ? made->body : "no answer");
    const json tile = json::parse(made->body);
    EXPECT_EQ(tile["recipe"].value("version", 0), api::kOutputContractVersion);
    const std::string id = tile["id"];
    got[name + " id"] = api::sha256_hex(id);
    const std::string base = "/v1/tiles/" + id;
    const std::string map = "width=150&height=100&x=-37&y=11&seed=5";
    const std::string blend = "a=" + brick + "&b=" + gravel + "&width=120&height=90&x=5&seed=2";
    const std::string stochastic = "arrangement=stochastic&patch=37&sharpness=1.5&";
    for (const std::string& e : kEncodings) {
      got[name + " image?variant=1&" + e] = api::sha256_hex(get(base + "/image?variant=1&" + e));
      got[name + " map?" + e] = api::sha256_hex(get(base + "/map?" + map + "&" + e));
      got[name + " map?" + stochastic + e] =
          api::sha256_hex(get(base + "/map?" + map + "&" + stochastic + e));
      if (e.find("bits=32") == std::string::npos || e.find("tiff") != std::string::npos) {
        got[name + " blend?" + e] = api::sha256_hex(get(base + "/blend?" + blend + "&" + e));
      }
    }
    got[name + " blend?" + stochastic] =
        api::sha256_hex(get(base + "/blend?" + blend + "&" + stochastic + "format=png"));
    got[name + " map?arrangement=stochastic"] =
        api::sha256_hex(get(base + "/map?" + map + "&arrangement=stochastic"));
    // Wider than two tiles: the maps' and shades' PNG fast path (cells_png.h) gives these bytes.
    const std::string wide = "width=400&height=130&x=-37&y=11&seed=5";
    got[name + " map?wide"] = api::sha256_hex(get(base + "/map?" + wide));
    got[name + " map?wide&bits=16"] = api::sha256_hex(get(base + "/map?" + wide + "&bits=16"));
    for (const char* fn : {"ramp", "marble", "wood", "clouds", "normal"}) {
      got[name + " shade?fn=" + fn + "&wide"] =
          api::sha256_hex(get(base + "/shade?fn=" + fn + "&" + wide));
      // The band writer, indexed or RGB, its chunks probed (level 6) or all searched (9).
      for (const char* level : {"6", "9"}) {
        const std::string query =
            std::string("fn=") + fn + "&" + stochastic + "compression=" + level + "&" + wide;
        got[name + " shade?" + query] = api::sha256_hex(get(base + "/shade?" + query));
      }
    }
    // A window at the plane's top: its group is probed in its middle chunk, not in its first
    // lines (the first filtered with no row above), whose probe would pass.
    got[name + " shade?fn=wood&" + stochastic + "top"] = api::sha256_hex(
        get(base + "/shade?fn=wood&" + stochastic + "width=2048&height=600&x=0&y=0&seed=5"));
    // RGB where an indexed PNG could be: 16 bits, and a ramp of more colours than a palette holds.
    got[name + " shade?fn=marble&bits=16&wide"] =
        api::sha256_hex(get(base + "/shade?fn=marble&bits=16&" + wide));
    const std::string many = "fn=ramp&stops=0:ff0000,0.33:00ff00,0.66:0000ff,1:ff0000&";
    got[name + " shade?fn=ramp&stops=many&wide"] =
        api::sha256_hex(get(base + "/shade?" + many + wide));
    // RGB through the band writer, its chunks probed and searched at level 6.
    got[name + " shade?fn=ramp&stops=many&" + stochastic + "wide"] =
        api::sha256_hex(get(base + "/shade?" + many + stochastic + wide));
    got[name + " image"] = api::sha256_hex(get(base + "/image"));
    got[name + " source?format=png&bits=16"] =
        api::sha256_hex(get(base + "/source?format=png&bits=16"));
  }

  if (std::getenv("BLENDTILE_REGENERATE_GOLDEN")) {
    write_hashes(BLENDTILE_GOLDEN_FILE, got);
    GTEST_SKIP() << "rewrote " << BLENDTILE_GOLDEN_FILE;
  }
  const std::map<std::string, std::string> want = read_hashes(BLENDTILE_GOLDEN_FILE);
  int changed = 0;
  for (const auto& [name, hash] : got) {
    auto it = want.find(name);
    if (it == want.end() || it->second != hash) {
      ++changed;
      ADD_FAILURE() << name << ": " << (it == want.end() ? "not in the golden file" : "changed");
    }
  }
  for (const auto& [name, hash] : want) {
    if (!got.count(name)) ADD_FAILURE() << name << ": no longer made";
  }
  EXPECT_EQ(changed, 0)
      << "Bytes that output contract version " << api::kOutputContractVersion
      << " promises have changed. If that is meant (a new algorithm, encoder setting or library),"
         " bump kOutputContractVersion in api/include/blendtile/api/output_contract.h and rewrite "
      << BLENDTILE_GOLDEN_FILE << " with BLENDTILE_REGENERATE_GOLDEN=1 ctest -R Golden.";
}

}  // namespace
}  // namespace blendtile
