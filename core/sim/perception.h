#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "core/common/dynamic_obstacle.h"
#include "core/common/status.h"
#include "core/sim/world.h"

namespace vantage {

/// Ground-truth tracks of the moving obstacles, as a detector would report them. Defaults are
/// of the order of the authors' detector.
struct PerceptionOptions {
  /// Obstacles whose centre is farther than this from the sensor are not seen [m]. Default 40 m
  /// (the LiDAR range).
  double range_m = 40.0;
  /// Standard deviation of the reported centre, per axis [m]. Default 0.11 m.
  double position_noise_m = 0.11;
  /// Standard deviation of the reported velocity, per axis [m/s]. Default 0.23 m/s.
  double velocity_noise_mps = 0.23;
  /// Only obstacles in line of sight are reported: the segment from the sensor to some point of
  /// the box (its centre or one of its eight corners, pulled in by 5 cm) is free of everything
  /// else. Default true.
  bool require_line_of_sight = true;
  /// Seed of the noise. Default 1.
  uint64_t seed = 1;

  Status Validate() const;
};

/// Reports the moving obstacles of a world. Deterministic for the same call sequence.
class ObstaclePerception {
 public:
  /// `options` must be valid.
  explicit ObstaclePerception(const PerceptionOptions& options);

  /// Tracks visible from sensor_p_W at time t_s. track_id is the moving box index.
  std::vector<DynamicObstacleTrack> Perceive(const World& world, const Eigen::Vector3d& sensor_p_W,
                                             double t_s);

 private:
  PerceptionOptions options_;
  std::mt19937_64 rng_;
};

/// True when some point of moving box `index` (centre or corners) is in line of sight from p_W.
bool MovingBoxVisible(const World& world, int index, const Eigen::Vector3d& p_W, double t_s);

}  // namespace vantage
