#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/sim/lidar.h"
#include "core/sim/perception.h"
#include "core/sim/vehicle.h"
#include "core/sim/world.h"

namespace vantage {

/// Where the ceiling of the simulated world is.
enum class CeilingMode {
  kTopOfMap,  ///< Key absent: at the top of the reference map (the drone cannot fly over walls).
  kHeight,    ///< "ceiling": z, metres.
  kOpenSky,   ///< "ceiling": null.
};

/// A simulation scenario (format "vantage.scenario", version 1; docs/scenario-format.md).
struct Scenario {
  std::string name;
  /// The reference map path as written in the file, and resolved against the scenario file's
  /// folder.
  std::string reference_map;
  std::string reference_map_path;
  Eigen::Vector3d start_W = Eigen::Vector3d::Zero();
  std::vector<OrientedBox> static_obstacles;
  std::vector<MovingBox> dynamic_obstacles;
  CeilingMode ceiling_mode = CeilingMode::kTopOfMap;
  double ceiling_z_m = 0.0;  ///< Used when ceiling_mode == kHeight.
  /// Seed of every noise source of the run. Optional key "seed"; default 1.
  uint64_t seed = 1;
  LidarOptions lidar;
  PerceptionOptions perception;
  VehicleModelOptions vehicle;
};

}  // namespace vantage
