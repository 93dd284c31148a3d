#include "core/flight/mpc_controller.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <ceres/ceres.h>

#include "core/common/angles.h"
#include "core/common/enum_names.h"
#include "core/flight/boxed_least_squares.h"

namespace vantage {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Semi-axes of the ellipsoid that encloses an axis-aligned box with the given half sizes
// (the minimum-volume one, sqrt(3) times the half sizes), inflated by `inflation_m`.
Eigen::Vector3d EllipsoidAxes(const DynamicObstacleTrack& track, double inflation_m) {
  return track.half_size_m.cwiseAbs() * std::sqrt(3.0) + Eigen::Vector3d::Constant(inflation_m);
}

// Signed distance from p to the axis-aligned box with centre c and half sizes `half` (negative
// inside), and its gradient: unit, away from the box; inside, along the axis of the nearest face
// (+ on a tie at the centre, deterministically).
double BoxDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& c, const Eigen::Vector3d& half,
                   Eigen::Vector3d* grad) {
  const Eigen::Vector3d d = p - c;
  const Eigen::Vector3d q = d.cwiseAbs() - half;
  const Eigen::Vector3d outside = q.cwiseMax(0.0);
  const double outside_norm = outside.norm();
  if (outside_norm > 0.0) {
    if (grad != nullptr) {
      for (int a = 0; a < 3; ++a)
        (*grad)[a] = (d[a] >= 0.0 ? 1.0 : -1.0) * outside[a] / outside_norm;
    }
    return outside_norm;
  }
  int axis = 0;
  const double inside = q.maxCoeff(&axis);
  if (grad != nullptr) {
    grad->setZero();
    (*grad)[axis] = d[axis] >= 0.0 ? 1.0 : -1.0;
  }
  return inside;
}

// Centres of a track at steps k = 0..N: constant velocity up to dynamic_prediction_s, then
// held; held from the first step at which the box's footprint would reach an obstacle of the
// field (its horizontal half size, at least one step beyond the current position).
std::vector<Eigen::Vector3d> PredictCenters(const MpcControllerOptions& options,
                                            const DynamicObstacleTrack& track,
                                            const DistanceField* field) {
  const int n = options.horizon_steps;
  std::vector<Eigen::Vector3d> centers(n + 1, track.center_W);
  const double footprint_m =
      std::min(std::abs(track.half_size_m.x()), std::abs(track.half_size_m.y()));
  bool held = false;
  for (int k = 1; k <= n; ++k) {
    const double t = std::min(k * options.step_s, options.dynamic_prediction_s);
    const Eigen::Vector3d c = track.PredictCenter(t);
    if (!held && field != nullptr) {
      const double d = field->Distance(c, nullptr);
      held = std::isfinite(d) && d < footprint_m;
    }
    centers[k] = held ? centers[k - 1] : c;
  }
  return centers;
}

// Half height of the column that stands for a track's box with dynamic_floor_to_sky, centred
// on z = 0: far beyond any flight volume, so the distance to it is the horizontal one.
constexpr double kColumnHalfHeightM = 1e4;

// The box the dynamic hinge sees for a track at centre c: the track's box, or with
// dynamic_floor_to_sky the vertical column around its footprint.
void DynamicBox(const MpcControllerOptions& options, const DynamicObstacleTrack& track,
                const Eigen::Vector3d& c, Eigen::Vector3d* center, Eigen::Vector3d* half) {
  *half = track.half_size_m.cwiseAbs();
  *center = c;
  if (options.dynamic_floor_to_sky) {
    half->z() = kColumnHalfHeightM;
    center->z() = 0.0;
  }
}

// Margin of p against a track at centre c: >= 1 outside the safety zone (see MpcSummary).
double DynamicMargin(const MpcControllerOptions& options, const DynamicObstacleTrack& track,
                     const Eigen::Vector3d& p, const Eigen::Vector3d& c) {
  if (options.dynamic_shape == DynamicObstacleShape::kBox) {
    Eigen::Vector3d center, half;
    DynamicBox(options, track, c, &center, &half);
    const double d = BoxDistance(p, center, half, nullptr);
    return options.dynamic_safety_distance_m > 0.0 ? d / options.dynamic_safety_distance_m : d;
  }
  return (p - c).cwiseQuotient(EllipsoidAxes(track, options.dynamic_safety_distance_m)).norm();
}

