#include "formats/mesh_header.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <vector>

#include "core/common/errors.h"
#include "formats/internal/header_text.h"

namespace vantage {
namespace {

constexpr int kMaxHeaderLines = 100000;

using internal::SplitWords;

// A whole number >= 0 written in decimal digits only, at most `limit`; -1 otherwise.
int64_t WholeNumber(const std::string& text, int64_t limit) {
  if (text.empty() || text.size() > 18) return -1;
  int64_t v = 0;
  for (const char c : text) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return -1;
    v = v * 10 + (c - '0');
  }
  return v <= limit ? v : -1;
}

int PlyTypeBytes(const std::string& type) {
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
  if (type == "int" || type == "uint" || type == "float" || type == "int32" || type == "uint32" ||
      type == "float32") {
    return 4;
  }
  if (type == "double" || type == "float64") return 8;
  return 0;
}

int64_t FileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  return in ? static_cast<int64_t>(in.tellg()) : -1;
}

}  // namespace

void CheckPlyHeader(const std::string& path, int64_t max_points) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the file; check that it exists and is readable");
  const int64_t file_bytes = FileBytes(path);
  std::string line;
  if (!internal::NextHeaderLine(in, path, "PLY", &line) ||
      SplitWords(line) != std::vector<std::string>{"ply"}) {
    throw InputError(path, "not a PLY file: it does not start with a \"ply\" line");
  }
  bool binary = false;
  bool have_format = false;
  struct Element {
    std::string name;
    int64_t count = 0;
    int64_t fixed_bytes = 0;  // Binary bytes per element without list items.
    int64_t values = 0;       // Ascii values per element without list items.
  };
  std::vector<Element> elements;
  for (int n = 2;; ++n) {
    if (n > kMaxHeaderLines || !internal::NextHeaderLine(in, path, "PLY", &line)) {
      throw InputError(path,
                       "PLY header: no end_header line; the file is truncated or not a "
                       "PLY file, export it again");
    }
    const std::vector<std::string> w = SplitWords(line);
    const std::string where = "PLY header line " + std::to_string(n) + ": ";
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "end_header") break;
    if (w[0] == "format") {
      if (w.size() != 3 ||
          (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian")) {
        throw InputError(path, where +
                                   "the format is not ascii, binary_little_endian or "
                                   "binary_big_endian; export it again");
      }
      binary = w[1] != "ascii";
      have_format = true;
    } else if (w[0] == "element") {
      const int64_t limit = w.size() == 3 && w[1] == "face" ? 4 * max_points : max_points;
      const int64_t count = w.size() == 3 ? WholeNumber(w[2], limit) : -1;
      if (count < 0) {
        throw InputError(path, where + "\"" + line.substr(0, 60) +
                                   "\" is not \"element NAME COUNT\" with a count from 0 to " +
                                   std::to_string(limit) + "; export it again or thin the map");
      }
      elements.push_back({w[1], count, 0, 0});
    } else if (w[0] == "property") {
      if (elements.empty()) {
        throw InputError(path, where + "a property before any element; export it again");
      }
      Element& e = elements.back();
      if (w.size() == 5 && w[1] == "list" && e.name != "face" && e.name != "range_grid") {
        // PCL 1.13 asserts (SIGABRT) on a list in the vertex element.
        throw InputError(path, where + "a list property in element \"" + e.name.substr(0, 40) +
                                   "\"; lists (vertex_indices) belong to the face element");
      }
      if (w.size() == 5 && w[1] == "list") {
        const int count_bytes = PlyTypeBytes(w[2]);
        if (count_bytes == 0 || PlyTypeBytes(w[3]) == 0) {
          throw InputError(path, where + "unknown list types \"" + w[2] + " " + w[3] + "\"");
        }
        e.fixed_bytes += count_bytes;
        e.values += 1;
      } else if (w.size() == 3 && PlyTypeBytes(w[1]) > 0) {
        e.fixed_bytes += PlyTypeBytes(w[1]);
        e.values += 1;
      } else {
        throw InputError(path, where + "\"" + line.substr(0, 60) +
                                   "\" is not \"property TYPE NAME\" or \"property list "
                                   "COUNT_TYPE ITEM_TYPE NAME\" with known types");
      }
    } else {
      throw InputError(path, where + "unknown keyword \"" + w[0].substr(0, 40) +
                                 "\"; the header is corrupt, export it again");
    }
  }
  if (!have_format) throw InputError(path, "PLY header: no format line; export it again");
  // The least the data can take: every fixed-size value (binary), two characters a value
  // (ascii: a digit and a separator).
  const int64_t data_bytes = file_bytes - static_cast<int64_t>(in.tellg());
  int64_t need = 0;
  for (const Element& e : elements) {
    need += e.count * (binary ? e.fixed_bytes : 2 * e.values);  // Bounded: counts are capped.
  }
  if (!binary && need > 0) need -= 1;  // No separator after the last value.
  if (data_bytes < need) {
    throw InputError(path, "PLY data is truncated: the header's element counts need at least " +
                               std::to_string(need) + " bytes, the file has " +
                               std::to_string(data_bytes) + "; export it again");
  }
}

