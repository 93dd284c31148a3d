#pragma once

#include <Eigen/Core>

namespace vantage {

/// A tracked moving obstacle as perception reports it: an axis-aligned box (the MPC treats it
/// as the enclosing ellipsoid) moving at constant velocity. World frame, metres, m/s.
struct DynamicObstacleTrack {
  int track_id = -1;
  Eigen::Vector3d center_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d half_size_m = Eigen::Vector3d(0.25, 0.25, 0.9);

  /// Centre predicted at `dt_s` seconds ahead with constant velocity.
  Eigen::Vector3d PredictCenter(double dt_s) const { return center_W + velocity_W * dt_s; }
};

}  // namespace vantage
