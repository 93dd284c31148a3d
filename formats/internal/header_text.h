#pragma once
// Reading the text headers of map files (PCD, PLY, OFF) before their own readers see them.

#include <istream>
#include <string>
#include <vector>

namespace vantage::internal {

/// The next line of `in`, without its "\n" or "\r\n"; false at the end of the file (nothing
/// read). Throws InputError(path, "not a <format> file: ...") on a line longer than 64 KiB.
bool NextHeaderLine(std::istream& in, const std::string& path, const char* format,
                    std::string* line);

/// The blank-separated words of `line`.
std::vector<std::string> SplitWords(const std::string& line);

}  // namespace vantage::internal
