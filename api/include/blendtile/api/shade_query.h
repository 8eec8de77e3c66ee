// The shade route's function parameters (fn, stops, frequency, strength, cover, softness,
// convention): read from a query, checked, and written into the cache key with every default
// filled in, so leaving a parameter out and giving its default share one key. Thread-safe.
#pragma once

#include <set>
#include <string>

#include "blendtile/api/query.h"
#include "blendtile/shade.h"
#include "blendtile/status.h"

namespace blendtile::api {

// The parameters shade_of reads.
const std::set<std::string, std::less<>>& shade_params();

// The options the query names (fn is required; an option that does not apply to fn is refused,
// naming it), and "&fn=…&…" appended to `key` for the resolved options.
Result<ShadeOptions> shade_of(const Query& q, std::string& key);

// The key text of resolved options: "fn=…" then each option that applies, in a fixed order.
std::string shade_key(const ShadeOptions& resolved_options);

}  // namespace blendtile::api
