#include "core/flight/bspline_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <ceres/ceres.h>
#include <Eigen/Cholesky>

namespace vantage {
namespace {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The feasibility hinge aims at this fraction of the limits: the term is soft, and the time
// scaling after it cannot always take back an excess near a fixed start (it refits the start).
constexpr double kFeasibilityMargin = 0.95;

struct Weights {
  double control = 0.0;
  double smooth = 0.0;
  double static_obstacle = 0.0;
  double feasibility = 0.0;
};

// Binomial coefficients with alternating signs: the r-th forward difference stencil.
std::vector<double> DifferenceStencil(int r) {
  std::vector<double> c(r + 1, 0.0);
  double binom = 1.0;
  for (int j = 0; j <= r; ++j) {
    c[j] = (((r - j) % 2 == 0) ? 1.0 : -1.0) * binom;
    binom = binom * (r - j) / (j + 1);
  }
  return c;
}

// The residuals of Eq. 2 over the free control points of one spline, with analytic Jacobian.
// Layout: control (3 per second difference), smooth (3 per jerk difference), static (1 per
// collision sample), feasibility (1 per velocity control point, then 1 per acceleration control
// point, each touching a free point). J = sum of squared residuals.
class SplineResiduals {
 public:
  SplineResiduals(const UniformBSpline& spline, const DistanceField& field,
                  const BsplinePlannerOptions& options, const Weights& weights)
      : field_(field),
        order_(spline.order()),
        dt_(spline.knot_span_s()),
        points_(spline.control_points_W()),
        num_points_(spline.num_control_points()),
        first_free_(spline.order() - 1),
        num_free_(spline.num_control_points() - 2 * (spline.order() - 1)),
        smooth_order_(std::min(3, spline.order() - 1)),
        samples_per_span_(options.collision_samples_per_span),
        safety_distance_m_(options.safety_distance_m),
        max_speed_mps_(options.max_speed_mps),
        max_accel_mps2_(options.max_accel_mps2),
        weights_(weights),
        velocity_stencil_(DifferenceStencil(1)),
        control_stencil_(DifferenceStencil(2)),
        smooth_stencil_(DifferenceStencil(smooth_order_)) {
    const Eigen::MatrixXd basis = UniformBSpline::BasisMatrix(order_);
    sample_weights_.resize(samples_per_span_, order_);
    for (int m = 0; m < samples_per_span_; ++m) {
      const double u = (m + 0.5) / samples_per_span_;
      for (int j = 0; j < order_; ++j) {
        double w = 0.0;
        for (int i = 0; i < order_; ++i) w += std::pow(u, i) * basis(i, j);
        sample_weights_(m, j) = w;
      }
    }
  }

  int num_parameters() const { return 3 * num_free_; }
  int num_control_residuals() const { return 3 * (num_points_ - 2); }
  int num_smooth_residuals() const { return 3 * (num_points_ - smooth_order_); }
  int num_static_residuals() const { return (num_points_ - order_ + 1) * samples_per_span_; }
  // Velocity control points (Q_{i+1} - Q_i) / dt and acceleration control points
  // (Q_i - 2 Q_{i+1} + Q_{i+2}) / dt^2 that involve a free point: i from first_free_ - 1 and
  // first_free_ - 2 up to the last free point.
  int num_velocity_residuals() const { return num_free_ + 1; }
  int num_accel_residuals() const { return num_free_ + 2; }
  int num_feasibility_residuals() const { return num_velocity_residuals() + num_accel_residuals(); }
  int num_nonlinear_residuals() const {
    return num_static_residuals() + num_feasibility_residuals();
  }
  int num_residuals() const {
    return num_control_residuals() + num_smooth_residuals() + num_nonlinear_residuals();
  }

