#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/common/dynamic_obstacle.h"
#include "core/common/status.h"
#include "core/flight/bspline.h"
#include "core/flight/distance_field.h"

namespace vantage {

/// How the MPC models a tracked moving obstacle (docs/flight-control.md).
enum class DynamicObstacleShape {
  /// The tracked box itself: the hinge is on the Euclidean distance to the box,
  /// max(0, dynamic_safety_distance_m - d). A person standing on the floor is a tall box, so
  /// beside it the push is horizontal and never towards the floor or over the head.
  kBox,
  /// The paper's model: the box's enclosing ellipsoid (semi-axes sqrt(3) * half size) inflated
  /// by dynamic_safety_distance_m. Below the centre its gradient points down, above it up.
  kEllipsoid,
};

const char* DynamicObstacleShapeName(DynamicObstacleShape shape);

/// Which solver minimises the MPC's cost (docs/flight-control.md, "The MPC's solver").
enum class MpcSolver {
  /// SolveBoxedLeastSquares (core/flight/boxed_least_squares.h): Ceres's projected
  /// Levenberg-Marquardt method, written for this problem's structure (a constant triangular
  /// linear part and a few active hinge rows). Several times faster; no clock inside. Opt-in.
  kStructured,
  /// ceres::Solve with DENSE_NORMAL_CHOLESKY over the whole dense Jacobian: the default and the
  /// reference.
  kCeres,
};

/// "structured" or "ceres".
const char* MpcSolverName(MpcSolver solver);
/// Parses an MpcSolverName; false (and `solver` untouched) for any other name.
bool ParseMpcSolver(const std::string& name, MpcSolver* solver);

/// Settings of the tracking MPC (paper Eq. 3). State x = [p, v], control u = a, double
/// integrator p+ = p + v dt + a dt^2 / 2, v+ = v + a dt. Only the controls are optimized; the
/// states come from a forward rollout inside one dense cost function with analytic Jacobian.
/// Constraints other than the acceleration box are squared hinge penalties.
struct MpcControllerOptions {
  /// Horizon length N (control steps). Default 30.
  int horizon_steps = 30;
  /// Step length dt, seconds. Default 0.1 s.
  double step_s = 0.1;
  /// Acceleration bound per axis |a_x|, |a_y|, |a_z| <= this, m/s^2; Ceres parameter bounds.
  /// Default 2.0 m/s^2.
  double max_accel_mps2 = 2.0;
  /// Deceleration of the braking fallback (a solve that fails, times out or ends in an
  /// obstacle), m/s^2: the airframe's, not the cruise's, since braking is the last resort and
  /// must stop short of the wall it was heading for. Never less than max_accel_mps2 is used;
  /// 0 (the default) means max_accel_mps2. The executor sets its evasion deceleration.
  double brake_accel_mps2 = 0.0;
  /// Speed limit (norm), m/s; hinge penalty. Default 1.5 m/s.
  double max_speed_mps = 1.5;
  /// Tracking weight on position error, 1/m^2. Default 10.
  double weight_position = 10.0;
  /// Tracking weight on velocity error, s^2/m^2. Default 1.
  double weight_velocity = 1.0;
  /// Effort weight lambda_u on |a|^2. Default 0.1.
  double weight_accel = 0.1;
  /// Weight on |a_k - a_{k-1}|^2 (smooth controls). Default 0.1.
  double weight_accel_change = 0.1;
  /// Weight of the speed-limit hinge. Default 1000.
  double weight_speed_limit = 1000.0;
  /// Weight of the static-obstacle hinge (safety_distance - distance). Default 10000: walls
  /// must win over the dynamic hinge when the drone is squeezed between a wall and a person
  /// (at equal pull a static penetration is a tenth of the dynamic one).
  double weight_static = 10000.0;
  /// Weight of the dynamic-obstacle hinge (metres inside the safety zone). Default 1000.
  double weight_dynamic = 1000.0;
  /// The static hinge is active below this distance-field value, metres. Default 0.5 m
  /// (drone radius 0.3 m + safety margin 0.2 m).
  double static_safety_distance_m = 0.5;
  /// Shape of a moving obstacle in the dynamic hinge. Default kBox.
  DynamicObstacleShape dynamic_shape = DynamicObstacleShape::kBox;
  /// The dynamic hinge is active closer than this to the obstacle (kBox), or inside the
  /// enclosing ellipsoid inflated by this (kEllipsoid), metres. Default 0.8 m: the drone
  /// radius 0.3 m plus 0.5 m, one second of a walking person, because people turn and the
  /// detector's velocity is noisy.
  double dynamic_safety_distance_m = 0.8;
  /// kBox only: a moving obstacle is a vertical column from the floor to the sky around its
  /// box's footprint, so only the horizontal distance counts. The drone never plans to fly over
  /// a person (rules for operations over people forbid it, and a person can raise an arm) nor
  /// under one: a track's height is noisy (the detector's position and velocity noise is 3-D),
  /// and a box predicted to float 0.3 m above the floor must not open an escape route under
  /// it, which once drove the drone into the floor. A drone beside, above or below a box is
  /// pushed sideways. Default true.
  bool dynamic_floor_to_sky = true;
  /// Moving obstacles are predicted at constant velocity for at most this long and then held
  /// where they are (people turn; a 3 s straight-line prediction sends the drone fleeing into
  /// walls), seconds. Default 1.5 s.
  double dynamic_prediction_s = 1.5;
  /// Clearance that counts as a collision when checking a plan (static distance, distance to a
  /// dynamic box, or the ellipsoid inflated only by this), metres. Default 0.3 m (the drone
  /// radius).
  double collision_distance_m = 0.3;
  /// The solver. Default kCeres: with kStructured the doorway world of
  /// people_safety_system_test flew into a wall at 0.9 m/s under the people guard, where Ceres
  /// did not (docs/flight-control.md, "The MPC's solver"); until that is understood the
  /// structured solver is opt-in (`vantage sim --mpc-solver structured`).
  MpcSolver solver = MpcSolver::kCeres;
  /// Iteration cap (accepted plus rejected steps) of either solver: what ends a solve that has
  /// not converged. Default 15.
  int max_iterations = 15;
  /// Wall-time cap per solve, seconds: a solve that takes longer is not used (kTimeout; Ceres
  /// stops at it, the structured solver is judged when it returns). A safety net for a loaded
  /// companion computer, not what decides solutions: deterministic runs set it out of reach.
  /// Default 0.015 s.
  double max_solver_time_s = 0.015;

