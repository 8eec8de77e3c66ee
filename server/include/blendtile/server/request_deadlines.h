// Whole-request deadlines, which cpp-httplib 0.11 lacks: its read timeout bounds one wait for
// bytes, so a client that drips a header line (or a body byte) just inside it keeps a thread for
// ever (slowloris). A request must have its headers within header_timeout of its first byte (of
// the accept, for a connection's first request) and its body at min_body_rate bytes/s after a
// grace of header_timeout (Apache's mod_reqtimeout rule: each byte earns more time).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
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
  enum class Body {
    kNone,     // no Content-Length and no Transfer-Encoding
    kLength,   // content_length bytes
    kChunked,  // Transfer-Encoding: chunked
    kOther,    // for the HTTP layer to judge: a bad or repeated length, another coding
  };
  bool headers_complete = false;
  // POST, PUT or PATCH: a request the HTTP layer reads a body of, to the end of the stream when
  // it has no length.
  bool expects_body = false;
  size_t header_bytes = 0;  // through the blank line, when complete
  Body body = Body::kNone;
  size_t content_length = 0;
  // The "Expect: 100-continue" line with its CRLF, if any: [expect_at, expect_at + expect_bytes).
  size_t expect_at = 0;
  size_t expect_bytes = 0;
};
ArrivedRequest scan_request(std::string_view received);

// Walks a chunked body one complete chunk at a time, so that bytes arriving a few at a time are
// read once each: `at` is where the next chunk-size line (or trailer line) starts.
struct ChunkScan {
  enum class State { kMore, kDone, kBad, kTooLarge };
  State state = State::kMore;
  size_t at = 0;          // into the body
  size_t data_bytes = 0;  // the chunks' data so far
  bool trailers = false;  // the last chunk came; trailer lines until a blank one
};
// Advances `scan` over `body` (the bytes after the headers); kTooLarge once the data would pass
// `max_data`. The end of the body is body[scan.at] once kDone.
void scan_chunks(std::string_view body, size_t max_data, ChunkScan& scan);

// The response written to a connection cut off at its deadline: a 408 problem, Connection: close.
std::string_view request_timeout_response();
// The response to a connection refused because the bytes held for requests still arriving reached
// their bound: a 503 problem with Retry-After, Connection: close.
std::string_view too_busy_response();

// The complete response (problem+json, Connection: close) the waiter gives a request whose body
// it will not gather: an over-long or unframed body would otherwise hold an HTTP thread while it
// trickles in; nullopt for one the HTTP layer may read. `max_body_bytes` is --max-body-mb's.
std::optional<std::string> refusal_of(const ArrivedRequest& arrived, const ChunkScan& chunks,
                                      size_t max_body_bytes);

}  // namespace blendtile::server
