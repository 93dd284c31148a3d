#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/common/dynamic_obstacle.h"
#include "core/common/status.h"
#include "core/flight/distance_field.h"

namespace vantage {

/// Settings of the onboard occupancy map. The sensor-model defaults are those of the paper
/// authors' stack; they are set explicitly because OctoMap's own defaults differ.
struct OccupancyMapOptions {
  /// Voxel edge, metres. Default 0.1 m. A reference OctoMap file must have the same resolution.
  double resolution_m = 0.1;
  /// Probability that a voxel holding a LiDAR return is occupied. Default 0.70.
  double prob_hit = 0.70;
  /// Probability that a voxel crossed by a LiDAR ray is occupied. Default 0.35.
  double prob_miss = 0.35;
  /// Lower clamping bound of the occupancy probability. Default 0.12.
  double clamping_min = 0.12;
  /// Upper clamping bound of the occupancy probability. Default 0.97.
  double clamping_max = 0.97;
  /// A voxel is occupied above this probability. Default 0.80.
  double occupancy_threshold = 0.80;
  /// Sensor range, metres. Returns farther than this are clipped to it and only clear free
  /// space along the clipped ray. Default 10 m.
  double max_range_m = 10.0;
  /// Returns nearer than this to the sensor are dropped: the sensor's blind zone, a return from
  /// the airframe, or a LiDAR reporting zero ranges. They neither mark nor clear, so that the
  /// drone's own place is never burned in as an obstacle. Default 0.1 m (the Livox Mid-360's
  /// blind zone).
  double min_range_m = 0.1;
  /// A ray that ends in a return clears free space only up to this distance before the
  /// return, metres, so that rays grazing a wall do not erode the wall voxels next to the one
  /// they hit (which also keeps the distance field from churning). Default 0.2 m.
  double free_space_margin_m = 0.2;
  /// Cap of the distance field, metres: Distance() never returns more. Default 2 m.
  double max_distance_m = 2.0;
  /// Volume covered by the distance field, world frame (usually the mission geofence). When
  /// bounds_min_W is not strictly below bounds_max_W on every axis (the default, both zero),
  /// the box of the reference's occupied voxels grown by `bounds_margin_m` is used.
  /// Scans update the octree outside the volume only with map_outside_volume.
  Eigen::Vector3d bounds_min_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d bounds_max_W = Eigen::Vector3d::Zero();
  /// Growth of the reference box when the bounds are derived from it, metres. Default 1 m.
  double bounds_margin_m = 1.0;
  /// Tracked dynamic obstacle boxes are grown by this on every side before returns inside
  /// them are dropped, metres. Default 0.2 m (two voxels).
  double dynamic_obstacle_margin_m = 0.2;
  /// Scans also update the octree outside the distance-field volume. Nothing in the flight
  /// stack looks there: Distance() counts it solid, and a ray between two points of the
  /// volume (a box) stays inside it. Mapping it cost as much as the volume itself in an
  /// open-ended tunnel (a LiDAR sees out of the geofence), so by default each ray keeps only
  /// the voxels it crosses inside the volume, the same ones as with this option on.
  /// Default false.
  bool map_outside_volume = false;
  /// Threads that walk a scan's rays (1 or 2; more count as 2). The map does not depend on it:
  /// the voxels are integrated in the same order whatever the count (and a thread that cannot
  /// be started is not an error: the caller's thread walks all rays). Default 2.
  int threads = 2;
  /// Trace one ray per hit voxel (the first return in it), like OctoMap's discrete update.
  /// Faster; differs from per-return tracing only at voxel scale. Default true.
  bool discretize_scan = true;
  /// Occluded space behind a new obstacle: an unknown voxel up to this far behind a LiDAR
  /// return on a voxel that is occupied but not in the reference counts as occupied in the
  /// distance field (a "shadow") until a ray observes it, metres. The sensor cannot tell a
  /// crate from a board, and the reference says nothing about the space behind what it does
  /// not show, so the flight stack does not plan into that space blind: a viewpoint in it is
  /// blocked, a trajectory through it is refused, and the MPC keeps its distance. Rays that
  /// stop at reference voxels cast no shadow, and a shadow stops at a reference or observed
  /// free voxel. 0 disables. Default 1 m (site clutter such as crates, pallets and machines
  /// is usually at least that deep; a shadow behind a thin object clears as soon as the drone
  /// sees past it).
  double shadow_depth_m = 1.0;
  /// Reference voxels always count as occupied in the distance field, whatever later rays say
  /// of them (the octree, and so State(), IsOccupied() and CastRay(), still records the
  /// evidence). The floor plan is trusted where it shows a wall: rays that graze a wall pass
  /// through the voxels its surface cuts and would otherwise clear them, so that the field
  /// churned (and dynamicEDT3D spent most of its time) re-drawing walls that never moved, and
  /// the walls it drew had holes. False lets rays erode reference voxels in the field as well.
  /// Default true.
  bool keep_reference_in_field = true;
  /// Largest distance-field volume accepted, in voxels, to bound memory (about 30 bytes a
  /// voxel: 25 for dynamicEDT3D, 5 for the scan caches and flags). Default 8e6 (about 240 MB, a
  /// small share of a companion computer's memory): the shared straight tunnel's geofence, 50 x 9.2
  /// x 8.5 m grown by two voxels on every side for the floor and ceiling layers, is 4.4 M voxels.
  double max_distance_field_voxels = 8e6;