  Status Validate() const;
};

/// One reference sample, at t0 + k dt for k = 0..N.
struct MpcReferencePoint {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  /// Yaw setpoint, radians, counter-clockwise from +x; passed through to the output.
  double yaw_rad = 0.0;
};

/// Samples `reference` at t0 + k dt, k = 0..N (clamped to its end), with a constant yaw.
std::vector<MpcReferencePoint> SampleReference(const UniformBSpline& reference, double t0_s,
                                               int horizon_steps, double step_s, double yaw_rad);

/// A setpoint for the flight controller. World frame.
struct MpcSetpoint {
  double t_s = 0.0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
};

enum class MpcOutcome {
  kSolved,  ///< A fresh solution is in use.
  /// The solve failed, timed out or ran into a static obstacle; the previous plan is still
  /// collision-free.
  kKeptPrevious,
  kBraking,  ///< Fallback: maximum deceleration to a stop along the current velocity.
};

const char* MpcOutcomeName(MpcOutcome outcome);

struct MpcSummary {
  /// OK when a fresh solution is in use; otherwise why not (kTimeout, kInternal for a solver
  /// failure or a non-finite value, kInvalidArgument for bad options/input, kInfeasible for
  /// a solution that still collides). A solution that comes closer than collision_distance_m
  /// to a static obstacle, or closer than the vehicle already is, is never used (walls are
  /// hard; the static hinge alone is a penalty): the outcome is then kKeptPrevious or
  /// kBraking with the reason "solution into a static obstacle". A solution that only keeps
  /// a dynamic collision is used (kSolved, status kInfeasible): braking does not help against
  /// a person who walks into the drone.
  Status status;
  MpcOutcome outcome = MpcOutcome::kBraking;
  /// Why a fallback was taken; empty when solved.
  std::string fallback_reason;
  int iterations = 0;
  /// Wall time of the Ceres solve, milliseconds (informational, not deterministic).
  double solve_time_ms = 0.0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  /// Constraint violations left in the plan in use (after any fallback):
  /// largest speed above max_speed_mps, m/s (0 when within);
  double max_speed_excess_mps = 0.0;
  /// smallest distance-field value along the plan, metres (infinity without a field);
  double min_static_clearance_m = 0.0;
  /// smallest dynamic margin over obstacles and steps, >= 1 outside the safety zone (infinity
  /// if none): for kBox the distance to the box over dynamic_safety_distance_m (the distance
  /// itself when that is 0; negative inside); for kEllipsoid the normalized radius
  /// |diag(1/axes) (p - c)| with axes inflated by dynamic_safety_distance_m;
  double min_dynamic_margin = 0.0;
  /// No step is closer than collision_distance_m to a static obstacle or inside a dynamic
  /// obstacle's box (ellipsoid) grown by collision_distance_m.
  bool collision_free = false;
};

struct MpcLinearPart;  // Defined in core/flight/internal/mpc_problem.h.

/// Receding-horizon tracking controller. Call Solve() once per control period (typically
/// 10-20 Hz) and Sample() at the setpoint rate (50-100 Hz). Not thread-safe.
class MpcController {
 public:
  explicit MpcController(const MpcControllerOptions& options = MpcControllerOptions());

