#include "formats/pcd_header.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>

#include "core/common/errors.h"
#include "formats/internal/header_text.h"

namespace vantage {
namespace {

constexpr int kMaxFields = 256;

int64_t ParseCount(const std::string& path, const std::string& key, const std::string& text) {
  size_t used = 0;
  long long v = -1;
  try {
    v = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || v < 0) {
    throw InputError(path, "PCD header: " + key + " must be a whole number >= 0, not \"" + text +
                               "\"; export the cloud again");
  }
  return v;
}

// Decodes an LZF block (liblzf's format: a control byte below 32 copies the next control + 1
// bytes; otherwise its top three bits, plus a further byte when they are all set, give a
// length of 2 more than that, and its low five bits with the next byte an offset back into
// the output). Every read and back reference is checked; false on any inconsistency.
bool DecodeLzf(const uint8_t* in, size_t in_size, uint8_t* out, size_t out_size) {
  size_t ip = 0, op = 0;
  while (ip < in_size) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {
      const size_t len = ctrl + 1;
      if (ip + len > in_size || op + len > out_size) return false;
      std::memcpy(out + op, in + ip, len);
      ip += len;
      op += len;
      continue;
    }
    size_t len = ctrl >> 5;
    if (len == 7) {
      if (ip >= in_size) return false;
      len += in[ip++];
    }
    len += 2;
    if (ip >= in_size) return false;
    const size_t back = ((ctrl & 0x1f) << 8) + in[ip++] + 1;
    if (back > op || op + len > out_size) return false;
    for (size_t k = 0; k < len; ++k, ++op) out[op] = out[op - back];  // May overlap.
  }
  return op == out_size;
}

// Parses one ascii value for a field of `type` and `size` into `out` (little-endian, as
// binary PCD stores it); false when it is not a number or out of the type's range.
bool StoreAsciiValue(const std::string& token, char type, int size, uint8_t* out) {
  const char* begin = token.c_str();
  char* end = nullptr;
  errno = 0;
  if (type == 'F') {
    const double v = std::strtod(begin, &end);
    if (end == begin || *end != '\0') return false;
    if (size == 4) {
      const float f = static_cast<float>(v);
      std::memcpy(out, &f, 4);
    } else if (size == 8) {
      std::memcpy(out, &v, 8);
    } else {
      return false;
    }
    return true;
  }
  if (type == 'I') {
    const long long v = std::strtoll(begin, &end, 10);
    if (end == begin || *end != '\0' || errno == ERANGE) return false;
    const long long lo =
        size == 8 ? std::numeric_limits<long long>::min() : -(1LL << (8 * size - 1));
    const long long hi =
        size == 8 ? std::numeric_limits<long long>::max() : (1LL << (8 * size - 1)) - 1;
    if (v < lo || v > hi) return false;
    std::memcpy(out, &v, static_cast<size_t>(size));  // Little-endian: the low bytes.
    return true;
  }
  if (token[0] == '-') return false;
  const unsigned long long v = std::strtoull(begin, &end, 10);
  if (end == begin || *end != '\0' || errno == ERANGE) return false;
  if (size < 8 && v > (1ULL << (8 * size)) - 1) return false;
  std::memcpy(out, &v, static_cast<size_t>(size));
  return true;
}

}  // namespace

