#include "core/common/angles.h"

#include <cmath>

namespace vantage {

double WrapAngle(double angle_rad) {
  double a = std::fmod(angle_rad + kPi, 2.0 * kPi);
  if (a < 0.0) a += 2.0 * kPi;
  a -= kPi;
  return a <= -kPi ? a + 2.0 * kPi : a;
}

}  // namespace vantage
