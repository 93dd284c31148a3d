#include "core/sim/perception.h"

#include <cmath>

namespace vantage {

Status PerceptionOptions::Validate() const {
  if (!(range_m > 0.0) || !std::isfinite(range_m)) {
    return Status::InvalidArgument("range_m must be positive");
  }
  if (!(position_noise_m >= 0.0) || !std::isfinite(position_noise_m)) {
    return Status::InvalidArgument("position_noise_m must be finite and >= 0");
  }
  if (!(velocity_noise_mps >= 0.0) || !std::isfinite(velocity_noise_mps)) {
    return Status::InvalidArgument("velocity_noise_mps must be finite and >= 0");
  }
  return Status::Ok();
}

ObstaclePerception::ObstaclePerception(const PerceptionOptions& options)
    : options_(options), rng_(options.seed) {}

bool MovingBoxVisible(const World& world, int index, const Eigen::Vector3d& p_W, double t_s) {
  const MovingBox& box = world.moving_boxes()[static_cast<size_t>(index)];
  const Eigen::Vector3d c = MovingBoxCenterAt(box, t_s);
  const Eigen::Vector3d half = (0.5 * box.size_m).cwiseMax(0.0) - Eigen::Vector3d::Constant(0.05);
  for (int k = -1; k < 8; ++k) {
    Eigen::Vector3d q = c;
    if (k >= 0) {
      q += Eigen::Vector3d((k & 1) ? half.x() : -half.x(), (k & 2) ? half.y() : -half.y(),
                           (k & 4) ? half.z() : -half.z());
    }
    const auto hit = world.CastRay(p_W, q - p_W, (q - p_W).norm(), t_s);
    if (hit && hit->object == WorldObject::kMovingBox && hit->index == index) return true;
  }
  return false;
}

std::vector<DynamicObstacleTrack> ObstaclePerception::Perceive(const World& world,
                                                               const Eigen::Vector3d& sensor_p_W,
                                                               double t_s) {
  std::vector<DynamicObstacleTrack> tracks;
  std::normal_distribution<double> n(0.0, 1.0);
  for (size_t i = 0; i < world.moving_boxes().size(); ++i) {
    const MovingBox& box = world.moving_boxes()[i];
    DynamicObstacleTrack track;
    track.track_id = static_cast<int>(i);
    track.center_W = MovingBoxCenterAt(box, t_s);
    track.velocity_W = MovingBoxVelocityAt(box, t_s);
    track.half_size_m = 0.5 * box.size_m;
    // Draw the noise for every obstacle, seen or not, so that one obstacle's visibility does not
    // change the noise of the others.
    Eigen::Vector3d dp, dv;
    for (int k = 0; k < 3; ++k) dp[k] = n(rng_) * options_.position_noise_m;
    for (int k = 0; k < 3; ++k) dv[k] = n(rng_) * options_.velocity_noise_mps;
    if ((track.center_W - sensor_p_W).norm() > options_.range_m) continue;
    if (options_.require_line_of_sight &&
        !MovingBoxVisible(world, static_cast<int>(i), sensor_p_W, t_s)) {
      continue;
    }
    track.center_W += dp;
    track.velocity_W += dv;
    tracks.push_back(track);
  }
  return tracks;
}

}  // namespace vantage
