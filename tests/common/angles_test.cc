#include "core/common/angles.h"

#include <cmath>

#include <gtest/gtest.h>

namespace vantage {
namespace {

TEST(AnglesTest, WrapAngleMapsIntoMinusPiExclusivePiInclusive) {
  EXPECT_NEAR(WrapAngle(3 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(WrapAngle(0.25), 0.25, 1e-12);
  EXPECT_NEAR(WrapAngle(-0.25 - 6 * kPi), -0.25, 1e-12);
  EXPECT_NEAR(WrapAngle(100.0), 100.0 - 32 * kPi, 1e-12);
  // The ends: -pi belongs to the range's other end.
  EXPECT_EQ(WrapAngle(kPi), kPi);
  EXPECT_EQ(WrapAngle(-kPi), kPi);
  for (int i = -1000; i <= 1000; ++i) {
    const double a = WrapAngle(0.0137 * i * i - 3.3 * i);
    EXPECT_GT(a, -kPi);
    EXPECT_LE(a, kPi);
  }
}

TEST(AnglesTest, WrapAngleKeepsWhatAtan2ReturnsWithinRounding) {
  for (int i = 0; i < 360; ++i) {
    const double t = 2.0 * kPi * i / 360.0;
    const double heading = std::atan2(std::sin(t), std::cos(t));
    EXPECT_NEAR(WrapAngle(heading), heading, 1e-15) << heading;
  }
  EXPECT_EQ(WrapAngle(std::atan2(0.0, -1.0)), kPi);
}

}  // namespace
}  // namespace vantage
