// Status and StatusOr: error results with a code and a one-line message.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace ibr {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,  // the caller passed something malformed
  kNotFound,         // a file or item does not exist
  kUnsupported,      // well-formed, but not something we handle (4D, RGB, ...)
  kCorrupt,          // data is damaged or inconsistent
  kTooLarge,         // a size or count beyond what we accept (refused before allocating)
  kNeedMoreBytes,    // streaming: the input ended early
  kIoError,          // the operating system refused a read or write
  kInternal,         // a bug: something that must never happen
};

const char* StatusCodeName(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}
  static Status Ok() { return {}; }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // "code: message", for printing on one line.
  std::string ToString() const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

template <typename T>
class [[nodiscard]] StatusOr {
 public:
  StatusOr(T value) : value_(std::move(value)) {}          // NOLINT: implicit by design
  StatusOr(Status status) : status_(std::move(status)) {}  // NOLINT: implicit by design
  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }
  T& value() & { return *value_; }
  const T& value() const& { return *value_; }
  T&& value() && { return std::move(*value_); }
  T* operator->() { return &*value_; }
  const T* operator->() const { return &*value_; }
  T& operator*() { return *value_; }

 private:
  Status status_;
  std::optional<T> value_;
};

#define IBR_RETURN_IF_ERROR(expr) \
  do {                            \
    ::ibr::Status _st = (expr);   \
    if (!_st.ok()) return _st;    \
  } while (0)

// `lhs = value of expr`, or return expr's status: IBR_ASSIGN_OR_RETURN(auto v, Load(path));
#define IBR_ASSIGN_OR_RETURN(lhs, expr) \
  IBR_ASSIGN_OR_RETURN_IMPL(IBR_STATUS_CONCAT(_statusOr, __LINE__), lhs, expr)
#define IBR_STATUS_CONCAT(a, b) IBR_STATUS_CONCAT_INNER(a, b)
#define IBR_STATUS_CONCAT_INNER(a, b) a##b
#define IBR_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                              \
  if (!tmp.ok()) return tmp.status();             \
  lhs = std::move(tmp).value()

}  // namespace ibr
