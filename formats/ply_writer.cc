#include "formats/ply_writer.h"

#include <cmath>
#include <cstdint>
#include <cstring>

namespace vantage {
namespace {

template <typename T>
void AppendLittleEndian(std::string* bytes, T value) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));  // x86-64 and ARM64 are little-endian
  bytes->append(raw, sizeof(T));
}

// Rounds to micrometres and turns -0 into 0.
float Snap(double value) {
  double snapped = std::round(value * 1e6) / 1e6;
  if (snapped == 0.0) snapped = 0.0;
  return static_cast<float>(snapped);
}

// The start of a binary PLY header up to the x, y, z vertex properties.
std::string HeaderStart(const std::vector<std::string>& comments, size_t vertex_count) {
  std::string header = "ply\nformat binary_little_endian 1.0\n";
  for (const std::string& comment : comments) header += "comment " + comment + "\n";
  header += "element vertex " + std::to_string(vertex_count) + "\n";
  header += "property float x\nproperty float y\nproperty float z\n";
  return header;
}

}  // namespace

std::string MeshToBinaryPly(const std::vector<Eigen::Vector3d>& vertices_W,
                            const std::vector<Eigen::Vector3i>& triangles,
                            const std::vector<std::string>& comments) {
  std::string bytes = HeaderStart(comments, vertices_W.size());
  bytes += "element face " + std::to_string(triangles.size()) + "\n";
  bytes += "property list uchar int vertex_indices\nend_header\n";
  bytes.reserve(bytes.size() + 12 * vertices_W.size() + 13 * triangles.size());
  for (const Eigen::Vector3d& v : vertices_W) {
    for (int axis = 0; axis < 3; ++axis) AppendLittleEndian(&bytes, Snap(v[axis]));
  }
  for (const Eigen::Vector3i& t : triangles) {
    AppendLittleEndian(&bytes, uint8_t{3});
    for (int k = 0; k < 3; ++k) AppendLittleEndian(&bytes, static_cast<int32_t>(t[k]));
  }
  return bytes;
}

std::string CloudToBinaryPly(const std::vector<Eigen::Vector3d>& points_W,
                             const std::vector<Eigen::Vector3d>& normals,
                             const std::vector<std::string>& comments) {
  std::string bytes = HeaderStart(comments, points_W.size());
  bytes += "property float nx\nproperty float ny\nproperty float nz\nend_header\n";
  for (size_t i = 0; i < points_W.size(); ++i) {
    for (int axis = 0; axis < 3; ++axis) AppendLittleEndian(&bytes, Snap(points_W[i][axis]));
    for (int axis = 0; axis < 3; ++axis) AppendLittleEndian(&bytes, Snap(normals[i][axis]));
  }
  return bytes;
}

}  // namespace vantage
