// Mission executor tests, planning a goal (mission_executor_planning.cc): a start too near a
// wall escapes before the first leg is planned. The worlds are scripted in code
// (executor_test_world.h).
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/common/angles.h"
#include "core/flight/flight_log.h"
#include "core/flight/mission_executor.h"
#include "core/flight/occupancy_map.h"
#include "core/geometry/camera_view.h"
#include "tests/support/executor_test_world.h"

namespace vantage {
namespace executor_test {
namespace {

TEST(MissionExecutorTest, GetsOutOfTheCollisionDistanceBeforePlanningALeg) {
  World world;
  world.reference = CorridorWalls();
  // The vehicle starts 0.22 m from the north wall, inside the 0.3 m collision distance (as
  // after being squeezed there): no optimized leg is collision-free from such a start.
  Mission mission = CorridorMission({{4.0, 0.0, 1.2}, {8.0, 0.0, 1.2}}, {kPi / 2, -kPi / 2});
  mission.start_p_W = Eigen::Vector3d(0.0, 1.28, 1.2);
  const RunResult r = Fly(world, mission, TestOptions(), 90.0);
  EXPECT_TRUE(r.finite);
  EXPECT_TRUE(r.within_limits);
  EXPECT_NE(r.log.find("\"detail\":\"escape: "), std::string::npos);
  EXPECT_EQ(r.summary.viewpoints_skipped, 0);
  EXPECT_EQ(r.summary.viewpoints_visited, 2);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_GT(r.min_true_distance_m, 0.18);  // It never went much further in.
}

}  // namespace
}  // namespace executor_test
}  // namespace vantage
