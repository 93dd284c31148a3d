#pragma once

#include <vector>

#include "core/common/mission.h"
#include "core/common/progress.h"
#include "core/planning/free_space.h"
#include "core/planning/inspection_targets.h"
#include "core/planning/planner_options.h"
#include "core/planning/reference_surface.h"

namespace vantage {

/// Predicted coverage of the target samples by a set of viewpoints: a sample is covered when
/// some viewpoint sees it within FoV and range, at an incidence of at most the camera's
/// maximum, with the line of sight not blocked by the reference map.
class CoverageModel {
 public:
  CoverageModel(const InspectionTargets& targets, const FreeSpace& space,
                const CameraModel& camera);

  /// True when a camera at (p_W, yaw) sees target sample i.
  bool Sees(const Eigen::Vector3d& p_W, double yaw_rad, int sample) const;
  /// Indices of the target samples a camera at (p_W, yaw) sees, increasing.
  std::vector<int> Visible(const Eigen::Vector3d& p_W, double yaw_rad) const;
  /// Like Visible(), restricted to samples with covered[i] == 0 (checked first, cheaply).
  std::vector<int> VisibleUncovered(const Eigen::Vector3d& p_W, double yaw_rad,
                                    const std::vector<uint8_t>& covered) const;
  /// Marks in `covered` every sample one of the viewpoints sees (2 threads, deterministic).
  void MarkCovered(const std::vector<Viewpoint>& viewpoints, std::vector<uint8_t>* covered) const;

 private:
  const InspectionTargets& targets_;
  const FreeSpace& space_;
  CameraModel camera_;
  PointIndex index_;
};

struct RepairSummary {
  int added = 0;
  int unrepairable_samples = 0;  ///< Uncovered samples for which no valid pose sees them.
};

/// Adds viewpoints for uncovered target samples, greedily: for the first uncovered sample, a
/// fan of candidate poses around its normal at several distances; the valid one that covers
/// the most uncovered samples is kept. Updates `covered`.
RepairSummary RepairCoverage(const CoverageModel& model, const InspectionTargets& targets,
                             const FreeSpace& space, const PlannerOptions& options,
                             std::vector<Viewpoint>* viewpoints, std::vector<uint8_t>* covered,
                             ProgressSink* progress);

/// Groups uncovered samples into cells of `cell_m` and reports the groups, largest first.
std::vector<UncoveredRegion> SummarizeUncovered(const InspectionTargets& targets,
                                                const std::vector<uint8_t>& covered, double cell_m,
                                                size_t max_regions);

}  // namespace vantage
