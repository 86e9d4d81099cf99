#pragma once

#include <optional>
#include <string>
#include <utility>

namespace flotilla {

// What kind of failure a Status reports; common/exit_code.h maps kinds to exit codes.
enum class ErrorKind {
  kBadInput,   // a flag, config file, checkpoint or message that is wrong: the user fixes it
  kIo,         // reading or writing a file failed
  kTransport,  // DDS refused a call
  kInternal,   // anything else: the work itself failed
};

// An error is a value at module boundaries: ok, or a one-line message saying what is wrong
// and the kind of failure.
class Status {
 public:
  Status() = default;
  static Status Ok() { return Status(); }
  static Status BadInput(std::string message) { return {ErrorKind::kBadInput, std::move(message)}; }
  static Status Io(std::string message) { return {ErrorKind::kIo, std::move(message)}; }
  static Status Transport(std::string message) {
    return {ErrorKind::kTransport, std::move(message)};
  }
  static Status Error(std::string message) { return {ErrorKind::kInternal, std::move(message)}; }

  bool ok() const { return !message_.has_value(); }
  ErrorKind kind() const { return kind_; }
  // The one-line reason; empty when ok().
  const std::string& message() const {
    static const std::string kEmpty;
    return message_ ? *message_ : kEmpty;
  }
  // The same kind with `prefix` put before the message (e.g. the file that named it).
  Status Prefixed(const std::string& prefix) const {
    return ok() ? *this : Status(kind_, prefix + *message_);
  }

 private:
  Status(ErrorKind kind, std::string message) : kind_(kind), message_(std::move(message)) {}
  ErrorKind kind_ = ErrorKind::kInternal;
  std::optional<std::string> message_;
};

// A value or the Status that explains why there is none.
template <typename T>
class Result {
 public:
  Result(T value) : value_(std::move(value)) {}          // NOLINT(google-explicit-constructor)
  Result(Status status) : status_(std::move(status)) {}  // NOLINT(google-explicit-constructor)

  bool ok() const { return value_.has_value(); }
  const Status& status() const { return status_; }
  const T& value() const& { return *value_; }
  T& value() & { return *value_; }
  T&& value() && { return std::move(*value_); }

 private:
  std::optional<T> value_;
  Status status_;
};

}  // namespace flotilla
