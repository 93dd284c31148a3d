#include "core/common/camera.h"

#include <cmath>

#include "core/common/angles.h"

namespace vantage {

Status CameraModel::Validate() const {
  auto bad = [](const char* field, const char* rule) {
    return Status::InvalidArgument(std::string("camera.") + field + " " + rule);
  };
  if (!(horizontal_fov_rad > 0.0 && horizontal_fov_rad < kPi))
    return bad("horizontal_fov_rad", "must be in (0, pi)");
  if (!(vertical_fov_rad > 0.0 && vertical_fov_rad < kPi))
    return bad("vertical_fov_rad", "must be in (0, pi)");
  if (!(min_range_m >= 0.0)) return bad("min_range_m", "must be >= 0");
  if (!(max_range_m > min_range_m)) return bad("max_range_m", "must be greater than min_range_m");
  if (!(std::abs(pitch_rad) < kPi / 2)) return bad("pitch_rad", "must be in (-pi/2, pi/2)");
  if (!(max_incidence_rad > 0.0 && max_incidence_rad <= kPi / 2))
    return bad("max_incidence_rad", "must be in (0, pi/2]");
  // Inspection cameras run at 1-60 Hz; 10^9 Hz (a typo) made vantage-fly log a frame per
  // nanosecond (issue 15).
  if (!(frame_rate_hz > 0.0 && frame_rate_hz <= 1000.0))
    return bad("frame_rate_hz", "must be in (0, 1000] Hz");
  return Status::Ok();
}

}  // namespace vantage
