#pragma once

#include <stdexcept>
#include <string>

namespace vantage {

/// Thrown at the formats and CLI edge when user input is wrong: a file that is missing,
/// malformed or physically implausible, or an option out of range. `file()` names the input
/// (may be empty for command-line options); `what()` says what is wrong and how to fix it.
/// The CLI prints "vantage: error: <file>: <what>" and exits with code 2.
/// Following Drake's policy, this is never used for our own bugs (those are assertions).
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, const std::string& message)
      : std::runtime_error(message), file_(std::move(file)) {}

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

}  // namespace vantage
