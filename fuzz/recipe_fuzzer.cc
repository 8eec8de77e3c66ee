// libFuzzer target: the recipe codec, as POST /v1/tiles meets a JSON body. Beyond "no crash, no
// sanitizer report" it checks the codec's promise: a recipe that parses and resolves has a
// canonical form that parses again to the same canonical form and id.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "blendtile/api/recipe_codec.h"

namespace {

void require(bool condition, const char* what, const std::string& detail) {
  if (condition) return;
  std::fprintf(stderr, "recipe_fuzzer: %s: %s\n", what, detail.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace blendtile::api;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  blendtile::Result<Recipe> recipe = parse_recipe(text);
  if (!recipe.ok()) return 0;
  // A texture recipe takes its default size from the texture: any even size will do here.
  if (!resolve(*recipe, 96, 64).ok()) return 0;
  const std::string canonical = canonical_json(*recipe);
  const std::string id = recipe_id(*recipe);
  require(is_hex_id(id, 32), "id is not 32 hex digits", id);

  blendtile::Result<Recipe> again = parse_recipe(canonical);
  require(again.ok(), "canonical form does not parse", canonical);
  require(resolve(*again, 96, 64).ok(), "canonical form does not resolve", canonical);
  require(canonical_json(*again) == canonical, "canonical form is not stable", canonical);
  require(recipe_id(*again) == id, "id changed on a round trip", canonical);
  return 0;
}
