#pragma once

// The MPC's problem, private to core/flight: the condensed linear rows, the residuals and hinge
// rows over the stacked controls, the rollout and the plan checks (mpc_problem.cc). The
// controller (mpc_controller.cc) builds a problem per solve, hands it to a solver and checks
// the answer with these.

#include <limits>
#include <vector>

#include <Eigen/Dense>

#include "core/flight/distance_field.h"
#include "core/flight/mpc_controller.h"

namespace vantage {

// The rows of the MPC objective that are linear in the stacked controls u:
//   position tracking   3N  sqrt(w_p) (p_k - p_ref_k), k = 1..N
//   velocity tracking   3N  sqrt(w_v) (v_k - v_ref_k), k = 1..N
//   effort              3N  sqrt(w_u) a_k, k = 0..N-1
//   control change      3(N-1)  sqrt(w_du) (a_k - a_{k-1}), k = 1..N-1
// With p_k = p_0 + k dt v_0 + sum_{j<k} dt^2 (k - j - 1/2) a_j and v_k = v_0 + dt sum_{j<k} a_j
// they are r_lin(u) = J u + r_0, where J depends on the options only and r_0 on the state and
// reference. Their squared norm equals |U u + c|^2 + const with U^T U = J^T J (Cholesky),
// c = U^-T J^T r_0 and const = |r_0|^2 - |c|^2: 3N rows instead of 12N - 3 for the solver.
struct MpcLinearPart {
  Eigen::MatrixXd jacobian;  // J, (12N - 3) x 3N.
  Eigen::MatrixXd upper;     // U, 3N x 3N upper triangular.
  Eigen::MatrixXd normal;    // U^T U, the Gauss-Newton matrix of the linear rows.
};

namespace mpc_internal {

constexpr double kInf = std::numeric_limits<double>::infinity();

// J, U and U^T U for `options` (valid ones).
MpcLinearPart BuildMpcLinearPart(const MpcControllerOptions& options);

// The residuals the solver sees, over the stacked controls, with analytic Jacobian:
//   condensed linear rows  3N  U u + c (see MpcLinearPart)
//   speed limit            N   sqrt(w_s) max(0, |v_k| - v_max), k = 1..N
//   static obstacles       N   sqrt(w_st) max(0, d_safe - d(p_k))        (only with a field)
//   dynamic obstacles      N   |(h_1k, ..., h_Ok)|                     (only with obstacles)
//                              kBox:       h_ok = sqrt(w_dyn) max(0, d_safe - d_box,o(p_k))
//                              kEllipsoid: h_ok = sqrt(w_dyn) a_min,o max(0, 1 - |E_o^-1 (p_k -
//                              c_ok)|)
// Merging the obstacles of one step into the norm of their hinges keeps the squared cost
// identical while the row count stays at N. A row that depends on p_k (or v_k) through a
// gradient g has g^T dt^2 (k - j - 1/2) (or g^T dt) in the columns of a_j, j < k.
// Keeps references to `options`, `linear` and `field`, which must outlive it.
class MpcProblem {
 public:
  MpcProblem(const MpcControllerOptions& options, const MpcLinearPart& linear,
             const KinematicState& state, const std::vector<MpcReferencePoint>& reference,
             const DistanceField* field, const std::vector<DynamicObstacleTrack>& obstacles);

  int num_parameters() const { return 3 * n_; }
  int num_residuals() const {
    return 3 * n_ + n_ + (field_ ? n_ : 0) + (obstacles_.empty() ? 0 : n_);
  }
  // The full objective is |residuals|^2 + constant().
  double constant() const { return constant_; }

  // The residuals at u and, when `jacobian` is non-null, their Jacobian (row-major, rows x
  // 3N). False when a value is not finite.
  bool Evaluate(const double* u, double* residuals, double* jacobian) const;

  // The hinge rows that are non-zero at u, with their Jacobian rows (rows x 3N); the rows the
  // structured solver sees beside the constant linear part.
  bool ActiveRows(const double* u, Eigen::VectorXd* values, Eigen::MatrixXd* jacobian) const;

  const Eigen::VectorXd& offset() const { return offset_; }

 private:
  struct Obstacle {
    Eigen::Vector3d half;
    Eigen::Vector3d axes;
    Eigen::Vector3d inv_axes;
    double min_axis = 0.0;
    std::vector<Eigen::Vector3d> centers;
  };

  // d p_k / d a_j (or d v_k / d a_j with `velocity`) per axis, j < k.
  double Coefficient(int k, int j, bool velocity) const {
    return velocity ? dt_ : dt_ * dt_ * (k - j - 0.5);
  }

  // Calls emit(row, k, value, g, velocity) for every hinge row that is non-zero at u: `row` its
  // index in the residual vector, k its step, g the gradient of its value with respect to v_k
  // (`velocity`) or p_k. False when the distance field gives a non-finite value. Defined in
  // mpc_problem.cc, the only place that calls it.
  template <class Emit>
  bool ForEachHinge(const double* u, Emit&& emit) const;

  const MpcControllerOptions& options_;
  const MpcLinearPart& linear_;
  int n_;
  double dt_;
  Eigen::Vector3d p0_;
  Eigen::Vector3d v0_;
  const DistanceField* field_;
  Eigen::VectorXd offset_;
  double constant_ = 0.0;
  std::vector<Obstacle> obstacles_;
};

// The states of the double integrator from (p0, v0) under `controls`, dt apart (N + 1 each).
void Rollout(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
             const std::vector<Eigen::Vector3d>& controls, double dt,
             std::vector<Eigen::Vector3d>* positions, std::vector<Eigen::Vector3d>* velocities);

struct PlanViolations {
  double max_speed_excess_mps = 0.0;
  double min_static_clearance_m = kInf;
  double min_dynamic_margin = kInf;
  bool collision_free = true;
};

// Checks the states of a plan starting at `plan_start_s` from `from_s` on; obstacles are
// known at `obstacles_time_s`.
PlanViolations CheckPlan(const MpcControllerOptions& options, double plan_start_s,
                         const std::vector<Eigen::Vector3d>& positions,
                         const std::vector<Eigen::Vector3d>& velocities, double from_s,
                         const DistanceField* field,
                         const std::vector<DynamicObstacleTrack>& obstacles,
                         double obstacles_time_s);

void CopyViolations(const PlanViolations& v, MpcSummary* summary);

// Every point of the reference finite.
bool ReferenceFinite(const std::vector<MpcReferencePoint>& reference);

}  // namespace mpc_internal
}  // namespace vantage
