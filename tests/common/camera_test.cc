#include "core/common/camera.h"

#include <gtest/gtest.h>

namespace vantage {
namespace {

TEST(CameraModelTest, DefaultsValidate) { EXPECT_TRUE(CameraModel().Validate().ok()); }

TEST(CameraModelTest, ValidateNamesTheBrokenField) {
  CameraModel c;
  c.max_range_m = 0.1;  // below min_range_m
  const Status s = c.Validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("camera.max_range_m"), std::string::npos) << s.message();

  CameraModel d;
  d.horizontal_fov_rad = 0.0;
  EXPECT_NE(d.Validate().message().find("horizontal_fov_rad"), std::string::npos);
}

}  // namespace
}  // namespace vantage
