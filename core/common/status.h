#pragma once

#include <string>
#include <utility>

namespace vantage {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,  ///< An option or input value is out of its valid range.
  kNotFound,         ///< A file, segment or viewpoint that was asked for does not exist.
  kInfeasible,       ///< The problem has no solution under the given constraints.
  kTimeout,          ///< A time budget ran out before a result was found.
  kInternal,         ///< A bug: an invariant of ours does not hold.
};

const char* StatusCodeName(StatusCode code);

/// The result of an operation that can fail without it being a programming error.
/// Modelled on absl::Status: cheap when OK, carries a human-readable message otherwise.
class Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }
  static Status InvalidArgument(std::string message) {
    return Status(StatusCode::kInvalidArgument, std::move(message));
  }
  static Status Infeasible(std::string message) {
    return Status(StatusCode::kInfeasible, std::move(message));
  }
  static Status NotFound(std::string message) {
    return Status(StatusCode::kNotFound, std::move(message));
  }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

  /// "OK" or "<code name>: <message>".
  std::string ToString() const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

}  // namespace vantage
