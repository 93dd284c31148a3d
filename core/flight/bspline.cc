#include "core/flight/bspline.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include <Eigen/Dense>

namespace vantage {
namespace {

// Cox-de Boor recursion for the basis function N_{i,order} on the integer knots 0, 1, 2, ...
double UniformBasis(int i, int order, double x) {
  if (order == 1) return (x >= i && x < i + 1) ? 1.0 : 0.0;
  const double denom = order - 1;
  return (x - i) / denom * UniformBasis(i, order - 1, x) +
         (i + order - x) / denom * UniformBasis(i + 1, order - 1, x);
}

// d^r/du^r of u^i.
double PowerDerivative(int i, int r, double u) {
  if (r > i) return 0.0;
  double factor = 1.0;
  for (int m = 0; m < r; ++m) factor *= (i - m);
  return factor * std::pow(u, i - r);
}

}  // namespace

Status UniformBSpline::Check(int order, const Eigen::Matrix3Xd& control_points_W,
                             double knot_span_s) {
  if (order < 2 || order > 8) {
    return Status::InvalidArgument("order must be in [2, 8], got " + std::to_string(order));
  }
  if (control_points_W.cols() < order) {
    return Status::InvalidArgument(
        "a spline of order " + std::to_string(order) + " needs at least " + std::to_string(order) +
        " control points, got " + std::to_string(control_points_W.cols()));
  }
  if (!(knot_span_s > 0.0) || !std::isfinite(knot_span_s)) {
    return Status::InvalidArgument("knot_span_s must be positive and finite");
  }
  if (!control_points_W.allFinite()) {
    return Status::InvalidArgument("control points must be finite");
  }
  return Status::Ok();
}

UniformBSpline::UniformBSpline(int order, Eigen::Matrix3Xd control_points_W, double knot_span_s) {
  if (!Check(order, control_points_W, knot_span_s).ok()) return;
  order_ = order;
  knot_span_s_ = knot_span_s;
  control_points_W_ = std::move(control_points_W);
  basis_ = BasisMatrix(order);
}

void UniformBSpline::set_knot_span_s(double knot_span_s) {
  if (knot_span_s > 0.0 && std::isfinite(knot_span_s)) knot_span_s_ = knot_span_s;
}

void UniformBSpline::set_control_points_W(const Eigen::Matrix3Xd& control_points_W) {
  if (control_points_W.cols() == control_points_W_.cols()) control_points_W_ = control_points_W;
}

Eigen::MatrixXd UniformBSpline::BasisMatrix(int order) {
  // Sample the k basis functions that are nonzero on the span [k-1, k) at k interior points
  // and solve the Vandermonde system for their power-basis coefficients.
  const int k = order;
  Eigen::MatrixXd vandermonde(k, k);
  Eigen::MatrixXd values(k, k);
  for (int s = 0; s < k; ++s) {
    const double u = (s + 0.5) / k;
    for (int i = 0; i < k; ++i) vandermonde(s, i) = std::pow(u, i);
    for (int j = 0; j < k; ++j) values(s, j) = UniformBasis(j, k, (k - 1) + u);
  }
  Eigen::MatrixXd basis = vandermonde.fullPivLu().solve(values);
  // The coefficients are rationals with small denominators; clean round-off.
  for (int r = 0; r < k; ++r) {
    for (int c = 0; c < k; ++c) {
      if (std::abs(basis(r, c)) < 1e-12) basis(r, c) = 0.0;
    }
  }
  return basis;
}

void UniformBSpline::BasisWeights(double t_s, int derivative, int* first_index,
                                  Eigen::VectorXd* weights) const {
  const int k = order_;
  weights->setZero(k);
  *first_index = 0;
  if (empty()) return;
  const double x = std::clamp(t_s, 0.0, duration_s()) / knot_span_s_;
  int span = static_cast<int>(std::floor(x));
  span = std::clamp(span, 0, num_spans() - 1);
  const double u = x - span;
  *first_index = span;
  if (derivative >= k) return;
  const double scale = std::pow(knot_span_s_, -derivative);
  for (int j = 0; j < k; ++j) {
    double w = 0.0;
    for (int i = derivative; i < k; ++i) w += PowerDerivative(i, derivative, u) * basis_(i, j);
    (*weights)(j) = w * scale;
  }
}

Eigen::Vector3d UniformBSpline::Evaluate(double t_s, int derivative) const {
  if (empty() || derivative < 0 || derivative >= order_) return Eigen::Vector3d::Zero();
  // Same as BasisWeights() but without allocations or pow(): this runs in inner loops.
  const int k = order_;
  const double x = std::clamp(t_s, 0.0, duration_s()) / knot_span_s_;
  const int span = std::clamp(static_cast<int>(std::floor(x)), 0, num_spans() - 1);
  const double u = x - span;
  double coefficient[8];  // d^r/du^r u^i, i = 0..k-1 (k <= 8 by Check()).
  double u_power = 1.0;   // u^(i - r)
  for (int i = 0; i < k; ++i) {
    if (i < derivative) {
      coefficient[i] = 0.0;
      continue;
    }
    double falling = 1.0;
    for (int m = 0; m < derivative; ++m) falling *= (i - m);
    coefficient[i] = falling * u_power;
    u_power *= u;
  }
  double scale = 1.0;
  for (int m = 0; m < derivative; ++m) scale /= knot_span_s_;
  Eigen::Vector3d value = Eigen::Vector3d::Zero();
  for (int j = 0; j < k; ++j) {
    double w = 0.0;
    for (int i = derivative; i < k; ++i) w += coefficient[i] * basis_(i, j);
    value += w * control_points_W_.col(span + j);
  }
  return value * scale;
}

Eigen::Matrix3Xd UniformBSpline::DerivativeControlPoints(int derivative) const {
  Eigen::Matrix3Xd points = control_points_W_;
  for (int r = 0; r < derivative && points.cols() > 1; ++r) {
    const Eigen::Index n = points.cols() - 1;
    Eigen::Matrix3Xd next = (points.rightCols(n) - points.leftCols(n)) / knot_span_s_;
    points = std::move(next);
  }
  if (derivative >= order_) return Eigen::Matrix3Xd::Zero(3, 1);
  return points;
}

double UniformBSpline::DerivativeBound(int derivative) const {
  if (empty()) return 0.0;
  return DerivativeControlPoints(derivative).colwise().norm().maxCoeff();
}

double UniformBSpline::SampledDerivativeMax(int derivative, int samples_per_span) const {
  if (empty()) return 0.0;
  const int count = std::max(1, samples_per_span) * num_spans();
  double best = 0.0;
  for (int s = 0; s <= count; ++s) {
    const double t = duration_s() * s / count;
    best = std::max(best, Evaluate(t, derivative).norm());
  }
  return best;
}

Eigen::Matrix3Xd UniformBSpline::BoundaryControlPoints(int order, double knot_span_s,
                                                       const KinematicState& state, bool at_end) {
  const int k = order;
  const int n = k - 1;
  const Eigen::MatrixXd basis = BasisMatrix(k);
  const double u = at_end ? 1.0 : 0.0;
  const int column_offset = at_end ? 1 : 0;
  // Row r: r-th derivative (w.r.t. u) at the boundary, columns: the n boundary points.
  Eigen::MatrixXd system(n, n);
  for (int r = 0; r < n; ++r) {
    for (int j = 0; j < n; ++j) {
      double w = 0.0;
      for (int i = r; i < k; ++i) w += PowerDerivative(i, r, u) * basis(i, j + column_offset);
      system(r, j) = w;
    }
  }
  // The point on the other side of the span has zero weight for derivatives up to k - 2, so
  // the n x n system determines the boundary points alone.
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, 3);
  rhs.row(0) = state.p_W.transpose();
  if (n > 1) rhs.row(1) = state.v_W.transpose() * knot_span_s;
  if (n > 2) rhs.row(2) = state.a_W.transpose() * knot_span_s * knot_span_s;
  const Eigen::MatrixXd points = system.fullPivLu().solve(rhs);
  return points.transpose();
}

