#pragma once

#include <limits>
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
  /// Weight of a sample already scanned. Default 0.1.
  double scanned_weight = 0.1;
  /// Weight of a sample not yet scanned that a viewpoint still to come nominally sees (see
  /// RegisterViewpoints): the global planner already counts on that viewpoint for it, so
  /// turning the camera to it now gains little. Takes precedence over `occluded_weight`.
  /// Default 0.1.
  double pending_weight = 0.1;
  /// The incumbent yaw (the goal's current yaw, at first the nominal one) stands unless a
  /// candidate scores more than (1 + switch_gain) times as much: hysteresis, so that a goal
  /// does not flip between two yaws of nearly equal score as the map changes. Default 0.1.
  double switch_gain = 0.1;
  /// ... and by at least this much in absolute terms (weighted samples: 8 is two occluded
  /// samples, or eight unobserved ones, about 0.5 m² at the executor's 0.25 m sample
  /// spacing), so that the camera is not turned away from the view the global planner chose
  /// for a handful of samples. Default 8.
  double min_switch_gain = 8.0;
  /// A cell counts as scanned once this fraction of its samples has been seen (the counts of
  /// ViewAngleSummary and CellWeightAt; the scoring itself is per sample). Default 0.5.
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
  /// A new occupied voxel whose centre is within this of a reference voxel's centre is the
  /// reference structure as the LiDAR sees it (a curved wall voxelised a little differently),
  /// not an unforeseen occluder, metres. Default 0.2 m (two voxels of the default map). A box
  /// standing against a wall has its back in this band and its front face outside it.
  double reference_tolerance_m = 0.2;
  /// The camera's rays treat shadows (the unknown space behind a new obstacle's returns, see
  /// OccupancyMapOptions::shadow_depth_m) as new occupied voxels: a LiDAR scan marks only some
  /// voxels of a box's faces, and a ray slipping between them into the space behind is not a
  /// view of the wall there. Without it, the wall behind a box counts as scanned, as seen and
  /// as worth turning to. Default true.
  bool shadows_occlude = true;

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
  /// Chosen heading, radians, in (-pi, pi]. The incumbent yaw when no candidate beats it by
  /// the switch gain.
  double yaw_rad = 0.0;
  /// Weighted visibility score of the chosen yaw, of the nominal yaw and of the incumbent yaw.
  double score = 0.0;
  double nominal_score = 0.0;
  double incumbent_score = 0.0;
  /// Score of each candidate yaw k, at yaw 2 pi k / num_yaws.
  std::vector<double> candidate_scores;
  /// Ray casts on the occupancy map: one per cell that some yaw could see (range, incidence,
  /// vertical FoV), shared by all yaws, and one per unscanned sample of a visible cell.
  int rays_cast = 0;
  /// Of those, cells with a clear line of sight.
  int visible_cells = 0;
  /// Cells of the whole grid currently occluded (and not scanned), and scanned.
  int occluded_cells = 0;
  int scanned_cells = 0;
};

/// Adaptive view angle (Alg. 2): keeps a grid of the reference surface with its scan state,
/// marks the cells that blocked viewpoints should have seen as occluded, and picks the yaw
/// that maximises the weighted surface it would newly see from the current position.
///
/// Cells are keyed by floor(p / cell_size_m) and by the dominant axis and sign of the sample
/// normal (so the two faces of a thin wall never share a cell), stored in a deterministic
/// order. Line of sight is one ray per cell, to its centroid, and one per sample where a sample
/// is scanned or counted as a gain. Each sample of a cell is
/// weighted: `scanned_weight` once scanned; else `pending_weight` when a viewpoint still to
/// come (other than the one being resolved) nominally sees the cell; else `occluded_weight`
/// when the cell is occluded; else `unobserved_weight`. The score of a yaw is the sum of the
/// sample weights over the cells that pass CheckView (centroid, mean normal) and have a clear
/// ray: what the camera would add there, not what it would see again.
class ViewAnglePlanner {
 public:
  /// Invalid options, camera or samples (non-finite, zero normal) leave the planner empty and
  /// are reported by status(). The camera is the mission's (FoV, range, incidence, pitch).
  ViewAnglePlanner(const ViewAnglePlannerOptions& options, const CameraModel& camera,
                   const std::vector<SurfaceSample>& samples);

  const Status& status() const { return status_; }

  /// Marks as scanned the samples that a camera at p_W with heading yaw_rad sees (CheckView
  /// and line of sight on `map`, both per sample). Returns the number of newly scanned samples.
  int MarkScanned(const OccupancyMap& map, const Eigen::Vector3d& p_W, double yaw_rad);

  /// Checks each viewpoint against the map (Alg. 2, IdentifyBlockedViewpoints) and marks the
  /// cells of the blocked ones as occluded (GetOccludedRegions): every cell it nominally sees
  /// when its position is blocked, the cut cells when its line of sight is cut. Occlusion
  /// marks persist until the cells are scanned. Returns only the blocked viewpoints.
  std::vector<BlockedViewpoint> UpdateBlockedViewpoints(const OccupancyMap& map,
                                                        const std::vector<Viewpoint>& viewpoints);