// True when p is within collision_distance_m of the track's box (inside its ellipsoid grown by
// it, for kEllipsoid).
bool DynamicCollision(const MpcControllerOptions& options, const DynamicObstacleTrack& track,
                      const Eigen::Vector3d& p, const Eigen::Vector3d& c) {
  if (options.dynamic_shape == DynamicObstacleShape::kBox) {
    Eigen::Vector3d center, half;
    DynamicBox(options, track, c, &center, &half);
    return BoxDistance(p, center, half, nullptr) < options.collision_distance_m;
  }
  return (p - c).cwiseQuotient(EllipsoidAxes(track, options.collision_distance_m)).norm() < 1.0;
}

// The rows of the MPC objective that are linear in the stacked controls u:
//   position tracking   3N  sqrt(w_p) (p_k - p_ref_k), k = 1..N
//   velocity tracking   3N  sqrt(w_v) (v_k - v_ref_k), k = 1..N
//   effort              3N  sqrt(w_u) a_k, k = 0..N-1
//   control change      3(N-1)  sqrt(w_du) (a_k - a_{k-1}), k = 1..N-1
// With p_k = p_0 + k dt v_0 + sum_{j<k} dt^2 (k - j - 1/2) a_j and v_k = v_0 + dt sum_{j<k} a_j
// they are r_lin(u) = J u + r_0, where J depends on the options only and r_0 on the state and
// reference. Their squared norm equals |U u + c|^2 + const with U^T U = J^T J (Cholesky),
// c = U^-T J^T r_0 and const = |r_0|^2 - |c|^2: 3N rows instead of 12N - 3 for the solver.
}  // namespace

struct MpcLinearPart {
  Eigen::MatrixXd jacobian;  // J, (12N - 3) x 3N.
  Eigen::MatrixXd upper;     // U, 3N x 3N upper triangular.
  Eigen::MatrixXd normal;    // U^T U, the Gauss-Newton matrix of the linear rows.
};

