#pragma once

#include <vector>

#include "core/common/mission.h"
#include "core/planning/free_space.h"
#include "core/planning/inspection_targets.h"
#include "core/planning/planner_options.h"

namespace vantage {

/// Viewpoint spacing derived from the camera footprint at the standoff: along the principal
/// axis the footprint width times (1 - overlap), across it the footprint height times
/// (1 - overlap). Fixed steps replace them when the options say so (baseline).
struct ViewpointSteps {
  double along_m = 0.0;
  double across_m = 0.0;
};
ViewpointSteps ComputeViewpointSteps(const PlannerOptions& options);

struct ViewpointGenerationResult {
  std::vector<Viewpoint> viewpoints;  ///< ids not yet assigned; segment set
  std::vector<DroppedViewpoint> dropped;
  int moved = 0;
};

/// The paper's linear pattern: for each segment with enough samples, a grid of cells of
/// `steps` over its box; every non-empty cell gets one viewpoint at the standoff along the
/// cell's mean normal, looking back at the cell's centroid. Invalid poses are moved along the
/// normal (then in altitude) within camera range, or dropped with the reason.
ViewpointGenerationResult GenerateViewpoints(const InspectionTargets& targets,
                                             const FreeSpace& space, const PlannerOptions& options);

/// Finds a valid pose that looks at `q_W` (unit normal `n_W`) from about `distance_m`:
/// tries the distance first, then nearer and farther along the normal, then other altitudes.
/// Returns false when none within the camera's range is valid and unoccluded.
bool PlaceViewpoint(const FreeSpace& space, const PlannerOptions& options,
                    const Eigen::Vector3d& q_W, const Eigen::Vector3d& n_W, double distance_m,
                    Eigen::Vector3d* p_W, double* yaw_rad, std::string* why_not);

}  // namespace vantage
