#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/common/status.h"
#include "core/common/worker_thread.h"
#include "core/sim/world.h"

namespace vantage {

/// A spinning 360 degree LiDAR. Field of view, range and rate are those of a Livox Mid-360
/// (vertical field of view 59 deg, 40 m range, 10 Hz), mounted upside down: the beams reach from
/// 52 deg below the horizon to 7 deg above it, so that the drone sees the floor and what stands
/// on it. Mounted upright (-7 deg .. +52 deg) it would not see a crate 0.3 m below its horizon
/// until it was 2.4 m away, nor ever from closer (docs/simulator.md, "LiDAR mount"). The
/// default density is lower
/// than the Mid-360's 20k points per scan: 16 x 360 = 5,760 beams (1 deg in azimuth, 3.9 deg
/// in elevation), which keeps `vantage sim` near 20x real time on two cores; 32 x 625 gives the
/// full density at about half that speed (docs/simulator.md, "LiDAR density").
struct LidarOptions {
  /// Beams around the vertical axis per scan. Default 360.
  int horizontal_beams = 360;
  /// Beams spread evenly over the vertical field of view. Default 16.
  int vertical_beams = 16;
  /// Lowest and highest beam elevation above the sensor's horizontal plane [rad].
  /// Defaults -52 deg and +7 deg (a Mid-360 upside down; upright is -7 deg and +52 deg).
  double min_elevation_rad = -0.9075712110370514;
  double max_elevation_rad = 0.12217304763960307;
  /// Closest and farthest return [m]. Defaults 0.1 m and 40 m.
  double min_range_m = 0.1;
  double max_range_m = 40.0;
  /// Scans per second [Hz]. Default 10 Hz.
  double rate_hz = 10.0;
  /// Standard deviation of the Gaussian range noise [m]; 0 for exact ranges. Default 0.02 m.
  double range_noise_m = 0.02;
  /// Seed of the noise generator. Default 1.
  uint64_t seed = 1;
  /// Layers the beams hit. Default everything.
  unsigned layers = kLayerAll;
  /// Threads that cast the beams of one scan (1 = in the calling thread); the scan is the same
  /// for every value. Must be in 1 .. 64. Default 2.
  int threads = 2;

  /// OK, or names the first field out of range.
  Status Validate() const;
};

/// One scan. The sensor frame S has x forward (along the vehicle yaw), y left, z up; it is
/// level (the double-integrator vehicle has no roll or pitch).
struct LidarScan {
  double t_s = 0.0;
  /// Pose of the sensor in the world: p_W = T_W_S * p_S.
  Eigen::Isometry3d T_W_S = Eigen::Isometry3d::Identity();
  /// Returns in the sensor frame [m, S]. Beams without a return within range give no point.
  std::vector<Eigen::Vector3d> points_S;
};

/// Ray casts one scan per call. Deterministic: the noise of scan k depends only on the seed and
/// on k (the number of earlier Scan calls), so the same call sequence gives the same points.
class LidarModel {
 public:
  /// `options` must be valid (see Validate).
  explicit LidarModel(const LidarOptions& options);

  /// Scans `world` at time `t_s` from a sensor at p_W with heading yaw_rad.
  LidarScan Scan(const World& world, const Eigen::Vector3d& p_W, double yaw_rad, double t_s);

  const LidarOptions& options() const { return options_; }
  /// Beam directions in the sensor frame (unit), row by row.
  const std::vector<Eigen::Vector3d>& directions_S() const { return directions_S_; }

 private:
  LidarOptions options_;
  std::vector<Eigen::Vector3d> directions_S_;
  uint64_t scan_count_ = 0;
  // Per-scan buffers, kept to avoid reallocating: beam directions [W], noise [m], hits.
  std::vector<Eigen::Vector3d> directions_W_;
  std::vector<double> noise_m_;
  std::vector<std::optional<WorldRayHit>> hits_;
  // Helper threads of the ray casting (LidarOptions::threads - 1), created at the first scan.
  std::vector<std::unique_ptr<WorkerThread>> workers_;
};

}  // namespace vantage
