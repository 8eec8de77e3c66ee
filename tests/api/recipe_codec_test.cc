#include "blendtile/api/recipe_codec.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "blendtile/api/output_contract.h"

namespace blendtile::api {
namespace {

Recipe resolved(std::string_view text, int tw = 0, int th = 0) {
  Result<Recipe> r = parse_recipe(text);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  if (!r.ok()) return Recipe();
  Status s = resolve(*r, tw, th);
  EXPECT_TRUE(s.ok()) << s.ToString();
  return *r;
}

// The field a bad recipe is rejected for ("" when it is accepted).
std::string rejected_field(std::string_view text, int tw = 0, int th = 0) {
  Result<Recipe> r = parse_recipe(text);
  if (!r.ok()) return r.status().field();
  return resolve(*r, tw, th).field();
}

const std::string kTexture(64, 'a');

TEST(RecipeCodec, FillsEveryDefaultInCanonicalForm) {
  EXPECT_EQ(canonical_json(resolved(R"({"source":"perlin"})")),
            R"({"basis":"bspline2","border":32,"frequency":4,"gain":0.5,"height":256,)"
            R"("lacunarity":2,"levels":1,"mode":"lowpass","normalize":"range","octaves":5,)"
            R"("periodize":true,"seed":0,"source":"perlin","variants":1,"version":5,"width":256})");
  EXPECT_EQ(
      canonical_json(resolved(R"({"source":"texture","texture":")" + kTexture + R"("})", 640, 480)),
      R"({"basis":"bspline2","border":60,"channel":"luma","fit":"crop","height":480,)"
      R"("levels":1,"mode":"lowpass","normalize":"range","periodize":true,"seed":0,)"
      R"("source":"texture","texture":")" +
          kTexture + R"(","variants":1,"version":5,"width":640})");
}

TEST(RecipeCodec, TheOutputContractVersionIsPartOfTheIdAndOnlyTheCurrentOneIsTaken) {
  const std::string current = std::to_string(kOutputContractVersion);
  const Recipe omitted = resolved(R"({"source":"perlin"})");
  EXPECT_EQ(to_json(omitted).at("version"), kOutputContractVersion);
  EXPECT_EQ(recipe_id(resolved(R"({"source":"perlin","version":)" + current + "}")),
            recipe_id(omitted));
  // The id covers the version: the same canonical form under another version hashes apart.
  nlohmann::json other = to_json(omitted);
  other["version"] = kOutputContractVersion + 1;
  EXPECT_NE(sha256_hex(other.dump()).substr(0, 32), recipe_id(omitted));
  for (const std::string& v :
       {std::to_string(kOutputContractVersion + 1), std::string("0"), std::string("-1"),
        std::string("\"1\""), std::string("1.5"), std::string("null")}) {
    EXPECT_EQ(rejected_field(R"({"source":"perlin","version":)" + v + "}"), "version") << v;
  }
}

TEST(RecipeCodec, SameTileSameIdWhateverTheSpelling) {
  const std::string id = recipe_id(resolved(R"({"source":"perlin"})"));
  EXPECT_EQ(id.size(), 32u);
  EXPECT_TRUE(is_hex_id(id, 32));
  EXPECT_EQ(recipe_id(resolved(R"({ "octaves": 5.0, "source": "perlin", "gain": 0.50 })")), id);
  EXPECT_EQ(recipe_id(resolved(R"({"width":256,"height":256,"border":32,"source":"perlin"})")), id);
  EXPECT_NE(recipe_id(resolved(R"({"source":"perlin","seed":1})")), id);
  EXPECT_NE(recipe_id(resolved(R"({"source":"perlin","gain":0.55})")), id);
  // The id is SHA-256 of the canonical form, which carries the texture's own hash.
  const Recipe t = resolved(R"({"source":"texture","texture":")" + kTexture + R"("})", 64, 64);
  EXPECT_EQ(recipe_id(t), sha256_hex(canonical_json(t)).substr(0, 32));
  const Recipe u =
      resolved(R"({"source":"texture","texture":")" + std::string(64, 'b') + R"("})", 64, 64);
  EXPECT_NE(recipe_id(t), recipe_id(u));
}

TEST(RecipeCodec, CanonicalFormRoundTrips) {
  const Recipe r = resolved(
      R"({"source":"perlin","seed":18446744073709551615,"gain":0.3,"frequency":7,"width":64,)"
      R"("height":32,"basis":"sinc","levels":2,"mode":"bandpass","normalize":"histogram",)"
      R"("variants":4,"border":5,"periodize":false})");
  const Recipe again = resolved(canonical_json(r));
  EXPECT_EQ(canonical_json(again), canonical_json(r));
  EXPECT_EQ(again.tile.seed, 18446744073709551615ull);
  EXPECT_EQ(again.tile.basis, Basis::kSinc);
  EXPECT_EQ(again.tile.mode, Mode::kBandpass);
  EXPECT_EQ(again.tile.normalize, Normalize::kHistogram);
  EXPECT_FALSE(again.tile.periodize);
  EXPECT_EQ(again.tile.perlin.gain, 0.3);
  EXPECT_NE(canonical_json(r).find("\"gain\":0.3,"), std::string::npos);  // shortest round trip
}

