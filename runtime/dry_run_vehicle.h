#pragma once

#include "core/flight/vehicle_interface.h"

namespace vantage {

/// Settings of the built-in dry-run vehicle.
struct DryRunVehicleOptions {
  /// Position and velocity gains of the setpoint follower, 1/s^2 and 1/s. Defaults 4 and 3.
  double position_gain = 4.0;
  double velocity_gain = 3.0;
  /// Largest acceleration the model can produce per axis, m/s^2. Default 3 m/s^2.
  double max_accel_mps2 = 3.0;
  /// Integration step, seconds. Default 1 ms.
  double integration_step_s = 0.001;

  Status Validate() const;
};

/// An ideal double integrator that follows position/velocity/acceleration setpoints with a PD
/// law plus feed-forward (a = a_sp + kp (p_sp - p) + kv (v_sp - v), clipped per axis), and takes
/// the yaw setpoint as given. No sensors: it never reports scans or obstacle tracks, so the
/// executor flies on the reference map alone. Time is simulated: WaitForTick() integrates.
class DryRunVehicle final : public VehicleInterface {
 public:
  DryRunVehicle(const DryRunVehicleOptions& options, const Eigen::Vector3d& p_W, double yaw_rad);

  bool ReadState(VehicleState* state) override;
  bool PollPointCloud(PointCloudInput* cloud) override;
  bool PollObstacles(DynamicObstacleInput* obstacles) override;
  void SendSetpoint(const FlightSetpoint& setpoint) override;
  Status WaitForTick(double t_s) override;

  const VehicleState& state() const { return state_; }

 private:
  DryRunVehicleOptions options_;
  VehicleState state_;
  FlightSetpoint setpoint_;
  bool have_setpoint_ = false;
};

}  // namespace vantage
