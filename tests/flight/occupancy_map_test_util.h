#pragma once

// Helpers shared by occupancy_map_test.cc and occupancy_map_scan_test.cc.

#include "core/flight/occupancy_map.h"

#include <octomap/OcTree.h>
#include <cmath>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <vector>
#include "core/common/angles.h"
#include "tests/support/shared_data.h"

#include <gtest/gtest.h>

namespace vantage {
namespace occupancy_map_test {

// A wall in the plane x = wall_x, spanning y in [-2, 2] and z in [0, 2.5], sampled every 5 cm.
inline std::vector<Eigen::Vector3d> WallPoints(double wall_x) {
  std::vector<Eigen::Vector3d> points;
  for (double y = -2.0; y <= 2.0 + 1e-9; y += 0.05) {
    for (double z = 0.0; z <= 2.5 + 1e-9; z += 0.05) points.emplace_back(wall_x, y, z);
  }
  return points;
}

inline OccupancyMapOptions SmallRoomOptions() {
  OccupancyMapOptions options;
  options.bounds_min_W = Eigen::Vector3d(-3.0, -3.0, -0.5);
  options.bounds_max_W = Eigen::Vector3d(6.0, 3.0, 3.0);
  return options;
}

inline std::unique_ptr<OccupancyMap> MapWithReference(
    const std::vector<Eigen::Vector3d>& reference,
    const OccupancyMapOptions& options = SmallRoomOptions()) {
  std::unique_ptr<OccupancyMap> map;
  const Status status = OccupancyMap::CreateFromPoints(options, reference, &map);
  EXPECT_TRUE(status.ok()) << status.ToString();
  return map;
}

// A scan in the sensor frame toward +x of the points `targets_W` for a sensor at `origin_W`
// with yaw `yaw_rad`.
inline std::vector<Eigen::Vector3d> ToSensor(const std::vector<Eigen::Vector3d>& targets_W,
                                             const Eigen::Isometry3d& T_WS) {
  std::vector<Eigen::Vector3d> points_S;
  points_S.reserve(targets_W.size());
  for (const Eigen::Vector3d& p : targets_W) points_S.push_back(T_WS.inverse() * p);
  return points_S;
}

inline Eigen::Isometry3d Pose(const Eigen::Vector3d& p_W, double yaw_rad) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = p_W;
  T.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

}  // namespace occupancy_map_test
}  // namespace vantage
