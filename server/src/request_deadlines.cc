#include "blendtile/server/request_deadlines.h"

#include <cctype>
#include <charconv>
#include <string>

#include "blendtile/api/problem.h"

namespace blendtile::server {
namespace {

bool name_is(std::string_view line, std::string_view lower_name) {
  if (line.size() <= lower_name.size() || line[lower_name.size()] != ':') return false;
  for (size_t i = 0; i < lower_name.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(line[i])) != lower_name[i]) return false;
  }
  return true;
}

bool equals_lower(std::string_view s, std::string_view lower) {
  if (s.size() != lower.size()) return false;
  for (size_t i = 0; i < s.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(s[i])) != lower[i]) return false;
  }
  return true;
}

std::string_view trimmed(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

}  // namespace

Clock::time_point RequestDeadlines::body_deadline(Clock::time_point body_start,
                                                  int64_t body_bytes) const {
  if (min_body_rate <= 0) return Clock::time_point::max();
  return body_start + header_timeout + std::chrono::milliseconds(body_bytes * 1000 / min_body_rate);
}

ArrivedRequest scan_request(std::string_view received) {
  using Body = ArrivedRequest::Body;
  ArrivedRequest arrived;
  const size_t end = received.find("\r\n\r\n");
  if (end == std::string_view::npos) return arrived;
  arrived.headers_complete = true;
  arrived.header_bytes = end + 4;
  const std::string_view method = received.substr(0, received.find(' '));
  arrived.expects_body = method == "POST" || method == "PUT" || method == "PATCH";
  size_t at = std::min(end + 2, received.find("\r\n") + 2);  // past the request line
  bool has_length = false;
  bool has_coding = false;
  while (at < end + 2) {
    const size_t eol = received.find("\r\n", at);
    const std::string_view line = received.substr(at, eol - at);
    if (name_is(line, "transfer-encoding")) {
      const std::string_view value = trimmed(line.substr(line.find(':') + 1));
      arrived.body = has_coding || !equals_lower(value, "chunked") ? Body::kOther : Body::kChunked;
      has_coding = true;
    } else if (name_is(line, "expect")) {
      if (equals_lower(trimmed(line.substr(line.find(':') + 1)), "100-continue")) {
        arrived.expect_at = at;
        arrived.expect_bytes = eol + 2 - at;
      }
    } else if (name_is(line, "content-length")) {
      const std::string_view value = trimmed(line.substr(line.find(':') + 1));
      size_t length = 0;
      const auto [end_of_number, error] =
          std::from_chars(value.data(), value.data() + value.size(), length);
      if (error != std::errc() || end_of_number != value.data() + value.size() || has_length) {
        arrived.body = Body::kOther;
        return arrived;
      }
      has_length = true;
      arrived.content_length = length;
    }
    at = eol + 2;
  }
  if (has_length && has_coding) {
    arrived.body = Body::kOther;  // ambiguous framing: the HTTP layer's to refuse
  } else if (has_length && arrived.body == Body::kNone) {
    arrived.body = Body::kLength;
  }
  return arrived;
}

void scan_chunks(std::string_view body, size_t max_data, ChunkScan& scan) {
  using State = ChunkScan::State;
  constexpr size_t kLongestLine = 4096;  // a size line with extensions, or a trailer
  while (scan.state == State::kMore) {
    const size_t eol = body.find("\r\n", scan.at);
    if (eol == std::string_view::npos) {
      if (body.size() - scan.at > kLongestLine) scan.state = State::kBad;
      return;
    }
    const std::string_view line = body.substr(scan.at, eol - scan.at);
    if (scan.trailers) {
      scan.at = eol + 2;
      if (line.empty()) scan.state = State::kDone;
      continue;
    }
    const std::string_view hex = trimmed(line.substr(0, line.find(';')));
    size_t size = 0;
    const auto [end_of_number, error] =
        std::from_chars(hex.data(), hex.data() + hex.size(), size, 16);
    if (hex.empty() || error != std::errc() || end_of_number != hex.data() + hex.size()) {
      scan.state = State::kBad;
      return;
    }
    if (size > max_data - scan.data_bytes) {
      scan.state = State::kTooLarge;
      return;
    }
    if (size == 0) {
      scan.trailers = true;
      scan.at = eol + 2;
      continue;
    }
    const size_t chunk_end = eol + 2 + size;
    if (body.size() < chunk_end + 2) return;  // the chunk is still coming
    if (body.substr(chunk_end, 2) != "\r\n") {
      scan.state = State::kBad;
      return;
    }
    scan.data_bytes += size;
    scan.at = chunk_end + 2;
  }
}

std::string_view request_timeout_response() {
  static const std::string response = [] {
    const std::string body = api::problem_json(
        api::make_problem(408,
                          "the request did not arrive in time: its headers within "
                          "--header-timeout, its body at --min-body-rate"));
    return "HTTP/1.1 408 Request Timeout\r\nContent-Type: application/problem+json\r\n"
           "Content-Length: " +
           std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body;
  }();
  return response;
}

std::string_view too_busy_response() {
  static const std::string response = [] {
    const std::string body = api::problem_json(
        api::make_problem(503, "too many requests are arriving at once; try again in a moment"));
    return "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/problem+json\r\n"
           "Retry-After: 1\r\nContent-Length: " +
           std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body;
  }();
  return response;
}

std::optional<std::string> refusal_of(const ArrivedRequest& arrived, const ChunkScan& chunks,
                                      size_t max_body_bytes) {
  using Body = ArrivedRequest::Body;
  int status = 0;
  std::string detail;
  if (arrived.body == Body::kOther) {
    status = 400;
    detail =
        "the body's framing is not understood: send one Content-Length, or "
        "Transfer-Encoding: chunked alone";
  } else if ((arrived.body == Body::kLength && arrived.content_length > max_body_bytes) ||
             chunks.state == ChunkScan::State::kTooLarge) {
    status = 413;
    detail = "the body is larger than the server takes (" + std::to_string(max_body_bytes) +
             " bytes, --max-body-mb)";
  } else if (chunks.state == ChunkScan::State::kBad) {
    status = 400;
    detail = "the chunked body is malformed";
  } else if (arrived.body == Body::kNone && arrived.expects_body) {
    status = 411;
    detail =
        "a body needs a Content-Length (or Transfer-Encoding: chunked); send "
        "Content-Length: 0 for none";
  } else {
    return std::nullopt;
  }
  const std::string body = api::problem_json(api::make_problem(status, detail));
  const char* reason = status == 413   ? "Content Too Large"
                       : status == 411 ? "Length Required"
                                       : "Bad Request";
  return "HTTP/1.1 " + std::to_string(status) + " " + reason +
         "\r\nContent-Type: application/problem+json\r\nContent-Length: " +
         std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body;
}

}  // namespace blendtile::server
