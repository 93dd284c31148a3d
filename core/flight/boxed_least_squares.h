#pragma once

#include <functional>
#include <string>

#include <Eigen/Core>

#include "core/common/status.h"

namespace vantage {

/// Settings of SolveBoxedLeastSquares. The defaults are those of the MPC's Ceres solve, so that
/// both solvers stop on the same tests (docs/flight-control.md, "The MPC's solver").
struct BoxedLeastSquaresOptions {
  /// Iteration cap: accepted plus rejected steps, as Ceres counts them. Default 15. Zero
  /// returns the (clamped) start unchanged.
  int max_iterations = 15;
  /// Stop when an accepted step lowers the cost by less than this fraction of it. Default 1e-5.
  double function_tolerance = 1e-5;
  /// Stop when the projected gradient max_i |x_i - clamp(x_i - g_i)| (g the gradient of half
  /// the cost) is at most this. Default 1e-8.
  double gradient_tolerance = 1e-8;
  /// Stop when the step is shorter than this times (|x| + this). Default 1e-6.
  double parameter_tolerance = 1e-6;
  /// Initial trust-region radius (the Levenberg-Marquardt damping starts at its inverse).
  /// Default 1e4.
  double initial_trust_region_radius = 1e4;
  /// A step is accepted when its actual cost decrease is more than this fraction of the
  /// decrease the Gauss-Newton model predicts. Default 1e-3.
  double min_relative_decrease = 1e-3;

  Status Validate() const;
};

enum class BoxedLeastSquaresTermination {
  kConverged,      ///< A function, gradient or parameter tolerance was met.
  kNoConvergence,  ///< The iteration cap was reached first; x is the best point found.
  kFailure,        ///< The residuals were not finite at the start; x is unchanged.
};

struct BoxedLeastSquaresSummary {
  BoxedLeastSquaresTermination termination = BoxedLeastSquaresTermination::kFailure;
  /// Which test stopped the solver, for logs.
  std::string message;
  int iterations = 0;        ///< Accepted plus rejected steps.
  int successful_steps = 0;  ///< Accepted steps.
  /// |U x + c|^2 + |h(x)|^2 at the clamped start and at the solution.
  double initial_cost = 0.0;
  double final_cost = 0.0;
};

/// The part of the residual that is not linear: at x, the rows of h that are non-zero, their
/// values `r` and their Jacobian rows `jacobian` (rows x n). Rows that are zero may be left
/// out, since they add nothing to the cost, gradient or Gauss-Newton matrix. Returns false when
/// h cannot be evaluated at x (the step to x is then rejected).
using NonlinearRows =
    std::function<bool(const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* jacobian)>;

/// Minimises |U x + c|^2 + |h(x)|^2 subject to -bound <= x_i <= bound, with U constant upper
/// triangular (n x n) and `normal` = U^T U. A projected Levenberg-Marquardt method with the
/// trust-region update, Jacobi scaling and stopping tests of Ceres's (the MPC's former solver,
/// kept as its reference in mpc_controller_test.cc). It exploits the structure Ceres cannot
/// see: the Gauss-Newton matrix is `normal` plus the outer products of the few rows of h that
/// are active, and those rows are all that is evaluated. `x` holds the start on entry (clamped
/// into the box first) and the solution on return. Deterministic: no wall-clock test.
BoxedLeastSquaresSummary SolveBoxedLeastSquares(const Eigen::MatrixXd& upper,
                                                const Eigen::MatrixXd& normal,
                                                const Eigen::VectorXd& offset, double bound,
                                                const NonlinearRows& rows,
                                                const BoxedLeastSquaresOptions& options,
                                                Eigen::VectorXd* x);

}  // namespace vantage
