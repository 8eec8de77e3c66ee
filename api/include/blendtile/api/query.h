// Strict parsing of query parameters: a whole decimal number or nothing, unknown parameters
// refused, every default written down. Used by the HTTP layer and fuzzed on its own.
// Thread-safe: pure functions.
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <string_view>

#include "blendtile/status.h"

namespace blendtile::api {

// Query parameters, one value each (a repeated parameter is an error of parse_query's caller).
class Query {
 public:
  // Fails (kMalformed, the parameter named) on a parameter not in `allowed` or given twice.
  static Result<Query> from(const std::multimap<std::string, std::string>& params,
                            const std::set<std::string, std::less<>>& allowed);

  bool has(std::string_view name) const { return values_.count(std::string(name)) > 0; }
  // The parameter as an integer in [lo, hi], or `fallback` when absent. Not a number: kMalformed;
  // out of range: kInvalidArgument.
  Result<int64_t> integer(std::string_view name, int64_t fallback, int64_t lo, int64_t hi) const;
  Result<uint64_t> unsigned_integer(std::string_view name, uint64_t fallback) const;
  Result<double> number(std::string_view name, double fallback, double lo, double hi) const;
  std::string text(std::string_view name, std::string fallback) const;

 private:
  std::map<std::string, std::string, std::less<>> values_;
};

}  // namespace blendtile::api
