// The recipe codec: recipe JSON ⇄ core TileRecipe, with every default filled in, unknown fields
// and out-of-range values rejected with the field named, and the canonical form and id of
// docs/design.md §3. Shared by the CLI and the HTTP API; knows nothing of HTTP. Never throws.
// Thread-safe: pure functions.
//
// A recipe is a flat JSON object:
//   {"version": 5, "source": "perlin", "frequency": 4, "octaves": 5, "lacunarity": 2, "gain": 0.5,
//   "seed": 0,
//    "width": 256, "height": 256, "periodize": true, "basis": "bspline2", "levels": 1,
//    "mode": "lowpass", "normalize": "range", "variants": 1, "border": 32}
// or, for a texture, "source": "texture", "texture": "<SHA-256 hex of the image bytes>",
// "channel": "luma" (or r, g, b, a; rgb and rgba for colour tiles), "fit": "crop" in place of the
// Perlin fields (width and height then default to the texture's own size). Every field but
// "source" (and "texture") is optional; "version" is the output contract (output_contract.h): only
// the current one is accepted, and none means it.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <span>
#include <string>
#include <string_view>

#include "blendtile/status.h"
#include "blendtile/tile.h"

namespace blendtile::api {

struct Recipe {
  TileRecipe tile;
  std::string texture;  // SHA-256 hex of the source texture's bytes; empty for Perlin
  // Filled by resolve(): until then width, height and border may still be 0 ("take the default").
  bool resolved = false;
};

// Parses JSON text that must be an object, at most 64 KiB and nested at most 16 deep (kMalformed,
// kTooLarge otherwise).
Result<nlohmann::json> parse_json_object(std::string_view json_text);

// Parses recipe JSON text (at most 64 KiB, nesting at most 16 deep). Checks syntax, types, ranges
// and unknown fields; does not yet fill the defaults that depend on the texture's size.
Result<Recipe> parse_recipe(std::string_view json_text);
Result<Recipe> recipe_from_json(const nlohmann::json& object);

// Fills width and height (Perlin: 256; texture: the texture's size, given here) and border, then
// checks the recipe as a whole. After success the recipe is complete and `resolved` is true.
Status resolve(Recipe& recipe, int texture_width = 0, int texture_height = 0);

// The canonical JSON object (every field explicit). The recipe must be resolved.
nlohmann::json to_json(const Recipe& recipe);
// Sorted keys, no spaces, numbers in shortest round-trip form.
std::string canonical_json(const Recipe& recipe);
// The first 32 hex digits of SHA-256 over the canonical form, which includes the texture's hash.
std::string recipe_id(const Recipe& recipe);

// A tile's metrics as the API, the CLI and the store write them: {"seam_score_source",
// "seam_score", "source_correlation"}.
nlohmann::json metrics_json(const TileMetrics& metrics);
// The metrics of such an object; a missing or non-numeric field reads as 0.
TileMetrics metrics_from_json(const nlohmann::json& object);

// Lowercase hex SHA-256 of bytes. Aborts, with OpenSSL's reason on stderr, if OpenSSL cannot make
// the digest: no id can be made without it.
std::string sha256_hex(std::span<const unsigned char> bytes);
std::string sha256_hex(std::string_view text);

// True for exactly `length` lowercase hex digits: how ids are checked before any use.
bool is_hex_id(std::string_view id, size_t length);

}  // namespace blendtile::api