namespace {

MpcLinearPart BuildMpcLinearPart(const MpcControllerOptions& options) {
  const int n = options.horizon_steps;
  const double dt = options.step_s;
  const double sp = std::sqrt(options.weight_position);
  const double sv = std::sqrt(options.weight_velocity);
  const double su = std::sqrt(options.weight_accel);
  const double sdu = std::sqrt(options.weight_accel_change);
  MpcLinearPart out;
  out.jacobian = Eigen::MatrixXd::Zero(12 * n - 3, 3 * n);
  Eigen::MatrixXd& jac = out.jacobian;
  int row = 0;
  for (int k = 1; k <= n; ++k, row += 3) {
    for (int j = 0; j < k; ++j) {
      for (int a = 0; a < 3; ++a) jac(row + a, 3 * j + a) = sp * dt * dt * (k - j - 0.5);
    }
  }
  for (int k = 1; k <= n; ++k, row += 3) {
    for (int j = 0; j < k; ++j) {
      for (int a = 0; a < 3; ++a) jac(row + a, 3 * j + a) = sv * dt;
    }
  }
  for (int k = 0; k < n; ++k, row += 3) {
    for (int a = 0; a < 3; ++a) jac(row + a, 3 * k + a) = su;
  }
  for (int k = 1; k < n; ++k, row += 3) {
    for (int a = 0; a < 3; ++a) {
      jac(row + a, 3 * k + a) = sdu;
      jac(row + a, 3 * (k - 1) + a) = -sdu;
    }
  }
  // A tiny ridge keeps the factorization defined when every linear weight is zero.
  Eigen::MatrixXd normal = jac.transpose() * jac;
  normal.diagonal().array() += 1e-12;
  out.upper = normal.llt().matrixU();
  out.normal = out.upper.transpose() * out.upper;
  return out;
}

// r_0: the linear rows at u = 0.
Eigen::VectorXd LinearOffset(const MpcControllerOptions& options, const KinematicState& state,
                             const std::vector<MpcReferencePoint>& reference) {
  const int n = options.horizon_steps;
  const double dt = options.step_s;
  const double sp = std::sqrt(options.weight_position);
  const double sv = std::sqrt(options.weight_velocity);
  Eigen::VectorXd r0 = Eigen::VectorXd::Zero(12 * n - 3);
  for (int k = 1; k <= n; ++k) {
    r0.segment<3>(3 * (k - 1)) = sp * (state.p_W + k * dt * state.v_W - reference[k].p_W);
    r0.segment<3>(3 * n + 3 * (k - 1)) = sv * (state.v_W - reference[k].v_W);
  }
  return r0;
}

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
class MpcProblem {
 public:
  MpcProblem(const MpcControllerOptions& options, const MpcLinearPart& linear,
             const KinematicState& state, const std::vector<MpcReferencePoint>& reference,
             const DistanceField* field, const std::vector<DynamicObstacleTrack>& obstacles)
      : options_(options),
        linear_(linear),
        n_(options.horizon_steps),
        dt_(options.step_s),
        p0_(state.p_W),
        v0_(state.v_W),
        field_(field) {
    const Eigen::VectorXd r0 = LinearOffset(options, state, reference);
    const Eigen::VectorXd g = linear.jacobian.transpose() * r0;
    offset_ = linear.upper.transpose().triangularView<Eigen::Lower>().solve(g);
    constant_ = r0.squaredNorm() - offset_.squaredNorm();
    for (const DynamicObstacleTrack& track : obstacles) {
      Obstacle o;
      o.half = track.half_size_m.cwiseAbs();
      o.axes = EllipsoidAxes(track, options.dynamic_safety_distance_m);
      o.inv_axes = o.axes.cwiseInverse();
      o.min_axis = o.axes.minCoeff();
      o.centers = PredictCenters(options, track, field);
      if (options.dynamic_shape == DynamicObstacleShape::kBox) {
        for (Eigen::Vector3d& c : o.centers) {
          const Eigen::Vector3d predicted = c;  // DynamicBox must not read what it writes.
          DynamicBox(options, track, predicted, &c, &o.half);
        }
      }
      obstacles_.push_back(std::move(o));
    }
  }

  int num_parameters() const { return 3 * n_; }
  int num_residuals() const {
    return 3 * n_ + n_ + (field_ ? n_ : 0) + (obstacles_.empty() ? 0 : n_);
  }
  // The full objective is |residuals|^2 + constant().
  double constant() const { return constant_; }

  bool Evaluate(const double* u, double* residuals, double* jacobian) const {
    const int n = n_;
    const int cols = 3 * n;
    const int rows = num_residuals();
    Eigen::Map<const Eigen::VectorXd> x(u, cols);
    Eigen::Map<Eigen::VectorXd> r(residuals, rows);
    r.setZero();
    r.head(cols) = linear_.upper.triangularView<Eigen::Upper>() * x + offset_;
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> jac(
        jacobian, jacobian ? rows : 0, jacobian ? cols : 0);
    if (jacobian) {
      jac.setZero();
      jac.topRows(cols) = linear_.upper.triangularView<Eigen::Upper>();
    }
    const bool ok =
        ForEachHinge(u, [&](int row, int k, double value, const Eigen::Vector3d& g, bool velocity) {
          r(row) = value;
          if (!jacobian) return;
          for (int j = 0; j < k; ++j)
            jac.block<1, 3>(row, 3 * j) += Coefficient(k, j, velocity) * g;
        });
    return ok && r.allFinite() && (!jacobian || jac.allFinite());
  }