void CheckOffHeader(const std::string& path, int64_t max_points) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the file; check that it exists and is readable");
  const int64_t file_bytes = FileBytes(path);
  std::string line;
  std::vector<std::string> words;
  // The keyword: [ST][C][N][4][n]OFF, optionally followed by BINARY and by the counts.
  bool binary = false;
  bool have_keyword = false;
  std::vector<std::string> counts;
  for (int n = 1; counts.size() < 3; ++n) {
    if (n > kMaxHeaderLines || !internal::NextHeaderLine(in, path, "OFF", &line)) {
      throw InputError(path,
                       "OFF header: the file ends before the vertex, face and edge "
                       "counts; export it again");
    }
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    words = SplitWords(line);
    size_t k = 0;
    if (!have_keyword) {
      if (words.empty()) continue;
      const std::string& key = words[0];
      const size_t off = key.rfind("OFF");
      bool prefix_ok = off != std::string::npos && off + 3 == key.size();
      for (size_t i = 0; prefix_ok && i < off; ++i) prefix_ok = std::strchr("STCN4n", key[i]);
      if (!prefix_ok) {
        throw InputError(path, "not an OFF file: the first line is \"" + line.substr(0, 40) +
                                   "\", not OFF; export the mesh again");
      }
      have_keyword = true;
      k = 1;
      if (k < words.size() && words[k] == "BINARY") {
        binary = true;
        ++k;
      }
    }
    for (; k < words.size() && counts.size() < 3; ++k) counts.push_back(words[k]);
  }
  const int64_t vertices = WholeNumber(counts[0], max_points);
  const int64_t faces = WholeNumber(counts[1], 4 * max_points);
  const int64_t edges = WholeNumber(counts[2], int64_t{1} << 40);
  if (vertices < 0 || faces < 0 || edges < 0) {
    throw InputError(path, "OFF header: the counts \"" + counts[0] + " " + counts[1] + " " +
                               counts[2] + "\" are not whole numbers (vertices up to " +
                               std::to_string(max_points) + ", faces up to " +
                               std::to_string(4 * max_points) + "); export the mesh again");
  }
  const int64_t data_bytes = file_bytes - static_cast<int64_t>(in.tellg());
  // The least: three coordinates a vertex and a vertex count a face (binary: 4 bytes each;
  // ascii: a digit and a separator each).
  const int64_t need = binary ? 4 * (3 * vertices + faces) : 2 * (3 * vertices + faces) - 1;
  if (data_bytes < need) {
    throw InputError(path, "OFF data is truncated: " + std::to_string(vertices) + " vertices and " +
                               std::to_string(faces) + " faces need at least " +
                               std::to_string(need) + " bytes, the file has " +
                               std::to_string(data_bytes) + "; export the mesh again");
  }
}

