#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/common/status.h"
#include "core/geometry/grid_search.h"
#include "core/geometry/voxel_grid.h"
#include "core/planning/planner_options.h"
#include "core/planning/reference_surface.h"

namespace vantage {

/// The flight volume derived from the reference map: where the vehicle centre may be, what
/// blocks the camera's view, and which free space is reachable from the start.
///
/// - Bounds: the map's bounding box in x and y, floor to ceiling in z (the geofence). Nothing
///   outside the box is flyable, so the outer faces of perimeter walls are never targets.
/// - Flyable: inside the altitude band and at least `limits.clearance_m()` from every surface
///   point (exact distance, checked with a k-d tree near the threshold). The band ends below
///   the top of the walls, so no path passes over a wall even without a ceiling in the mesh.
/// - Reachable: flyable and 26-connected to the start cell.
class FreeSpace {
 public:
  /// `obstacle_points_W` are dense points on every surface (mesh samples or raw cloud).
  /// Returns an error Status when the start is blocked or nothing is flyable.
  static Status Build(const std::vector<Eigen::Vector3d>& obstacle_points_W,
                      const Eigen::Vector3d& map_min_W, const Eigen::Vector3d& map_max_W,
                      const PlannerOptions& options, std::unique_ptr<FreeSpace>* out);

  const FlightGraph& graph() const { return *graph_; }
  const OccupancyGrid& occlusion() const { return occlusion_; }
  const PointIndex& obstacles() const { return *obstacles_; }
  double altitude_min_m() const { return altitude_min_m_; }
  double altitude_max_m() const { return altitude_max_m_; }
  const Eigen::Vector3d& bounds_min_W() const { return bounds_min_W_; }
  const Eigen::Vector3d& bounds_max_W() const { return bounds_max_W_; }
  const Eigen::Vector3d& start_p_W() const { return start_p_W_; }
  double clearance_m() const { return clearance_m_; }

  /// Flyable and connected to the start.
  bool IsReachable(const Eigen::Vector3d& p_W) const;
  /// Reachable, and the exact distance to the nearest surface point is >= clearance.
  bool IsValidPose(const Eigen::Vector3d& p_W) const;
  /// True when the line of sight from `from_W` to the surface point `to_W` is not blocked by
  /// the reference map (the last `ignore_end_m` before the target are not checked).
  bool LineOfSight(const Eigen::Vector3d& from_W, const Eigen::Vector3d& to_W,
                   double ignore_end_m) const {
    return occlusion_.SegmentIsFree(from_W, to_W, ignore_end_m);
  }
  /// True when the surface point `q_W` (unit normal `n_W`) is not hidden from `p_W` by the
  /// reference map. The last stretch of the ray, where it is within
  /// `kSurfaceOffsetCells` occlusion cells of the target's tangent plane, is not checked, so
  /// that the target's own voxels (and the noise of a scanned wall) do not hide it.
  bool SurfaceVisibleFrom(const Eigen::Vector3d& p_W, const Eigen::Vector3d& q_W,
                          const Eigen::Vector3d& n_W) const;
  static constexpr double kSurfaceOffsetCells = 2.5;
  /// Clamps z into the band where reachable cells exist: the altitude band, narrowed to the
  /// centre of the lowest (highest) lattice layer that holds a reachable cell when the layer
  /// at the band's edge holds none. A pose clamped to the edge of the nominal band can
  /// otherwise fall into a layer that the clearance empties everywhere: the straight tunnel's
  /// floor skin is at z = 0.01 m, so the layer at the band's floor + 0.5 m is never flyable,
  /// and every probe for its lowest wall strip failed (docs/planner.md).
  double ClampAltitude(double z) const;
  /// The band ClampAltitude() clamps into, metres.
  double reachable_altitude_min_m() const { return reachable_altitude_min_m_; }
  double reachable_altitude_max_m() const { return reachable_altitude_max_m_; }

  int64_t reachable_cells() const { return reachable_cells_; }

 private:
  FreeSpace() = default;

  std::unique_ptr<FlightGraph> graph_;
  OccupancyGrid occlusion_;
  std::unique_ptr<PointIndex> obstacles_;
  std::vector<int32_t> labels_;
  int32_t start_label_ = -1;
  int64_t reachable_cells_ = 0;
  double altitude_min_m_ = 0.0;
  double altitude_max_m_ = 0.0;
  double reachable_altitude_min_m_ = 0.0;
  double reachable_altitude_max_m_ = 0.0;
  double clearance_m_ = 0.0;
  Eigen::Vector3d bounds_min_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d bounds_max_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d start_p_W_ = Eigen::Vector3d::Zero();
};

}  // namespace vantage
