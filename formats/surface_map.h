#pragma once
// The in-memory surface map that the map readers produce (formats/map_reader.h). Std and Eigen
// only, so that code which takes a map but reads no file (the simulator's world, the scenario
// format) does not depend on the PCL, CGAL and OctoMap readers.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace vantage {

/// What a surface map was made from.
enum class MapKind {
  kMesh,        ///< Triangles over shared vertices (PLY with faces, OBJ, STL, OFF).
  kPointCloud,  ///< Surface samples (PCD, PLY without faces, XYZ text).
  kOccupancy,   ///< Occupied voxels of an OctoMap (.bt, .ot).
};

/// A map of the surfaces to inspect, in the world frame W (ENU, z up, metres).
struct SurfaceMap {
  MapKind kind = MapKind::kPointCloud;
  /// Mesh vertices, cloud points, or occupied voxel centres [m, W].
  std::vector<Eigen::Vector3d> points_W;
  /// Meshes only: vertex indices into points_W. Counter-clockwise seen from outside, so the
  /// outward normal is (b - a) x (c - a). Polygons with more than three corners are split
  /// into a fan; triangles of zero area are dropped (with a warning).
  std::vector<Eigen::Vector3i> triangles;
  /// Empty, or one unit normal per point when the file stores normals (PCD normal_x/y/z,
  /// PLY nx/ny/nz or normal_x/y/z, XYZ text with six columns).
  std::vector<Eigen::Vector3d> normals_W;
  /// Occupancy maps: the OctoMap resolution [m]; every point is the centre of one voxel of
  /// this size (coarse, pruned leaves are expanded). 0 for meshes and clouds.
  double voxel_size_m = 0.0;
  /// Axis-aligned bounding box of points_W [m, W].
  Eigen::Vector3d min_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_W = Eigen::Vector3d::Zero();
  /// Things the user should know that do not stop planning, e.g. a suspected unit mistake.
  std::vector<std::string> warnings;
};

}  // namespace vantage