Status TimeReparametrizationOptions::Validate() const {
  if (!(max_speed_mps > 0.0)) return Status::InvalidArgument("max_speed_mps must be > 0");
  if (!(max_accel_mps2 > 0.0)) return Status::InvalidArgument("max_accel_mps2 must be > 0");
  if (!(tolerance > 0.0 && tolerance < 0.5)) {
    return Status::InvalidArgument("tolerance must be in (0, 0.5)");
  }
  if (samples_per_span < 1) return Status::InvalidArgument("samples_per_span must be >= 1");
  if (max_iterations < 1) return Status::InvalidArgument("max_iterations must be >= 1");
  return Status::Ok();
}

namespace {

void RefitBoundaries(const KinematicState& start, const KinematicState& goal,
                     UniformBSpline* spline) {
  const int k = spline->order();
  Eigen::Matrix3Xd points = spline->control_points_W();
  points.leftCols(k - 1) =
      UniformBSpline::BoundaryControlPoints(k, spline->knot_span_s(), start, false);
  points.rightCols(k - 1) =
      UniformBSpline::BoundaryControlPoints(k, spline->knot_span_s(), goal, true);
  spline->set_control_points_W(points);
}

}  // namespace

TimeReparametrizationSummary ReparametrizeTime(const KinematicState& start,
                                               const KinematicState& goal,
                                               const TimeReparametrizationOptions& options,
                                               UniformBSpline* spline) {
  TimeReparametrizationSummary summary;
  summary.status = options.Validate();
  if (!summary.status.ok()) return summary;
  if (spline == nullptr || spline->empty() ||
      spline->num_control_points() < 2 * (spline->order() - 1)) {
    summary.status =
        Status::InvalidArgument("spline must be non-empty with at least 2 (k - 1) control points");
    return summary;
  }
  if (!start.AllFinite() || !goal.AllFinite()) {
    summary.status = Status::InvalidArgument("start and goal states must be finite");
    return summary;
  }
  summary.initial_knot_span_s = spline->knot_span_s();
  const int samples = options.samples_per_span;
  double speed = 0.0;
  double accel = 0.0;
  bool within = false;
  double previous_ratio = std::numeric_limits<double>::infinity();
  for (int it = 0; it < options.max_iterations; ++it) {
    summary.iterations = it + 1;
    speed = spline->SampledDerivativeMax(1, samples);
    accel = spline->SampledDerivativeMax(2, samples);
    // Uniform time scaling by c divides speeds by c and accelerations by c^2.
    const double ratio =
        std::max(speed / options.max_speed_mps, std::sqrt(accel / options.max_accel_mps2));
    within = ratio <= 1.0;
    const bool tight_enough = !options.allow_speed_up || ratio >= 1.0 - options.tolerance;
    if (within && tight_enough) break;
    if (!(ratio > 1e-9)) break;  // A spline that does not move: nothing to scale.
    // Slowing down that no longer helps: the refit boundary states themselves break the limits
    // (scaling on would only stretch the duration without end). Only between two slow-downs: a
    // slow-down after a speed-up that overshot is the loop converging, not failing.
    if (ratio > 1.0 && previous_ratio > 1.0 && ratio > 0.99 * previous_ratio) break;
    previous_ratio = ratio;
    // Aim slightly inside the limits so that the refit boundaries do not push us over.
    const double factor = ratio * (1.0 + 0.25 * options.tolerance);
    spline->set_knot_span_s(spline->knot_span_s() * factor);
    RefitBoundaries(start, goal, spline);
    within = false;
  }
  if (!within) {
    speed = spline->SampledDerivativeMax(1, samples);
    accel = spline->SampledDerivativeMax(2, samples);
    within = speed <= options.max_speed_mps && accel <= options.max_accel_mps2;
  }
  summary.final_knot_span_s = spline->knot_span_s();
  summary.max_speed_mps = speed;
  summary.max_accel_mps2 = accel;
  if (!within) {
    const bool boundary_violation =
        start.v_W.norm() > options.max_speed_mps || start.a_W.norm() > options.max_accel_mps2 ||
        goal.v_W.norm() > options.max_speed_mps || goal.a_W.norm() > options.max_accel_mps2;
    summary.status = Status::Infeasible(
        std::string(boundary_violation ? "the start or goal state breaks the limits; "
                                       : "rescaling did not converge; ") +
        "sampled max speed " + std::to_string(speed) + " m/s, max accel " + std::to_string(accel) +
        " m/s^2");
  }
  return summary;
}

}  // namespace vantage
