#include "formats/internal/header_text.h"

#include <sstream>

#include "core/common/errors.h"

namespace vantage::internal {

bool NextHeaderLine(std::istream& in, const std::string& path, const char* format,
                    std::string* line) {
  constexpr size_t kMaxHeaderLine = 1 << 16;
  line->clear();
  char c = 0;
  bool any = false;
  while (in.get(c)) {
    any = true;
    if (c == '\n') break;
    line->push_back(c);
    if (line->size() > kMaxHeaderLine) {
      throw InputError(path, std::string("not a ") + format +
                                 " file: a header line is longer than 64 KiB; export it again");
    }
  }
  if (!line->empty() && line->back() == '\r') line->pop_back();
  return any;
}

std::vector<std::string> SplitWords(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> words;
  std::string w;
  while (in >> w) words.push_back(w);
  return words;
}

}  // namespace vantage::internal
