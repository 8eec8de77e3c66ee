// libFuzzer target: the shade route's function parameters, from a raw query string to resolved
// options. Checks that options it accepts pass validate, that their stops print canonically and
// parse back to the same stops, and that the ramp stays within its stops' colours.
#include <httplib.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "blendtile/api/query.h"
#include "blendtile/api/shade_query.h"
#include "blendtile/shade.h"

namespace {

void require(bool condition, const char* what) {
  if (condition) return;
  std::fprintf(stderr, "shade_fuzzer: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace blendtile;
  httplib::Params params;
  httplib::detail::parse_query_text(std::string(reinterpret_cast<const char*>(data), size), params);
  Result<api::Query> query = api::Query::from({params.begin(), params.end()}, api::shade_params());
  if (!query.ok()) return 0;
  std::string key;
  Result<ShadeOptions> o = api::shade_of(*query, key);
  if (!o.ok()) {
    require(!o.status().field().empty(), "a refusal names no parameter");
    return 0;
  }
  require(validate(*o).ok(), "accepted options do not validate");
  require(key == "&" + api::shade_key(*o), "the key is not the options' key");
  if (o->function == ShadeFunction::kNormal) return 0;
  require(!o->stops.empty(), "no stops");
  Result<std::vector<ColorStop>> again = parse_stops(stops_text(o->stops));
  require(again.ok() && *again == o->stops, "stops do not print and parse back");
  float lo = 1, hi = 0;
  for (const ColorStop& s : o->stops) {
    for (float c : s.rgb) lo = std::min(lo, c), hi = std::max(hi, c);
  }
  for (float v : {-1.0f, 0.0f, 0.3f, 0.5f, 0.999f, 1.0f, 2.0f}) {
    for (float c : ramp_color(o->stops, v)) require(c >= lo && c <= hi, "ramp outside its stops");
  }
  return 0;
}
