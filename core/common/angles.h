#pragma once

namespace vantage {

/// pi, radians.
inline constexpr double kPi = 3.14159265358979323846;

/// `angle_rad` wrapped into (-pi, pi], radians: the range of std::atan2, so a heading from
/// atan2 comes back unchanged up to rounding, and pi stays pi. Every wrap in the project is this
/// one.
double WrapAngle(double angle_rad);

}  // namespace vantage