  /// OK, or names the first field that is out of range.
  Status Validate() const;
};

/// Occupancy of one voxel, as OctoMap thresholds it.
enum class VoxelState { kUnknown, kFree, kOccupied };

/// Result of a ray cast against the occupied voxels.
struct RayHit {
  bool hit = false;
  /// Centre of the first occupied voxel along the segment (valid when `hit`).
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  /// Distance along the segment from its start to where it enters the hit voxel, metres
  /// (0 when the start is inside it; valid when `hit`).
  double distance_m = 0.0;
  /// The hit voxel was occupied in the reference map (false for new obstacles).
  bool in_reference = false;
  /// The hit voxel is a shadow, not an occupied voxel (only with RayBlockers::kOccupiedOrShadow).
  bool shadow = false;
};

/// What stops a ray in OccupancyMap::CastRay().
enum class RayBlockers {
  /// Occupied voxels only; unknown voxels and shadows are passed through.
  kOccupied,
  /// Occupied voxels and shadows (see OccupancyMapOptions::shadow_depth_m): the unknown space
  /// behind a new obstacle, which may be the obstacle itself.
  kOccupiedOrShadow,
};

/// What one scan insertion did.
struct ScanInsertSummary {
  int points = 0;               ///< Returns given.
  int points_beyond_range = 0;  ///< Returns farther than max_range_m (cleared only).
  int points_dynamic = 0;       ///< Returns inside a tracked dynamic obstacle (not burned in).
  int points_invalid = 0;       ///< Non-finite returns, ignored.
  int points_too_close = 0;     ///< Returns nearer than min_range_m, ignored.
  int free_updates = 0;         ///< Voxels updated as free.
  int occupied_updates = 0;     ///< Voxels updated as occupied.
  int state_changes = 0;        ///< Voxels that flipped between occupied and not occupied.
  int new_occupied_voxels = 0;  ///< Occupied voxels not in the reference, after this scan.
  int shadow_voxels = 0;        ///< Shadow voxels (see shadow_depth_m), after this scan.
};

namespace occupancy_internal {
class ScanInsertion;  // OccupancyMap::InsertScan's steps.
}  // namespace occupancy_internal

/// The onboard occupancy map: an OctoMap occupancy octree seeded with the reference map and
/// updated from LiDAR scans, with an incremental Euclidean distance field (dynamicEDT3D) for
/// the trajectory optimizers.
///
/// Distance(): distances are between voxel centres as dynamicEDT3D computes them (so a point
/// on the face of an occupied voxel reads about resolution/2), trilinearly interpolated
/// between the eight surrounding voxel centres, capped at `max_distance_m`. The gradient is
/// the exact derivative of that interpolant (continuous inside a cell, with unit norm up to
/// interpolation error away from obstacles and medial surfaces; zero where the field is capped
/// or inside thick obstacles, where every neighbour reads 0). Outside the distance-field
/// volume (the geofence grown by a margin) everything counts as solid: the distance is minus
/// the distance to the volume and the gradient points back into it, so that no optimizer
/// escapes a floor or a wall layer by passing through it to the "free" space beyond, as the
/// MPC once did through the two floor voxels of a floor plan. Unknown voxels count as free, except
/// the shadows behind new obstacles (see OccupancyMapOptions::shadow_depth_m), which count as
/// occupied in the distance field only: State(), IsOccupied() and CastRay() see the octree.
/// Never returns NaN.
///
/// Not thread-safe: queries may run concurrently with each other but not with InsertScan().
class OccupancyMap final : public DistanceField {
 public:
  /// Loads the reference OctoMap binary file (`.bt`, as `vantage plan` writes beside the
  /// mission). Occupied reference voxels start at `clamping_max`, free ones at `clamping_min`.
  /// Returns NotFound when the file cannot be read, InvalidArgument for a bad file or options.
  static Status CreateFromOctomapFile(const OccupancyMapOptions& options,
                                      const std::string& bt_path,
                                      std::unique_ptr<OccupancyMap>* map);