PcdHeader CheckPcdFile(const std::string& path, int64_t max_points) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the file; check that it exists and is readable");
  in.seekg(0, std::ios::end);
  const int64_t file_bytes = static_cast<int64_t>(in.tellg());
  in.seekg(0, std::ios::beg);

  // The keys in the order PCL writes and requires them; VERSION, COUNT and VIEWPOINT may be
  // missing.
  static const char* const kOrder[] = {"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                       "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
  constexpr int kKeys = sizeof(kOrder) / sizeof(kOrder[0]);
  PcdHeader h;
  int last = -1;
  bool seen[kKeys] = {};
  std::string line;
  int line_number = 0;
  while (true) {
    if (!internal::NextHeaderLine(in, path, "PCD", &line)) {
      throw InputError(path, "not a PCD file: the header ends before its DATA line (" +
                                 std::to_string(line_number) +
                                 " lines read); export the cloud as PCD again");
    }
    ++line_number;
    const std::vector<std::string> w = internal::SplitWords(line);
    if (w.empty() || w[0][0] == '#') continue;
    int key = -1;
    for (int k = 0; k < kKeys; ++k) {
      if (w[0] == kOrder[k]) key = k;
    }
    if (key < 0) {
      throw InputError(path, "not a PCD file: line " + std::to_string(line_number) +
                                 " starts with \"" + w[0].substr(0, 40) +
                                 "\", not a PCD header keyword; export the cloud as PCD again");
    }
    if (key <= last || seen[key]) {
      throw InputError(path, std::string("PCD header: ") + kOrder[key] + " on line " +
                                 std::to_string(line_number) +
                                 " is out of order or repeated; export the cloud again");
    }
    seen[key] = true;
    last = key;
    const std::string name = kOrder[key];
    const std::vector<std::string> args(w.begin() + 1, w.end());
    if (name != "VERSION" && name != "VIEWPOINT" && args.empty()) {
      throw InputError(path, "PCD header: " + name + " has no value; export the cloud again");
    }
    if (static_cast<int>(args.size()) > kMaxFields) {
      throw InputError(path, "PCD header: " + name + " lists more than " +
                                 std::to_string(kMaxFields) + " entries");
    }
    if (name == "FIELDS") {
      h.fields = args;
    } else if (name == "SIZE") {
      for (const std::string& a : args) {
        const int64_t s = ParseCount(path, "SIZE", a);
        if (s != 1 && s != 2 && s != 4 && s != 8) {
          throw InputError(path, "PCD header: SIZE " + a + " is not 1, 2, 4 or 8 bytes");
        }
        h.sizes.push_back(static_cast<int>(s));
      }
    } else if (name == "TYPE") {
      for (const std::string& a : args) {
        if (a.size() != 1 || std::strchr("IUF", a[0]) == nullptr) {
          throw InputError(path, "PCD header: TYPE \"" + a.substr(0, 20) + "\" is not I, U or F");
        }
        h.types.push_back(a[0]);
      }
    } else if (name == "COUNT") {
      for (const std::string& a : args) {
        const int64_t n = ParseCount(path, "COUNT", a);
        if (n < 1 || n > (1 << 20)) {
          throw InputError(path, "PCD header: COUNT " + a +
                                     " is out of range (1 to 1048576 elements per field)");
        }
        h.counts.push_back(static_cast<int>(n));
      }
    } else if (name == "WIDTH") {
      h.width = ParseCount(path, "WIDTH", args[0]);
    } else if (name == "HEIGHT") {
      h.height = ParseCount(path, "HEIGHT", args[0]);
    } else if (name == "POINTS") {
      h.points = ParseCount(path, "POINTS", args[0]);
    } else if (name == "DATA") {
      h.data = args[0];
      break;
    }
  }
  h.data_offset = static_cast<int64_t>(in.tellg());
  for (const char* required : {"FIELDS", "SIZE", "TYPE", "WIDTH", "HEIGHT"}) {
    for (int k = 0; k < kKeys; ++k) {
      if (std::strcmp(kOrder[k], required) == 0 && !seen[k]) {
        throw InputError(path, std::string("PCD header: no ") + required +
                                   " line before DATA; export the cloud again");
      }
    }
  }
  if (h.counts.empty()) h.counts.assign(h.fields.size(), 1);
  if (h.sizes.size() != h.fields.size() || h.types.size() != h.fields.size() ||
      h.counts.size() != h.fields.size()) {
    throw InputError(path, "PCD header: FIELDS lists " + std::to_string(h.fields.size()) +
                               " fields but SIZE " + std::to_string(h.sizes.size()) + ", TYPE " +
                               std::to_string(h.types.size()) + " and COUNT " +
                               std::to_string(h.counts.size()) + "; export the cloud again");
  }
  if (h.width > max_points || h.height > max_points || h.points > max_points) {
    throw InputError(path,
                     "PCD header: " + std::to_string(std::max({h.width, h.height, h.points})) +
                         " points, more than the " + std::to_string(max_points) +
                         " this reader takes; thin the cloud (e.g. a voxel grid filter)");
  }
  if (!seen[8]) h.points = h.width * h.height;  // POINTS is optional in v0.6.
  if (h.width * h.height != h.points) {
    throw InputError(path, "PCD header: WIDTH " + std::to_string(h.width) + " * HEIGHT " +
                               std::to_string(h.height) + " is not POINTS " +
                               std::to_string(h.points) + "; export the cloud again");
  }
  for (size_t i = 0; i < h.fields.size(); ++i) {
    h.point_bytes += static_cast<int64_t>(h.sizes[i]) * h.counts[i];
  }
  const int64_t left = file_bytes - h.data_offset;
  if (h.data == "ascii") return h;  // PCL checks each line.
  // Guarded against overflow: points <= max_points, point_bytes <= 256 * 8 * 2^20.
  const int64_t want = h.points * h.point_bytes;
  if (h.data == "binary") {
    if (left < want) {
      throw InputError(path, "PCD data is truncated: POINTS " + std::to_string(h.points) + " * " +
                                 std::to_string(h.point_bytes) + " bytes need " +
                                 std::to_string(want) + " bytes, the file has " +
                                 std::to_string(left) + "; export the cloud again");
    }
    return h;
  }
  if (h.data == "binary_compressed") {
    uint32_t sizes[2] = {0, 0};
    if (left < 8 || !in.read(reinterpret_cast<char*>(sizes), sizeof(sizes))) {
      throw InputError(path,
                       "PCD data is truncated: binary_compressed data needs its two size "
                       "words; export the cloud again");
    }
    if (static_cast<int64_t>(sizes[0]) > left - 8) {
      throw InputError(path, "PCD data is truncated: the compressed block claims " +
                                 std::to_string(sizes[0]) + " bytes, the file has " +
                                 std::to_string(left - 8) + "; export the cloud again");
    }
    if (static_cast<int64_t>(sizes[1]) != want) {
      throw InputError(path, "PCD data: the uncompressed size " + std::to_string(sizes[1]) +
                                 " is not POINTS * point size = " + std::to_string(want) +
                                 " bytes; export the cloud again");
    }
    return h;
  }
  throw InputError(path, "PCD header: DATA \"" + h.data.substr(0, 40) +
                             "\" is not ascii, binary or binary_compressed");
}

