#include "core/geometry/camera_view.h"

#include <cmath>

namespace vantage {

Eigen::Vector3d OpticalAxis(const CameraModel& camera, double yaw_rad) {
  const double c = std::cos(camera.pitch_rad);
  return Eigen::Vector3d(c * std::cos(yaw_rad), c * std::sin(yaw_rad), std::sin(camera.pitch_rad));
}

ViewCheck CheckView(const CameraModel& camera, const Eigen::Vector3d& p_W, double yaw_rad,
                    const Eigen::Vector3d& q_W, const Eigen::Vector3d& n_W) {
  const Eigen::Vector3d d = q_W - p_W;
  const double range = d.norm();
  if (range < camera.min_range_m || range > camera.max_range_m || range <= 0.0) {
    return ViewCheck::kOutOfRange;
  }
  // Camera frame: x forward (optical axis), y left, z up (pitched with the mount).
  const double cy = std::cos(yaw_rad), sy = std::sin(yaw_rad);
  const double cp = std::cos(camera.pitch_rad), sp = std::sin(camera.pitch_rad);
  const Eigen::Vector3d forward(cp * cy, cp * sy, sp);
  const Eigen::Vector3d left(-sy, cy, 0.0);
  const Eigen::Vector3d up(-sp * cy, -sp * sy, cp);
  const double x = d.dot(forward);
  if (x <= 0.0) return ViewCheck::kOutsideFov;
  const double y = d.dot(left);
  const double z = d.dot(up);
  if (std::abs(y) > x * std::tan(0.5 * camera.horizontal_fov_rad) ||
      std::abs(z) > x * std::tan(0.5 * camera.vertical_fov_rad)) {
    return ViewCheck::kOutsideFov;
  }
  const double cos_incidence = -d.dot(n_W) / range;
  if (cos_incidence < std::cos(camera.max_incidence_rad)) return ViewCheck::kGrazing;
  return ViewCheck::kVisible;
}

}  // namespace vantage
