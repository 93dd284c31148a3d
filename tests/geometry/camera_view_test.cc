#include "core/geometry/camera_view.h"
#include "core/common/angles.h"

#include <cmath>

#include <gtest/gtest.h>

namespace vantage {
namespace {

TEST(CameraViewTest, SeesWallStraightAhead) {
  CameraModel cam;
  // Camera at origin looking +x; wall at x = 2 facing -x.
  EXPECT_EQ(CheckView(cam, {0, 0, 0}, 0.0, {2, 0, 0}, {-1, 0, 0}), ViewCheck::kVisible);
  // Same wall seen from behind is a back face.
  EXPECT_EQ(CheckView(cam, {0, 0, 0}, 0.0, {2, 0, 0}, {1, 0, 0}), ViewCheck::kGrazing);
  // Looking the other way.
  EXPECT_EQ(CheckView(cam, {0, 0, 0}, kPi, {2, 0, 0}, {-1, 0, 0}), ViewCheck::kOutsideFov);
  // Too far.
  EXPECT_EQ(CheckView(cam, {0, 0, 0}, 0.0, {9, 0, 0}, {-1, 0, 0}), ViewCheck::kOutOfRange);
}

TEST(CameraViewTest, FieldOfViewEdges) {
  CameraModel cam;
  cam.horizontal_fov_rad = kPi / 2;  // +-45 deg
  cam.max_incidence_rad = kPi / 2;
  // 40 deg to the left: inside. 50 deg: outside.
  const double r = 2.0;
  auto at = [&](double deg) {
    const double a = deg * kPi / 180;
    return Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0);
  };
  EXPECT_EQ(CheckView(cam, {0, 0, 0}, 0.0, at(40), {-1, 0, 0}), ViewCheck::kVisible);
  EXPECT_EQ(CheckView(cam, {0, 0, 0}, 0.0, at(50), {-1, 0, 0}), ViewCheck::kOutsideFov);
  // Yaw of +90 deg looks along +y (ENU, counter-clockwise).
  EXPECT_EQ(CheckView(cam, {0, 0, 0}, kPi / 2, {0, 2, 0}, {0, -1, 0}), ViewCheck::kVisible);
}

}  // namespace
}  // namespace vantage
