// peakcast — errors as values (STYLE.md "Errors").
//
// Library functions that can fail on user input return Status or Expected<T>. The message
// names the file and the field ("scene.json: camera.fov_deg: must lie in (0, 180), got 190")
// and the code tells the CLI which documented exit code to use.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace peakcast {

/// Exit codes of the `peakcast` CLI; the error code of a Status maps onto them.
enum class ErrorCode : int {
  kOk = 0,
  kFailure = 1,   ///< anything that is not the user's input: I/O failure, internal error
  kBadInput = 2,  ///< malformed scene, unknown key, bad volume, impossible parameter
  kInterrupted = 130,  ///< stopped by SIGINT/SIGTERM (the CLI exits 128 + the signal: 130, 143)
};

class Status {
 public:
  Status() = default;
  static Status ok() { return Status(); }
  static Status badInput(std::string message) { return Status(ErrorCode::kBadInput, std::move(message)); }
  static Status failure(std::string message) { return Status(ErrorCode::kFailure, std::move(message)); }
  /// Stopped by a signal before finishing (src/core/interrupt.h); nothing was written.
  static Status interrupted(std::string message) { return Status(ErrorCode::kInterrupted, std::move(message)); }

  bool isOk() const { return code_ == ErrorCode::kOk; }
  explicit operator bool() const { return isOk(); }
  ErrorCode code() const { return code_; }
  int exitCode() const { return static_cast<int>(code_); }
  const std::string& message() const { return message_; }

 private:
  Status(ErrorCode code, std::string message) : code_(code), message_(std::move(message)) {}
  ErrorCode code_ = ErrorCode::kOk;
  std::string message_;
};

/// A value or the Status explaining why there is none.
template <class T>
class Expected {
 public:
  Expected(T value) : v_(std::move(value)) {}
  Expected(Status status) : v_(std::move(status)) {}

  bool hasValue() const { return v_.index() == 0; }
  explicit operator bool() const { return hasValue(); }
  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() { return value(); }
  const T& operator*() const { return value(); }
  const Status& status() const {
    static const Status kOkStatus;
    return hasValue() ? kOkStatus : std::get<1>(v_);
  }

 private:
  std::variant<T, Status> v_;
};

/// Thrown inside parsers and turned into Status::badInput at the API boundary.
struct InputError {
  std::string message;
};

}  // namespace peakcast
