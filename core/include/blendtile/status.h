// Status and Result<T>: how every core function reports failure, as a value, never by throwing.
// A Status carries a code the HTTP layer maps to a status, a message a person can act on, and the
// name of the offending field or parameter, if any.
// Rules: every factory that names a field takes (field, message), and a field is a Field, so a swap
// does not compile. Both types are [[nodiscard]]. Not synchronized: const methods may be called
// from many threads at once; assigning to one shared between threads needs a lock.
#pragma once

#include <cassert>
#include <string>
#include <string_view>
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

// The name of a request field or parameter, as a factory's first argument. A string literal
// converts implicitly and is checked at compile time to be a name (letters, digits, '_', '-', '.',
// '[', ']'), which a message is not; any other string must be wrapped, Field(name), so it cannot
// take a message's place unseen. A view, not a copy: a parameter type, not for keeping.
class Field {
 public:
  consteval Field(const char* name) : name_(name) {  // NOLINT: implicit by design
    if (!is_name(name_)) throw "a Field is a name such as \"width\", not a message";
  }
  explicit Field(std::string_view name) : name_(name) {}

  // True if `s` is non-empty and made only of the characters a field name has.
  static constexpr bool is_name(std::string_view s) {
    if (s.empty()) return false;
    for (char c : s) {
      bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                c == '_' || c == '-' || c == '.' || c == '[' || c == ']';
      if (!ok) return false;
    }
    return true;
  }
  std::string_view name() const { return name_; }

 private:
  std::string_view name_;
};

class [[nodiscard]] Status {
 public:
  Status() = default;  // ok

  static Status Ok() { return Status(); }
  static Status InvalidArgument(Field field, std::string message) {
    return Status(StatusCode::kInvalidArgument, std::move(message), field);
  }
  static Status Malformed(Field field, std::string message) {
    return Status(StatusCode::kMalformed, std::move(message), field);
  }
  static Status Unsupported(Field field, std::string message) {
    return Status(StatusCode::kUnsupported, std::move(message), field);
  }
  static Status Unsupported(std::string message) {
    return Status(StatusCode::kUnsupported, std::move(message));
  }
  static Status TooLarge(Field field, std::string message) {
    return Status(StatusCode::kTooLarge, std::move(message), field);
  }
  static Status TooLarge(std::string message) {
    return Status(StatusCode::kTooLarge, std::move(message));
  }
  static Status Unavailable(std::string message) {
    return Status(StatusCode::kUnavailable, std::move(message));
  }
  static Status NotFound(std::string message) {
    return Status(StatusCode::kNotFound, std::move(message));
  }
  static Status CorruptData(std::string message) {
    return Status(StatusCode::kCorruptData, std::move(message));
  }
  static Status IoError(std::string message) {
    return Status(StatusCode::kIoError, std::move(message));
  }
  static Status NoSpace(std::string message) {
    return Status(StatusCode::kNoSpace, std::move(message));
  }
  static Status Internal(std::string message) {
    return Status(StatusCode::kInternal, std::move(message));
  }

  // True for the ok Status, which has code kOk and an empty message and field.
  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // The request field or parameter the problem is about; empty when it is about no one field.
  const std::string& field() const { return field_; }
  // "field: message", the message alone when there is no field, and "" for the ok Status.
  std::string ToString() const { return field_.empty() ? message_ : field_ + ": " + message_; }

 private:
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}
  Status(StatusCode code, std::string message, Field field)
      : code_(code), message_(std::move(message)), field_(field.name()) {}

  StatusCode code_ = StatusCode::kOk;
  std::string message_;
  std::string field_;
};

// Either a value or a non-ok Status. Built from an ok Status, a Result is a bug: debug builds
// assert, and release builds hold Status::Internal instead, so an error never reads as success.
// value() of a failed Result is a bug too: debug builds assert, and release builds throw
// std::bad_variant_access (from std::get).
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}                            // NOLINT: implicit by design
  Result(Status status) : v_(error_or_internal(std::move(status))) {}  // NOLINT: implicit by design

  bool ok() const { return std::holds_alternative<T>(v_); }
  // Status::Ok() when ok(); the error otherwise.
  const Status& status() const {
    static const Status kOk;
    return ok() ? kOk : std::get<Status>(v_);
  }
  T& value() & {
    assert(ok());
    return std::get<T>(v_);
  }
  const T& value() const& {
    assert(ok());
    return std::get<T>(v_);
  }
  T&& value() && {
    assert(ok());
    return std::get<T>(std::move(v_));
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  static Status error_or_internal(Status status) {
    assert(!status.ok() && "a Result is made from a value or an error, not from an ok Status");
    if (status.ok())
      return Status::Internal("a Result was made from an ok Status, without a value");
    return status;
  }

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
