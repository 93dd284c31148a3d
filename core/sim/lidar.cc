#include "core/sim/lidar.h"

#include <cmath>

namespace vantage {

Status LidarOptions::Validate() const {
  if (horizontal_beams < 1) return Status::InvalidArgument("horizontal_beams must be >= 1");
  if (vertical_beams < 1) return Status::InvalidArgument("vertical_beams must be >= 1");
  if (!std::isfinite(min_elevation_rad) || min_elevation_rad < -M_PI / 2) {
    return Status::InvalidArgument("min_elevation_rad must be finite and >= -pi/2");
  }
  if (!std::isfinite(max_elevation_rad) || max_elevation_rad > M_PI / 2 ||
      max_elevation_rad < min_elevation_rad) {
    return Status::InvalidArgument(
        "max_elevation_rad must be finite, <= pi/2 and >= min_elevation_rad");
  }
  if (!(min_range_m >= 0.0)) return Status::InvalidArgument("min_range_m must be >= 0");
  if (!(max_range_m > min_range_m) || !std::isfinite(max_range_m)) {
    return Status::InvalidArgument("max_range_m must be finite and > min_range_m");
  }
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) {
    return Status::InvalidArgument("rate_hz must be positive");
  }
  if (!(range_noise_m >= 0.0) || !std::isfinite(range_noise_m)) {
    return Status::InvalidArgument("range_noise_m must be finite and >= 0");
  }
  return Status::Ok();
}

LidarModel::LidarModel(const LidarOptions& options) : options_(options) {
  directions_S_.reserve(static_cast<size_t>(options.horizontal_beams) * options.vertical_beams);
  for (int r = 0; r < options.vertical_beams; ++r) {
    const double f = options.vertical_beams == 1 ? 0.5 : r / (options.vertical_beams - 1.0);
    const double el =
        options.min_elevation_rad + f * (options.max_elevation_rad - options.min_elevation_rad);
    for (int c = 0; c < options.horizontal_beams; ++c) {
      const double az = 2.0 * M_PI * c / options.horizontal_beams;
      directions_S_.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                 std::sin(el));
    }
  }
}

LidarScan LidarModel::Scan(const World& world, const Eigen::Vector3d& p_W, double yaw_rad,
                           double t_s) {
  LidarScan scan;
  scan.t_s = t_s;
  scan.T_W_S = Eigen::Isometry3d::Identity();
  scan.T_W_S.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  scan.T_W_S.translation() = p_W;
  const Eigen::Matrix3d R_W_S = scan.T_W_S.linear();
  std::seed_seq seq{static_cast<uint32_t>(options_.seed),
                    static_cast<uint32_t>(options_.seed >> 32), static_cast<uint32_t>(scan_count_),
                    static_cast<uint32_t>(scan_count_ >> 32)};
  std::mt19937_64 rng(seq);
  std::normal_distribution<double> noise(0.0, 1.0);
  ++scan_count_;
  scan.points_S.reserve(directions_S_.size());
  for (const Eigen::Vector3d& d_S : directions_S_) {
    const auto hit = world.CastRay(p_W, R_W_S * d_S, options_.max_range_m, t_s, options_.layers);
    // Draw for every beam so that the noise of one beam does not depend on other beams' hits.
    const double n = options_.range_noise_m > 0.0 ? noise(rng) * options_.range_noise_m : 0.0;
    if (!hit || hit->distance_m < options_.min_range_m) continue;
    const double range = std::max(0.0, hit->distance_m + n);
    scan.points_S.push_back(range * d_S);
  }
  return scan;
}

}  // namespace vantage
