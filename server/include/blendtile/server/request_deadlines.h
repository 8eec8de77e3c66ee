// Whole-request deadlines, which cpp-httplib 0.11 lacks: its read timeout bounds one wait for
// bytes, so a client that drips a header line (or a body byte) just inside it keeps a thread for
// ever (slowloris). A request must have its headers within header_timeout of its first byte (of
// the accept, for a connection's first request) and its body at min_body_rate bytes/s after a
// grace of header_timeout (Apache's mod_reqtimeout rule: each byte earns more time).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace blendtile::server {

using Clock = std::chrono::steady_clock;

struct RequestDeadlines {
  std::chrono::milliseconds header_timeout{10000};
  int64_t min_body_rate = 1024;  // bytes/s after the headers; 0: no floor
  std::chrono::milliseconds read_timeout{10000};
  std::chrono::milliseconds write_timeout{10000};
  std::chrono::milliseconds keep_alive{2000};

  // When a body that started at `body_start` and has brought `body_bytes` is overdue.
  Clock::time_point body_deadline(Clock::time_point body_start, int64_t body_bytes) const;
};

// What the bytes a connection has received so far say about its request.
struct ArrivedRequest {
  bool headers_complete = false;
  size_t header_bytes = 0;  // through the blank line, when complete
  // The whole request is these many bytes (headers and a Content-Length body); 0 when the rest
  // is for the HTTP layer to read (no length given, chunked, or Expect: 100-continue).
  size_t whole_bytes = 0;
};
ArrivedRequest scan_request(std::string_view received);

// The response written to a connection cut off at its deadline: a 408 problem, Connection: close.
std::string_view request_timeout_response();

}  // namespace blendtile::server
