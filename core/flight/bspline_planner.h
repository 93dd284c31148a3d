#pragma once

#include <vector>

#include <Eigen/Core>

#include "core/common/status.h"
#include "core/flight/bspline.h"
#include "core/flight/distance_field.h"

namespace vantage {

/// Settings of the static reference planner (paper Eq. 2):
///   J = a_control J_control + a_smooth J_smooth + a_static J_static
/// over the intermediate control points of a uniform B-spline.
struct BsplinePlannerOptions {
  /// Spline order k (degree k - 1). Default 4 (cubic).
  int order = 4;
  /// Spacing of the initial control points along the guide, metres. Default 0.4 m.
  double control_point_spacing_m = 0.4;
  /// Speed used to pick the initial knot span (spacing / speed), and the reparametrization
  /// speed limit, m/s. Default 1.0 m/s.
  double max_speed_mps = 1.0;
  /// Acceleration limit of the reparametrization, m/s^2. Default 1.0 m/s^2.
  double max_accel_mps2 = 1.0;
  /// a_control: weight of the integrated squared acceleration. Default 0.05.
  double weight_control = 0.05;
  /// a_smooth: weight of the integrated squared jerk. Default 0.01.
  double weight_smooth = 0.01;
  /// a_static: weight of the squared hinge (safety_distance - distance) at the collision
  /// samples. Default 200.
  double weight_static = 200.0;
  /// Weight of the feasibility term (not in the paper's Eq. 2; Fast-Planner's lambda_f): the
  /// squared excess of each velocity control point's norm over max_speed_mps and of each
  /// acceleration control point's norm over max_accel_mps2. By the convex hull property the
  /// spline keeps the limits where its derivative control points do. Without it the optimizer
  /// ignored the limits and the time scaling alone had to meet them; a start moving away from
  /// the goal then stretched the spline without end (docs/flight-control.md, "Feasibility").
  /// 0 turns it off. Default 10.
  double weight_feasibility = 10.0;
  /// Distance from obstacles below which the static cost is active, metres. Default 0.7 m
  /// (drone radius 0.3 m + safety margin 0.2 m + 0.2 m optimizer slack).
  double safety_distance_m = 0.7;
  /// Clearance below which the final trajectory counts as colliding, metres. Default 0.3 m
  /// (the drone radius).
  double collision_distance_m = 0.3;
  /// Collision samples per span in the static cost. Default 3.
  int collision_samples_per_span = 3;
  /// Samples per span of the final clearance check. Default 10.
  int check_samples_per_span = 10;
  /// Ceres iteration cap. Default 20.
  int max_iterations = 20;
  /// Ceres wall-time cap, seconds. Default 0.03 s (the authors' planner timeout).
  double max_solver_time_s = 0.03;
  /// Run the time reparametrization after the optimization. Default true.
  bool reparametrize_time = true;
  /// When the time reparametrization does not bring the spline within the limits, Plan()
  /// plans once more with the control points this many times as far apart (more, shorter
  /// spans for the same motion) and keeps that result when it is within the limits or
  /// shorter. The uniform scaling stretches every span alike and refits the start's fixed
  /// points at each step; a start moving fast, or away from the goal, then came out 3-4 times
  /// as long as needed, or not within the limits at all (docs/flight-control.md,
  /// "Feasibility"). In (0, 1); 0 turns the retry off. Default 0.5.
  double retry_spacing_factor = 0.5;

  Status Validate() const;
};

/// What one Plan() call did.
struct BsplinePlanSummary {
  /// OK; kInvalidArgument (options or input); kInfeasible (the result collides or breaks the
  /// limits); kTimeout (Ceres ran out of time: the result is the best iterate, still checked).
  Status status;
  /// The three terms of Eq. 2 and the feasibility term (unweighted), and the weighted total, at
  /// the optimum and before.
  double cost_control = 0.0;
  double cost_smooth = 0.0;
  double cost_static = 0.0;
  double cost_feasibility = 0.0;
  double cost_total = 0.0;
  double initial_cost_total = 0.0;
  /// Smallest distance-field value along the final trajectory, metres.
  double min_clearance_m = 0.0;
  /// min_clearance_m >= collision_distance_m.
  bool collision_free = false;
  int iterations = 0;
  /// Wall time of the whole Plan() call, milliseconds (informational, not deterministic).
  double solve_time_ms = 0.0;
  int num_control_points = 0;
  int num_free_control_points = 0;
  double duration_s = 0.0;
  /// Sampled maxima after the reparametrization.
  double max_speed_mps = 0.0;
  double max_accel_mps2 = 0.0;
  /// The spline is clear of obstacles, but the time reparametrization left it beyond the limits
  /// (status kInfeasible).
  bool limits_exceeded = false;
  /// The first spline was beyond the limits and Plan() planned again at
  /// retry_spacing_factor times the spacing (the summary is of the result kept).
  bool retried = false;
};

/// Static reference planner: a uniform B-spline from the current state to the next viewpoint,
/// optimized with Ceres (one dense residual block, analytic Jacobian) and then reparametrized
/// in time. Stateless and const: one planner may serve several threads.
class BsplinePlanner {
 public:
  explicit BsplinePlanner(const BsplinePlannerOptions& options = BsplinePlannerOptions());

