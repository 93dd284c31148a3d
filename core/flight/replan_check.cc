// Checking a trajectory against the map: the clearance along it and the replanning triggers
// (declared in bspline_planner.h; the planner itself is in bspline_planner.cc).
#include "core/flight/bspline_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vantage {

ClearanceReport CheckClearance(const UniformBSpline& trajectory, const DistanceField& field,
                               double t_begin_s, double t_end_s, double threshold_m,
                               double step_s) {
  ClearanceReport report;
  if (trajectory.empty()) return report;
  const double begin = std::clamp(t_begin_s, 0.0, trajectory.duration_s());
  const double end = std::clamp(t_end_s, begin, trajectory.duration_s());
  const double step = step_s > 0.0 ? step_s : 0.05;
  const int count = std::max(1, static_cast<int>(std::ceil((end - begin) / step)));
  report.min_clearance_m = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= count; ++i) {
    const double t = std::min(end, begin + i * step);
    double d = field.Distance(trajectory.Position(t), nullptr);
    if (!std::isfinite(d)) d = 0.0;  // A broken field counts as occupied.
    report.min_clearance_m = std::min(report.min_clearance_m, d);
    if (d < threshold_m && report.first_violation_s < 0.0) report.first_violation_s = t;
  }
  return report;
}

Status ReplanOptions::Validate() const {
  if (!(lookahead_s > 0.0)) return Status::InvalidArgument("lookahead_s must be > 0");
  if (!(collision_distance_m >= 0.0)) {
    return Status::InvalidArgument("collision_distance_m must be >= 0");
  }
  if (!(goal_tolerance_m >= 0.0)) return Status::InvalidArgument("goal_tolerance_m must be >= 0");
  if (!(check_step_s > 0.0)) return Status::InvalidArgument("check_step_s must be > 0");
  return Status::Ok();
}

const char* ReplanReasonName(ReplanReason reason) {
  switch (reason) {
    case ReplanReason::kNone:
      return "none";
    case ReplanReason::kNoTrajectory:
      return "no trajectory";
    case ReplanReason::kGoalChanged:
      return "goal changed";
    case ReplanReason::kCollisionAhead:
      return "collision ahead";
  }
  return "unknown";
}

ReplanDecision CheckReplan(const UniformBSpline& trajectory, double t_now_s,
                           const Eigen::Vector3d& goal_W, const DistanceField& field,
                           const ReplanOptions& options) {
  ReplanDecision decision;
  if (trajectory.empty()) {
    decision.replan = true;
    decision.reason = ReplanReason::kNoTrajectory;
    return decision;
  }
  const ClearanceReport clearance =
      CheckClearance(trajectory, field, t_now_s, t_now_s + options.lookahead_s,
                     options.collision_distance_m, options.check_step_s);
  decision.min_clearance_m = clearance.min_clearance_m;
  const Eigen::Vector3d end_W = trajectory.Position(trajectory.duration_s());
  if (!goal_W.allFinite() || (end_W - goal_W).norm() > options.goal_tolerance_m) {
    decision.replan = true;
    decision.reason = ReplanReason::kGoalChanged;
    return decision;
  }
  if (!clearance.clear()) {
    decision.replan = true;
    decision.reason = ReplanReason::kCollisionAhead;
    decision.collision_time_s = clearance.first_violation_s;
  }
  return decision;
}

}  // namespace vantage