  // `free` holds the free points stacked x, y, z. `jacobian` (row-major, residuals x params)
  // may be null. Returns false when something is not finite.
  bool Evaluate(const double* free, double* residuals, double* jacobian) const {
    Eigen::Matrix3Xd q = points_;
    for (int f = 0; f < num_free_; ++f) {
      q.col(first_free_ + f) = Eigen::Vector3d(free[3 * f], free[3 * f + 1], free[3 * f + 2]);
    }
    Eigen::Map<Eigen::VectorXd> r(residuals, num_residuals());
    r.setZero();
    Eigen::Map<RowMajorMatrix> jac(jacobian, jacobian ? num_residuals() : 0,
                                   jacobian ? num_parameters() : 0);
    if (jacobian) jac.setZero();

    int row = 0;
    // Difference terms: sqrt(w dt) / dt^r * sum_j c_j Q_{i+j}, i.e. the derivative control
    // points, integrated over a knot span each.
    auto add_difference = [&](const std::vector<double>& stencil, double weight) {
      const int r_order = static_cast<int>(stencil.size()) - 1;
      const double scale = std::sqrt(weight * dt_) / std::pow(dt_, r_order);
      for (int i = 0; i + r_order < num_points_; ++i) {
        Eigen::Vector3d value = Eigen::Vector3d::Zero();
        for (int j = 0; j <= r_order; ++j) value += stencil[j] * q.col(i + j);
        r.segment<3>(row) = scale * value;
        if (jacobian) {
          for (int j = 0; j <= r_order; ++j) {
            const int f = i + j - first_free_;
            if (f < 0 || f >= num_free_) continue;
            for (int c = 0; c < 3; ++c) jac(row + c, 3 * f + c) = scale * stencil[j];
          }
        }
        row += 3;
      }
    };
    add_difference(control_stencil_, weights_.control);
    add_difference(smooth_stencil_, weights_.smooth);

    const int linear_rows = row;
    return EvaluateNonlinear(free, residuals + linear_rows,
                             jacobian
                                 ? jacobian + static_cast<size_t>(linear_rows) * num_parameters()
                                 : nullptr) &&
           r.allFinite();
  }

  // Only the static and feasibility rows (num_nonlinear_residuals() of them), same conventions.
  bool EvaluateNonlinear(const double* free, double* residuals, double* jacobian) const {
    Eigen::Matrix3Xd q = points_;
    for (int f = 0; f < num_free_; ++f) {
      q.col(first_free_ + f) = Eigen::Vector3d(free[3 * f], free[3 * f + 1], free[3 * f + 2]);
    }
    Eigen::Map<Eigen::VectorXd> r(residuals, num_nonlinear_residuals());
    r.setZero();
    Eigen::Map<RowMajorMatrix> jac(jacobian, jacobian ? num_nonlinear_residuals() : 0,
                                   jacobian ? num_parameters() : 0);
    if (jacobian) jac.setZero();
    const double sqrt_static = std::sqrt(weights_.static_obstacle);
    const int num_spans = num_points_ - order_ + 1;
    int row = 0;
    for (int s = 0; s < num_spans; ++s) {
      for (int m = 0; m < samples_per_span_; ++m, ++row) {
        Eigen::Vector3d p = Eigen::Vector3d::Zero();
        for (int j = 0; j < order_; ++j) p += sample_weights_(m, j) * q.col(s + j);
        Eigen::Vector3d grad = Eigen::Vector3d::Zero();
        const double d = field_.Distance(p, &grad);
        if (!std::isfinite(d) || !grad.allFinite()) return false;
        if (d >= safety_distance_m_) continue;
        r(row) = sqrt_static * (safety_distance_m_ - d);
        if (!jacobian) continue;
        for (int j = 0; j < order_; ++j) {
          const int f = s + j - first_free_;
          if (f < 0 || f >= num_free_) continue;
          jac.block<1, 3>(row, 3 * f) = -sqrt_static * sample_weights_(m, j) * grad.transpose();
        }
      }
    }
    // Feasibility: a hinge on the norm of each derivative control point beyond its limit.
    const double sqrt_feasibility = std::sqrt(weights_.feasibility);
    auto add_hinge = [&](int first, const std::vector<double>& stencil, double scale,
                         double limit) {
      Eigen::Vector3d value = Eigen::Vector3d::Zero();
      for (size_t j = 0; j < stencil.size(); ++j) value += stencil[j] * q.col(first + j);
      value *= scale;
      const double norm = value.norm();
      if (sqrt_feasibility > 0.0 && norm > limit) {
        r(row) = sqrt_feasibility * (norm - limit);
        if (jacobian) {
          const Eigen::RowVector3d unit = value.transpose() / norm;
          for (size_t j = 0; j < stencil.size(); ++j) {
            const int f = first + static_cast<int>(j) - first_free_;
            if (f < 0 || f >= num_free_) continue;
            jac.block<1, 3>(row, 3 * f) = sqrt_feasibility * scale * stencil[j] * unit;
          }
        }
      }
      ++row;
    };
    for (int i = first_free_ - 1; i < first_free_ + num_free_; ++i) {
      add_hinge(i, velocity_stencil_, 1.0 / dt_, kFeasibilityMargin * max_speed_mps_);
    }
    for (int i = first_free_ - 2; i < first_free_ + num_free_; ++i) {
      add_hinge(i, control_stencil_, 1.0 / (dt_ * dt_), kFeasibilityMargin * max_accel_mps2_);
    }
    return r.allFinite();
  }