  // The hinge rows that are non-zero at u, with their Jacobian rows (rows x 3N); the rows the
  // structured solver sees beside the constant linear part.
  bool ActiveRows(const double* u, Eigen::VectorXd* values, Eigen::MatrixXd* jacobian) const {
    struct Row {
      int k;
      double value;
      Eigen::Vector3d g;
      bool velocity;
    };
    std::vector<Row> active;
    const bool ok = ForEachHinge(
        u, [&](int /*row*/, int k, double value, const Eigen::Vector3d& g, bool velocity) {
          active.push_back({k, value, g, velocity});
        });
    if (!ok) return false;
    const int m = static_cast<int>(active.size());
    values->resize(m);
    jacobian->setZero(m, 3 * n_);
    for (int i = 0; i < m; ++i) {
      const Row& row = active[i];
      (*values)(i) = row.value;
      for (int j = 0; j < row.k; ++j) {
        jacobian->block<1, 3>(i, 3 * j) = (Coefficient(row.k, j, row.velocity) * row.g).transpose();
      }
    }
    return values->allFinite();
  }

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
  // (`velocity`) or p_k. False when the distance field gives a non-finite value.
  template <class Emit>
  bool ForEachHinge(const double* u, Emit&& emit) const {
    const int n = n_;
    std::vector<Eigen::Vector3d> p(n + 1), v(n + 1);
    p[0] = p0_;
    v[0] = v0_;
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3d a(u[3 * k], u[3 * k + 1], u[3 * k + 2]);
      p[k + 1] = p[k] + v[k] * dt_ + 0.5 * dt_ * dt_ * a;
      v[k + 1] = v[k] + dt_ * a;
    }
    int row = 3 * n;
    const double ss = std::sqrt(options_.weight_speed_limit);
    for (int k = 1; k <= n; ++k, ++row) {
      const double speed = v[k].norm();
      if (speed <= options_.max_speed_mps) continue;
      emit(row, k, ss * (speed - options_.max_speed_mps), Eigen::Vector3d(ss * v[k] / speed), true);
    }
    if (field_) {
      const double sst = std::sqrt(options_.weight_static);
      const double safety = options_.static_safety_distance_m;
      for (int k = 1; k <= n; ++k, ++row) {
        Eigen::Vector3d grad = Eigen::Vector3d::Zero();
        const double d = field_->Distance(p[k], &grad);
        if (!std::isfinite(d) || !grad.allFinite()) return false;
        if (d >= safety) continue;
        emit(row, k, sst * (safety - d), Eigen::Vector3d(-sst * grad), false);
      }
    }
    if (!obstacles_.empty()) {
      const double sdyn = std::sqrt(options_.weight_dynamic);
      for (int k = 1; k <= n; ++k, ++row) {
        double sum_sq = 0.0;
        Eigen::Vector3d weighted_grad = Eigen::Vector3d::Zero();  // sum_o h_o dh_o/dp.
        for (const Obstacle& o : obstacles_) {
          if (options_.dynamic_shape == DynamicObstacleShape::kBox) {
            Eigen::Vector3d grad;
            const double d = BoxDistance(p[k], o.centers[k], o.half, &grad);
            const double safety = options_.dynamic_safety_distance_m;
            if (d >= safety) continue;
            const double h = sdyn * (safety - d);
            sum_sq += h * h;
            weighted_grad += h * (-sdyn) * grad;
            continue;
          }
          const Eigen::Vector3d e = (p[k] - o.centers[k]).cwiseProduct(o.inv_axes);
          const double s = e.norm();
          if (s >= 1.0) continue;
          const double h = sdyn * o.min_axis * (1.0 - s);
          sum_sq += h * h;
          // d s / d p = E^-1 e / s; at the centre any direction descends, so pick +x
          // deterministically instead of dividing by zero.
          Eigen::Vector3d ds = Eigen::Vector3d(o.inv_axes(0), 0.0, 0.0);
          if (s > 1e-9) ds = e.cwiseProduct(o.inv_axes) / s;
          weighted_grad += h * (-sdyn * o.min_axis) * ds;
        }
        if (sum_sq <= 0.0) continue;
        const double norm = std::sqrt(sum_sq);
        emit(row, k, norm, Eigen::Vector3d(weighted_grad / norm), false);
      }
    }
    return true;
  }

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

void Rollout(const Eigen::Vector3d& p0, const Eigen::Vector3d& v0,
             const std::vector<Eigen::Vector3d>& controls, double dt,
             std::vector<Eigen::Vector3d>* positions, std::vector<Eigen::Vector3d>* velocities) {
  positions->assign(1, p0);
  velocities->assign(1, v0);
  for (const Eigen::Vector3d& a : controls) {
    const Eigen::Vector3d p = positions->back();
    const Eigen::Vector3d v = velocities->back();
    positions->push_back(p + v * dt + 0.5 * dt * dt * a);
    velocities->push_back(v + dt * a);
  }
}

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
                         double obstacles_time_s) {
  PlanViolations out;
  for (size_t k = 0; k < positions.size(); ++k) {
    const double t = plan_start_s + static_cast<double>(k) * options.step_s;
    if (t < from_s - 1e-9) continue;
    const Eigen::Vector3d& p = positions[k];
    if (!p.allFinite() || !velocities[k].allFinite()) {
      out.collision_free = false;
      continue;
    }
    out.max_speed_excess_mps =
        std::max(out.max_speed_excess_mps, velocities[k].norm() - options.max_speed_mps);
    if (field) {
      double d = field->Distance(p, nullptr);
      if (!std::isfinite(d)) d = 0.0;
      out.min_static_clearance_m = std::min(out.min_static_clearance_m, d);
      if (d < options.collision_distance_m) out.collision_free = false;
    }
    for (const DynamicObstacleTrack& track : obstacles) {
      const Eigen::Vector3d c = track.PredictCenter(
          std::min(std::max(0.0, t - obstacles_time_s), options.dynamic_prediction_s));
      out.min_dynamic_margin =
          std::min(out.min_dynamic_margin, DynamicMargin(options, track, p, c));
      if (DynamicCollision(options, track, p, c)) out.collision_free = false;
    }
  }
  out.max_speed_excess_mps = std::max(0.0, out.max_speed_excess_mps);
  return out;
}

