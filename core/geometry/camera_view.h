#pragma once

#include <Eigen/Core>

#include "core/common/camera.h"

namespace vantage {

/// Unit optical axis in the world frame for a camera at heading `yaw_rad` with the model's
/// mount pitch. ENU: yaw 0 looks along +x, yaw pi/2 along +y.
Eigen::Vector3d OpticalAxis(const CameraModel& camera, double yaw_rad);

/// Why a surface point is or is not seen by a camera pose, ignoring occlusion.
enum class ViewCheck {
  kVisible,
  kOutOfRange,  ///< Closer than min_range_m or farther than max_range_m.
  kOutsideFov,  ///< Outside the horizontal or vertical field of view.
  kGrazing,     ///< Incidence angle above max_incidence_rad, or the back face.
};

/// Tests a surface point `q_W` with unit normal `n_W` (pointing to the seen side) against a
/// camera at `p_W` with heading `yaw_rad`. Occlusion is the caller's business.
ViewCheck CheckView(const CameraModel& camera, const Eigen::Vector3d& p_W, double yaw_rad,
                    const Eigen::Vector3d& q_W, const Eigen::Vector3d& n_W);

inline bool SeesPoint(const CameraModel& camera, const Eigen::Vector3d& p_W, double yaw_rad,
                      const Eigen::Vector3d& q_W, const Eigen::Vector3d& n_W) {
  return CheckView(camera, p_W, yaw_rad, q_W, n_W) == ViewCheck::kVisible;
}

}  // namespace vantage
