#pragma once

#include <cstdint>
#include <random>

#include <Eigen/Core>

#include "core/common/status.h"

namespace vantage {

/// What the flight controller asks for. World frame, metres, seconds, radians.
struct VehicleSetpoint {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  /// Feed-forward acceleration [m/s^2, W].
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
};

struct SimVehicleState {
  double t_s = 0.0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
};

/// A double integrator behind a tracking controller: the commanded acceleration is
///   a_cmd = a_sp + kp (p_sp - p) + kd (v_sp - v), clipped to max_accel_mps2,
/// and the actual acceleration follows it with a first-order lag of time constant lag_s.
/// Velocity is clipped to max_speed_mps. Yaw follows yaw_sp with its own first-order lag,
/// limited to max_yaw_rate_radps.
struct VehicleModelOptions {
  /// Position gain [1/s^2]. Default 4.
  double position_gain = 4.0;
  /// Velocity gain [1/s]. Default 4.
  double velocity_gain = 4.0;
  /// Time constant of the acceleration response [s]. Default 0.1 s.
  double lag_s = 0.1;
  /// Time constant of the yaw response [s]. Default 0.2 s.
  double yaw_lag_s = 0.2;
  /// Limits. Defaults 2 m/s, 3 m/s^2, 90 deg/s (above the mission's planning limits, so that
  /// the vehicle can follow what the planner asks).
  double max_speed_mps = 2.0;
  double max_accel_mps2 = 3.0;
  double max_yaw_rate_radps = 1.5707963267948966;
  /// Integration step [s]; Step() subdivides longer steps. Default 0.01 s.
  double integration_step_s = 0.01;
  /// Odometry noise: standard deviations of position [m], velocity [m/s] and yaw [rad].
  /// Defaults 0 (exact odometry).
  double odometry_position_noise_m = 0.0;
  double odometry_velocity_noise_mps = 0.0;
  double odometry_yaw_noise_rad = 0.0;
  /// Seed of the odometry noise. Default 1.
  uint64_t seed = 1;

  /// OK, or names the first field out of range.
  Status Validate() const;
};

class VehicleModel {
 public:
  /// `options` must be valid.
  VehicleModel(const VehicleModelOptions& options, const SimVehicleState& initial);

  /// Advances the true state by dt_s towards `setpoint`.
  void Step(const VehicleSetpoint& setpoint, double dt_s);

  /// The true state.
  const SimVehicleState& state() const { return state_; }
  /// The state as odometry reports it (true state plus the configured noise).
  SimVehicleState Odometry();

 private:
  VehicleModelOptions options_;
  SimVehicleState state_;
  double yaw_rate_radps_ = 0.0;
  std::mt19937_64 rng_;
};

}  // namespace vantage
