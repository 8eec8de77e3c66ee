// Request ids: every response carries one in X-Request-Id and every access line logs it, so a
// client's report, a proxy's log and the server's log meet on one string. Thread-safe.
#pragma once

#include <string>
#include <string_view>

namespace blendtile::server {

// True for an id a client or a proxy in front may pass in (nginx's $request_id is 32 hex digits):
// 1 to 64 characters of A–Z, a–z, 0–9, '.', '_', '-'. Anything else is replaced, never logged.
bool is_acceptable_request_id(std::string_view id);

// A new id: 32 lowercase hex digits, distinct within a run (a counter under a random per-process
// key), unpredictable across runs and replicas.
std::string new_request_id();

}  // namespace blendtile::server
