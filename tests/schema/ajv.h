#pragma once
// Runs ajv-cli, the independent JSON Schema validator pinned in tests/schema/package-lock.json
// (installed by scripts/install-node-deps.sh), on files, and reads its verdict per file.

#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/system/run_binary.h"

namespace vantage {
namespace schema_test {

inline std::string AjvPath() {
  return std::string(VANTAGE_SOURCE_DIR) + "/tests/schema/node_modules/.bin/ajv";
}

/// "" when ajv can run; else why not.
inline std::string AjvUnavailableReason() {
  if (!std::filesystem::exists(AjvPath()))
    return AjvPath() + " is missing; run scripts/install-node-deps.sh (needs node and npm)";
  if (std::system("node --version > /dev/null 2>&1") != 0) return "node is not installed";
  return "";
}

/// CI must run the schema tests: there a missing validator is a failure, elsewhere a skip.
inline bool InCi() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

struct AjvResult {
  int exit_code = -1;
  std::string output;
  /// file -> true (valid) / false (invalid); files ajv did not report are absent.
  std::map<std::string, bool> valid;
};

/// Validates every file against `schema` (draft 2020-12, strict mode) in one ajv run.
inline AjvResult AjvValidate(const std::string& schema, const std::vector<std::string>& files) {
  std::string args = "validate --spec=draft2020 --strict=true --errors=line -s '" + schema + "'";
  for (const auto& f : files) args += " -d '" + f + "'";
  const system_test::RunResult r = system_test::RunBinary(AjvPath(), args);
  AjvResult out;
  out.exit_code = r.exit_code;
  out.output = r.output;
  std::istringstream lines(r.output);
  std::string line;
  while (std::getline(lines, line)) {
    for (const auto& f : files) {
      if (line == f + " valid") out.valid[f] = true;
      if (line == f + " invalid") out.valid[f] = false;
    }
  }
  return out;
}

}  // namespace schema_test
}  // namespace vantage

// Skips (locally) or fails (CI=true) the current test when ajv cannot run.
#define VANTAGE_REQUIRE_AJV()                                               \
  do {                                                                      \
    const std::string why = ::vantage::schema_test::AjvUnavailableReason(); \
    if (!why.empty()) {                                                     \
      if (::vantage::schema_test::InCi())                                   \
        FAIL() << "the schema validator is required in CI: " << why;        \
      GTEST_SKIP() << why;                                                  \
    }                                                                       \
  } while (0)