  // Splits sum r^2 into the four groups.
  void GroupCosts(const Eigen::VectorXd& r, double* control, double* smooth,
                  double* static_obstacle, double* feasibility) const {
    const int nc = num_control_residuals();
    const int ns = num_smooth_residuals();
    *control = r.head(nc).squaredNorm();
    *smooth = r.segment(nc, ns).squaredNorm();
    *static_obstacle = r.segment(nc + ns, num_static_residuals()).squaredNorm();
    *feasibility = r.tail(num_feasibility_residuals()).squaredNorm();
  }

 private:
  const DistanceField& field_;
  int order_;
  double dt_;
  Eigen::Matrix3Xd points_;
  int num_points_;
  int first_free_;
  int num_free_;
  int smooth_order_;
  int samples_per_span_;
  double safety_distance_m_;
  double max_speed_mps_;
  double max_accel_mps2_;
  Weights weights_;
  std::vector<double> velocity_stencil_;
  std::vector<double> control_stencil_;
  std::vector<double> smooth_stencil_;
  Eigen::MatrixXd sample_weights_;
};

// The objective as Ceres sees it. The control and smooth rows are linear in the free points,
// r_lin = J x + r_0, so their squared norm is |U x + c|^2 + const with U^T U = J^T J: the
// solver gets 3F condensed rows plus the static rows instead of about 6F + static rows.
class CondensedSplineCost final : public ceres::CostFunction {
 public:
  // `x0` is any free vector at which `residuals` evaluates finitely.
  CondensedSplineCost(const SplineResiduals& residuals, const Eigen::VectorXd& x0)
      : residuals_(residuals) {
    const int params = residuals.num_parameters();
    const int linear_rows = residuals.num_control_residuals() + residuals.num_smooth_residuals();
    Eigen::VectorXd r(residuals.num_residuals());
    RowMajorMatrix jac(residuals.num_residuals(), params);
    residuals.Evaluate(x0.data(), r.data(), jac.data());
    const Eigen::MatrixXd j_lin = jac.topRows(linear_rows);
    const Eigen::VectorXd r0 = r.head(linear_rows) - j_lin * x0;
    Eigen::MatrixXd normal = j_lin.transpose() * j_lin;
    normal.diagonal().array() += 1e-12;
    upper_ = normal.llt().matrixU();
    offset_ = upper_.transpose().triangularView<Eigen::Lower>().solve(j_lin.transpose() * r0);
    constant_ = r0.squaredNorm() - offset_.squaredNorm();
    set_num_residuals(params + residuals.num_nonlinear_residuals());
    mutable_parameter_block_sizes()->push_back(params);
  }

