#pragma once

#include <string>

namespace vantage {

/// SHA-256 (FIPS 180-4) of `bytes`, as 64 lower-case hexadecimal digits.
/// Used to record the exact input map in a mission file, so a mission can be traced back to
/// the map it was planned on.
std::string Sha256Hex(const std::string& bytes);

/// SHA-256 of the whole content of the file at `path`, as 64 lower-case hexadecimal digits.
/// The file is read in blocks, so its size is not limited by memory.
/// Throws InputError(path, ...) when the file cannot be opened or read.
std::string Sha256OfFile(const std::string& path);

}  // namespace vantage
