#pragma once

#include <cstddef>
#include <string>

namespace vantage {

/// The value of `values` whose name_of() is `name`; false (and `out` untouched) when none is.
/// With a name function next to each enum, this is the one parser of enum names the CLI and the
/// file readers share.
template <typename Enum, size_t N>
bool ParseByName(const std::string& name, const Enum (&values)[N], const char* (*name_of)(Enum),
                 Enum* out) {
  for (Enum value : values) {
    if (name == name_of(value)) {
      *out = value;
      return true;
    }
  }
  return false;
}

/// The names of `values`, "a | b | c", for help texts and error messages.
template <typename Enum, size_t N>
std::string JoinNames(const Enum (&values)[N], const char* (*name_of)(Enum)) {
  std::string out;
  for (Enum value : values) out += (out.empty() ? "" : " | ") + std::string(name_of(value));
  return out;
}

}  // namespace vantage
