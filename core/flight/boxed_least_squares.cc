#include "core/flight/boxed_least_squares.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

namespace vantage {
namespace {

// The bounds of the Levenberg-Marquardt diagonal and of the trust-region radius, as in Ceres
// (Solver::Options::min_lm_diagonal, max_lm_diagonal, min/max_trust_region_radius).
constexpr double kMinDiagonal = 1e-6;
constexpr double kMaxDiagonal = 1e32;
constexpr double kMinRadius = 1e-32;
constexpr double kMaxRadius = 1e16;

// One point of the solve: x, its linear rows U x + c, the active nonlinear rows and half the
// cost (the scale the Gauss-Newton model works in).
struct Point {
  Eigen::VectorXd x;
  Eigen::VectorXd linear;
  Eigen::VectorXd rows;
  Eigen::MatrixXd jacobian;
  double half_cost = 0.0;
};

}  // namespace

Status BoxedLeastSquaresOptions::Validate() const {
  if (max_iterations < 0) return Status::InvalidArgument("max_iterations must be >= 0");
  if (!(function_tolerance >= 0.0)) {
    return Status::InvalidArgument("function_tolerance must be >= 0");
  }
  if (!(gradient_tolerance >= 0.0)) {
    return Status::InvalidArgument("gradient_tolerance must be >= 0");
  }
  if (!(parameter_tolerance >= 0.0)) {
    return Status::InvalidArgument("parameter_tolerance must be >= 0");
  }
  if (!(initial_trust_region_radius > 0.0) || !std::isfinite(initial_trust_region_radius)) {
    return Status::InvalidArgument("initial_trust_region_radius must be finite and > 0");
  }
  if (!(min_relative_decrease >= 0.0 && min_relative_decrease < 1.0)) {
    return Status::InvalidArgument("min_relative_decrease must be in [0, 1)");
  }
  return Status::Ok();
}

BoxedLeastSquaresSummary SolveBoxedLeastSquares(const Eigen::MatrixXd& upper,
                                                const Eigen::MatrixXd& normal,
                                                const Eigen::VectorXd& offset, double bound,
                                                const NonlinearRows& rows,
                                                const BoxedLeastSquaresOptions& options,
                                                Eigen::VectorXd* x) {
  BoxedLeastSquaresSummary summary;
  const Eigen::Index n = offset.size();
  const Status options_status = options.Validate();
  if (!options_status.ok()) {
    summary.message = "invalid options: " + options_status.message();
    return summary;
  }
  if (x == nullptr || x->size() != n || upper.rows() != n || upper.cols() != n ||
      normal.rows() != n || normal.cols() != n || !(bound > 0.0) || !rows) {
    summary.message = "inconsistent problem sizes, bound or rows";
    return summary;
  }
  auto clamp = [bound](const Eigen::VectorXd& v) -> Eigen::VectorXd {
    return v.cwiseMax(-bound).cwiseMin(bound);
  };
  auto evaluate = [&](Point* p) -> bool {
    p->linear.noalias() = upper.triangularView<Eigen::Upper>() * p->x;
    p->linear += offset;
    if (!rows(p->x, &p->rows, &p->jacobian)) return false;
    if (p->jacobian.rows() != p->rows.size()) return false;
    if (p->rows.size() > 0 && p->jacobian.cols() != n) return false;
    p->half_cost = 0.5 * (p->linear.squaredNorm() + p->rows.squaredNorm());
    return std::isfinite(p->half_cost) && p->jacobian.allFinite();
  };
  // The gradient of half the cost, J^T r, and the Gauss-Newton matrix J^T J (its lower
  // triangle only): U^T U is constant, the active rows add their outer products.
  Eigen::VectorXd gradient(n);
  Eigen::MatrixXd gauss_newton(n, n);
  auto derivatives = [&](const Point& p) {
    gradient.noalias() = upper.triangularView<Eigen::Upper>().transpose() * p.linear;
    gauss_newton = normal;
    if (p.rows.size() > 0) {
      gradient.noalias() += p.jacobian.transpose() * p.rows;
      gauss_newton.selfadjointView<Eigen::Lower>().rankUpdate(p.jacobian.transpose());
    }
  };
  auto projected_gradient_norm = [&](const Point& p) {
    return (p.x - clamp(p.x - gradient)).lpNorm<Eigen::Infinity>();
  };

  Point current;
  current.x = x->unaryExpr([](double v) { return std::isfinite(v) ? v : 0.0; });
  current.x = clamp(current.x);
  if (!evaluate(&current)) {
    summary.message = "the residuals are not finite at the start";
    return summary;
  }
  *x = current.x;
  summary.initial_cost = summary.final_cost = 2.0 * current.half_cost;
  derivatives(current);
  // Jacobi scaling, fixed at the start as Ceres does: column i is scaled by 1 / (1 + |J_i|).
  const Eigen::VectorXd scale =
      (1.0 + gauss_newton.diagonal().array().max(0.0).sqrt()).inverse().matrix();

  summary.termination = BoxedLeastSquaresTermination::kNoConvergence;
  summary.message = "iteration cap";
  if (projected_gradient_norm(current) <= options.gradient_tolerance) {
    summary.termination = BoxedLeastSquaresTermination::kConverged;
    summary.message = "gradient tolerance";
    return summary;
  }
  double radius = options.initial_trust_region_radius;
  double decrease_factor = 2.0;
  Eigen::MatrixXd damped(n, n);
  Eigen::LLT<Eigen::MatrixXd, Eigen::Lower> cholesky(n);
  Point candidate;
  // Shrinks the trust region after a step that is not taken; false once it is too small to go on.
  auto reject = [&]() {
    radius /= decrease_factor;
    decrease_factor *= 2.0;
    if (radius >= kMinRadius) return true;
    summary.termination = BoxedLeastSquaresTermination::kConverged;
    summary.message = "trust region too small";
    return false;
  };
  while (summary.iterations < options.max_iterations) {
    ++summary.iterations;
    // In the scaled variables the step solves (S H S + D / radius) z = -S g, D the clamped
    // diagonal of S H S; in x = S z that is (H + diag(D_i / s_i^2) / radius) dx = -g.
    damped = gauss_newton;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double s2 = scale(i) * scale(i);
      const double d = std::clamp(s2 * gauss_newton(i, i), kMinDiagonal, kMaxDiagonal);
      damped(i, i) += d / s2 / radius;
    }
    cholesky.compute(damped);
    if (cholesky.info() != Eigen::Success) {
      if (!reject()) break;
      continue;
    }
    candidate.x = clamp(current.x - cholesky.solve(gradient));
    const Eigen::VectorXd step = candidate.x - current.x;
    if (!step.allFinite()) {
      if (!reject()) break;
      continue;
    }
    if (step.norm() <=
        options.parameter_tolerance * (current.x.norm() + options.parameter_tolerance)) {
      summary.termination = BoxedLeastSquaresTermination::kConverged;
      summary.message = "parameter tolerance";
      break;
    }
    if (!evaluate(&candidate)) {
      if (!reject()) break;
      continue;
    }
    const double cost_change = current.half_cost - candidate.half_cost;
    const double model_change =
        -(gradient.dot(step) + 0.5 * step.dot(gauss_newton.selfadjointView<Eigen::Lower>() * step));
    const bool better = cost_change > 0.0;
    if (std::abs(cost_change) <= options.function_tolerance * current.half_cost) {
      // Ceres stops here without moving; a candidate that is better is taken.
      if (better) {
        std::swap(current, candidate);
        ++summary.successful_steps;
      }
      summary.termination = BoxedLeastSquaresTermination::kConverged;
      summary.message = "function tolerance";
      break;
    }
    const double quality = model_change > 0.0 ? cost_change / model_change : -1.0;
    if (better && quality > options.min_relative_decrease) {
      std::swap(current, candidate);
      ++summary.successful_steps;
      derivatives(current);
      radius = std::min(kMaxRadius,
                        radius / std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * quality - 1.0, 3)));
      decrease_factor = 2.0;
      if (projected_gradient_norm(current) <= options.gradient_tolerance) {
        summary.termination = BoxedLeastSquaresTermination::kConverged;
        summary.message = "gradient tolerance";
        break;
      }
    } else if (!reject()) {
      break;
    }
  }
  *x = current.x;
  summary.final_cost = 2.0 * current.half_cost;
  return summary;
}

}  // namespace vantage
