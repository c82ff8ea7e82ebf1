#pragma once

// Errors at a boundary (files, configs, datasets, maps, devices): a Status or an Expected<T> whose
// message names the file, the field and what was expected. Broken invariants are bugs and use
// LONGMAP_CHECK (check.h) instead; algorithmic outcomes are enums or result structs.

#include <optional>
#include <string>
#include <utility>
#include <variant>

#include "shared/core/check.h"

namespace longmap::core {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,    // a value out of range or of the wrong type
  kNotFound,           // a file, key, topic or id that does not exist
  kIoError,            // the OS refused a read, write, rename or fsync
  kParseError,         // text or binary that does not follow its format
  kCorrupt,            // a checksum or structural check failed
  kUnsupported,        // a version, model or format we do not handle
  kFailedPrecondition  // a call in the wrong state
};

const char* StatusCodeName(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;  // ok
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {
    LONGMAP_CHECK(code != StatusCode::kOk, "an error Status needs an error code");
  }
  static Status Ok() { return {}; }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // "parse error: file.csv:12: field 'timestamp': expected an integer, got 'abc'".
  std::string ToString() const;

  // Returns this status with `context` prepended to the message ("loading map: " + message).
  Status WithContext(const std::string& context) const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status InvalidArgument(std::string m) { return {StatusCode::kInvalidArgument, std::move(m)}; }
inline Status NotFound(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
inline Status IoError(std::string m) { return {StatusCode::kIoError, std::move(m)}; }
inline Status ParseError(std::string m) { return {StatusCode::kParseError, std::move(m)}; }
inline Status Corrupt(std::string m) { return {StatusCode::kCorrupt, std::move(m)}; }
inline Status Unsupported(std::string m) { return {StatusCode::kUnsupported, std::move(m)}; }
inline Status FailedPrecondition(std::string m) {
  return {StatusCode::kFailedPrecondition, std::move(m)};
}

// A value or the Status that explains why there is none.
template <typename T>
class [[nodiscard]] Expected {
 public:
  Expected(T value) : data_(std::move(value)) {}  // NOLINT: implicit by design
  Expected(Status status) : data_(std::move(status)) {  // NOLINT: implicit by design
    LONGMAP_CHECK(!std::get<Status>(data_).ok(), "Expected<T> built from an ok Status");
  }

  bool ok() const { return std::holds_alternative<T>(data_); }
  explicit operator bool() const { return ok(); }

  const Status& status() const {
    static const Status kOk;
    return ok() ? kOk : std::get<Status>(data_);
  }
  T& value() & {
    LONGMAP_CHECK(ok(), "value() of a failed Expected: " + status().ToString());
    return std::get<T>(data_);
  }
  const T& value() const& {
    LONGMAP_CHECK(ok(), "value() of a failed Expected: " + status().ToString());
    return std::get<T>(data_);
  }
  // By value, not T&&: `for (auto& x : Load().value())` would otherwise iterate a destroyed
  // temporary (range-for extends the lifetime of a prvalue, not of a reference into one).
  T value() && {
    LONGMAP_CHECK(ok(), "value() of a failed Expected: " + status().ToString());
    return std::get<T>(std::move(data_));
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::variant<T, Status> data_;
};

}  // namespace longmap::core

#define LONGMAP_STATUS_CONCAT_INNER(a, b) a##b
#define LONGMAP_STATUS_CONCAT(a, b) LONGMAP_STATUS_CONCAT_INNER(a, b)

// Returns the Status of `expr` from the enclosing function when it is an error.
#define LONGMAP_RETURN_IF_ERROR(expr)               \
  do {                                              \
    ::longmap::core::Status _longmap_status = (expr); \
    if (!_longmap_status.ok()) return _longmap_status; \
  } while (0)

// LONGMAP_ASSIGN_OR_RETURN(auto x, Function()): declares x from an Expected or returns its Status.
#define LONGMAP_ASSIGN_OR_RETURN(lhs, expr) \
  LONGMAP_ASSIGN_OR_RETURN_IMPL(LONGMAP_STATUS_CONCAT(_longmap_expected_, __LINE__), lhs, expr)
#define LONGMAP_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                                  \
  if (!tmp.ok()) return tmp.status();                 \
  lhs = std::move(tmp).value()
