#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/common/mission.h"
#include "core/common/progress.h"
#include "core/common/status.h"
#include "core/planning/planner_options.h"
#include "core/planning/reference_surface.h"

namespace vantage {

struct StageTiming {
  std::string stage;
  double seconds = 0.0;
};

/// What happened during planning, in the spirit of ceres::Solver::Summary.
struct PlanSummary {
  /// OK, or why no mission could be made (no segment, no feasible viewpoint, blocked start).
  Status status;
  std::vector<StageTiming> timings;
  double total_seconds = 0.0;
  int surface_samples = 0;
  int target_samples = 0;
  int excluded_samples = 0;
  int lattice_viewpoints = 0;
  int tsp_trials = 0;
  std::string tsp_termination;
  int clusters_after_remap = 0;
  int clusters_after_merge = 0;
  /// Flight time estimate before and after LocalReorder, seconds.
  double cost_before_reorder_s = 0.0;
  double cost_after_reorder_s = 0.0;

  /// A few human-readable lines.
  std::string BriefReport() const;
};

/// Alg. 1: region growing, per-segment viewpoints, coverage repair, TSP, Remap, MergeOutlier,
/// LocalReorder, and collision-free legs. Fills everything in `mission` except provenance,
/// the options echo and the reference OctoMap. `obstacle_points_W` receives the dense
/// surface points the free space was built from (for the onboard reference map).
PlanSummary PlanMission(const ReferenceSurface& map, const PlannerOptions& options,
                        ProgressSink* progress, Mission* mission,
                        std::vector<Eigen::Vector3d>* obstacle_points_W);

}  // namespace vantage
