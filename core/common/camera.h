#pragma once

#include "core/common/status.h"

namespace vantage {

/// The inspection camera. It turns with the vehicle in yaw only; `pitch_rad` is a fixed
/// mount tilt. Angles are full angles (not half angles). Defaults follow the FC-Planner
/// office example camera (85 deg x 70 deg, 3.2 m useful range) with a little more range.
struct CameraModel {
  /// Full horizontal field of view, radians. Default 85 deg.
  double horizontal_fov_rad = 1.4835298641951802;
  /// Full vertical field of view, radians. Default 70 deg.
  double vertical_fov_rad = 1.2217304763960306;
  /// Closest distance at which a surface is in focus, metres. Default 0.3 m.
  double min_range_m = 0.3;
  /// Farthest distance at which a surface is resolved well enough to count, metres. Default 4 m.
  double max_range_m = 4.0;
  /// Mount tilt of the optical axis above the horizontal, radians (positive looks up). Default 0.
  double pitch_rad = 0.0;
  /// Largest angle between the surface normal and the ray to the camera that still counts as
  /// seen, radians. Default 75 deg.
  double max_incidence_rad = 1.3089969389957472;
  /// Frames per second recorded during flight (simulator and flight log). Default 5 Hz.
  double frame_rate_hz = 5.0;

  /// OK, or names the first field that is out of range.
  Status Validate() const;
};

}  // namespace vantage