  /// Records the mission's viewpoints and, for each, the cells it nominally sees on `map`
  /// (CheckView at its pose, line of sight not cut by a reference voxel). Until a viewpoint is
  /// retired (MarkViewpointDone, or found blocked by UpdateBlockedViewpoints) its cells weigh
  /// `pending_weight`. Without this call no cell is pending. Viewpoints with a non-finite pose
  /// are ignored.
  void RegisterViewpoints(const OccupancyMap& map, const std::vector<Viewpoint>& viewpoints);

  /// Retires a registered viewpoint (captured or given up): its cells are no longer counted on.
  /// Unknown or already retired ids are ignored.
  void MarkViewpointDone(ViewpointId id);

  /// Scores the candidate yaws from p_W and returns the argmax. `viewpoint` is the viewpoint
  /// being resolved: its own cells are not pending (they are what is at stake). The incumbent
  /// yaw (`incumbent_yaw_rad`; the nominal yaw when it is NaN) stands unless a candidate scores
  /// more than (1 + switch_gain) times as much and at least min_switch_gain more; among the
  /// best candidates the one closest to the nominal yaw wins, then the lower index.
  ViewAngleSummary SelectYaw(const OccupancyMap& map, const Eigen::Vector3d& p_W,
                             double nominal_yaw_rad, ViewpointId viewpoint = ViewpointId(),
                             double incumbent_yaw_rad = kNoIncumbent) const;

  /// After a capture at p_W with heading current_yaw_rad: the yaw of one more view there, the
  /// candidate whose view adds the most surface not yet scanned (scanned samples weigh nothing
  /// here) among those at least half the horizontal FoV away from the current yaw, when it
  /// adds more than (1 + switch_gain) times what the current view still adds and at least
  /// min_switch_gain; else current_yaw_rad. A sample counts as a gain only where some yaw from
  /// p_W sees it (its own range, incidence and vertical FoV). The executor takes that extra view
  /// after the nominal one at a blocked viewpoint, so that adapting never gives up the view the
  /// global planner chose.
  ViewAngleSummary SelectExtraYaw(const OccupancyMap& map, const Eigen::Vector3d& p_W,
                                  double current_yaw_rad, ViewpointId viewpoint) const;

  /// The `incumbent_yaw_rad` of SelectYaw that means "the nominal yaw".
  static constexpr double kNoIncumbent = std::numeric_limits<double>::quiet_NaN();

  int cell_count() const { return static_cast<int>(cells_.size()); }
  int sample_count() const { return static_cast<int>(sample_cell_.size()); }
  int scanned_sample_count() const;
  int occluded_cell_count() const;
  /// Cells that some registered, not retired viewpoint nominally sees.
  int pending_cell_count() const;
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
    /// Registered, not retired viewpoints that nominally see this cell.
    int pending = 0;
  };

  struct RegisteredViewpoint {
    ViewpointId id;
    std::vector<int> cells;  // Nominally seen, ascending.
    bool retired = false;
  };

  /// What the ray from a camera to a cell centroid meets first.
  enum class Sight { kClear, kReferenceOccluder, kNewOccluder };

  /// Weight of the cell's samples that are not scanned yet; `own` says that the viewpoint
  /// being resolved is one of the cell's pending viewers.
  double UnscannedWeight(const Cell& cell, bool own = false) const;
  /// The weight CellWeightAt reports: scanned_weight for a scanned cell, else UnscannedWeight.
  double Weight(const Cell& cell) const;
  void Retire(RegisteredViewpoint* v);
  bool IsScanned(const Cell& cell) const;
  Sight LineOfSight(const OccupancyMap& map, const Eigen::Vector3d& p_W, const Cell& cell) const;
  /// What the ray from p_W to the surface point q_W (normal n_W) meets first.
  Sight LineOfSightTo(const OccupancyMap& map, const Eigen::Vector3d& p_W,
                      const Eigen::Vector3d& q_W, const Eigen::Vector3d& n_W) const;
  /// SelectYaw with the weight of scanned samples given; candidates closer than min_turn_rad
  /// to the incumbent yaw are not chosen (0: all may be).
  ViewAngleSummary Score(const OccupancyMap& map, const Eigen::Vector3d& p_W,
                         double nominal_yaw_rad, ViewpointId viewpoint, double incumbent_yaw_rad,
                         double scanned_weight, double min_turn_rad) const;
  /// CheckView of surface point q_W (normal n_W) for a camera at p_W turned straight at it: the
  /// yaw-independent part of visibility (range, incidence, vertical FoV).
  bool CanSeeSomeYaw(const Eigen::Vector3d& p_W, const Eigen::Vector3d& q_W,
                     const Eigen::Vector3d& n_W) const;

  ViewAnglePlannerOptions options_;
  CameraModel camera_;
  Status status_;
  std::vector<SurfaceSample> samples_;
  std::vector<int> sample_cell_;
  std::vector<bool> sample_scanned_;
  std::vector<Cell> cells_;                      // Sorted by index (x, then y, then z).
  std::vector<RegisteredViewpoint> viewpoints_;  // In registration order.
};

}  // namespace vantage