TEST(RecipeCodec, TextureSizeIsTheDefault) {
  const Recipe r = resolved(R"({"source":"texture","texture":")" + kTexture + R"("})", 512, 384);
  EXPECT_EQ(r.tile.width, 512);
  EXPECT_EQ(r.tile.height, 384);
  EXPECT_EQ(r.tile.border, 48);
  EXPECT_EQ(r.texture, kTexture);
}

TEST(RecipeCodec, RejectsBadRecipesNamingTheField) {
  const std::string tex = R"("source":"texture","texture":")" + kTexture + R"(")";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "recipe"},
      {"[1,2]", "recipe"},
      {"{\"source\":", "recipe"},
      {"{}", "source"},
      {R"({"source":"voronoi"})", "source"},
      {R"({"source":3})", "source"},
      {R"({"source":"perlin","colour":"red"})", "colour"},
      {R"({"source":"perlin","channel":"r"})", "channel"},
      {"{" + tex + R"(,"octaves":3})", "octaves"},
      {R"({"source":"perlin","octaves":"5"})", "octaves"},
      {R"({"source":"perlin","octaves":4.5})", "octaves"},
      {R"({"source":"perlin","octaves":0})", "octaves"},
      {R"({"source":"perlin","octaves":17})", "octaves"},
      {R"({"source":"perlin","frequency":-1})", "frequency"},
      {R"({"source":"perlin","lacunarity":1})", "lacunarity"},
      {R"({"source":"perlin","gain":0})", "gain"},
      {R"({"source":"perlin","gain":1.5})", "gain"},
      {R"({"source":"perlin","gain":null})", "gain"},
      {R"({"source":"perlin","seed":-1})", "seed"},
      {R"({"source":"perlin","seed":1.5})", "seed"},
      {R"({"source":"perlin","width":255})", "width"},
      {R"({"source":"perlin","width":1e9})", "width"},
      {R"({"source":"perlin","height":0})", "height"},
      {R"({"source":"perlin","periodize":"yes"})", "periodize"},
      {R"({"source":"perlin","basis":"haar"})", "basis"},
      {R"({"source":"perlin","levels":13})", "levels"},
      {R"({"source":"perlin","levels":3,"width":100})", "levels"},
      {R"({"source":"perlin","mode":"highpass"})", "mode"},
      {R"({"source":"perlin","normalize":"clip"})", "normalize"},
      {R"({"source":"perlin","variants":0})", "variants"},
      {R"({"source":"perlin","variants":65})", "variants"},
      {R"({"source":"perlin","variants":2,"border":100})", "border"},
      {R"({"source":"perlin","border":0})", "border"},
      {R"({"source":"texture"})", "texture"},
      {R"({"source":"texture","texture":"../../etc/passwd"})", "texture"},
      {R"({"source":"texture","texture":")" + std::string(64, 'A') + R"("})", "texture"},
      {"{" + tex + R"(,"channel":"y"})", "channel"},
      {"{" + tex + R"(,"fit":"stretch"})", "fit"},
  };
  for (const auto& [text, field] : cases) {
    EXPECT_EQ(rejected_field(text, 64, 64), field) << text;
  }
}

TEST(RecipeCodec, OddTextureNeedsAnExplicitSize) {
  const std::string text = R"({"source":"texture","texture":")" + kTexture + R"("})";
  EXPECT_EQ(rejected_field(text, 451, 300), "width");
  EXPECT_EQ(rejected_field(
                R"({"source":"texture","width":200,"height":200,"texture":")" + kTexture + R"("})",
                451, 300),
            "");
}

TEST(RecipeCodec, RefusesDeepNestingAndHugeRecipes) {
  std::string deep =
      R"({"source":"perlin","x":)" + std::string(100, '[') + std::string(100, ']') + "}";
  Result<Recipe> r = parse_recipe(deep);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("nested"), std::string::npos);
  std::string huge = R"({"source":"perlin","pad":")" + std::string(70000, ' ') + "\"}";
  EXPECT_EQ(parse_recipe(huge).status().code(), StatusCode::kTooLarge);
}

TEST(RecipeCodec, Sha256) {
  EXPECT_EQ(sha256_hex(std::string_view("abc")),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_FALSE(is_hex_id("abc", 4));
  EXPECT_FALSE(is_hex_id("abcg", 4));
  EXPECT_TRUE(is_hex_id("0a9f", 4));
}

// The one JSON form of a tile's metrics, written by the API, the CLI and the store: each field
// under its name, and read back; what is missing or not a number reads as 0.
TEST(RecipeCodec, MetricsJsonRoundTrips) {
  const TileMetrics m{12.5, 0.75, -0.25};
  const nlohmann::json j = metrics_json(m);
  EXPECT_EQ(j,
            nlohmann::json::parse(
                R"({"seam_score_source": 12.5, "seam_score": 0.75, "source_correlation": -0.25})"));
  const TileMetrics back = metrics_from_json(j);
  EXPECT_EQ(back.seam_score_source, m.seam_score_source);
  EXPECT_EQ(back.seam_score, m.seam_score);
  EXPECT_EQ(back.source_correlation, m.source_correlation);
  const TileMetrics partial = metrics_from_json(nlohmann::json::parse(R"({"seam_score": "x"})"));
  EXPECT_EQ(partial.seam_score, 0.0);
  EXPECT_EQ(metrics_from_json(nlohmann::json::array()).seam_score_source, 0.0);
}

}  // namespace
}  // namespace blendtile::api