  const BsplinePlannerOptions& options() const { return options_; }

  /// Plans from `start` to `goal` (usually zero velocity and acceleration at a viewpoint).
  /// `guide_W` is a collision-free polyline from start to goal (the caller's A* path on its
  /// map); when empty the straight line is used. The intermediate control points start evenly
  /// spaced along the guide, so the optimizer never starts inside a wall the guide avoids.
  /// The first and last k - 1 control points are fixed by the start and goal states.
  BsplinePlanSummary Plan(const KinematicState& start, const KinematicState& goal,
                          const std::vector<Eigen::Vector3d>& guide_W, const DistanceField& field,
                          UniformBSpline* trajectory) const;

  /// The initial spline Plan() optimizes from: boundary points from the states, intermediate
  /// points along the guide (or the straight line). Exposed for tests and diagnostics.
  UniformBSpline InitialSpline(const KinematicState& start, const KinematicState& goal,
                               const std::vector<Eigen::Vector3d>& guide_W) const;

  /// The weighted objective J of Eq. 2 for `spline` (its knot span held fixed) and, when
  /// `gradient` is non-null, dJ/dQ over the free control points Q_{k-1}..Q_{M-k}, stacked
  /// x, y, z per point. Uses the same residuals and Jacobian as the optimizer.
  double EvaluateCost(const UniformBSpline& spline, const DistanceField& field,
                      Eigen::VectorXd* gradient) const;

 private:
  UniformBSpline InitialSplineAt(const KinematicState& start, const KinematicState& goal,
                                 const std::vector<Eigen::Vector3d>& guide_W,
                                 double spacing_m) const;
  BsplinePlanSummary PlanAt(const KinematicState& start, const KinematicState& goal,
                            const std::vector<Eigen::Vector3d>& guide_W, const DistanceField& field,
                            double spacing_m, UniformBSpline* trajectory) const;
  BsplinePlannerOptions options_;
};

/// Result of a clearance scan along a trajectory.
struct ClearanceReport {
  /// Smallest distance-field value over the scanned interval, metres.
  double min_clearance_m = 0.0;
  /// Time of the first sample below the threshold, seconds; negative when none is.
  double first_violation_s = -1.0;
  bool clear() const { return first_violation_s < 0.0; }
};

/// Scans `trajectory` from `t_begin_s` to `t_end_s` (clamped to its duration) every `step_s`
/// and reports the first time the distance field drops below `threshold_m`. This is the
/// "occupied?" predicate of the planners: threshold = drone radius means collision.
ClearanceReport CheckClearance(const UniformBSpline& trajectory, const DistanceField& field,
                               double t_begin_s, double t_end_s, double threshold_m, double step_s);

/// When to throw the current reference away and plan again.
struct ReplanOptions {
  /// How far ahead of the current time the trajectory is checked, seconds. Default 3 s.
  double lookahead_s = 3.0;
  /// A sample closer than this to an obstacle triggers a replan, metres. Default 0.4 m
  /// (drone radius 0.3 m + 0.1 m).
  double collision_distance_m = 0.4;
  /// The goal moved by more than this from the trajectory's end, metres. Default 0.1 m.
  double goal_tolerance_m = 0.1;
  /// Time step of the scan, seconds. Default 0.05 s.
  double check_step_s = 0.05;

  Status Validate() const;
};

enum class ReplanReason {
  kNone,            ///< Keep the current trajectory.
  kNoTrajectory,    ///< There is no current trajectory.
  kGoalChanged,     ///< The goal is not where the trajectory ends.
  kCollisionAhead,  ///< The map shows an obstacle on the trajectory within the lookahead.
};

const char* ReplanReasonName(ReplanReason reason);

struct ReplanDecision {
  bool replan = false;
  ReplanReason reason = ReplanReason::kNone;
  /// Time of the first sample below the threshold, seconds (kCollisionAhead only), else -1.
  double collision_time_s = -1.0;
  /// Smallest clearance over the lookahead window, metres (0 without a trajectory).
  double min_clearance_m = 0.0;
};

/// Replan trigger: replan when there is no trajectory, when `goal_W` is not where `trajectory`
/// ends, or when the map shows a collision ahead on [t_now_s, t_now_s + lookahead_s].
ReplanDecision CheckReplan(const UniformBSpline& trajectory, double t_now_s,
                           const Eigen::Vector3d& goal_W, const DistanceField& field,
                           const ReplanOptions& options);

}  // namespace vantage
