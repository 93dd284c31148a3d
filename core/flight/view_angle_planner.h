#pragma once

#include <vector>

#include <Eigen/Core>

#include "core/common/camera.h"
#include "core/common/mission.h"
#include "core/common/status.h"
#include "core/common/typed_id.h"

namespace vantage {

class OccupancyMap;

/// One sample of the reference surface to inspect.
struct SurfaceSample {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  /// Unit normal pointing to the inspected side (into the free space the camera is in).
  Eigen::Vector3d n_W = Eigen::Vector3d::UnitX();
};

/// Settings of the view-angle planner (Alg. 2 of the paper).
struct ViewAnglePlannerOptions {
  /// Edge of the cubic cells the surface samples are bucketed into, metres. A cell is scored
  /// as one unit (its centroid, mean normal and sample count). Default 0.5 m.
  double cell_size_m = 0.5;
  /// Candidate yaws, evenly spaced over the full turn starting at yaw 0. Default 72 (5 deg).
  int num_yaws = 72;
  /// Weight of a cell that a blocked viewpoint should have seen. Default 4.
  double occluded_weight = 4.0;
  /// Weight of a cell neither occluded nor scanned. Default 1.
  double unobserved_weight = 1.0;
  /// Weight of a cell already scanned. Default 0.1.
  double scanned_weight = 0.1;
  /// A cell counts as scanned once this fraction of its samples has been seen. Default 0.5.
  double scanned_fraction = 0.5;
  /// A viewpoint closer than this to a new (not in the reference) occupied voxel centre is
  /// blocked, metres. Default 0.5 m (the default drone radius plus safety margin).
  double blocked_clearance_m = 0.5;
  /// A viewpoint is blocked when at least this fraction of the cells it nominally sees has
  /// its line of sight cut by new occupied voxels. Default 0.25.
  double blocked_view_fraction = 0.25;
  /// An occupied voxel whose centre is less than this in front of the target cell's surface
  /// plane (along the cell normal) is the target's own surface, not an occluder, metres.
  /// Default 0.2 m (two voxels of the default map).
  double surface_tolerance_m = 0.2;

  /// OK, or names the first field that is out of range.
  Status Validate() const;
};

/// Why a viewpoint is blocked.
enum class BlockReason {
  kNone,
  kInsideObstacle,  ///< Its position is in or too close to newly occupied space.
  kLineOfSightCut,  ///< New obstacles cut the rays to enough of its surface.
};

struct BlockedViewpoint {
  ViewpointId id;
  BlockReason reason = BlockReason::kNone;
  /// Cells marked occluded because of this viewpoint.
  int occluded_cells = 0;
  /// Cells the viewpoint nominally sees (FoV, range, incidence, reference occlusion).
  int nominal_cells = 0;
};

/// What one view-angle selection did.
struct ViewAngleSummary {
  Status status;
  /// Chosen heading, radians, in (-pi, pi]. The nominal yaw when no candidate beats it.
  double yaw_rad = 0.0;
  /// Weighted visibility score of the chosen yaw and of the nominal yaw.
  double score = 0.0;
  double nominal_score = 0.0;
  /// Score of each candidate yaw k, at yaw 2 pi k / num_yaws.
  std::vector<double> candidate_scores;
  /// Ray casts on the occupancy map: one per cell that some yaw could see (range, incidence,
  /// vertical FoV), shared by all yaws.
  int rays_cast = 0;
  /// Of those, cells with a clear line of sight.
  int visible_cells = 0;
  /// Cells of the whole grid currently occluded (and not scanned), and scanned.
  int occluded_cells = 0;
  int scanned_cells = 0;
};

/// Adaptive view angle (Alg. 2): keeps a grid of the reference surface with its scan state,
/// marks the cells that blocked viewpoints should have seen as occluded, and picks the yaw
/// that maximises the weighted visible surface from the current position.
///
/// Cells are keyed by floor(p / cell_size_m) and by the dominant axis and sign of the sample
/// normal (so the two faces of a thin wall never share a cell), stored in a deterministic
/// order. Line of sight is one ray per cell, to its centroid. A cell's weight is `scanned_weight`
/// once it is scanned (this takes precedence over occlusion, so that recovered cells stop
/// attracting the camera), else `occluded_weight` when occluded, else `unobserved_weight`. The
/// score of a yaw is the sum over cells that pass CheckView (centroid, mean normal) and have a
/// clear ray of weight * sample_count.
class ViewAnglePlanner {
 public:
  /// Invalid options, camera or samples (non-finite, zero normal) leave the planner empty and
  /// are reported by status(). The camera is the mission's (FoV, range, incidence, pitch).
  ViewAnglePlanner(const ViewAnglePlannerOptions& options, const CameraModel& camera,
                   const std::vector<SurfaceSample>& samples);