PcdData ReadPcdFile(const std::string& path, int64_t max_points) {
  PcdData d;
  d.header = CheckPcdFile(path, max_points);
  const PcdHeader& h = d.header;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the file; check that it exists and is readable");
  in.seekg(h.data_offset);
  const size_t want = static_cast<size_t>(h.points * h.point_bytes);
  d.records.assign(want, 0);
  if (h.data == "binary") {
    if (want > 0 &&
        !in.read(reinterpret_cast<char*>(d.records.data()), static_cast<std::streamsize>(want))) {
      throw InputError(path, "PCD data is truncated; export the cloud again");
    }
    return d;
  }
  if (h.data == "binary_compressed") {
    uint32_t sizes[2] = {0, 0};
    in.read(reinterpret_cast<char*>(sizes), sizeof(sizes));
    std::vector<uint8_t> packed(sizes[0]);
    if (!in || (sizes[0] > 0 && !in.read(reinterpret_cast<char*>(packed.data()), sizes[0]))) {
      throw InputError(path, "PCD data is truncated; export the cloud again");
    }
    std::vector<uint8_t> by_field(want);
    if (want > 0 && !DecodeLzf(packed.data(), packed.size(), by_field.data(), want)) {
      throw InputError(path,
                       "PCD binary_compressed data does not decode (corrupt LZF block); "
                       "export the cloud again");
    }
    // Field by field (all x, then all y, ...) into one record per point.
    size_t field_offset = 0;
    for (size_t f = 0; f < h.fields.size(); ++f) {
      const size_t bytes = static_cast<size_t>(h.sizes[f]) * h.counts[f];
      const uint8_t* from = by_field.data() + field_offset * static_cast<size_t>(h.points);
      for (int64_t p = 0; p < h.points; ++p) {
        std::memcpy(d.records.data() + p * h.point_bytes + field_offset, from + p * bytes, bytes);
      }
      field_offset += bytes;
    }
    return d;
  }
  // ascii: values separated by blanks, points one after the other.
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  size_t at = 0;
  auto next_token = [&](std::string* token) {
    while (at < text.size() && std::isspace(static_cast<unsigned char>(text[at]))) ++at;
    const size_t start = at;
    while (at < text.size() && !std::isspace(static_cast<unsigned char>(text[at]))) ++at;
    token->assign(text, start, at - start);
    return at > start;
  };
  std::string token;
  for (int64_t p = 0; p < h.points; ++p) {
    uint8_t* record = d.records.data() + p * h.point_bytes;
    for (size_t f = 0; f < h.fields.size(); ++f) {
      for (int c = 0; c < h.counts[f]; ++c) {
        if (!next_token(&token)) {
          throw InputError(path, "PCD data is truncated: POINTS says " + std::to_string(h.points) +
                                     ", the data ends in point " + std::to_string(p + 1) +
                                     "; export the cloud again");
        }
        if (!StoreAsciiValue(token, h.types[f], h.sizes[f], record)) {
          throw InputError(path, "PCD data: \"" + token.substr(0, 40) + "\" in point " +
                                     std::to_string(p + 1) + " is not a valid value of field " +
                                     h.fields[f] + " (TYPE " + h.types[f] + ", SIZE " +
                                     std::to_string(h.sizes[f]) + "); export the cloud again");
        }
        record += h.sizes[f];
      }
    }
  }
  if (next_token(&token)) {
    throw InputError(path, "PCD data has more values than POINTS " + std::to_string(h.points) +
                               " points of " + std::to_string(h.fields.size()) +
                               " fields; check POINTS and FIELDS");
  }
  return d;
}

}  // namespace vantage
