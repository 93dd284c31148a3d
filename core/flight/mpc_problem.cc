#include "core/flight/internal/mpc_problem.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace vantage {
namespace mpc_internal {
namespace {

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

}  // namespace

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

MpcProblem::MpcProblem(const MpcControllerOptions& options, const MpcLinearPart& linear,
                       const KinematicState& state, const std::vector<MpcReferencePoint>& reference,
                       const DistanceField* field,
                       const std::vector<DynamicObstacleTrack>& obstacles)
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

template <class Emit>
bool MpcProblem::ForEachHinge(const double* u, Emit&& emit) const {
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

bool MpcProblem::Evaluate(const double* u, double* residuals, double* jacobian) const {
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
        for (int j = 0; j < k; ++j) jac.block<1, 3>(row, 3 * j) += Coefficient(k, j, velocity) * g;
      });
  return ok && r.allFinite() && (!jacobian || jac.allFinite());
}

bool MpcProblem::ActiveRows(const double* u, Eigen::VectorXd* values,
                            Eigen::MatrixXd* jacobian) const {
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

}  // namespace mpc_internal

using mpc_internal::BuildMpcLinearPart;
using mpc_internal::MpcProblem;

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

}  // namespace vantage