  const MpcControllerOptions& options() const { return options_; }

  /// Solves from the current state (p, v; its acceleration is ignored) at time `t_s` towards
  /// `reference` (N + 1 points at t_s + k dt). `field` may be null (no static obstacles).
  /// Obstacle tracks are given at time t_s and predicted with constant velocity for
  /// dynamic_prediction_s; a prediction also stops where the track's box would run into the
  /// field's obstacles (people do not walk through walls). Warm-starts
  /// from the previous solution shifted to t_s. Never leaves a non-finite plan. With invalid
  /// options it reports kInvalidArgument, switches to the default options and brakes.
  MpcSummary Solve(double t_s, const KinematicState& state,
                   const std::vector<MpcReferencePoint>& reference, const DistanceField* field,
                   const std::vector<DynamicObstacleTrack>& obstacles);

  /// The plan at time `t_s` (same clock as Solve), exact for the double integrator between
  /// steps; before the plan it gives the first state, after it the last state with zero
  /// acceleration. Without a plan it gives a zero setpoint. Always finite.
  MpcSetpoint Sample(double t_s) const;

  bool has_plan() const { return !plan_controls_.empty(); }
  /// Controls of the plan in use (N entries, step_s apart from plan_start_s()).
  const std::vector<Eigen::Vector3d>& plan_controls() const { return plan_controls_; }
  /// States of the plan in use (N + 1 entries).
  const std::vector<Eigen::Vector3d>& plan_positions() const { return plan_positions_; }
  const std::vector<Eigen::Vector3d>& plan_velocities() const { return plan_velocities_; }
  double plan_start_s() const { return plan_start_s_; }

  /// Forgets the plan and the warm start.
  void Reset();

  /// Fault injection (the simulator's `mpc-fail` fault, tests): the next `count` solves fail
  /// as a solver failure would, after the input checks, and take the usual fallback (keep the
  /// previous plan while it is collision-free, else brake) with the reason "injected solver
  /// failure". Not used in flight.
  void InjectFailures(int count) { injected_failures_ = count > 0 ? count : 0; }

 private:
  void SetPlan(double t_s, const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
               const std::vector<Eigen::Vector3d>& controls, const std::vector<double>& yaws);
  void Brake(double t_s, const KinematicState& state, const std::vector<double>& yaws);
  // Fills the violation fields of `summary` for the plan in use.
  void MeasurePlan(const DistanceField* field, const std::vector<DynamicObstacleTrack>& obstacles,
                   double obstacles_time_s, MpcSummary* summary) const;

  MpcControllerOptions options_;
  // The options-only part of the problem (condensed tracking rows), built on first use.
  std::shared_ptr<const MpcLinearPart> linear_;
  double plan_start_s_ = 0.0;
  std::vector<Eigen::Vector3d> plan_controls_;
  std::vector<Eigen::Vector3d> plan_positions_;
  std::vector<Eigen::Vector3d> plan_velocities_;
  std::vector<double> plan_yaws_;
  int injected_failures_ = 0;
};

/// The residual vector of the MPC problem and, when `jacobian` is non-null, its Jacobian with
/// respect to the stacked controls [a_0; a_1; ...; a_{N-1}] (3N columns), exactly as the
/// controller's cost function computes them (the linear tracking/effort rows condensed into
/// 3N rows, then speed, static and dynamic hinge rows; see docs/flight-control.md). When
/// `cost` is non-null it receives the full objective
///   sum_k w_p|p_k - p_ref_k|^2 + w_v|v_k - v_ref_k|^2 + w_u|a_k|^2 + w_du|a_k - a_{k-1}|^2
///         + hinge penalties,
/// which is |residuals|^2 plus a constant. Returns false when a value is not finite.
/// Exposed for gradient tests and diagnostics.
bool EvaluateMpcResiduals(const MpcControllerOptions& options, const KinematicState& state,
                          const std::vector<MpcReferencePoint>& reference,
                          const DistanceField* field,
                          const std::vector<DynamicObstacleTrack>& obstacles,
                          const Eigen::VectorXd& controls, Eigen::VectorXd* residuals,
                          Eigen::MatrixXd* jacobian, double* cost = nullptr);

}  // namespace vantage
