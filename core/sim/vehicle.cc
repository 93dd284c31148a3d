#include "core/sim/vehicle.h"

#include <algorithm>
#include <cmath>

#include "core/common/angles.h"
#include "core/geometry/camera_view.h"

namespace vantage {
namespace {

bool Positive(double v) { return v > 0.0 && std::isfinite(v); }
bool NonNegative(double v) { return v >= 0.0 && std::isfinite(v); }

Eigen::Vector3d ClipNorm(const Eigen::Vector3d& v, double max_norm) {
  const double n = v.norm();
  return n > max_norm ? Eigen::Vector3d(v * (max_norm / n)) : v;
}

}  // namespace

Status VehicleModelOptions::Validate() const {
  if (!NonNegative(position_gain)) return Status::InvalidArgument("position_gain must be >= 0");
  if (!NonNegative(velocity_gain)) return Status::InvalidArgument("velocity_gain must be >= 0");
  if (!NonNegative(lag_s)) return Status::InvalidArgument("lag_s must be >= 0");
  if (!NonNegative(yaw_lag_s)) return Status::InvalidArgument("yaw_lag_s must be >= 0");
  if (!Positive(max_speed_mps)) return Status::InvalidArgument("max_speed_mps must be positive");
  if (!Positive(max_accel_mps2)) return Status::InvalidArgument("max_accel_mps2 must be positive");
  if (!Positive(max_yaw_rate_radps)) {
    return Status::InvalidArgument("max_yaw_rate_radps must be positive");
  }
  if (!Positive(integration_step_s)) {
    return Status::InvalidArgument("integration_step_s must be positive");
  }
  if (!NonNegative(odometry_position_noise_m)) {
    return Status::InvalidArgument("odometry_position_noise_m must be >= 0");
  }
  if (!NonNegative(odometry_velocity_noise_mps)) {
    return Status::InvalidArgument("odometry_velocity_noise_mps must be >= 0");
  }
  if (!NonNegative(odometry_yaw_noise_rad)) {
    return Status::InvalidArgument("odometry_yaw_noise_rad must be >= 0");
  }
  return Status::Ok();
}

VehicleModel::VehicleModel(const VehicleModelOptions& options, const SimVehicleState& initial)
    : options_(options), state_(initial), rng_(options.seed) {}

void VehicleModel::Step(const VehicleSetpoint& sp, double dt_s) {
  if (!(dt_s > 0.0)) return;
  const int steps = std::max(1, static_cast<int>(std::ceil(dt_s / options_.integration_step_s)));
  const double h = dt_s / steps;
  for (int i = 0; i < steps; ++i) {
    const Eigen::Vector3d a_cmd = ClipNorm(sp.a_W + options_.position_gain * (sp.p_W - state_.p_W) +
                                               options_.velocity_gain * (sp.v_W - state_.v_W),
                                           options_.max_accel_mps2);
    // Exact discretisation of the first-order lag over one step.
    const double alpha = options_.lag_s > 0.0 ? 1.0 - std::exp(-h / options_.lag_s) : 1.0;
    state_.a_W += alpha * (a_cmd - state_.a_W);
    const Eigen::Vector3d v_next = ClipNorm(state_.v_W + h * state_.a_W, options_.max_speed_mps);
    state_.p_W += 0.5 * h * (state_.v_W + v_next);
    state_.v_W = v_next;
    const double yaw_error = WrapAngle(sp.yaw_rad - state_.yaw_rad);
    const double rate_cmd =
        options_.yaw_lag_s > 0.0 ? yaw_error / options_.yaw_lag_s : yaw_error / h;
    yaw_rate_radps_ =
        std::clamp(rate_cmd, -options_.max_yaw_rate_radps, options_.max_yaw_rate_radps);
    // Never overshoot the setpoint within one step.
    double step = yaw_rate_radps_ * h;
    if (std::abs(step) > std::abs(yaw_error)) step = yaw_error;
    state_.yaw_rad = WrapAngle(state_.yaw_rad + step);
    state_.t_s += h;
  }
}

SimVehicleState VehicleModel::Odometry() {
  SimVehicleState s = state_;
  std::normal_distribution<double> n(0.0, 1.0);
  if (options_.odometry_position_noise_m > 0.0) {
    for (int k = 0; k < 3; ++k) s.p_W[k] += options_.odometry_position_noise_m * n(rng_);
  }
  if (options_.odometry_velocity_noise_mps > 0.0) {
    for (int k = 0; k < 3; ++k) s.v_W[k] += options_.odometry_velocity_noise_mps * n(rng_);
  }
  if (options_.odometry_yaw_noise_rad > 0.0) {
    s.yaw_rad = WrapAngle(s.yaw_rad + options_.odometry_yaw_noise_rad * n(rng_));
  }
  return s;
}

}  // namespace vantage
