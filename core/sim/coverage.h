#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/common/camera.h"
#include "core/common/status.h"
#include "core/sim/world.h"

namespace vantage {

/// A point of the reference surface with the unit normal of its triangle (the side the
/// triangle's winding faces; the metric tries both sides, see docs/coverage.md).
struct CoverageSample {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d n_W = Eigen::Vector3d::UnitZ();
  int triangle = -1;
};

/// One recorded frame of the inspection camera.
struct CameraFrame {
  double t_s = 0.0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
};

/// Samples every triangle of `world`'s reference map: a triangle whose longest edge is L is
/// cut into n x n similar sub-triangles, n = ceil(L / spacing_m), and each contributes its
/// centroid, so neighbouring samples are at most spacing_m apart. Deterministic order.
std::vector<CoverageSample> SampleReferenceSurface(const World& world, double spacing_m);

struct CoverageOptions {
  /// Sample spacing on the reference surface [m]. Default 0.1 m (the maximum).
  double sample_spacing_m = 0.1;
  /// Edge of the free-space voxels flooded from the start [m]. Default 0.2 m.
  double free_voxel_m = 0.2;
  /// A voxel is free when its centre is at least this far from the reference world (map,
  /// floor, ceiling) [m]: the drone's body radius. Default 0.3 m.
  double body_radius_m = 0.3;
  /// Directions tried per sample and side when looking for reachable free space. Default 96.
  int target_rays = 96;
  /// The surface type the mission targets: when set, only samples whose triangle normal has
  /// |n_z| <= this can be targets (a mission planned for walls, `targets: vertical`, gives
  /// sin(vertical_tolerance_rad)); floors, ceilings and tunnel crowns are then not counted.
  /// Unset (default): every surface.
  std::optional<double> max_abs_normal_z;
  /// A sample within this distance of an unforeseen static box (or inside it) is excluded:
  /// buried inside or flush behind the obstacle [m]. Default 0.1 m.
  double flush_tolerance_m = 0.1;
  /// FC-Planner-style metric: z-buffer resolution (pixels across the horizontal FoV and
  /// the vertical FoV) and depth tolerance [m]. Defaults 320 x 240, 0.1 m.
  int zbuffer_width_px = 320;
  int zbuffer_height_px = 240;
  double zbuffer_tolerance_m = 0.1;
  /// Threads of EvaluateCoverage (the frames are split between them); the result does not
  /// depend on it. Default 2.
  int threads = 2;

  Status Validate() const;
};

/// Which samples are targets. A sample is a target when one of its two sides sees reachable
/// free space: some ray from the sample, within the camera's max incidence of that side's
/// normal, reaches a voxel flooded from the start before hitting the reference world and
/// within the camera's max range. `side_n_W` is the normal of the side that saw it.
struct CoverageTargets {
  std::vector<uint8_t> is_target;
  std::vector<Eigen::Vector3d> side_n_W;
  int target_count = 0;
  /// Samples left out because their surface is not of the type the mission targets.
  int other_surface_samples = 0;
  int reachable_voxels = 0;
  /// False when the start voxel itself is not free (then no sample is a target).
  bool start_free = false;
};

/// Flood-fills the free space of the reference world (reference map, floor, ceiling) inside the
/// box map_min_W .. (map_max_W.xy, ceiling or map top) from `start_W`, then classifies samples.
CoverageTargets FindCoverageTargets(const World& world, const std::vector<CoverageSample>& samples,
                                    const Eigen::Vector3d& start_W, const CameraModel& camera,
                                    const CoverageOptions& options);

/// Per-sample outcome.
enum class SampleState : uint8_t {
  kNotTarget = 0,
  kExcluded = 1,  ///< Buried inside or flush behind an unforeseen static box.
  kUncovered = 2,
  kCovered = 3,
};

struct CoverageResult {
  std::vector<SampleState> state;
  int target_samples = 0;    ///< Before exclusion.
  int excluded_samples = 0;  ///< Targets buried inside / flush behind a static box.
  int covered_samples = 0;
  /// covered / (target - excluded); 0 when there is nothing to cover.
  double coverage = 0.0;
  /// FC-Planner-style: fraction of the same (non-excluded target) samples that win a pinhole
  /// z-buffer built from all samples in some frame (no incidence limit, no obstacles).
  double zbuffer_coverage = 0.0;
  int zbuffer_covered_samples = 0;
};

/// Evaluates the camera frames against the targets. A sample is covered when some frame sees it
/// with CheckView (FoV, range, incidence on its target side) and the segment camera -> sample is
/// free in the actual world at the frame's time (all layers).
CoverageResult EvaluateCoverage(const World& world, const std::vector<CoverageSample>& samples,
                                const CoverageTargets& targets,
                                const std::vector<CameraFrame>& frames, const CameraModel& camera,
                                const CoverageOptions& options);

}  // namespace vantage