  double constant() const { return constant_; }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const int params = residuals_.num_parameters();
    Eigen::Map<const Eigen::VectorXd> x(parameters[0], params);
    Eigen::Map<Eigen::VectorXd>(residuals, params) =
        upper_.triangularView<Eigen::Upper>() * x + offset_;
    double* jac = (jacobians && jacobians[0]) ? jacobians[0] : nullptr;
    if (jac) {
      Eigen::Map<RowMajorMatrix>(jac, params, params) = upper_.triangularView<Eigen::Upper>();
    }
    return residuals_.EvaluateNonlinear(parameters[0], residuals + params,
                                        jac ? jac + static_cast<size_t>(params) * params : nullptr);
  }

 private:
  const SplineResiduals& residuals_;
  Eigen::MatrixXd upper_;
  Eigen::VectorXd offset_;
  double constant_ = 0.0;
};

Weights OptionWeights(const BsplinePlannerOptions& options) {
  return Weights{options.weight_control, options.weight_smooth, options.weight_static,
                 options.weight_feasibility};
}

Eigen::VectorXd FreeVector(const UniformBSpline& spline) {
  const int k = spline.order();
  const int num_free = spline.num_control_points() - 2 * (k - 1);
  Eigen::VectorXd x(3 * num_free);
  for (int f = 0; f < num_free; ++f) x.segment<3>(3 * f) = spline.control_points_W().col(k - 1 + f);
  return x;
}

// Unweighted terms (weights 1) of `spline`.
void UnweightedTerms(const UniformBSpline& spline, const DistanceField& field,
                     const BsplinePlannerOptions& options, double* control, double* smooth,
                     double* static_obstacle, double* feasibility) {
  const SplineResiduals residuals(spline, field, options, Weights{1.0, 1.0, 1.0, 1.0});
  const Eigen::VectorXd x = FreeVector(spline);
  Eigen::VectorXd r(residuals.num_residuals());
  residuals.Evaluate(x.data(), r.data(), nullptr);
  residuals.GroupCosts(r, control, smooth, static_obstacle, feasibility);
}

std::vector<Eigen::Vector3d> CompleteGuide(const KinematicState& start, const KinematicState& goal,
                                           const std::vector<Eigen::Vector3d>& guide_W) {
  std::vector<Eigen::Vector3d> guide;
  guide.reserve(guide_W.size() + 2);
  if (guide_W.empty() || (guide_W.front() - start.p_W).norm() > 1e-6) guide.push_back(start.p_W);
  for (const Eigen::Vector3d& p : guide_W) {
    if (guide.empty() || (p - guide.back()).norm() > 1e-9) guide.push_back(p);
  }
  if ((guide.back() - goal.p_W).norm() > 1e-6) guide.push_back(goal.p_W);
  if (guide.size() == 1) guide.push_back(goal.p_W);
  return guide;
}

Eigen::Vector3d PointAtArcLength(const std::vector<Eigen::Vector3d>& polyline, double s) {
  for (size_t i = 0; i + 1 < polyline.size(); ++i) {
    const double len = (polyline[i + 1] - polyline[i]).norm();
    if (s <= len || i + 2 == polyline.size()) {
      const double f = len > 0.0 ? std::clamp(s / len, 0.0, 1.0) : 0.0;
      return polyline[i] + f * (polyline[i + 1] - polyline[i]);
    }
    s -= len;
  }
  return polyline.back();
}

double PolylineLength(const std::vector<Eigen::Vector3d>& polyline) {
  double length = 0.0;
  for (size_t i = 0; i + 1 < polyline.size(); ++i) length += (polyline[i + 1] - polyline[i]).norm();
  return length;
}

double ElapsedMs(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since)
      .count();
}

}  // namespace

