#include "blendtile/api/recipe_codec.h"

#include <openssl/err.h>
#include <openssl/evp.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "blendtile/api/output_contract.h"

namespace blendtile::api {
namespace {

using nlohmann::json;

constexpr size_t kMaxRecipeBytes = 64 * 1024;
constexpr int kMaxDepth = 16;

template <class E>
struct EnumName {
  E value;
  std::string_view name;
};

constexpr EnumName<Basis> kBases[] = {{Basis::kBSpline2, "bspline2"}, {Basis::kSinc, "sinc"}};
constexpr EnumName<Mode> kModes[] = {{Mode::kLowpass, "lowpass"}, {Mode::kBandpass, "bandpass"}};
constexpr EnumName<Normalize> kNormalizes[] = {
    {Normalize::kRange, "range"}, {Normalize::kHistogram, "histogram"}, {Normalize::kNone, "none"}};
constexpr EnumName<Channel> kChannels[] = {
    {Channel::kLuma, "luma"}, {Channel::kR, "r"},     {Channel::kG, "g"},      {Channel::kB, "b"},
    {Channel::kA, "a"},       {Channel::kRgb, "rgb"}, {Channel::kRgba, "rgba"}};
constexpr EnumName<Fit> kFits[] = {{Fit::kCrop, "crop"}, {Fit::kResize, "resize"}};
constexpr EnumName<SourceKind> kSources[] = {{SourceKind::kPerlin, "perlin"},
                                             {SourceKind::kTexture, "texture"}};

template <class E, size_t N>
std::string_view name_of(const EnumName<E> (&table)[N], E value) {
  for (const auto& e : table) {
    if (e.value == value) return e.name;
  }
  return "";
}

template <class E, size_t N>
Status read_enum(const json& o, const char* key, const EnumName<E> (&table)[N], E& out) {
  auto it = o.find(key);
  if (it == o.end()) return Status::Ok();
  std::string choices;
  for (const auto& e : table) choices += (choices.empty() ? "" : ", ") + std::string(e.name);
  if (!it->is_string())
    return Status::InvalidArgument(Field(std::string_view(key)), "must be one of " + choices);
  for (const auto& e : table) {
    if (e.name == it->get_ref<const std::string&>()) {
      out = e.value;
      return Status::Ok();
    }
  }
  return Status::InvalidArgument(
      Field(std::string_view(key)),
      "unknown value '" + it->get<std::string>() + "'; must be one of " + choices);
}

// An integer in [lo, hi]; a number with no fractional part (4.0) counts as an integer.
template <class Int>
Status read_int(const json& o, const char* key, int64_t lo, int64_t hi, Int& out) {
  auto it = o.find(key);
  if (it == o.end()) return Status::Ok();
  const std::string range =
      "must be an integer from " + std::to_string(lo) + " to " + std::to_string(hi);
  int64_t v = 0;
  if (it->is_number_unsigned()) {
    const uint64_t u = it->get<uint64_t>();
    if (u > static_cast<uint64_t>(hi))
      return Status::InvalidArgument(Field(std::string_view(key)), range);
    v = static_cast<int64_t>(u);
  } else if (it->is_number_integer()) {
    v = it->get<int64_t>();
  } else if (it->is_number_float()) {
    const double d = it->get<double>();
    if (!(std::floor(d) == d && d >= static_cast<double>(lo) && d <= static_cast<double>(hi))) {
      return Status::InvalidArgument(Field(std::string_view(key)), range);
    }
    v = static_cast<int64_t>(d);
  } else {
    return Status::InvalidArgument(Field(std::string_view(key)), range);
  }
  if (v < lo || v > hi) return Status::InvalidArgument(Field(std::string_view(key)), range);
  out = static_cast<Int>(v);
  return Status::Ok();
}

Status read_seed(const json& o, uint64_t& out) {
  auto it = o.find("seed");
  if (it == o.end()) return Status::Ok();
  if (it->is_number_unsigned()) {
    out = it->get<uint64_t>();
    return Status::Ok();
  }
  if (it->is_number_integer() && it->get<int64_t>() >= 0) {
    out = static_cast<uint64_t>(it->get<int64_t>());
    return Status::Ok();
  }
  return Status::InvalidArgument("seed", "must be an integer from 0 to 2^64 − 1");
}

Status read_number(const json& o, const char* key, double lo, double hi, double& out) {
  auto it = o.find(key);
  if (it == o.end()) return Status::Ok();
  const std::string range =
      "must be a number in (" + json(lo).dump() + ", " + json(hi).dump() + "]";
  if (!it->is_number()) return Status::InvalidArgument(Field(std::string_view(key)), range);
  const double v = it->get<double>();
  if (!(v > lo && v <= hi)) return Status::InvalidArgument(Field(std::string_view(key)), range);
  out = v;
  return Status::Ok();
}

Status read_bool(const json& o, const char* key, bool& out) {
  auto it = o.find(key);
  if (it == o.end()) return Status::Ok();
  if (!it->is_boolean())
    return Status::InvalidArgument(Field(std::string_view(key)), "must be true or false");
  out = it->get<bool>();
  return Status::Ok();
}

const std::set<std::string_view> kCommonFields = {"version", "source",    "seed",     "width",
                                                  "height",  "periodize", "basis",    "levels",
                                                  "mode",    "normalize", "variants", "border"};

// A recipe names the output contract it was written for; none means the current one. Another
// version's bytes cannot be made here, so it is refused rather than answered with other bytes.
Status read_version(const json& o) {
  auto it = o.find("version");
  if (it == o.end()) return Status::Ok();
  const std::string only = "this build makes outputs of contract version " +
                           std::to_string(kOutputContractVersion) + " only; give " +
                           std::to_string(kOutputContractVersion) + " or leave it out";
  if (!it->is_number() || it->get<double>() != kOutputContractVersion) {
    return Status::InvalidArgument("version", only);
  }
  return Status::Ok();
}
const std::set<std::string_view> kPerlinFields = {"frequency", "octaves", "lacunarity", "gain"};
const std::set<std::string_view> kTextureFields = {"texture", "channel", "fit"};

Status check_fields(const json& o, SourceKind source) {
  const auto& own = source == SourceKind::kPerlin ? kPerlinFields : kTextureFields;
  const auto& other = source == SourceKind::kPerlin ? kTextureFields : kPerlinFields;
  for (const auto& [key, value] : o.items()) {
    if (kCommonFields.count(key) || own.count(key)) continue;
    if (other.count(key)) {
      return Status::InvalidArgument(
          Field(key), std::string("applies to source '") +
                          (source == SourceKind::kPerlin ? "texture" : "perlin") + "' only");
    }
    return Status::InvalidArgument(Field(key), "unknown field");
  }
  return Status::Ok();
}

}  // namespace

bool is_hex_id(std::string_view id, size_t length) {
  if (id.size() != length) return false;
  for (char c : id) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

Result<Recipe> recipe_from_json(const json& o) {
  if (!o.is_object()) return Status::InvalidArgument("recipe", "must be a JSON object");
  Recipe r;
  TileRecipe& t = r.tile;
  t.width = t.height = t.border = 0;  // defaults that depend on the size, filled by resolve()
  if (!o.contains("source")) {
    return Status::InvalidArgument("source", "is required: 'perlin' or 'texture'");
  }
  BLENDTILE_RETURN_IF_ERROR(read_enum(o, "source", kSources, t.source));
  BLENDTILE_RETURN_IF_ERROR(check_fields(o, t.source));
  BLENDTILE_RETURN_IF_ERROR(read_version(o));
  BLENDTILE_RETURN_IF_ERROR(read_seed(o, t.seed));
  BLENDTILE_RETURN_IF_ERROR(read_int(o, "width", 2, 65536, t.width));
  BLENDTILE_RETURN_IF_ERROR(read_int(o, "height", 2, 65536, t.height));
  BLENDTILE_RETURN_IF_ERROR(read_bool(o, "periodize", t.periodize));
  BLENDTILE_RETURN_IF_ERROR(read_enum(o, "basis", kBases, t.basis));
  BLENDTILE_RETURN_IF_ERROR(read_int(o, "levels", 0, 12, t.levels));
  BLENDTILE_RETURN_IF_ERROR(read_enum(o, "mode", kModes, t.mode));
  BLENDTILE_RETURN_IF_ERROR(read_enum(o, "normalize", kNormalizes, t.normalize));
  BLENDTILE_RETURN_IF_ERROR(read_int(o, "variants", 1, 64, t.variants));
  BLENDTILE_RETURN_IF_ERROR(read_int(o, "border", 1, 16384, t.border));
  if (t.source == SourceKind::kPerlin) {
    BLENDTILE_RETURN_IF_ERROR(read_int(o, "frequency", 1, 4096, t.perlin.frequency));
    BLENDTILE_RETURN_IF_ERROR(read_int(o, "octaves", 1, 16, t.perlin.octaves));
    BLENDTILE_RETURN_IF_ERROR(read_int(o, "lacunarity", 2, 8, t.perlin.lacunarity));
    BLENDTILE_RETURN_IF_ERROR(read_number(o, "gain", 0.0, 1.0, t.perlin.gain));
  } else {
    auto it = o.find("texture");
    if (it == o.end() || !it->is_string() || !is_hex_id(it->get_ref<const std::string&>(), 64)) {
      return Status::InvalidArgument("texture",
                                     "must be the 64-hex-digit SHA-256 id of an uploaded texture");
    }
    r.texture = it->get<std::string>();
    BLENDTILE_RETURN_IF_ERROR(read_enum(o, "channel", kChannels, t.channel));
    BLENDTILE_RETURN_IF_ERROR(read_enum(o, "fit", kFits, t.fit));
  }
  return r;
}

Result<json> parse_json_object(std::string_view text) {
  if (text.size() > kMaxRecipeBytes) {
    return Status::TooLarge("recipe", "a recipe is at most 64 KiB of JSON");
  }
  bool too_deep = false;
  json::parser_callback_t depth_guard = [&](int depth, json::parse_event_t, json&) {
    if (depth > kMaxDepth) too_deep = true;
    return !too_deep;
  };
  json o = json::parse(text.begin(), text.end(), depth_guard, /*allow_exceptions=*/false);
  if (too_deep) return Status::Malformed("recipe", "JSON nested more than 16 deep");
  if (o.is_discarded()) return Status::Malformed("recipe", "is not valid JSON");
  if (!o.is_object()) return Status::Malformed("recipe", "must be a JSON object");
  return o;
}

Result<Recipe> parse_recipe(std::string_view text) {
  BLENDTILE_ASSIGN_OR_RETURN(json o, parse_json_object(text));
  return recipe_from_json(o);
}

Status resolve(Recipe& r, int texture_width, int texture_height) {
  TileRecipe& t = r.tile;
  if (t.source == SourceKind::kTexture && (t.width == 0 || t.height == 0)) {
    if (texture_width <= 0 || texture_height <= 0) {
      return Status::InvalidArgument("width", "the texture's size is not known");
    }
    if (t.width == 0 && t.height == 0 && (texture_width % 2 || texture_height % 2)) {
      return Status::InvalidArgument("width",
                                     "the texture is " + std::to_string(texture_width) + "x" +
                                         std::to_string(texture_height) +
                                         "; tiles need even sides, so give width and height");
    }
    if (t.width == 0) t.width = texture_width;
    if (t.height == 0) t.height = texture_height;
  }
  if (t.width == 0) t.width = 256;
  if (t.height == 0) t.height = 256;
  if (t.border == 0) t.border = default_border(t.width, t.height);
  BLENDTILE_RETURN_IF_ERROR(validate(t));
  r.resolved = true;
  return Status::Ok();
}

json metrics_json(const TileMetrics& m) {
  return {{"seam_score_source", m.seam_score_source},
          {"seam_score", m.seam_score},
          {"source_correlation", m.source_correlation}};
}

TileMetrics metrics_from_json(const json& j) {
  auto number = [&](const char* key) {
    const auto it = j.is_object() ? j.find(key) : j.end();
    return it != j.end() && it->is_number() ? it->get<double>() : 0.0;
  };
  return {number("seam_score_source"), number("seam_score"), number("source_correlation")};
}

json to_json(const Recipe& r) {
  const TileRecipe& t = r.tile;
  json o = {{"version", kOutputContractVersion},
            {"source", name_of(kSources, t.source)},
            {"seed", t.seed},
            {"width", t.width},
            {"height", t.height},
            {"periodize", t.periodize},
            {"basis", name_of(kBases, t.basis)},
            {"levels", t.levels},
            {"mode", name_of(kModes, t.mode)},
            {"normalize", name_of(kNormalizes, t.normalize)},
            {"variants", t.variants},
            {"border", t.border}};
  if (t.source == SourceKind::kPerlin) {
    o["frequency"] = t.perlin.frequency;
    o["octaves"] = t.perlin.octaves;
    o["lacunarity"] = t.perlin.lacunarity;
    o["gain"] = t.perlin.gain;
  } else {
    o["texture"] = r.texture;
    o["channel"] = name_of(kChannels, t.channel);
    o["fit"] = name_of(kFits, t.fit);
  }
  return o;
}

std::string canonical_json(const Recipe& r) { return to_json(r).dump(); }

std::string recipe_id(const Recipe& r) { return sha256_hex(canonical_json(r)).substr(0, 32); }

namespace {

// Ids and ETags name bytes by their hash; one made without it would name the wrong bytes, and
// there is nothing to answer instead. So a digest OpenSSL cannot make (no SHA-256 provider) ends
// the process, with OpenSSL's reason.
[[noreturn]] void sha256_failed(const char* call) {
  char reason[256] = "no reason given";
  if (const unsigned long e = ERR_get_error(); e != 0) ERR_error_string_n(e, reason, sizeof reason);
  std::fprintf(stderr, "blendtile: SHA-256 is not available (%s failed: %s)\n", call, reason);
  std::abort();
}

// Fetched once: EVP_sha256() makes OpenSSL 3 look the algorithm up on every digest, which was
// half the cost of a short one (an ETag on the cached-response path).
const EVP_MD* sha256() {
  static EVP_MD* const kSha256 = EVP_MD_fetch(nullptr, "SHA256", nullptr);
  if (kSha256 == nullptr) sha256_failed("EVP_MD_fetch");
  return kSha256;
}

}  // namespace

std::string sha256_hex(std::span<const unsigned char> bytes) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int length = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest.data(), &length, sha256(), nullptr) != 1) {
    sha256_failed("EVP_Digest");
  }
  if (length != 32) sha256_failed("EVP_Digest (not 32 bytes)");
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  hex.reserve(2 * length);
  for (unsigned int i = 0; i < length; ++i) {
    hex += kHex[digest[i] >> 4];
    hex += kHex[digest[i] & 15];
  }
  return hex;
}

std::string sha256_hex(std::string_view text) {
  return sha256_hex(std::span(reinterpret_cast<const unsigned char*>(text.data()), text.size()));
}

}  // namespace blendtile::api
