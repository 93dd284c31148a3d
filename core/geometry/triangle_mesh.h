#pragma once

#include <vector>

#include <Eigen/Core>

namespace vantage {

/// A point of a swept profile's axis (see TriangleMesh::AddSweptProfile): position in the
/// horizontal plane [m, W] and the unit direction of travel there.
struct AxisSample {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  Eigen::Vector2d t = Eigen::Vector2d::UnitX();
};

/// A triangle mesh under construction (world frame, metres). Every triangle winds
/// counter-clockwise seen from the side its normal (b - a) x (c - a) points to, so the solids
/// and surfaces built here are consistently wound. Used by the sample maps and by the world
/// generator; written by formats/ply_writer.h.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices_W;
  std::vector<Eigen::Vector3i> triangles;

  /// Appends a vertex and returns its index.
  int AddVertex(const Eigen::Vector3d& p_W);

  /// Adds triangle (a, b, c), flipped if needed so that its normal has a positive component
  /// along `facing` (the side the surface is seen from).
  void AddTriangle(int a, int b, int c, const Eigen::Vector3d& facing);

  /// A closed box with outward normals: 8 vertices, 12 triangles. `yaw_rad` turns it about the
  /// vertical axis through its centre.
  void AddBox(const Eigen::Vector3d& center_W, const Eigen::Vector3d& size_m, double yaw_rad = 0.0);

  /// A box given by its axis-aligned corners.
  void AddAlignedBox(const Eigen::Vector3d& min_corner_W, const Eigen::Vector3d& max_corner_W);

  /// A closed vertical prism of `sides` faces around a circle of `radius_m` (a round column),
  /// from z0 to z1, with caps; outward normals.
  void AddCylinder(const Eigen::Vector2d& center_xy_W, double radius_m, double z0_m, double z1_m,
                   int sides);

  /// The inner surface of a tunnel: the closed convex cross-section `profile` (lateral offset
  /// to the left of travel [m], height [m]), swept along `axis` (at least two samples). Each
  /// profile point becomes one vertex per axis sample; the quads between neighbouring rings
  /// face `inner_point` of the cross-section (a point inside the loop). Returns the vertex
  /// indices of every ring, in axis order.
  std::vector<std::vector<int>> AddSweptProfile(const std::vector<AxisSample>& axis,
                                                const std::vector<Eigen::Vector2d>& profile,
                                                const Eigen::Vector2d& inner_point);

  /// A fan that closes a ring of AddSweptProfile, seen from the side `facing` points to, around
  /// a new vertex at `center_W`.
  void AddCap(const std::vector<int>& ring, const Eigen::Vector3d& center_W,
              const Eigen::Vector3d& facing);

  /// Total triangle area [m^2].
  double Area() const;
};

/// The world point of cross-section point q = (lateral offset to the left, height) at axis
/// sample s.
Eigen::Vector3d ProfilePointAt(const AxisSample& s, const Eigen::Vector2d& q);

}  // namespace vantage
