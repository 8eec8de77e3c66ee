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
  ArrivedRequest arrived;
  const size_t end = received.find("\r\n\r\n");
  if (end == std::string_view::npos) return arrived;
  arrived.headers_complete = true;
  arrived.header_bytes = end + 4;
  std::string_view headers = received.substr(0, end + 2);
  headers.remove_prefix(std::min(headers.size(), headers.find("\r\n") + 2));  // the request line
  size_t length = 0;
  bool has_length = false;
  while (!headers.empty()) {
    const size_t eol = headers.find("\r\n");
    const std::string_view line = headers.substr(0, eol);
    headers.remove_prefix(eol + 2);
    if (name_is(line, "transfer-encoding") || name_is(line, "expect")) return arrived;
    if (name_is(line, "content-length")) {
      const std::string_view value = trimmed(line.substr(line.find(':') + 1));
      const auto [at, error] = std::from_chars(value.data(), value.data() + value.size(), length);
      if (error != std::errc() || at != value.data() + value.size() || has_length) return arrived;
      has_length = true;
    }
  }
  arrived.whole_bytes = arrived.header_bytes + length;
  return arrived;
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

}  // namespace blendtile::server
