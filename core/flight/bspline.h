#pragma once

#include <Eigen/Core>

#include "core/common/status.h"

namespace vantage {

/// Position, velocity and acceleration of the vehicle at one instant. World frame (ENU),
/// metres, m/s, m/s^2.
struct KinematicState {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();

  bool AllFinite() const { return p_W.allFinite() && v_W.allFinite() && a_W.allFinite(); }
};

/// A uniform (unclamped) B-spline of order k (degree k - 1) in 3D, parametrized by time.
///
/// With M control points Q_0..Q_{M-1} and knot span dt, the curve has M - k + 1 spans and is
/// defined for t in [0, (M - k + 1) dt]. On span s (t = (s + u) dt, u in [0, 1]) the curve is
///   p(u) = [1 u u^2 ... u^{k-1}] * B * [Q_s ... Q_{s+k-1}]^T
/// with B the k x k power-basis matrix of the uniform B-spline (BasisMatrix()). The r-th time
/// derivative lies in the convex hull of the r-th divided differences of the control points,
/// which is what the time reparametrization and the optimizers rely on.
class UniformBSpline {
 public:
  UniformBSpline() = default;
  /// `order` >= 2, `control_points_W` with at least `order` columns, `knot_span_s` > 0.
  /// Invalid arguments give an empty spline (empty() is true); use Check() to learn why.
  UniformBSpline(int order, Eigen::Matrix3Xd control_points_W, double knot_span_s);

  /// Why the constructor arguments were invalid, or OK.
  static Status Check(int order, const Eigen::Matrix3Xd& control_points_W, double knot_span_s);

  bool empty() const { return control_points_W_.cols() == 0; }
  int order() const { return order_; }
  double knot_span_s() const { return knot_span_s_; }
  const Eigen::Matrix3Xd& control_points_W() const { return control_points_W_; }
  int num_control_points() const { return static_cast<int>(control_points_W_.cols()); }
  int num_spans() const { return empty() ? 0 : num_control_points() - order_ + 1; }
  double duration_s() const { return num_spans() * knot_span_s_; }

  /// Changes the knot span (time scaling) without touching the control points; must be > 0.
  void set_knot_span_s(double knot_span_s);
  /// Replaces the control points; the count must stay the same.
  void set_control_points_W(const Eigen::Matrix3Xd& control_points_W);

  /// The `derivative`-th time derivative (0 = position) at `t_s`, clamped to [0, duration].
  /// Derivatives of order >= k are zero. An empty spline gives zero.
  Eigen::Vector3d Evaluate(double t_s, int derivative = 0) const;
  Eigen::Vector3d Position(double t_s) const { return Evaluate(t_s, 0); }
  Eigen::Vector3d Velocity(double t_s) const { return Evaluate(t_s, 1); }
  Eigen::Vector3d Acceleration(double t_s) const { return Evaluate(t_s, 2); }

  /// The curve's `derivative`-th derivative at t is sum_j weights(j) * Q_{first_index + j},
  /// j = 0..k-1. The weights include the 1/dt^derivative factor.
  void BasisWeights(double t_s, int derivative, int* first_index, Eigen::VectorXd* weights) const;

  /// Control points of the `derivative`-th derivative spline (order k - derivative), i.e. the
  /// divided differences (Q_{i+1} - Q_i) / dt applied `derivative` times.
  Eigen::Matrix3Xd DerivativeControlPoints(int derivative) const;

  /// Largest norm of the derivative control points: a bound on |p^(r)(t)| over the curve.
  double DerivativeBound(int derivative) const;

  /// Largest |p^(r)(t)| over `samples_per_span` evenly spaced samples per span plus the end.
  double SampledDerivativeMax(int derivative, int samples_per_span) const;

  /// The k x k power-basis matrix of the uniform B-spline of order k (rows: powers of u,
  /// columns: the k control points of a span). For k = 4 it is the classic
  /// 1/6 [1 4 1 0; -3 0 3 0; 3 -6 3 0; -1 3 -3 1].
  static Eigen::MatrixXd BasisMatrix(int order);

  /// The k - 1 control points (3 x (k-1)) that fix position, velocity, acceleration and zero
  /// higher derivatives (up to order k - 2) at the start of the first span (`at_end` false,
  /// points Q_0..Q_{k-2}) or the end of the last span (`at_end` true, points
  /// Q_{M-k+1}..Q_{M-1}). The curve then starts/ends exactly in `state`.
  static Eigen::Matrix3Xd BoundaryControlPoints(int order, double knot_span_s,
                                                const KinematicState& state, bool at_end);

 private:
  int order_ = 4;
  double knot_span_s_ = 1.0;
  Eigen::Matrix3Xd control_points_W_;
  Eigen::MatrixXd basis_;  // BasisMatrix(order_), cached.
};

/// Limits for ReparametrizeTime().
struct TimeReparametrizationOptions {
  /// Speed limit, m/s. Default 1.0 m/s.
  double max_speed_mps = 1.0;
  /// Acceleration limit (norm), m/s^2. Default 1.0 m/s^2.
  double max_accel_mps2 = 1.0;
  /// When true the trajectory is also sped up until one limit is reached (within
  /// `tolerance`); when false it is only ever slowed down. Default true.
  bool allow_speed_up = true;
  /// Relative slack: the result uses at least (1 - tolerance) of the tighter limit when
  /// speeding up. Default 0.02.
  double tolerance = 0.02;
  /// Samples per span used to measure speed and acceleration. Default 16.
  int samples_per_span = 16;
  /// Upper bound on the rescale / refit rounds. Default 30.
  int max_iterations = 30;

  Status Validate() const;
};

struct TimeReparametrizationSummary {
  /// OK when the limits hold; kInfeasible when the boundary states themselves break them (the
  /// spline is then as slow as the rounds allowed); kInvalidArgument for bad options/input.
  Status status;
  double initial_knot_span_s = 0.0;
  double final_knot_span_s = 0.0;
  /// Sampled maxima of the final spline.
  double max_speed_mps = 0.0;
  double max_accel_mps2 = 0.0;
  int iterations = 0;
};

/// Rescales the knot span of `spline` uniformly so that sampled speed and acceleration stay
/// within the limits. After every rescale the k - 1 boundary control points at each end are
/// refitted for the new knot span, so the spline still starts in `start` and ends in `goal`
/// (position, velocity and acceleration), and the intermediate control points are kept.
TimeReparametrizationSummary ReparametrizeTime(const KinematicState& start,
                                               const KinematicState& goal,
                                               const TimeReparametrizationOptions& options,
                                               UniformBSpline* spline);

}  // namespace vantage
