// libFuzzer target: query-parameter parsing, from the raw query string cpp-httplib splits to the
// typed values the routes read. Checks that every value it hands out is within its bounds.
#include <httplib.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <string>

#include "blendtile/api/query.h"

namespace {

void require(bool condition, const char* what, const std::string& name) {
  if (condition) return;
  std::fprintf(stderr, "query_fuzzer: %s: %s\n", what, name.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using blendtile::api::Query;
  // The parameters of the map and blend routes, the widest set.
  static const std::set<std::string, std::less<>> kAllowed = {
      "width",       "height",  "x",       "y", "seed", "format",    "bits",
      "compression", "quality", "variant", "a", "b",    "threshold", "softness"};
  httplib::Params params;
  httplib::detail::parse_query_text(std::string(reinterpret_cast<const char*>(data), size), params);
  blendtile::Result<Query> query = Query::from({params.begin(), params.end()}, kAllowed);
  if (!query.ok()) return 0;
  for (const std::string& name : kAllowed) {
    blendtile::Result<int64_t> i = query->integer(name, 7, -65536, 65536);
    if (i.ok()) require(*i >= -65536 && *i <= 65536, "integer out of its range", name);
    if (!query->has(name)) {
      require(i.ok() && *i == 7, "absent integer is not the fallback", name);
    }
    blendtile::Result<uint64_t> u = query->unsigned_integer(name, 3);
    if (!query->has(name)) require(u.ok() && *u == 3, "absent unsigned is not the fallback", name);
    blendtile::Result<double> x = query->number(name, 0.5, 0.0, 1.0);
    if (x.ok()) require(std::isfinite(*x) && *x >= 0.0 && *x <= 1.0, "number out of range", name);
    (void)query->text(name, "png");
  }
  return 0;
}
