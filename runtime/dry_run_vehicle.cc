#include "runtime/dry_run_vehicle.h"

#include <algorithm>
#include <cmath>

namespace vantage {

Status DryRunVehicleOptions::Validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(position_gain)) return Status::InvalidArgument("position_gain must be > 0");
  if (!positive(velocity_gain)) return Status::InvalidArgument("velocity_gain must be > 0");
  if (!positive(max_accel_mps2)) return Status::InvalidArgument("max_accel_mps2 must be > 0");
  if (!positive(integration_step_s)) {
    return Status::InvalidArgument("integration_step_s must be > 0");
  }
  return Status::Ok();
}

DryRunVehicle::DryRunVehicle(const DryRunVehicleOptions& options, const Eigen::Vector3d& p_W,
                             double yaw_rad)
    : options_(options) {
  state_.p_W = p_W;
  state_.yaw_rad = yaw_rad;
}

bool DryRunVehicle::ReadState(VehicleState* state) {
  *state = state_;
  return true;
}

bool DryRunVehicle::PollPointCloud(PointCloudInput*) { return false; }

bool DryRunVehicle::PollObstacles(DynamicObstacleInput*) { return false; }

void DryRunVehicle::SendSetpoint(const FlightSetpoint& setpoint) {
  setpoint_ = setpoint;
  have_setpoint_ = true;
}

Status DryRunVehicle::WaitForTick(double t_s) {
  if (!std::isfinite(t_s)) return Status::InvalidArgument("non-finite tick time");
  while (state_.t_s < t_s - 1e-12) {
    const double h = std::min(options_.integration_step_s, t_s - state_.t_s);
    Eigen::Vector3d a = Eigen::Vector3d::Zero();
    if (have_setpoint_) {
      // The setpoint moves on with its own velocity and acceleration between ticks.
      const double age = state_.t_s - setpoint_.t_s;
      const Eigen::Vector3d p_sp =
          setpoint_.p_W + setpoint_.v_W * age + 0.5 * setpoint_.a_W * age * age;
      const Eigen::Vector3d v_sp = setpoint_.v_W + setpoint_.a_W * age;
      a = setpoint_.a_W + options_.position_gain * (p_sp - state_.p_W) +
          options_.velocity_gain * (v_sp - state_.v_W);
      a = a.cwiseMax(-options_.max_accel_mps2).cwiseMin(options_.max_accel_mps2);
      state_.yaw_rad = setpoint_.yaw_rad;  // Ideal yaw control: the setpoint is rate limited.
    }
    state_.v_W += a * h;
    state_.p_W += state_.v_W * h;
    state_.t_s += h;
  }
  return Status::Ok();
}

}  // namespace vantage
