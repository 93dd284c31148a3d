#include "formats/atomic_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "core/common/errors.h"

namespace vantage {

void WriteFileAtomically(const std::string& path, const std::string& contents) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      throw InputError(path, std::string("cannot create the output file (") + std::strerror(errno) +
                                 "); check that the directory exists and is writable");
    }
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw InputError(path, "writing failed (disk full?)");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    std::remove(tmp.c_str());
    throw InputError(path, std::string("cannot move the output into place: ") + std::strerror(err));
  }
}

namespace {

namespace fs = std::filesystem;

// The path made absolute and free of "." and "..", with links resolved as far as it exists.
fs::path Resolved(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec) p = fs::absolute(path).lexically_normal();
  return p;
}

bool SameFile(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) {
    const bool same = fs::equivalent(a, b, ec);
    if (!ec) return same;
  }
  return Resolved(a) == Resolved(b);
}

}  // namespace

void RefuseOutputOverInput(const std::string& output_path,
                           const std::vector<std::string>& input_paths, const std::string& option) {
  if (output_path.empty()) return;
  for (const std::string& input : input_paths) {
    if (input.empty() || !SameFile(output_path, input)) continue;
    throw InputError(output_path, "is also an input (" + input +
                                      "); writing it would destroy the input: choose another " +
                                      option);
  }
}

void RefuseMissingOutputFolder(const std::string& output_path, const std::string& option) {
  if (output_path.empty()) return;
  const fs::path folder = fs::path(output_path).parent_path();
  std::error_code ec;
  if (folder.empty() || fs::is_directory(folder, ec)) return;
  throw InputError(output_path, "its folder " + folder.string() +
                                    " does not exist; create it or choose another " + option);
}

void RefuseOutputDirHoldingInput(const std::string& output_dir,
                                 const std::vector<std::string>& input_paths,
                                 const std::string& option) {
  if (output_dir.empty()) return;
  fs::path dir = Resolved(output_dir);
  if (dir.filename().empty()) dir = dir.parent_path();  // "out/"
  for (const std::string& input : input_paths) {
    if (input.empty()) continue;
    const fs::path in = Resolved(input);
    // `in` lies inside `dir` when `dir` is a prefix of it, element by element.
    auto d = dir.begin();
    auto i = in.begin();
    for (; d != dir.end() && i != in.end() && *d == *i; ++d, ++i) {
    }
    if (d == dir.end()) {
      throw InputError(output_dir, "holds an input (" + input +
                                       "), and the output replaces the whole folder: choose "
                                       "another " +
                                       option + " or move the input out of it");
    }
  }
}

std::string ReadFileToString(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(path, "is a folder, not a file; give the file's path");
  }
  // Missions, scenarios and configs: a mission of 10^6 viewpoints is about 300 MB of JSON and
  // would take gigabytes to parse (issue 15: "a mission with 10^7 viewpoints").
  constexpr uintmax_t kMaxTextFileBytes = uintmax_t{512} << 20;
  const uintmax_t bytes = std::filesystem::file_size(path, ec);
  if (!ec && bytes > kMaxTextFileBytes) {
    throw InputError(path, "is " + std::to_string(bytes >> 20) +
                               " MB; Vantage's JSON files are at most 512 MB (a mission of "
                               "about 10^6 viewpoints): split the mission, or check the path");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the file: " + std::string(std::strerror(errno)));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace vantage