Status BsplinePlannerOptions::Validate() const {
  if (order < 3 || order > 6) return Status::InvalidArgument("order must be in [3, 6]");
  if (!(control_point_spacing_m > 0.0)) {
    return Status::InvalidArgument("control_point_spacing_m must be > 0");
  }
  if (!(max_speed_mps > 0.0)) return Status::InvalidArgument("max_speed_mps must be > 0");
  if (!(max_accel_mps2 > 0.0)) return Status::InvalidArgument("max_accel_mps2 must be > 0");
  if (!(weight_control >= 0.0)) return Status::InvalidArgument("weight_control must be >= 0");
  if (!(weight_smooth >= 0.0)) return Status::InvalidArgument("weight_smooth must be >= 0");
  if (!(weight_static >= 0.0)) return Status::InvalidArgument("weight_static must be >= 0");
  if (!(weight_feasibility >= 0.0)) {
    return Status::InvalidArgument("weight_feasibility must be >= 0");
  }
  if (!(weight_control + weight_smooth > 0.0)) {
    return Status::InvalidArgument("weight_control + weight_smooth must be > 0");
  }
  if (!(safety_distance_m > 0.0)) {
    return Status::InvalidArgument("safety_distance_m must be > 0");
  }
  if (!(collision_distance_m >= 0.0 && collision_distance_m <= safety_distance_m)) {
    return Status::InvalidArgument("collision_distance_m must be in [0, safety_distance_m]");
  }
  if (collision_samples_per_span < 1) {
    return Status::InvalidArgument("collision_samples_per_span must be >= 1");
  }
  if (check_samples_per_span < 1) {
    return Status::InvalidArgument("check_samples_per_span must be >= 1");
  }
  if (max_iterations < 0) return Status::InvalidArgument("max_iterations must be >= 0");
  if (!(max_solver_time_s > 0.0)) {
    return Status::InvalidArgument("max_solver_time_s must be > 0");
  }
  if (!(retry_spacing_factor >= 0.0 && retry_spacing_factor < 1.0)) {
    return Status::InvalidArgument("retry_spacing_factor must be in [0, 1)");
  }
  return Status::Ok();
}

BsplinePlanner::BsplinePlanner(const BsplinePlannerOptions& options) : options_(options) {}

UniformBSpline BsplinePlanner::InitialSpline(const KinematicState& start,
                                             const KinematicState& goal,
                                             const std::vector<Eigen::Vector3d>& guide_W) const {
  return InitialSplineAt(start, goal, guide_W, options_.control_point_spacing_m);
}

UniformBSpline BsplinePlanner::InitialSplineAt(const KinematicState& start,
                                               const KinematicState& goal,
                                               const std::vector<Eigen::Vector3d>& guide_W,
                                               double spacing) const {
  const int k = options_.order;
  const std::vector<Eigen::Vector3d> guide = CompleteGuide(start, goal, guide_W);
  const double length = PolylineLength(guide);
  const double dt = spacing / options_.max_speed_mps;
  // Enough spans for the limits: stopping from the start speed, then flying from the stopping
  // point to the goal rest to rest (a trapezoid at the limits), with 20 % slack. With fewer, a
  // start moving fast or away from the goal cannot be turned round within the limits at this
  // span, and stretching the span also stretches the start's own motion (see ReparametrizeTime).
  const double v_max = options_.max_speed_mps;
  const double a_max = options_.max_accel_mps2;
  const double v0 = start.v_W.norm();
  const Eigen::Vector3d stop_W = start.p_W + start.v_W * (0.5 * v0 / a_max);
  const double rest = (goal.p_W - stop_W).norm();
  const double rest_s =
      rest >= v_max * v_max / a_max ? rest / v_max + v_max / a_max : 2.0 * std::sqrt(rest / a_max);
  const double needed_s = 1.2 * (v0 / a_max + rest_s);
  const int spans_needed = static_cast<int>(std::ceil(needed_s / dt));
  const int num_free =
      std::max({1, static_cast<int>(std::ceil(length / spacing)) - 1, spans_needed - (k - 1)});
  const int num_points = num_free + 2 * (k - 1);
  Eigen::Matrix3Xd points(3, num_points);
  points.leftCols(k - 1) = UniformBSpline::BoundaryControlPoints(k, dt, start, false);
  points.rightCols(k - 1) = UniformBSpline::BoundaryControlPoints(k, dt, goal, true);
  for (int f = 0; f < num_free; ++f) {
    points.col(k - 1 + f) = PointAtArcLength(guide, length * (f + 1) / (num_free + 1));
  }
  return UniformBSpline(k, points, dt);
}

