// Status and Result<T>: how every core function reports failure, as a value, never by throwing.
// A Status carries a code the HTTP layer maps to a status, a message a person can act on, and the
// name of the offending field or parameter, if any. Thread-safe: immutable values.
#pragma once

#include <string>
#include <utility>
#include <variant>

namespace blendtile {

enum class StatusCode {
  kOk,
  kMalformed,        // a request that cannot be parsed at all (not JSON, not a number)
  kInvalidArgument,  // a value out of range, a wrong combination of options
  kNotFound,         // a named file or resource does not exist
  kUnsupported,      // a format or feature this build cannot handle
  kCorruptData,      // input that claims a format but cannot be decoded
  kTooLarge,         // over a configured limit (pixels, bytes)
  kIoError,          // the disk or the OS failed
  kNoSpace,          // the disk or a quota is full: nothing was written
  kUnavailable,      // busy right now (a full queue); the same call may succeed later
  kInternal,         // a bug: an invariant did not hold
};

class Status {
 public:
  Status() = default;  // ok

  static Status Ok() { return Status(); }
  static Status InvalidArgument(std::string field, std::string message) {
    return Status(StatusCode::kInvalidArgument, std::move(message), std::move(field));
  }
  static Status Malformed(std::string field, std::string message) {
    return Status(StatusCode::kMalformed, std::move(message), std::move(field));
  }
  static Status Unavailable(std::string message) {
    return Status(StatusCode::kUnavailable, std::move(message));
  }
  static Status NotFound(std::string message) { return Status(StatusCode::kNotFound, message); }
  static Status Unsupported(std::string message, std::string field = "") {
    return Status(StatusCode::kUnsupported, std::move(message), std::move(field));
  }
  static Status CorruptData(std::string message) {
    return Status(StatusCode::kCorruptData, std::move(message));
  }
  static Status TooLarge(std::string message, std::string field = "") {
    return Status(StatusCode::kTooLarge, std::move(message), std::move(field));
  }
  static Status IoError(std::string message) { return Status(StatusCode::kIoError, message); }
  static Status NoSpace(std::string message) { return Status(StatusCode::kNoSpace, message); }
  static Status Internal(std::string message) { return Status(StatusCode::kInternal, message); }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // The request field or parameter the problem is about; empty when it is about no one field.
  const std::string& field() const { return field_; }
  // "field: message", or the message alone.
  std::string ToString() const { return field_.empty() ? message_ : field_ + ": " + message_; }

 private:
  Status(StatusCode code, std::string message, std::string field = "")
      : code_(code), message_(std::move(message)), field_(std::move(field)) {}

  StatusCode code_ = StatusCode::kOk;
  std::string message_;
  std::string field_;
};

// Either a value or a non-ok Status. Accessing value() of a failed Result is a bug (checked by
// assertions in debug builds).
template <class T>
class Result {
 public:
  Result(T value) : v_(std::move(value)) {}         // NOLINT: implicit by design
  Result(Status status) : v_(std::move(status)) {}  // NOLINT: implicit by design

  bool ok() const { return std::holds_alternative<T>(v_); }
  const Status& status() const {
    static const Status kOk;
    return ok() ? kOk : std::get<Status>(v_);
  }
  T& value() & { return std::get<T>(v_); }
  const T& value() const& { return std::get<T>(v_); }
  T&& value() && { return std::get<T>(std::move(v_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::variant<Status, T> v_;
};

}  // namespace blendtile

#define BLENDTILE_CONCAT_INNER(a, b) a##b
#define BLENDTILE_CONCAT(a, b) BLENDTILE_CONCAT_INNER(a, b)

// Returns the Status of `expr` from the enclosing function if it is not ok.
#define BLENDTILE_RETURN_IF_ERROR(expr)                    \
  do {                                                     \
    ::blendtile::Status blendtile_status_ = (expr);        \
    if (!blendtile_status_.ok()) return blendtile_status_; \
  } while (0)

// `lhs = value of expr`, or returns its Status from the enclosing function.
#define BLENDTILE_ASSIGN_OR_RETURN(lhs, expr) \
  BLENDTILE_ASSIGN_OR_RETURN_IMPL(BLENDTILE_CONCAT(blendtile_result_, __LINE__), lhs, expr)
#define BLENDTILE_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                                    \
  if (!tmp.ok()) return tmp.status();                   \
  lhs = std::move(tmp).value()
