#pragma once

// Shared by the system tests: runs a built binary through the shell and captures what it
// prints.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

namespace vantage {
namespace system_test {

struct RunResult {
  int exit_code = -1;  ///< The process's exit code, or -1 when it did not exit normally.
  std::string output;  ///< stdout and stderr, interleaved as written.
};

/// The whole content of a text file ("" when it cannot be read).
inline std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Runs `binary args` with stdout and stderr captured into a per-process log file.
inline RunResult RunBinary(const std::string& binary, const std::string& args) {
  const std::filesystem::path log = std::filesystem::temp_directory_path() /
                                    ("vantage_system_test_" + std::to_string(::getpid()) + ".log");
  const std::string cmd = binary + " " + args + " > " + log.string() + " 2>&1";
  RunResult r;
  const int status = std::system(cmd.c_str());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.output = ReadText(log);
  std::filesystem::remove(log);
  return r;
}

}  // namespace system_test
}  // namespace vantage
