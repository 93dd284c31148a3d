#pragma once
// Shared by the fuzz harnesses: the readers take paths, so each input goes to a file first.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace vantage::fuzz {

/// Writes the input to one reused file named "input<extension>" in a per-process folder under
/// the temporary directory ($TMPDIR, else /tmp) and returns its path.
inline std::string WriteInput(const uint8_t* data, size_t size, const std::string& extension) {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d =
        std::filesystem::temp_directory_path() / ("vantage_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  const std::filesystem::path p = dir / ("input" + extension);
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return p.string();
}

}  // namespace vantage::fuzz
