// Problems (RFC 9457): how every error leaves the service. The mapping from a Status to an HTTP
// status lives here and nowhere else. Thread-safe: pure functions.
#pragma once

#include <string>

#include "blendtile/status.h"

namespace blendtile::api {

struct Problem {
  int status = 500;
  std::string type;   // "tag:blendtile,2026:<kind>"
  std::string title;  // the HTTP reason phrase
  std::string detail;
  std::string field;  // the offending field or parameter; may be empty
};

// kMalformed 400, kInvalidArgument and kCorruptData 422, kNotFound 404, kUnsupported 415,
// kTooLarge 413, kUnavailable and kIoError 503, anything else 500 (with a generic detail:
// internals never leak).
Problem problem_from_status(const Status& status);

// A problem for a status decided by the HTTP layer itself (404 route, 405 method, …).
Problem make_problem(int http_status, std::string detail, std::string field = "");

// The application/problem+json body.
std::string problem_json(const Problem& problem);

std::string reason_phrase(int http_status);

}  // namespace blendtile::api