OffMesh ReadOffFile(const std::string& path, int64_t max_points) {
  CheckOffHeader(path, max_points);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the file; check that it exists and is readable");
  std::string line;
  int line_number = 0;
  // The next line's numbers, comments and blank lines skipped; false at the end.
  std::vector<std::string> words;
  auto next = [&]() {
    while (internal::NextHeaderLine(in, path, "OFF", &line)) {
      ++line_number;
      const size_t hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      words = SplitWords(line);
      if (!words.empty()) return true;
    }
    return false;
  };
  next();  // The keyword line (CheckOffHeader accepted it).
  const std::string key = words[0];
  if (key.find('4') != std::string::npos || key.find('n') != std::string::npos ||
      (words.size() > 1 && words[1] == "BINARY")) {
    throw InputError(path, "OFF variant \"" + line.substr(0, 40) +
                               "\" is not supported (4D, nOFF or BINARY); save the mesh as ascii "
                               "OFF, PLY or OBJ");
  }
  std::vector<std::string> counts(words.begin() + 1, words.end());
  while (counts.size() < 3) {
    next();
    counts.insert(counts.end(), words.begin(), words.end());
  }
  const int64_t vertices = WholeNumber(counts[0], max_points);
  const int64_t faces = WholeNumber(counts[1], 4 * max_points);
  OffMesh mesh;
  mesh.points.reserve(static_cast<size_t>(vertices));
  mesh.faces.reserve(static_cast<size_t>(faces));
  const std::string at = " (line ";
  for (int64_t v = 0; v < vertices; ++v) {
    if (!next()) {
      throw InputError(path, "OFF data is truncated: " + std::to_string(vertices) +
                                 " vertices in the header, " + std::to_string(v) +
                                 " in the file; export the mesh again");
    }
    std::array<double, 3> p{};
    for (int k = 0; k < 3; ++k) {
      char* end = nullptr;
      const double x =
          k < static_cast<int>(words.size()) ? std::strtod(words[k].c_str(), &end) : 0.0;
      if (k >= static_cast<int>(words.size()) || *end != '\0' || !std::isfinite(x)) {
        throw InputError(path, "OFF vertex " + std::to_string(v) + at +
                                   std::to_string(line_number) +
                                   ") does not start with three finite coordinates");
      }
      p[static_cast<size_t>(k)] = x;
    }
    mesh.points.push_back(p);
  }
  constexpr int64_t kMaxFaceCorners = 1000000;
  for (int64_t f = 0; f < faces; ++f) {
    if (!next()) {
      throw InputError(path, "OFF data is truncated: " + std::to_string(faces) +
                                 " faces in the header, " + std::to_string(f) +
                                 " in the file; export the mesh again");
    }
    const int64_t n = WholeNumber(words[0], kMaxFaceCorners);
    if (n < 1 || static_cast<int64_t>(words.size()) < n + 1) {
      throw InputError(path, "OFF face " + std::to_string(f) + at + std::to_string(line_number) +
                                 ") must be a vertex count from 1 to 10^6 and that many "
                                 "vertex indices");
    }
    std::vector<int64_t> face;
    face.reserve(static_cast<size_t>(n));
    for (int64_t k = 1; k <= n; ++k) {
      const int64_t index = WholeNumber(words[static_cast<size_t>(k)], vertices - 1);
      if (index < 0) {
        throw InputError(path, "OFF face " + std::to_string(f) + at + std::to_string(line_number) +
                                   ") refers to vertex \"" +
                                   words[static_cast<size_t>(k)].substr(0, 20) +
                                   "\", not one of 0.." + std::to_string(vertices - 1) +
                                   "; the file is corrupt");
      }
      face.push_back(index);
    }
    mesh.faces.push_back(std::move(face));
  }
  return mesh;
}

}  // namespace vantage
