#include "core/planning/viewpoint_generation.h"
#include "core/common/angles.h"

#include <cmath>

#include <gtest/gtest.h>

namespace vantage {
namespace {

TEST(ViewpointStepsTest, DerivedFromTheFootprint) {
  PlannerOptions o;
  o.standoff_m = 2.0;
  o.overlap = 0.25;
  o.camera.horizontal_fov_rad = kPi / 2;  // footprint width 2 * 2 * tan(45 deg) = 4 m
  o.camera.vertical_fov_rad = kPi / 3;    // height 2 * 2 * tan(30 deg) = 2.309 m
  const ViewpointSteps s = ComputeViewpointSteps(o);
  EXPECT_NEAR(s.along_m, 3.0, 1e-9);
  EXPECT_NEAR(s.across_m, 2.0 * 2.0 * std::tan(kPi / 6) * 0.75, 1e-9);
}

TEST(ViewpointStepsTest, FixedStepsOverrideForTheBaseline) {
  const PlannerOptions o = PlannerOptions::PaperBaseline();
  const ViewpointSteps s = ComputeViewpointSteps(o);
  EXPECT_DOUBLE_EQ(s.along_m, 0.5);
  EXPECT_DOUBLE_EQ(s.across_m, 2.0);
}

}  // namespace
}  // namespace vantage
