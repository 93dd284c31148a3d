#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/common/dynamic_obstacle.h"
#include "core/common/status.h"

namespace vantage {

/// What the vehicle reports about itself. World frame (ENU), metres, m/s, radians.
struct VehicleState {
  /// Time of the estimate on the executor's clock, seconds.
  double t_s = 0.0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  /// Heading, radians, counter-clockwise from +x.
  double yaw_rad = 0.0;
  /// False when the estimator has no valid solution (the executor then holds position).
  bool valid = true;
};

/// One LiDAR scan: returns in the sensor frame and the sensor pose (p_W = T_WS * p_S).
struct PointCloudInput {
  double t_s = 0.0;
  std::vector<Eigen::Vector3d> points_S;
  Eigen::Isometry3d T_WS = Eigen::Isometry3d::Identity();
};

/// The tracks of moving obstacles, as perception reports them at `t_s`.
struct DynamicObstacleInput {
  double t_s = 0.0;
  std::vector<DynamicObstacleTrack> tracks;
};

/// A position/velocity/acceleration/yaw setpoint for the vehicle's flight controller. World
/// frame. The executor guarantees every field is finite and within the mission limits.
struct FlightSetpoint {
  double t_s = 0.0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  /// Commanded yaw rate, rad/s (feed-forward; within max_yaw_rate_radps).
  double yaw_rate_radps = 0.0;
};

/// The small vehicle boundary that the simulator, the built-in dry-run model and (later) the
/// MAVLink adapter implement. Everything is polled by the caller's single-threaded loop:
///
///   while (!executor.done()) {
///     vehicle.ReadState(&inputs.state);          // required every tick
///     inputs.cloud = vehicle.PollPointCloud(&cloud) ? &cloud : nullptr;
///     inputs.obstacles = vehicle.PollObstacles(&tracks) ? &tracks : nullptr;
///     vehicle.SendSetpoint(executor.Step(t, inputs));
///     vehicle.WaitForTick(t += period);          // real time, or simulated time
///   }
///
/// Implementations must not block in the poll calls; an adapter with its own threads keeps the
/// latest message and hands it out here.
class VehicleInterface {
 public:
  virtual ~VehicleInterface() = default;
  /// The latest state estimate. Returns false when there is none (dropout).
  virtual bool ReadState(VehicleState* state) = 0;
  /// A scan that arrived since the last call, if any.
  virtual bool PollPointCloud(PointCloudInput* cloud) = 0;
  /// New obstacle tracks since the last call, if any.
  virtual bool PollObstacles(DynamicObstacleInput* obstacles) = 0;
  /// Forwards one setpoint to the flight controller.
  virtual void SendSetpoint(const FlightSetpoint& setpoint) = 0;
  /// Returns at `t_s` on the executor's clock: sleeps for a real vehicle, integrates the model
  /// for a simulated one. Returns a non-OK status when the link is lost.
  virtual Status WaitForTick(double t_s) = 0;
};

}  // namespace vantage
