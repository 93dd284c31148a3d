#pragma once

#include <vector>

#include <Eigen/Core>

#include "core/common/mission.h"
#include "core/common/progress.h"
#include "core/planning/free_space.h"
#include "core/planning/planner_options.h"
#include "core/planning/reference_surface.h"

namespace vantage {

/// The surface to inspect: samples whose inspected side can be seen from reachable free
/// space, grouped into segments. A sample of a two-sided patch appears once per side.
struct InspectionTargets {
  std::vector<Segment> segments;  ///< segments[i].id == SegmentId(i)
  std::vector<Eigen::Vector3d> p_W;
  /// Unit normal pointing to the side the sample is inspected from.
  std::vector<Eigen::Vector3d> n_W;
  std::vector<double> area_m2;
  std::vector<int> segment;  ///< Index into segments, per sample.
  /// Samples of the selected surface type that no reachable free pose can see (outer faces
  /// of perimeter walls, faces buried in other walls, closed rooms).
  int unreachable_samples = 0;
  double unreachable_area_m2 = 0.0;
  /// Samples that are not of the selected surface type (floors, ceilings, tops of walls).
  int excluded_samples = 0;

  size_t size() const { return p_W.size(); }
};

/// Whether a surface sample (p, n) can be seen, by the camera model, from some reachable pose
/// on the side n points to. Probes a fan of directions around the horizontal normal at
/// several distances; used to decide the inspected side.
bool SideIsVisible(const FreeSpace& space, const CameraModel& camera, double standoff_m,
                   const Eigen::Vector3d& p_W, const Eigen::Vector3d& n_W);

/// Selects target samples (by TargetSurfaces), segments them, decides each segment's
/// inspected side(s) and computes its box, normal and area.
InspectionTargets BuildInspectionTargets(const SurfaceSamples& samples, const FreeSpace& space,
                                         const PlannerOptions& options, ProgressSink* progress);

/// Oriented box of a set of points with normals: axis 2 along the mean normal; for vertical
/// patches axis 1 is the in-plane direction closest to +z and axis 0 is horizontal.
void FitSegmentBox(const std::vector<Eigen::Vector3d>& p_W, const std::vector<Eigen::Vector3d>& n_W,
                   Segment* segment);

}  // namespace vantage
