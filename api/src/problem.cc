#include "blendtile/api/problem.h"

#include <nlohmann/json.hpp>

namespace blendtile::api {
namespace {

std::string kind_of(int status) {
  switch (status) {
    case 400:
      return "malformed-request";
    case 404:
      return "not-found";
    case 405:
      return "method-not-allowed";
    case 413:
      return "too-large";
    case 414:
      return "uri-too-long";
    case 415:
      return "unsupported-media-type";
    case 422:
      return "invalid-value";
    case 431:
      return "headers-too-large";
    case 503:
      return "unavailable";
    case 507:
      return "insufficient-storage";
    default:
      return status >= 500 ? "internal-error" : "client-error";
  }
}

}  // namespace

std::string reason_phrase(int s) {
  switch (s) {
    case 400:
      return "Bad Request";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 408:
      return "Request Timeout";
    case 413:
      return "Content Too Large";
    case 414:
      return "URI Too Long";
    case 415:
      return "Unsupported Media Type";
    case 422:
      return "Unprocessable Content";
    case 431:
      return "Request Header Fields Too Large";
    case 503:
      return "Service Unavailable";
    case 507:
      return "Insufficient Storage";
    default:
      return s >= 500 ? "Internal Server Error" : "Client Error";
  }
}

Problem make_problem(int http_status, std::string detail, std::string field) {
  return Problem{http_status, "tag:blendtile,2026:" + kind_of(http_status),
                 reason_phrase(http_status), std::move(detail), std::move(field)};
}

Problem problem_from_status(const Status& s) {
  int http = 500;
  switch (s.code()) {
    case StatusCode::kMalformed:
      http = 400;
      break;
    case StatusCode::kInvalidArgument:
    case StatusCode::kCorruptData:
      http = 422;
      break;
    case StatusCode::kNotFound:
      http = 404;
      break;
    case StatusCode::kUnsupported:
      http = 415;
      break;
    case StatusCode::kTooLarge:
      http = 413;
      break;
    case StatusCode::kUnavailable:
    case StatusCode::kIoError:
      http = 503;
      break;
    case StatusCode::kNoSpace:
      http = 507;
      break;
    case StatusCode::kOk:
    case StatusCode::kInternal:
      http = 500;
      break;
  }
  if (http == 500) return make_problem(500, "an internal error occurred; it has been logged");
  // The store's messages name paths: what went wrong is logged, not sent.
  if (s.code() == StatusCode::kIoError) {
    return make_problem(503, "the data directory cannot be used right now; try again later");
  }
  if (s.code() == StatusCode::kNoSpace) {
    return make_problem(507, "the data directory is full; nothing was stored");
  }
  return make_problem(http, s.message(), s.field());
}

std::string problem_json(const Problem& p) {
  nlohmann::json j = {
      {"type", p.type}, {"title", p.title}, {"status", p.status}, {"detail", p.detail}};
  if (!p.field.empty()) j["field"] = p.field;
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace blendtile::api