  const Status& status() const { return status_; }

  /// Marks as scanned the samples that a camera at p_W with heading yaw_rad sees (CheckView
  /// per sample, line of sight per cell on `map`). Returns the number of newly scanned samples.
  int MarkScanned(const OccupancyMap& map, const Eigen::Vector3d& p_W, double yaw_rad);

  /// Checks each viewpoint against the map (Alg. 2, IdentifyBlockedViewpoints) and marks the
  /// cells of the blocked ones as occluded (GetOccludedRegions): every cell it nominally sees
  /// when its position is blocked, the cut cells when its line of sight is cut. Occlusion
  /// marks persist until the cells are scanned. Returns only the blocked viewpoints.
  std::vector<BlockedViewpoint> UpdateBlockedViewpoints(const OccupancyMap& map,
                                                        const std::vector<Viewpoint>& viewpoints);

  /// Scores the candidate yaws from p_W and returns the argmax (ties go to the candidate
  /// closest to the nominal yaw; the nominal yaw wins unless a candidate scores higher).
  ViewAngleSummary SelectYaw(const OccupancyMap& map, const Eigen::Vector3d& p_W,
                             double nominal_yaw_rad) const;

  int cell_count() const { return static_cast<int>(cells_.size()); }
  int sample_count() const { return static_cast<int>(sample_cell_.size()); }
  int scanned_sample_count() const;
  int occluded_cell_count() const;
  /// Largest weight of the cells holding p_W (one per normal direction), or 0 when no sample
  /// is in that cell. Linear in the number of cells; for tests and logs.
  double CellWeightAt(const Eigen::Vector3d& p_W) const;

 private:
  struct Cell {
    Eigen::Vector3i index = Eigen::Vector3i::Zero();
    int normal_bin = 0;  // 2 * dominant axis + (negative ? 1 : 0).
    Eigen::Vector3d centroid_W = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal_W = Eigen::Vector3d::UnitX();
    std::vector<int> samples;
    int scanned = 0;
    bool occluded = false;
  };

  /// What the ray from a camera to a cell centroid meets first.
  enum class Sight { kClear, kReferenceOccluder, kNewOccluder };

  double Weight(const Cell& cell) const;
  bool IsScanned(const Cell& cell) const;
  Sight LineOfSight(const OccupancyMap& map, const Eigen::Vector3d& p_W, const Cell& cell) const;
  /// CheckView of the cell's centroid and normal for a camera turned straight at it: the
  /// yaw-independent part of visibility (range, incidence, vertical FoV).
  bool CanSeeSomeYaw(const Eigen::Vector3d& p_W, const Cell& cell) const;

  ViewAnglePlannerOptions options_;
  CameraModel camera_;
  Status status_;
  std::vector<SurfaceSample> samples_;
  std::vector<int> sample_cell_;
  std::vector<bool> sample_scanned_;
  std::vector<Cell> cells_;  // Sorted by index (x, then y, then z).
};

}  // namespace vantage
