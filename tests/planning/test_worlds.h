#pragma once
// Small worlds built in code for planner tests.

#include <vector>

#include <Eigen/Core>

#include "core/planning/reference_surface.h"

namespace vantage::testing {

/// Appends an axis-aligned closed box (12 triangles, outward normals) to a mesh.
inline void AddBox(ReferenceSurface* mesh, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const int base = static_cast<int>(mesh->points_W.size());
  for (int i = 0; i < 8; ++i) {
    mesh->points_W.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                                i & 4 ? hi.z() : lo.z());
  }
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    mesh->triangles.emplace_back(base + f[0], base + f[1], base + f[2]);
    mesh->triangles.emplace_back(base + f[0], base + f[2], base + f[3]);
  }
}

/// A room of inner size sx x sy with 0.15 m walls of height h, its inner corner at the origin.
inline ReferenceSurface Room(double sx, double sy, double h) {
  ReferenceSurface m;
  const double t = 0.15;
  AddBox(&m, {-t, -t, 0}, {sx + t, 0, h});
  AddBox(&m, {-t, sy, 0}, {sx + t, sy + t, h});
  AddBox(&m, {-t, 0, 0}, {0, sy, h});
  AddBox(&m, {sx, 0, 0}, {sx + t, sy, h});
  return m;
}

/// Points on the inner faces of a room's walls, `spacing` apart.
inline std::vector<Eigen::Vector3d> RoomPoints(double sx, double sy, double h, double spacing) {
  std::vector<Eigen::Vector3d> pts;
  for (double z = 0; z <= h + 1e-9; z += spacing) {
    for (double x = 0; x <= sx + 1e-9; x += spacing) {
      pts.emplace_back(x, 0, z);
      pts.emplace_back(x, sy, z);
    }
    for (double y = 0; y <= sy + 1e-9; y += spacing) {
      pts.emplace_back(0, y, z);
      pts.emplace_back(sx, y, z);
    }
  }
  return pts;
}

}  // namespace vantage::testing
