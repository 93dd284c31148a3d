#pragma once

// Shared by the system tests: worlds made of axis-aligned boxes, written as the ASCII PLY
// meshes and scenario files that the real binaries read.

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace vantage {
namespace system_test {

/// Writes `text` to `path` (replacing it).
inline void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

/// An axis-aligned box given by its (min, max) corners, metres.
struct Box {
  double x0, y0, z0, x1, y1, z1;
};

/// An ASCII PLY mesh of the boxes, each a closed box wound outwards.
inline std::string BoxesPly(const std::vector<Box>& boxes) {
  std::ostringstream v, f;
  int base = 0;
  for (const Box& b : boxes) {
    for (int i = 0; i < 8; ++i) {
      v << ((i & 1) ? b.x1 : b.x0) << ' ' << ((i & 2) ? b.y1 : b.y0) << ' '
        << ((i & 4) ? b.z1 : b.z0) << '\n';
    }
    // Two triangles per face, wound outwards.
    const int faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                              {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
    for (const auto& t : faces) {
      f << "3 " << base + t[0] << ' ' << base + t[1] << ' ' << base + t[2] << '\n';
    }
    base += 8;
  }
  std::ostringstream out;
  out << "ply\nformat ascii 1.0\nelement vertex " << base
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face "
      << 12 * boxes.size() << "\nproperty list uchar int vertex_indices\nend_header\n"
      << v.str() << f.str();
  return out.str();
}

}  // namespace system_test
}  // namespace vantage