double BsplinePlanner::EvaluateCost(const UniformBSpline& spline, const DistanceField& field,
                                    Eigen::VectorXd* gradient) const {
  const SplineResiduals residuals(spline, field, options_, OptionWeights(options_));
  const Eigen::VectorXd x = FreeVector(spline);
  Eigen::VectorXd r(residuals.num_residuals());
  RowMajorMatrix jac(residuals.num_residuals(), residuals.num_parameters());
  residuals.Evaluate(x.data(), r.data(), gradient ? jac.data() : nullptr);
  if (gradient) *gradient = 2.0 * jac.transpose() * r;
  return r.squaredNorm();
}

BsplinePlanSummary BsplinePlanner::Plan(const KinematicState& start, const KinematicState& goal,
                                        const std::vector<Eigen::Vector3d>& guide_W,
                                        const DistanceField& field,
                                        UniformBSpline* trajectory) const {
  const auto t0 = std::chrono::steady_clock::now();
  BsplinePlanSummary summary;
  summary.status = options_.Validate();
  if (!summary.status.ok()) return summary;
  if (trajectory == nullptr) {
    summary.status = Status::InvalidArgument("trajectory must not be null");
    return summary;
  }
  if (!start.AllFinite() || !goal.AllFinite()) {
    summary.status = Status::InvalidArgument("start and goal states must be finite");
    return summary;
  }
  for (const Eigen::Vector3d& p : guide_W) {
    if (!p.allFinite()) {
      summary.status = Status::InvalidArgument("guide points must be finite");
      return summary;
    }
  }
  summary = PlanAt(start, goal, guide_W, field, options_.control_point_spacing_m, trajectory);
  if (options_.retry_spacing_factor > 0.0 && summary.limits_exceeded) {
    // The time scaling did not bring the spline within the limits: plan once more with more,
    // shorter spans. Kept when it is within the limits, or when it is at least shorter.
    UniformBSpline retry;
    BsplinePlanSummary second =
        PlanAt(start, goal, guide_W, field,
               options_.control_point_spacing_m * options_.retry_spacing_factor, &retry);
    if (second.status.ok() || (second.collision_free && second.duration_s < summary.duration_s)) {
      summary = second;
      *trajectory = retry;
    }
    summary.retried = true;
  }
  summary.solve_time_ms = ElapsedMs(t0);
  return summary;
}