void CopyViolations(const PlanViolations& v, MpcSummary* summary) {
  summary->max_speed_excess_mps = v.max_speed_excess_mps;
  summary->min_static_clearance_m = v.min_static_clearance_m;
  summary->min_dynamic_margin = v.min_dynamic_margin;
  summary->collision_free = v.collision_free;
}

bool ReferenceFinite(const std::vector<MpcReferencePoint>& reference) {
  for (const MpcReferencePoint& r : reference) {
    if (!r.p_W.allFinite() || !r.v_W.allFinite() || !std::isfinite(r.yaw_rad)) return false;
  }
  return true;
}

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

bool EvaluateMpcResiduals(const MpcControllerOptions& options, const KinematicState& state,
                          const std::vector<MpcReferencePoint>& reference,
                          const DistanceField* field,
                          const std::vector<DynamicObstacleTrack>& obstacles,
                          const Eigen::VectorXd& controls, Eigen::VectorXd* residuals,
                          Eigen::MatrixXd* jacobian, double* cost) {
  if (!options.Validate().ok() || static_cast<int>(reference.size()) != options.horizon_steps + 1 ||
      controls.size() != 3 * options.horizon_steps || residuals == nullptr) {
    return false;
  }
  const MpcLinearPart linear = BuildMpcLinearPart(options);
  const MpcProblem problem(options, linear, state, reference, field, obstacles);
  residuals->resize(problem.num_residuals());
  bool ok = false;
  if (jacobian == nullptr) {
    ok = problem.Evaluate(controls.data(), residuals->data(), nullptr);
  } else {
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> jac(
        problem.num_residuals(), problem.num_parameters());
    ok = problem.Evaluate(controls.data(), residuals->data(), jac.data());
    *jacobian = jac;
  }
  if (cost) *cost = residuals->squaredNorm() + problem.constant();
  return ok;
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
