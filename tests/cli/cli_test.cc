// End-to-end tests of the built `blendtile` binary.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "blendtile/api/output_contract.h"
#include "blendtile/api/recipe_codec.h"
#include "blendtile/codec.h"
#include "blendtile/metrics.h"
#include "test_util.h"

namespace blendtile {
namespace {

struct CliRun {
  int status = -1;
  std::string out, err;
};

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Runs the CLI with `args`, no shell in between.
CliRun run_cli(const std::vector<std::string>& args) {
  static int counter = 0;
  test::TempDir dir;
  const std::string out = dir.file("out" + std::to_string(counter)),
                    err = dir.file("err" + std::to_string(counter++));
  const pid_t pid = fork();
  if (pid == 0) {
    const int o = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(o, 1);
    dup2(e, 2);
    std::vector<char*> argv{const_cast<char*>(BLENDTILE_CLI_PATH)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  int wstatus = 0;
  waitpid(pid, &wstatus, 0);
  CliRun r;
  r.status = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : 128 + WTERMSIG(wstatus);
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

std::string image(const std::string& name) { return test::testdata_dir() + "/" + name; }

Image decode(const std::string& path) {
  Result<Bytes> b = read_file(path);
  EXPECT_TRUE(b.ok()) << path;
  if (!b.ok()) return Image();
  Result<Image> img = decode_image(*b);
  EXPECT_TRUE(img.ok()) << img.status().ToString();
  return img.ok() ? *img : Image();
}

Plane luma_of(const std::string& path) { return *extract_channel(decode(path), Channel::kLuma); }

class Cli : public ::testing::Test {
 protected:
  test::TempDir dir;
  std::string out(const std::string& name) { return dir.file(name); }
};

TEST_F(Cli, PerlinTileWithJson) {
  const CliRun r = run_cli(
      {"tile", "--perlin", "--seed", "3", "--size", "128x64", "--json", "-o", out("p.png")});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["width"], 128);
  EXPECT_EQ(j["height"], 64);
  EXPECT_EQ(j["recipe"]["seed"], 3);
  EXPECT_EQ(j["recipe"]["version"], api::kOutputContractVersion);
  EXPECT_TRUE(api::is_hex_id(j["id"].get<std::string>(), 32));
  EXPECT_LE(j["metrics"]["seam_score"].get<double>(), 1.3);
  const Image img = decode(out("p.png"));
  EXPECT_EQ(img.width(), 128);
  EXPECT_EQ(img.height(), 64);
  // The id is the recipe codec's for the printed canonical recipe.
  api::Recipe back = *api::recipe_from_json(j["recipe"]);
  ASSERT_TRUE(api::resolve(back).ok());
  EXPECT_EQ(api::recipe_id(back), j["id"]);
}

TEST_F(Cli, TextureKeepsItsOwnSizeAndWritesTheSource) {
  const CliRun r = run_cli({"tile", "--texture", image("astronaut.png"), "--json", "-o",
                            out("t.png"), "--source-out", out("s.png")});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["width"], 512);
  EXPECT_EQ(j["recipe"]["texture"], api::sha256_hex(*read_file(image("astronaut.png"))));
  const Plane t = luma_of(out("t.png")), s = luma_of(out("s.png"));
  EXPECT_EQ(t.width(), 512);
  EXPECT_GT(seam_score(s), 5.0);
  EXPECT_LE(seam_score(t), 1.3);
}

TEST_F(Cli, EveryOutputFormat) {
  for (const char* ext : {"png", "tif", "tiff", "exr", "jpg"}) {
    const std::string path = out(std::string("t.") + ext);
    const CliRun r = run_cli({"tile", "--perlin", "--size", "64", "-o", path});
    ASSERT_EQ(r.status, 0) << ext << ": " << r.err;
    EXPECT_EQ(decode(path).width(), 64) << ext;
  }
  const CliRun r16 =
      run_cli({"tile", "--perlin", "--size", "64", "--bits", "16", "-o", out("16.png")});
  ASSERT_EQ(r16.status, 0) << r16.err;
  EXPECT_EQ(*read_header(*read_file(out("16.png"))), (ImageHeader{64, 64, 1, 16, "png"}));
  const CliRun raw = run_cli({"tile", "--perlin", "--size", "64", "-o", out("t.f32")});
  ASSERT_EQ(raw.status, 0) << raw.err;
  EXPECT_EQ(read_file(out("t.f32"))->size(), 64u * 64u * 4u);
}

TEST_F(Cli, PaperModeLevelsZeroIsTheCrop) {
  const CliRun r = run_cli({"tile", "--texture", image("camera.png"), "--size", "64", "--levels",
                            "0", "--no-periodize", "--normalize", "none", "-o", out("crop.f32"),
                            "--source-out", out("src.f32")});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(*read_file(out("crop.f32")), *read_file(out("src.f32")));
}

TEST_F(Cli, SameBytesForAnyThreadCount) {
  std::vector<Bytes> outputs;
  for (const char* threads : {"1", "2", "5"}) {
    const std::string path = out(std::string("m") + threads + ".png");
    const CliRun r = run_cli({"map", "--texture", image("gravel.png"), "--size", "256",
                              "--variants", "4", "--width", "700", "--height", "500", "--x", "-33",
                              "--threads", threads, "-o", path});
    ASSERT_EQ(r.status, 0) << r.err;
    outputs.push_back(*read_file(path));
  }
  EXPECT_EQ(outputs[0], outputs[1]);
  EXPECT_EQ(outputs[0], outputs[2]);
}

TEST_F(Cli, MapPiecesJoin) {
  const std::vector<std::string> tile = {"--perlin", "--variants", "3", "--arrangement-seed", "5"};
  auto map = [&](const std::string& name, const char* w, const char* h, const char* x,
                 const char* y) {
    std::vector<std::string> args = {"map"};
    args.insert(args.end(), tile.begin(), tile.end());
    for (const char* a : {"--width", w, "--height", h, "--x", x, "--y", y}) args.push_back(a);
    args.push_back("-o");
    args.push_back(out(name));
    const CliRun r = run_cli(args);
    EXPECT_EQ(r.status, 0) << r.err;
    return luma_of(out(name));
  };
  const Plane whole = map("whole.png", "600", "300", "-100", "40");
  const Plane right = map("right.png", "250", "300", "250", "40");
  for (int y = 0; y < 300; ++y) {
    for (int x = 0; x < 250; ++x) ASSERT_EQ(right.at(x, y), whole.at(350 + x, y));
  }
}

// With a hard edge (softness 0) every output pixel is a's or b's pixel at the same plane
// coordinates (sampled periodically, gray spread to RGB), and a Perlin map at threshold 0.5 picks
// each for a good share of the pixels: a blend that ignored either texture fails here.
// --patch takes 4–16384, as the server's patch does: 0 (MapOptions' "left out") is refused too,
// naming the flag; left out, the patch is the tile's default.
TEST_F(Cli, PatchOutOfItsRangeIsRefusedNamingIt) {
  for (const char* patch : {"0", "3", "16385", "-4"}) {
    const CliRun r = run_cli({"map", "--perlin", "--size", "32", "--width", "16", "--height", "16",
                              "--arrangement", "stochastic", "--patch", patch, "-o", out("p.png")});
    EXPECT_NE(r.status, 0) << patch;
    EXPECT_NE(r.err.find("patch: must be between 4 and 16384"), std::string::npos)
        << patch << ": " << r.err;
  }
  const CliRun given =
      run_cli({"map", "--perlin", "--size", "32", "--width", "16", "--height", "16",
               "--arrangement", "stochastic", "--patch", "16", "--json", "-o", out("given.png")});
  const CliRun left_out =
      run_cli({"map", "--perlin", "--size", "32", "--width", "16", "--height", "16",
               "--arrangement", "stochastic", "--json", "-o", out("left_out.png")});
  ASSERT_EQ(given.status, 0) << given.err;
  ASSERT_EQ(left_out.status, 0) << left_out.err;
  EXPECT_EQ(nlohmann::json::parse(left_out.out)["patch"], 16);  // half the 32-pixel tile
  EXPECT_EQ(slurp(out("given.png")), slurp(out("left_out.png")));
}

TEST_F(Cli, BlendUsesBothTextures) {
  const CliRun r =
      run_cli({"blend", "--perlin", "--a", image("brick.png"), "--b", image("coffee.png"),
               "--width", "300", "--height", "200", "--softness", "0", "-o", out("b.png")});
  ASSERT_EQ(r.status, 0) << r.err;
  const Image blend = decode(out("b.png"));
  ASSERT_EQ(blend.width(), 300);
  ASSERT_EQ(blend.height(), 200);
  ASSERT_EQ(blend.channels(), 3);
  const Image a = decode(image("brick.png")), b = decode(image("coffee.png"));
  auto channel = [](const Image& image, int x, int y, int k) {
    const float* p = image.pixel(x % image.width(), y % image.height());
    return image.channels() < 3 ? p[0] : p[k];
  };
  auto same = [&](const Image& source, int x, int y) {
    for (int k = 0; k < 3; ++k) {
      if (std::abs(blend.pixel(x, y)[k] - channel(source, x, y, k)) > 0.5f / 255) return false;
    }
    return true;
  };
  int from_a = 0, from_b = 0, neither = 0;
  for (int y = 0; y < 200; ++y) {
    for (int x = 0; x < 300; ++x) {
      const bool is_a = same(a, x, y), is_b = same(b, x, y);
      if (is_a && is_b) continue;  // the two textures agree here: no evidence either way
      from_a += is_a;
      from_b += is_b;
      neither += !is_a && !is_b;
    }
  }
  EXPECT_EQ(neither, 0) << "pixels that are neither a's nor b's";
  const int decided = from_a + from_b;
  ASSERT_GT(decided, 300 * 200 / 2);
  EXPECT_GT(from_a, decided / 5) << "a is hardly used";
  EXPECT_GT(from_b, decided / 5) << "b is hardly used";
}

TEST_F(Cli, RecipeFileGivesTheSameTileAsFlags) {
  {
    std::ofstream f(out("r.json"));
    f << R"({"source":"perlin","seed":9,"octaves":3,"width":96,"height":96})";
  }
  const CliRun a = run_cli({"tile", "--recipe", out("r.json"), "--json", "-o", out("a.png")});
  const CliRun b = run_cli({"tile", "--perlin", "--seed", "9", "--octaves", "3", "--size", "96",
                            "--json", "-o", out("b.png")});
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_EQ(nlohmann::json::parse(a.out)["id"], nlohmann::json::parse(b.out)["id"]);
  EXPECT_EQ(*read_file(out("a.png")), *read_file(out("b.png")));
  // Flags override the file.
  const CliRun c =
      run_cli({"tile", "--recipe", out("r.json"), "--seed", "10", "--json", "-o", out("c.png")});
  EXPECT_EQ(nlohmann::json::parse(c.out)["recipe"]["seed"], 10);
}

TEST_F(Cli, ScorePrintsTheSeamScore) {
  const CliRun r = run_cli({"score", image("coffee.png")});
  ASSERT_EQ(r.status, 0) << r.err;
  const double expected = seam_score(luma_of(image("coffee.png")));
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(r.out)["seam_score"].get<double>(), expected);
}

// Each bad input: exit status 1, one line on stderr naming the problem, no output file.
TEST_F(Cli, BadInputExitsOneWithOneLine) {
  {
    std::ofstream f(out("garbage.png"));
    f << "this is not an image";
  }
  {
    std::ofstream f(out("bad.json"));
    f << "{\"source\": \"perlin\", ";
  }
  {
    std::ofstream f(out("future.json"));
    f << "{\"source\": \"perlin\", \"version\": " << api::kOutputContractVersion + 1 << "}";
  }
  for (const char* name : {"r1.json", "r2.json"}) {
    std::ofstream f(out(name));
    f << R"({"source": "perlin", "width": 64, "height": 64})";
  }
  const std::string tiles = out("r1.json") + "," + out("r2.json");
  const std::string o = out("never.png");
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      // Positive, but 0 or subnormal as the float the weights use.
      {{"splat", "--tiles", tiles, "--width", "8", "--height", "8", "--depth", "1e-300", "-o", o},
       "depth"},
      {{"splat", "--tiles", tiles, "--width", "8", "--height", "8", "--depth", "1e-46", "-o", o},
       "depth"},
      // What the server refuses on the same forms.
      {{"splat", "--tiles", tiles, "--width", "8", "--height", "8", "--layers", "3", "-o", o},
       "layers"},
      {{"splat", "--tiles", tiles, "--width", "8", "--height", "8", "--thresholds", "0.5", "-o", o},
       "thresholds"},
      {{"splat", "--tiles", tiles, "--width", "8", "--height", "8", "--softness", "0.3", "-o", o},
       "softness"},
      {{"blend", "--perlin", "--layers", image("brick.png") + "," + image("coffee.png"),
        "--threshold", "0.9", "--width", "8", "--height", "8", "-o", o},
       "threshold:"},
      {{"blend", "--perlin", "--a", image("brick.png"), "--b", image("coffee.png"), "--thresholds",
        "0.5", "--width", "8", "--height", "8", "-o", o},
       "thresholds:"},
      {{"splat", "--perlin", "--depth", "0.3", "--width", "8", "--height", "8", "-o", o}, "depth:"},
      {{"splat", "--perlin", "--layers", "3", "--thresholds", "0.3,x", "--width", "8", "--height",
        "8", "-o", o},
       "comma-separated numbers"},
      {{"tile", "--texture", out("missing.png"), "-o", o}, "cannot open"},
      {{"tile", "--texture", out("garbage.png"), "-o", o}, "not an image"},
      {{"tile", "--texture", image("chelsea.png"), "-o", o}, "even"},  // 451x300
      {{"tile", "--perlin", "--size", "255", "-o", o}, "width"},
      {{"tile", "--perlin", "--size", "12x", "-o", o}, "size"},
      {{"tile", "--perlin", "--octaves", "99", "-o", o}, "octaves"},
      {{"tile", "--perlin", "--octaves", "many", "-o", o}, "octaves"},
      {{"tile", "--perlin", "--gain", "2", "-o", o}, "gain"},
      {{"tile", "--perlin", "--basis", "haar", "-o", o}, "basis"},
      {{"tile", "--perlin", "--levels", "3", "--size", "100", "-o", o}, "levels"},
      {{"tile", "--perlin", "--variants", "2", "--variant", "2", "-o", o}, "variant"},
      {{"tile", "--perlin", "--bits", "32", "-o", o}, "bits"},
      {{"tile", "--perlin", "--compression", "11", "-o", o}, "compression"},
      {{"tile", "--perlin", "-o", out("x.gif")}, "extension"},
      {{"tile", "--perlin", "-o", out("no/such/dir/x.png")}, "write"},
      {{"tile", "--perlin"}, "output"},
      {{"tile", "-o", o}, "perlin"},
      {{"tile", "--perlin", "--texture", image("brick.png"), "-o", o}, "excludes"},
      {{"tile", "--perlin", "--frobnicate", "-o", o}, "frobnicate"},
      {{"tile", "--recipe", out("bad.json"), "-o", o}, "recipe"},
      {{"tile", "--recipe", out("missing.json"), "-o", o}, "cannot open"},
      {{"tile", "--recipe", out("future.json"), "-o", o}, "version"},
      {{"map", "--perlin", "--width", "0", "--height", "10", "-o", o}, "width"},
      {{"map", "--perlin", "--height", "10", "-o", o}, "width"},
      {{"blend", "--perlin", "--a", out("missing.png"), "--b", image("brick.png"), "--width", "8",
        "--height", "8", "-o", o},
       "a:"},
      {{"blend", "--perlin", "--a", image("brick.png"), "--b", image("brick.png"), "--threshold",
        "3", "--width", "8", "--height", "8", "-o", o},
       "threshold"},
      {{"score", out("garbage.png")}, "not an image"},
      {{"frobnicate"}, "frobnicate"},
      {{}, "subcommand"},
  };
  for (const auto& [args, needle] : cases) {
    std::string joined;
    for (const auto& a : args) joined += a + " ";
    const CliRun r = run_cli(args);
    EXPECT_EQ(r.status, 1) << joined << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << joined << "\n" << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << joined << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("blendtile: ", 0), 0u) << r.err;
    EXPECT_FALSE(std::filesystem::exists(o)) << joined;
    std::filesystem::remove(o);
  }
}

TEST_F(Cli, TruncatedJpegIsRefused) {
  // A real damaged file from the same package as the test images.
  test::TempDir d;
  const std::string damaged = d.file("damaged.jpg");
  Bytes jpg = *read_file(image("rocket.jpg"));
  jpg.resize(jpg.size() / 3);
  ASSERT_TRUE(write_file(damaged, jpg).ok());
  const CliRun r = run_cli({"tile", "--texture", damaged, "--size", "64", "-o", out("x.png")});
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("damaged or truncated"), std::string::npos) << r.err;
}

TEST_F(Cli, HelpExitsZero) {
  const CliRun r = run_cli({"tile", "--help"});
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("--perlin"), std::string::npos);
}

}  // namespace
}  // namespace blendtile
