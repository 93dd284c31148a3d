#pragma once

#include <cstdio>
#include <string>

namespace vantage {

/// "text (default v)" for a command-line help line, with v printed by "%g" (the shortest
/// form that reads back as itself to 6 significant digits) and `note` right after it. The
/// CLIs take v from a default-constructed options struct, so the help cannot drift from the
/// defaults that are really used.
inline std::string WithDefault(const std::string& text, double value,
                               const std::string& note = "") {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%g", value);
  return text + " (default " + buffer + note + ")";
}

}  // namespace vantage
