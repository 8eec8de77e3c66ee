#include "blendtile/api/query.h"

#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>

namespace blendtile::api {
namespace {

// "'value' is not …", the value cut short: built by appending (GCC 12 misreads the + chain).
std::string not_a(const std::string& value, const char* what) {
  std::string m = "'";
  m.append(value, 0, 40).append("' is not ").append(what);
  return m;
}

}  // namespace

Result<Query> Query::from(const std::multimap<std::string, std::string>& params,
                          const std::set<std::string, std::less<>>& allowed) {
  Query q;
  for (const auto& [name, value] : params) {
    if (!allowed.count(name)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      return Status::Malformed(Field(name), "unknown query parameter; this route takes " +
                                                (list.empty() ? std::string("none") : list));
    }
    if (!q.values_.emplace(name, value).second) {
      return Status::Malformed(Field(name), "given more than once");
    }
  }
  return q;
}

namespace {

template <class T>
struct Parsed {
  T value;
  bool out_of_range;
};

// The whole of `s` as a T (nothing before or after the number), or kMalformed.
template <class T>
Result<Parsed<T>> parse_whole(std::string_view name, const std::string& s, const char* what) {
  T v{};
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec == std::errc::invalid_argument || end != s.data() + s.size()) {
    return Status::Malformed(Field(name), not_a(s, what));
  }
  return Parsed<T>{v, ec == std::errc::result_out_of_range};
}

}  // namespace

Result<int64_t> Query::integer(std::string_view name, int64_t fallback, int64_t lo,
                               int64_t hi) const {
  auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  BLENDTILE_ASSIGN_OR_RETURN(Parsed<int64_t> p,
                             parse_whole<int64_t>(name, it->second, "an integer"));
  if (p.out_of_range || p.value < lo || p.value > hi) {
    return Status::InvalidArgument(
        Field(name), "must be an integer from " + std::to_string(lo) + " to " + std::to_string(hi));
  }
  return p.value;
}

Result<uint64_t> Query::unsigned_integer(std::string_view name, uint64_t fallback) const {
  auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  BLENDTILE_ASSIGN_OR_RETURN(Parsed<uint64_t> p,
                             parse_whole<uint64_t>(name, it->second, "a non-negative integer"));
  if (p.out_of_range) return Status::InvalidArgument(Field(name), "must be below 2^64");
  return p.value;
}

Result<double> Query::number(std::string_view name, double fallback, double lo, double hi) const {
  auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  BLENDTILE_ASSIGN_OR_RETURN(Parsed<double> p, parse_whole<double>(name, it->second, "a number"));
  if (p.out_of_range || !std::isfinite(p.value) || p.value < lo || p.value > hi) {
    return Status::InvalidArgument(
        Field(name),
        "must be a number from " + nlohmann::json(lo).dump() + " to " + nlohmann::json(hi).dump());
  }
  return p.value;
}

std::string Query::text(std::string_view name, std::string fallback) const {
  auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
}

}  // namespace blendtile::api
