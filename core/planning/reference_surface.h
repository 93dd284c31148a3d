#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "core/common/progress.h"

namespace vantage {

/// The reference map as the planner sees it, whatever file it came from.
struct ReferenceSurface {
  /// Mesh vertices, cloud points or occupied voxel centres, world frame.
  std::vector<Eigen::Vector3d> points_W;
  /// Mesh triangles (indices into points_W, counter-clockwise seen from outside). Empty for
  /// clouds and occupancy maps.
  std::vector<Eigen::Vector3i> triangles;
  /// Per-point unit normals when the file carried them; otherwise empty.
  std::vector<Eigen::Vector3d> normals_W;
  /// Leaf size of an occupancy map, metres; 0 otherwise.
  double voxel_size_m = 0.0;

  bool is_mesh() const { return !triangles.empty(); }
};

/// Points on the reference surface with unit normals and the area each one stands for.
struct SurfaceSamples {
  std::vector<Eigen::Vector3d> p_W;
  std::vector<Eigen::Vector3d> n_W;
  std::vector<double> area_m2;
  /// Index of the mesh triangle each sample lies on; empty for clouds.
  std::vector<int> triangle;
  /// Surface variation from normal estimation (clouds); empty for meshes (flat faces).
  std::vector<float> curvature;
  /// True when normals point out of the material (meshes); false when their sign is
  /// arbitrary (estimated from a cloud).
  bool oriented = false;

  size_t size() const { return p_W.size(); }
};

/// Samples a mesh uniformly by area: every triangle gets a barycentric lattice whose spacing
/// is at most `spacing_m`, so sampling is deterministic and has no holes. Each sample carries
/// its face normal. Degenerate (zero-area) triangles contribute nothing.
SurfaceSamples SampleMesh(const ReferenceSurface& mesh, double spacing_m);

/// Voxel-downsamples a cloud (or occupancy centres) to `spacing_m` and estimates normals from
/// `normal_neighbours` nearest neighbours (PCL). Normals from the file are kept when present.
/// The area of a sample is spacing^2.
SurfaceSamples SampleCloud(const ReferenceSurface& cloud, double spacing_m, int normal_neighbours);

/// Nearest-neighbour and radius queries over a fixed point set (a PCL k-d tree inside).
class PointIndex {
 public:
  explicit PointIndex(const std::vector<Eigen::Vector3d>& points_W);
  ~PointIndex();
  PointIndex(const PointIndex&) = delete;
  PointIndex& operator=(const PointIndex&) = delete;

  /// Distance to the nearest point, metres (+infinity when empty).
  double NearestDistance(const Eigen::Vector3d& q_W) const;
  /// Indices of points within `radius_m`, in increasing index order.
  std::vector<int> WithinRadius(const Eigen::Vector3d& q_W, double radius_m) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vantage
