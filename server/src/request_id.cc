#include "blendtile/server/request_id.h"

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <random>

#include "blendtile/hash.h"

namespace blendtile::server {

bool is_acceptable_request_id(std::string_view id) {
  if (id.empty() || id.size() > 64) return false;
  for (char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

std::string new_request_id() {
  static const uint64_t key = [] {
    std::random_device device;
    return (uint64_t{device()} << 32) ^ device();
  }();
  static std::atomic<uint64_t> counter{0};
  const uint64_t n = counter.fetch_add(1, std::memory_order_relaxed);
  // mix64 is a bijection, so distinct counters give distinct halves: no two ids of a run agree.
  const uint64_t high = mix64(key ^ n), low = hash_values({key, n});
  char buf[33];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(high),
                static_cast<unsigned long long>(low));
  return buf;
}

}  // namespace blendtile::server
