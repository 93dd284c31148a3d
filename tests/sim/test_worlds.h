#pragma once
// Small worlds shared by the simulator tests.

#include <vector>

#include <Eigen/Core>

#include "core/sim/world.h"

namespace vantage::testing {

/// Appends the 12 outward-facing triangles of an axis-aligned box lo..hi.
inline void AddBoxMesh(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, WorldDescription* d) {
  const int b = static_cast<int>(d->vertices_W.size());
  for (int k = 0; k < 8; ++k) {
    d->vertices_W.emplace_back((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(),
                               (k & 4) ? hi.z() : lo.z());
  }
  // Faces as (corner indices counter-clockwise seen from outside).
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    d->triangles.emplace_back(b + f[0], b + f[1], b + f[2]);
    d->triangles.emplace_back(b + f[0], b + f[2], b + f[3]);
  }
}

/// A closed room 0..10 x 0..6 x 0..3 m made of four 0.2 m thick wall boxes that overlap at the
/// corners (so each corner hides faces inside the other wall). Floor at 0, ceiling at the top.
inline WorldDescription Room() {
  WorldDescription d;
  AddBoxMesh({-0.2, -0.2, 0.0}, {10.2, 0.0, 3.0}, &d);  // south wall, inner face y = 0
  AddBoxMesh({-0.2, 6.0, 0.0}, {10.2, 6.2, 3.0}, &d);   // north wall, inner face y = 6
  AddBoxMesh({-0.2, -0.2, 0.0}, {0.0, 6.2, 3.0}, &d);   // west wall, inner face x = 0
  AddBoxMesh({10.0, -0.2, 0.0}, {10.2, 6.2, 3.0}, &d);  // east wall, inner face x = 10
  return d;
}

}  // namespace vantage::testing
