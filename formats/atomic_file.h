#pragma once

#include <string>

namespace vantage {

/// Writes `contents` to `path` through a temporary file in the same directory and a rename,
/// so that readers never see a partial file and a failed run leaves nothing behind.
/// Throws InputError(path, ...) when the directory is not writable.
void WriteFileAtomically(const std::string& path, const std::string& contents);

/// Reads a whole file. Throws InputError(path, ...) when it cannot be read.
std::string ReadFileToString(const std::string& path);

}  // namespace vantage