BsplinePlanSummary BsplinePlanner::PlanAt(const KinematicState& start, const KinematicState& goal,
                                          const std::vector<Eigen::Vector3d>& guide_W,
                                          const DistanceField& field, double spacing_m,
                                          UniformBSpline* trajectory) const {
  BsplinePlanSummary summary;
  UniformBSpline spline = InitialSplineAt(start, goal, guide_W, spacing_m);
  const int k = spline.order();
  summary.num_control_points = spline.num_control_points();
  summary.num_free_control_points = spline.num_control_points() - 2 * (k - 1);

  const SplineResiduals residuals(spline, field, options_, OptionWeights(options_));
  Eigen::VectorXd x = FreeVector(spline);
  {
    Eigen::VectorXd r(residuals.num_residuals());
    if (!residuals.Evaluate(x.data(), r.data(), nullptr)) {
      summary.status = Status::InvalidArgument(
          "the distance field returned a non-finite value on the initial spline");
      return summary;
    }
    summary.initial_cost_total = r.squaredNorm();
  }

  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  problem.AddResidualBlock(new CondensedSplineCost(residuals, x), nullptr, x.data());
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  solver_options.max_num_iterations = options_.max_iterations;
  solver_options.max_solver_time_in_seconds = options_.max_solver_time_s;
  solver_options.num_threads = 1;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  // The hinge makes the last percent of cost reduction slow (the step keeps entering new
  // safety zones); 1e-3 stops there.
  solver_options.function_tolerance = 1e-3;
  solver_options.parameter_tolerance = 1e-6;
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(solver_options, &problem, &ceres_summary);
  summary.iterations = ceres_summary.num_successful_steps + ceres_summary.num_unsuccessful_steps;

  if (ceres_summary.termination_type == ceres::FAILURE || !x.allFinite()) {
    summary.status =
        Status(StatusCode::kInternal, "the optimizer failed: " + ceres_summary.message);
    return summary;
  }
  const bool timed_out = ceres_summary.termination_type == ceres::NO_CONVERGENCE &&
                         ceres_summary.message.find("time") != std::string::npos;

  Eigen::Matrix3Xd points = spline.control_points_W();
  for (int f = 0; f < summary.num_free_control_points; ++f) {
    points.col(k - 1 + f) = x.segment<3>(3 * f);
  }
  spline.set_control_points_W(points);
  UnweightedTerms(spline, field, options_, &summary.cost_control, &summary.cost_smooth,
                  &summary.cost_static, &summary.cost_feasibility);
  summary.cost_total = options_.weight_control * summary.cost_control +
                       options_.weight_smooth * summary.cost_smooth +
                       options_.weight_static * summary.cost_static +
                       options_.weight_feasibility * summary.cost_feasibility;

  Status limits_status = Status::Ok();
  if (options_.reparametrize_time) {
    TimeReparametrizationOptions time_options;
    time_options.max_speed_mps = options_.max_speed_mps;
    time_options.max_accel_mps2 = options_.max_accel_mps2;
    const TimeReparametrizationSummary time_summary =
        ReparametrizeTime(start, goal, time_options, &spline);
    limits_status = time_summary.status;
    summary.max_speed_mps = time_summary.max_speed_mps;
    summary.max_accel_mps2 = time_summary.max_accel_mps2;
  } else {
    summary.max_speed_mps = spline.SampledDerivativeMax(1, 16);
    summary.max_accel_mps2 = spline.SampledDerivativeMax(2, 16);
  }
  summary.duration_s = spline.duration_s();

  const double step = spline.knot_span_s() / options_.check_samples_per_span;
  const ClearanceReport clearance =
      CheckClearance(spline, field, 0.0, spline.duration_s(), options_.collision_distance_m, step);
  summary.min_clearance_m = clearance.min_clearance_m;
  summary.collision_free = clearance.clear();
  *trajectory = spline;

  if (!summary.collision_free) {
    summary.status = Status::Infeasible(
        "the optimized trajectory comes within " + std::to_string(summary.min_clearance_m) +
        " m of an obstacle (collision distance " + std::to_string(options_.collision_distance_m) +
        " m) at t = " + std::to_string(clearance.first_violation_s) +
        " s; give a guide path that avoids it");
  } else if (!limits_status.ok()) {
    summary.status = limits_status;
    summary.limits_exceeded = true;
  } else if (timed_out) {
    summary.status = Status(StatusCode::kTimeout, "Ceres ran out of time after " +
                                                      std::to_string(summary.iterations) +
                                                      " iterations; the result is usable");
  }
  return summary;
}

}  // namespace vantage