  /// Seeds the reference from occupied points (world frame); their voxels start at
  /// `clamping_max`, everything else is unknown.
  /// The distance-field volume is allocated here (see max_distance_field_voxels).
  static Status CreateFromPoints(const OccupancyMapOptions& options,
                                 const std::vector<Eigen::Vector3d>& occupied_W,
                                 std::unique_ptr<OccupancyMap>* map);

  ~OccupancyMap() override;
  OccupancyMap(const OccupancyMap&) = delete;
  OccupancyMap& operator=(const OccupancyMap&) = delete;

  /// Integrates one LiDAR scan. `points_S` are returns in the sensor frame; `T_WS` maps sensor
  /// to world coordinates (p_W = T_WS * p_S), so the ray origin is T_WS.translation(). For a
  /// sensor that only yaws, T_WS = Translation(p_W) * AngleAxis(yaw_rad, UnitZ). Returns
  /// inside a box of `dynamic_obstacles` (grown by dynamic_obstacle_margin_m) still clear the
  /// space in front of them but do not mark their voxel occupied. The distance field and the
  /// set of new voxels are updated before returning.
  ScanInsertSummary InsertScan(const std::vector<Eigen::Vector3d>& points_S,
                               const Eigen::Isometry3d& T_WS,
                               const std::vector<DynamicObstacleTrack>& dynamic_obstacles);

  /// Thresholded state of the voxel holding p_W (kUnknown outside the octree's key range).
  VoxelState State(const Eigen::Vector3d& p_W) const;
  bool IsOccupied(const Eigen::Vector3d& p_W) const { return State(p_W) == VoxelState::kOccupied; }

  /// See the class comment.
  double Distance(const Eigen::Vector3d& p_W, Eigen::Vector3d* grad_W) const override;

  /// First occupied voxel on the segment from `from_W` to `to_W` (unknown voxels are passed
  /// through; shadows too unless `blockers` says otherwise). A start inside an occupied voxel
  /// is a hit at distance 0.
  RayHit CastRay(const Eigen::Vector3d& from_W, const Eigen::Vector3d& to_W,
                 RayBlockers blockers = RayBlockers::kOccupied) const;

  /// Whether the voxel holding p_W was occupied in the reference map.
  bool InReference(const Eigen::Vector3d& p_W) const;

  /// Whether some voxel occupied in the reference map has its centre within radius_m of p_W
  /// (a cube of keys around p_W; false for a non-finite p_W or radius_m <= 0).
  bool ReferenceWithin(const Eigen::Vector3d& p_W, double radius_m) const;

  /// Centres of the voxels that are occupied now but were not in the reference, sorted by
  /// key (deterministic).
  std::vector<Eigen::Vector3d> NewOccupiedVoxels() const;
  int NewOccupiedCount() const;
  /// Distance from p_W to the nearest new occupied voxel centre, metres; +infinity when there
  /// is none. Brute force over the new voxels.
  double DistanceToNewOccupied(const Eigen::Vector3d& p_W) const;
  /// Whether a new occupied voxel centre lies closer than `radius_m` to p_W; the same answer as
  /// DistanceToNewOccupied(p_W) < radius_m, but it looks up only the voxels of the cube around
  /// p_W when that is cheaper than visiting every new voxel (a flight gathers thousands).
  bool NewOccupiedWithin(const Eigen::Vector3d& p_W, double radius_m) const;

  /// Whether the voxel holding p_W is a shadow (see OccupancyMapOptions::shadow_depth_m).
  bool InShadow(const Eigen::Vector3d& p_W) const;
  int ShadowCount() const;

  /// Number of occupied voxels in the reference (at full resolution).
  int ReferenceOccupiedCount() const;

  /// Centres of the lowest and highest corner voxels of the distance-field volume, world frame.
  Eigen::Vector3d distance_bounds_min_W() const;
  Eigen::Vector3d distance_bounds_max_W() const;

  const OccupancyMapOptions& options() const { return options_; }

 private:
  struct Impl;
  friend class occupancy_internal::ScanInsertion;
  OccupancyMap(const OccupancyMapOptions& options, std::unique_ptr<Impl> impl);
  static Status Finish(const OccupancyMapOptions& options, std::unique_ptr<Impl> impl,
                       std::unique_ptr<OccupancyMap>* map);

  OccupancyMapOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vantage
