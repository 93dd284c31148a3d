#include "core/flight/mpc_controller.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <ceres/ceres.h>

#include "core/common/angles.h"
#include "core/common/enum_names.h"
#include "core/flight/boxed_least_squares.h"
#include "core/flight/internal/mpc_problem.h"

namespace vantage {
namespace {

using mpc_internal::BuildMpcLinearPart;
using mpc_internal::CheckPlan;
using mpc_internal::CopyViolations;
using mpc_internal::MpcProblem;
using mpc_internal::PlanViolations;
using mpc_internal::ReferenceFinite;
using mpc_internal::Rollout;

class MpcCostFunction final : public ceres::CostFunction {
 public:
  explicit MpcCostFunction(const MpcProblem& problem) : problem_(problem) {
    set_num_residuals(problem.num_residuals());
    mutable_parameter_block_sizes()->push_back(problem.num_parameters());
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    return problem_.Evaluate(parameters[0], residuals, jacobians ? jacobians[0] : nullptr);
  }

 private:
  const MpcProblem& problem_;
};

}  // namespace

const char* MpcOutcomeName(MpcOutcome outcome) {
  switch (outcome) {
    case MpcOutcome::kSolved:
      return "solved";
    case MpcOutcome::kKeptPrevious:
      return "kept previous";
    case MpcOutcome::kBraking:
      return "braking";
  }
  return "unknown";
}

const char* DynamicObstacleShapeName(DynamicObstacleShape shape) {
  switch (shape) {
    case DynamicObstacleShape::kBox:
      return "box";
    case DynamicObstacleShape::kEllipsoid:
      return "ellipsoid";
  }
  return "unknown";
}

const char* MpcSolverName(MpcSolver solver) {
  switch (solver) {
    case MpcSolver::kStructured:
      return "structured";
    case MpcSolver::kCeres:
      return "ceres";
  }
  return "unknown";
}

bool ParseMpcSolver(const std::string& name, MpcSolver* solver) {
  constexpr MpcSolver kAll[] = {MpcSolver::kCeres, MpcSolver::kStructured};
  return ParseByName(name, kAll, MpcSolverName, solver);
}

Status MpcControllerOptions::Validate() const {
  if (horizon_steps < 2 || horizon_steps > 200) {
    return Status::InvalidArgument("horizon_steps must be in [2, 200]");
  }
  if (!(step_s > 0.0 && step_s <= 1.0)) return Status::InvalidArgument("step_s must be in (0, 1]");
  if (!(max_accel_mps2 > 0.0)) return Status::InvalidArgument("max_accel_mps2 must be > 0");
  if (!(max_speed_mps > 0.0)) return Status::InvalidArgument("max_speed_mps must be > 0");
  if (!(brake_accel_mps2 >= 0.0) || !std::isfinite(brake_accel_mps2)) {
    return Status::InvalidArgument("brake_accel_mps2 must be finite and >= 0");
  }
  const std::pair<const char*, double> weights[] = {{"weight_position", weight_position},
                                                    {"weight_velocity", weight_velocity},
                                                    {"weight_accel", weight_accel},
                                                    {"weight_accel_change", weight_accel_change},
                                                    {"weight_speed_limit", weight_speed_limit},
                                                    {"weight_static", weight_static},
                                                    {"weight_dynamic", weight_dynamic}};
  for (const auto& [name, value] : weights) {
    if (!(value >= 0.0) || !std::isfinite(value)) {
      return Status::InvalidArgument(std::string(name) + " must be finite and >= 0");
    }
  }
  if (!(static_safety_distance_m >= 0.0)) {
    return Status::InvalidArgument("static_safety_distance_m must be >= 0");
  }
  if (dynamic_shape != DynamicObstacleShape::kBox &&
      dynamic_shape != DynamicObstacleShape::kEllipsoid) {
    return Status::InvalidArgument("dynamic_shape must be kBox or kEllipsoid");
  }
  if (solver != MpcSolver::kStructured && solver != MpcSolver::kCeres) {
    return Status::InvalidArgument("solver must be kStructured or kCeres");
  }
  if (!(dynamic_safety_distance_m >= 0.0)) {
    return Status::InvalidArgument("dynamic_safety_distance_m must be >= 0");
  }
  if (!(dynamic_prediction_s >= 0.0) || !std::isfinite(dynamic_prediction_s)) {
    return Status::InvalidArgument("dynamic_prediction_s must be finite and >= 0");
  }
  if (!(collision_distance_m >= 0.0)) {
    return Status::InvalidArgument("collision_distance_m must be >= 0");
  }
  if (max_iterations < 0) return Status::InvalidArgument("max_iterations must be >= 0");
  if (!(max_solver_time_s > 0.0)) return Status::InvalidArgument("max_solver_time_s must be > 0");
  return Status::Ok();
}

std::vector<MpcReferencePoint> SampleReference(const UniformBSpline& reference, double t0_s,
                                               int horizon_steps, double step_s, double yaw_rad) {
  std::vector<MpcReferencePoint> out(std::max(0, horizon_steps) + 1);
  for (int k = 0; k <= horizon_steps; ++k) {
    const double t = t0_s + k * step_s;
    out[k].p_W = reference.Position(t);
    // Past the end of the reference the target is to hold still there.
    out[k].v_W = t <= reference.duration_s() ? reference.Velocity(t) : Eigen::Vector3d::Zero();
    out[k].yaw_rad = yaw_rad;
  }
  return out;
}

MpcController::MpcController(const MpcControllerOptions& options) : options_(options) {}

void MpcController::Reset() {
  plan_controls_.clear();
  plan_positions_.clear();
  plan_velocities_.clear();
  plan_yaws_.clear();
  plan_start_s_ = 0.0;
}

void MpcController::SetPlan(double t_s, const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
                            const std::vector<Eigen::Vector3d>& controls,
                            const std::vector<double>& yaws) {
  plan_start_s_ = t_s;
  plan_controls_ = controls;
  Rollout(p0, v0, controls, options_.step_s, &plan_positions_, &plan_velocities_);
  plan_yaws_ = yaws;
  plan_yaws_.resize(plan_positions_.size(), yaws.empty() ? 0.0 : yaws.back());
}

void MpcController::Brake(double t_s, const KinematicState& state,
                          const std::vector<double>& yaws) {
  // Decelerate along the velocity at the braking deceleration until stopped (the norm stays
  // within it): the airframe's, which may exceed the cruise's max_accel_mps2.
  const double dt = options_.step_s;
  const double decel = std::max(options_.brake_accel_mps2, options_.max_accel_mps2);
  std::vector<Eigen::Vector3d> controls;
  controls.reserve(options_.horizon_steps);
  Eigen::Vector3d v = state.v_W;
  for (int k = 0; k < options_.horizon_steps; ++k) {
    const double speed = v.norm();
    Eigen::Vector3d a = Eigen::Vector3d::Zero();
    if (speed > 1e-9) a = -v / speed * std::min(decel, speed / dt);
    controls.push_back(a);
    v += dt * a;
  }
  SetPlan(t_s, state.p_W, state.v_W, controls, yaws);
}

void MpcController::MeasurePlan(const DistanceField* field,
                                const std::vector<DynamicObstacleTrack>& obstacles,
                                double obstacles_time_s, MpcSummary* summary) const {
  CopyViolations(CheckPlan(options_, plan_start_s_, plan_positions_, plan_velocities_,
                           obstacles_time_s, field, obstacles, obstacles_time_s),
                 summary);
}

MpcSummary MpcController::Solve(double t_s, const KinematicState& state,
                                const std::vector<MpcReferencePoint>& reference,
                                const DistanceField* field,
                                const std::vector<DynamicObstacleTrack>& obstacles) {
  MpcSummary summary;
  // Invalid options: switch to the defaults (known valid) first, so that everything below,
  // braking included, works with a sane step, horizon and bound.
  const Status options_status = options_.Validate();
  if (!options_status.ok()) {
    options_ = MpcControllerOptions();
    linear_.reset();
  }
  const int n = options_.horizon_steps;

  // Yaw setpoints: the caller's, or the current ones when the reference is unusable.
  std::vector<double> yaws;
  const bool reference_ok =
      static_cast<int>(reference.size()) == n + 1 && ReferenceFinite(reference);
  if (reference_ok) {
    for (const MpcReferencePoint& r : reference) yaws.push_back(WrapAngle(r.yaw_rad));
  } else {
    yaws.assign(n + 1, has_plan() ? Sample(t_s).yaw_rad : 0.0);
  }

  auto fall_back = [&](Status status, const std::string& reason, bool may_keep) {
    summary.status = std::move(status);
    summary.fallback_reason = reason;
    bool keep = false;
    if (may_keep && has_plan()) {
      const double plan_end = plan_start_s_ + options_.step_s * n;
      if (t_s < plan_end - options_.step_s) {
        keep = CheckPlan(options_, plan_start_s_, plan_positions_, plan_velocities_, t_s, field,
                         obstacles, t_s)
                   .collision_free;
      }
    }
    if (keep) {
      summary.outcome = MpcOutcome::kKeptPrevious;
    } else {
      summary.outcome = MpcOutcome::kBraking;
      KinematicState from = state;
      if (!state.p_W.allFinite() || !state.v_W.allFinite()) {
        // No trustworthy state: brake from where the plan says we are, or hold the reference.
        if (has_plan()) {
          const MpcSetpoint s = Sample(t_s);
          from.p_W = s.p_W;
          from.v_W = s.v_W;
        } else {
          from.p_W = (!reference.empty() && reference[0].p_W.allFinite()) ? reference[0].p_W
                                                                          : Eigen::Vector3d::Zero();
          from.v_W.setZero();
        }
      }
      Brake(t_s, from, yaws);
    }
    MeasurePlan(field, obstacles, t_s, &summary);
    return summary;
  };

  if (!options_status.ok()) {
    return fall_back(options_status, "invalid options: " + options_status.message(), false);
  }
  if (!std::isfinite(t_s) || !state.p_W.allFinite() || !state.v_W.allFinite()) {
    return fall_back(Status::InvalidArgument("time and state must be finite"),
                     "non-finite time or state", false);
  }
  if (!reference_ok) {
    return fall_back(Status::InvalidArgument("reference needs horizon_steps + 1 = " +
                                             std::to_string(n + 1) + " finite points"),
                     "bad reference", true);
  }
  for (const DynamicObstacleTrack& track : obstacles) {
    if (!track.center_W.allFinite() || !track.velocity_W.allFinite() ||
        !track.half_size_m.allFinite()) {
      return fall_back(Status::InvalidArgument("dynamic obstacle tracks must be finite"),
                       "non-finite obstacle track", true);
    }
  }

  if (injected_failures_ > 0) {
    --injected_failures_;
    return fall_back(Status::Infeasible("injected solver failure"), "injected solver failure",
                     true);
  }

  // Warm start: the previous controls shifted to t_s, else the reference's feed-forward.
  const double bound = options_.max_accel_mps2;
  Eigen::VectorXd x(3 * n);
  if (has_plan()) {
    const int shift = static_cast<int>(std::lround((t_s - plan_start_s_) / options_.step_s));
    for (int k = 0; k < n; ++k) {
      const int src = k + shift;
      Eigen::Vector3d a = Eigen::Vector3d::Zero();
      if (src >= 0 && src < static_cast<int>(plan_controls_.size())) a = plan_controls_[src];
      x.segment<3>(3 * k) = a;
    }
  } else {
    for (int k = 0; k < n; ++k) {
      x.segment<3>(3 * k) = (reference[k + 1].v_W - reference[k].v_W) / options_.step_s;
    }
  }
  for (int i = 0; i < x.size(); ++i)
    x(i) = std::isfinite(x(i)) ? std::clamp(x(i), -bound, bound) : 0.0;

  if (linear_ == nullptr) linear_ = std::make_shared<MpcLinearPart>(BuildMpcLinearPart(options_));
  const MpcProblem problem(options_, *linear_, state, reference, field, obstacles);
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed_ms = [&t0]() {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  };
  bool timed_out = false;
  if (options_.solver == MpcSolver::kStructured) {
    BoxedLeastSquaresOptions lm;
    lm.max_iterations = options_.max_iterations;
    lm.function_tolerance = 1e-5;
    lm.gradient_tolerance = 1e-8;
    lm.parameter_tolerance = 1e-6;
    const NonlinearRows rows = [&problem](const Eigen::VectorXd& u, Eigen::VectorXd* values,
                                          Eigen::MatrixXd* jacobian) {
      return problem.ActiveRows(u.data(), values, jacobian);
    };
    const BoxedLeastSquaresSummary lm_summary = SolveBoxedLeastSquares(
        linear_->upper, linear_->normal, problem.offset(), bound, rows, lm, &x);
    summary.solve_time_ms = elapsed_ms();
    summary.iterations = lm_summary.iterations;
    summary.initial_cost = lm_summary.initial_cost + problem.constant();
    summary.final_cost = lm_summary.final_cost + problem.constant();
    if (lm_summary.termination == BoxedLeastSquaresTermination::kFailure) {
      return fall_back(Status(StatusCode::kInternal, "MPC solver failed: " + lm_summary.message),
                       "solver failure", true);
    }
  } else {
    ceres::Problem::Options problem_options;
    problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem ceres_problem(problem_options);
    ceres_problem.AddResidualBlock(new MpcCostFunction(problem), nullptr, x.data());
    for (int i = 0; i < 3 * n; ++i) {
      ceres_problem.SetParameterLowerBound(x.data(), i, -bound);
      ceres_problem.SetParameterUpperBound(x.data(), i, bound);
    }
    ceres::Solver::Options solver_options;
    solver_options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    solver_options.max_num_iterations = options_.max_iterations;
    solver_options.max_solver_time_in_seconds = options_.max_solver_time_s;
    solver_options.num_threads = 1;
    solver_options.logging_type = ceres::SILENT;
    solver_options.minimizer_progress_to_stdout = false;
    solver_options.function_tolerance = 1e-5;
    solver_options.gradient_tolerance = 1e-8;
    solver_options.parameter_tolerance = 1e-6;
    ceres::Solver::Summary ceres_summary;
    ceres::Solve(solver_options, &ceres_problem, &ceres_summary);
    summary.solve_time_ms = elapsed_ms();
    summary.iterations = ceres_summary.num_successful_steps + ceres_summary.num_unsuccessful_steps;
    // Ceres reports half the squared norm of the condensed residuals.
    summary.initial_cost = 2.0 * ceres_summary.initial_cost + problem.constant();
    summary.final_cost = 2.0 * ceres_summary.final_cost + problem.constant();
    if (ceres_summary.termination_type == ceres::FAILURE ||
        ceres_summary.termination_type == ceres::USER_FAILURE) {
      return fall_back(Status(StatusCode::kInternal, "Ceres failed: " + ceres_summary.message),
                       "solver failure", true);
    }
    timed_out = ceres_summary.termination_type == ceres::NO_CONVERGENCE &&
                ceres_summary.message.find("time") != std::string::npos;
  }
  // The wall-time cap: Ceres stops at it; the structured solver, which has no clock inside, is
  // judged when it returns. A deterministic run sets the cap out of reach.
  if (options_.solver == MpcSolver::kStructured) {
    timed_out = summary.solve_time_ms > 1e3 * options_.max_solver_time_s;
  }
  if (timed_out) {
    return fall_back(
        Status(StatusCode::kTimeout, "the MPC solve hit max_solver_time_s = " +
                                         std::to_string(options_.max_solver_time_s) + " s"),
        "solver timeout", true);
  }
  if (!x.allFinite() || !std::isfinite(summary.final_cost)) {
    return fall_back(Status(StatusCode::kInternal, "the solution is not finite"),
                     "non-finite solution", true);
  }

  std::vector<Eigen::Vector3d> controls(n);
  for (int k = 0; k < n; ++k) {
    controls[k] = x.segment<3>(3 * k).cwiseMax(-bound).cwiseMin(bound);
  }
  std::vector<Eigen::Vector3d> positions, velocities;
  Rollout(state.p_W, state.v_W, controls, options_.step_s, &positions, &velocities);
  for (size_t k = 0; k < positions.size(); ++k) {
    if (!positions[k].allFinite() || !velocities[k].allFinite()) {
      return fall_back(Status(StatusCode::kInternal, "the rollout is not finite"),
                       "non-finite rollout", true);
    }
  }
  // The fresh plan's violations, measured once: for the wall check below and for the summary.
  const PlanViolations fresh =
      CheckPlan(options_, t_s, positions, velocities, t_s, field, obstacles, t_s);
  // Walls are hard: the static hinge is a penalty, and a strong enough push from a person's
  // safety zone can make it worth paying (the office flight once went through a thin wall at
  // 1.1 m/s while a person walked at the drone). A solution that takes the drone closer than
  // the collision distance to a static obstacle, or closer than it already is when it is
  // there, is not used: the previous plan if it is still collision-free, else braking. (The
  // minimum includes the current state, which alone never trips the check.)
  if (field != nullptr) {
    const double now_m = field->Distance(state.p_W, nullptr);
    const double allowed_m =
        std::min(options_.collision_distance_m, std::isfinite(now_m) ? now_m : 0.0) - 1e-3;
    if (fresh.min_static_clearance_m < allowed_m) {
      char detail[160];
      std::snprintf(detail, sizeof(detail),
                    "the solution runs into a static obstacle (clearance %.3f m, %.3f m now)",
                    fresh.min_static_clearance_m, now_m);
      return fall_back(Status::Infeasible(detail), "solution into a static obstacle", true);
    }
  }
  SetPlan(t_s, state.p_W, state.v_W, controls, yaws);
  summary.outcome = MpcOutcome::kSolved;
  CopyViolations(fresh, &summary);
  if (!summary.collision_free) {
    summary.status =
        Status::Infeasible("the solution keeps a collision: min static clearance " +
                           std::to_string(summary.min_static_clearance_m) +
                           " m, min dynamic margin " + std::to_string(summary.min_dynamic_margin));
  }
  return summary;
}

MpcSetpoint MpcController::Sample(double t_s) const {
  MpcSetpoint out;
  out.t_s = std::isfinite(t_s) ? t_s : plan_start_s_;
  if (!has_plan()) return out;
  const double dt = options_.step_s;
  const int n = static_cast<int>(plan_controls_.size());
  const double tau = out.t_s - plan_start_s_;
  if (tau <= 0.0) {
    out.p_W = plan_positions_[0];
    out.v_W = plan_velocities_[0];
    out.a_W = plan_controls_[0];
    out.yaw_rad = plan_yaws_[0];
    return out;
  }
  const int k = static_cast<int>(std::floor(tau / dt));
  if (k >= n) {
    out.p_W = plan_positions_[n];
    out.v_W = plan_velocities_[n];
    out.a_W.setZero();
    out.yaw_rad = plan_yaws_[n];
    return out;
  }
  const double s = tau - k * dt;
  const Eigen::Vector3d& a = plan_controls_[k];
  out.p_W = plan_positions_[k] + plan_velocities_[k] * s + 0.5 * s * s * a;
  out.v_W = plan_velocities_[k] + s * a;
  out.a_W = a;
  const double dyaw = WrapAngle(plan_yaws_[k + 1] - plan_yaws_[k]);
  out.yaw_rad = WrapAngle(plan_yaws_[k] + dyaw * (s / dt));
  return out;
}

}  // namespace vantage
