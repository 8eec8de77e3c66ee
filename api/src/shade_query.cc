#include "blendtile/api/shade_query.h"

#include <nlohmann/json.hpp>

namespace blendtile::api {
namespace {

constexpr const char* kOptions[] = {"stops", "frequency", "strength",
                                    "cover", "softness",  "convention"};

}  // namespace

const std::set<std::string, std::less<>>& shade_params() {
  static const std::set<std::string, std::less<>> kParams = {
      "fn", "stops", "frequency", "strength", "cover", "softness", "convention"};
  return kParams;
}

Result<ShadeOptions> shade_of(const Query& q, std::string& key) {
  if (!q.has("fn")) {
    return Status::Malformed("fn", "is required: ramp, marble, wood, clouds or normal");
  }
  ShadeOptions o;
  const std::string name = q.text("fn", "");
  if (!shade_function_from_name(name, &o.function)) {
    std::string detail = "must be ramp, marble, wood, clouds or normal, not '";
    detail.append(name, 0, 40).append("'");
    return Status::InvalidArgument("fn", detail);
  }
  for (const char* option : kOptions) {
    if (q.has(option) && !shade_option_applies(o.function, option)) {
      return Status::InvalidArgument(Field(std::string_view(option)),
                                     std::string("does not apply to fn=") + name);
    }
  }
  if (q.has("stops")) {
    BLENDTILE_ASSIGN_OR_RETURN(o.stops, parse_stops(q.text("stops", "")));
  }
  BLENDTILE_ASSIGN_OR_RETURN(int64_t frequency,
                             q.integer("frequency", default_shade_frequency(o.function),
                                       kMinShadeFrequency, kMaxShadeFrequency));
  o.frequency = static_cast<int>(frequency);
  BLENDTILE_ASSIGN_OR_RETURN(
      o.strength, q.number("strength", default_shade_strength(o.function), 0.0, kMaxShadeStrength));
  BLENDTILE_ASSIGN_OR_RETURN(o.cover, q.number("cover", o.cover, 0.0, 1.0));
  BLENDTILE_ASSIGN_OR_RETURN(o.softness, q.number("softness", o.softness, 0.0, 1.0));
  const std::string convention = q.text("convention", "opengl");
  if (convention == "directx") {
    o.convention = NormalConvention::kDirectX;
  } else if (convention != "opengl") {
    return Status::InvalidArgument("convention", "must be opengl or directx");
  }
  o = resolved(o);
  BLENDTILE_RETURN_IF_ERROR(validate(o));
  key += "&" + shade_key(o);
  return o;
}

std::string shade_key(const ShadeOptions& o) {
  using nlohmann::json;
  std::string key = std::string("fn=") + shade_function_name(o.function);
  if (shade_option_applies(o.function, "stops")) key += "&stops=" + stops_text(o.stops);
  if (shade_option_applies(o.function, "frequency")) {
    key += "&frequency=" + std::to_string(o.frequency);
  }
  if (shade_option_applies(o.function, "strength")) key += "&strength=" + json(o.strength).dump();
  if (shade_option_applies(o.function, "cover")) {
    key += "&cover=" + json(o.cover).dump() + "&softness=" + json(o.softness).dump();
  }
  if (shade_option_applies(o.function, "convention")) {
    key += o.convention == NormalConvention::kOpenGl ? "&convention=opengl" : "&convention=directx";
  }
  return key;
}

}  // namespace blendtile::api
