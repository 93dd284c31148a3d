// Mission executor tests, sensor intake (mission_executor_sensors.cc): state and LiDAR
// dropouts, scans registered at a wrong pose, scans that disagree for long, unforeseen
// obstacles, a jump of the position estimate. The worlds are scripted in code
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

TEST(MissionExecutorTest, RidesOutStateAndLidarDropouts) {
  World world;
  world.reference = CorridorWalls();
  world.state_dropout_begin_s = 2.0;
  world.state_dropout_end_s = 3.0;
  world.scan_dropout_begin_s = 5.0;
  world.scan_dropout_end_s = 7.0;
  const Mission mission = CorridorMission({{4.0, 0.0, 1.2}, {8.0, 0.0, 1.2}}, {kPi / 2, -kPi / 2});
  const RunResult r = Fly(world, mission, TestOptions(), 120.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 2);
  EXPECT_EQ(r.summary.sensor_dropouts, 2);
  EXPECT_GE(r.summary.fallbacks, 2);
  EXPECT_NE(r.log.find("\"event\":\"sensor_dropout\",\"viewpoint\":0,\"detail\":\"state\""),
            std::string::npos);
  EXPECT_NE(r.log.find("\"detail\":\"lidar\""), std::string::npos);
  EXPECT_NE(r.log.find("\"event\":\"sensor_recovered\""), std::string::npos);
}

// Fault injection (issue 15): scans registered at a wrong pose disagree with the map in most
// directions; they are refused (a LiDAR dropout: brake and hover) instead of drawing phantom
// walls, and the flight goes on when they agree again.
TEST(MissionExecutorTest, RefusesScansRegisteredAtAWrongPose) {
  World world;
  world.reference = CorridorWalls();
  world.pose_error_begin_s = 6.0;
  world.pose_error_end_s = 9.0;
  const Mission mission = CorridorMission({{4.0, 0.0, 1.2}, {8.0, 0.0, 1.2}}, {kPi / 2, -kPi / 2});
  const RunResult r = Fly(world, mission, TestOptions(), 120.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 2);
  // 3 s of scans at 10 Hz: all 30 refused, none inserted.
  EXPECT_EQ(r.summary.scans_inconsistent, 30);
  EXPECT_EQ(r.summary.scans_rejected, 30);
  EXPECT_EQ(r.summary.sensor_dropouts, 1);
  EXPECT_NE(r.log.find("its pose looks wrong"), std::string::npos);
  EXPECT_NE(r.log.find("lidar scans consistent with the map again"), std::string::npos);
}

// A disagreement that lasts is not refused for ever: after scan_max_refusal_s the scans are
// taken again (blind is worse than a map with phantom walls).
TEST(MissionExecutorTest, TakesScansAgainWhenTheyDisagreeForLong) {
  World world;
  world.reference = CorridorWalls();
  world.pose_error_begin_s = 6.0;
  world.pose_error_end_s = 1e9;
  const Mission mission = CorridorMission({{4.0, 0.0, 1.2}, {8.0, 0.0, 1.2}}, {kPi / 2, -kPi / 2});
  const RunResult r = Fly(world, mission, TestOptions(), 90.0);
  EXPECT_TRUE(r.finite);
  EXPECT_GT(r.min_true_distance_m, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.scans_inconsistent, 30);  // 6.0 to 8.9 s, then taken again.
  EXPECT_NE(r.log.find("have disagreed with the map for 3.0 s: taking them again"),
            std::string::npos);
  EXPECT_GT(r.summary.scans_inserted, 60);  // About 60 before 6 s; more after 9 s.
}

// And the check does not mistake a new obstacle for a wrong pose: a box in front of a wall
// and a pillar in the corridor are mapped, not refused.
TEST(MissionExecutorTest, MapsUnforeseenObstaclesWithoutCallingTheirScansInconsistent) {
  World world;
  world.reference = CorridorWalls();
  world.unforeseen = {{{5.3, -1.5, 0.0}, {6.7, -0.9, 2.6}}, {{8.7, 0.4, 0.0}, {9.3, 1.0, 3.0}}};
  const Mission mission = CorridorMission({{3.0, 0.0, 1.2}, {6.0, 0.4, 1.2}}, {kPi / 2, -kPi / 2});
  const RunResult r = Fly(world, mission, TestOptions(), 120.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.scans_inconsistent, 0);
  EXPECT_EQ(r.summary.sensor_dropouts, 0);
}

// Fault injection (issue 15): a jump of the position estimate is detected, braked for and
// flown on from; the MPC and the static planner failing in a row take their fallbacks.
TEST(MissionExecutorTest, BrakesAndReplansAfterAJumpOfThePositionEstimate) {
  World world;
  world.reference = CorridorWalls();
  world.state_offset_from_s = 4.0;
  world.state_offset_W = Eigen::Vector3d(0.8, 0.0, 0.0);
  const Mission mission = CorridorMission({{4.0, 0.0, 1.2}, {8.0, 0.0, 1.2}}, {kPi / 2, -kPi / 2});
  const RunResult r = Fly(world, mission, TestOptions(), 120.0);
  EXPECT_TRUE(r.finite);
  EXPECT_TRUE(r.in_fence);
  EXPECT_GT(r.min_true_distance_m, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.state_jumps, 1);
  EXPECT_NE(r.log.find("state estimate jumped by 0.8"), std::string::npos);
  EXPECT_NE(r.log.find("\"detail\":\"state jump, duration"), std::string::npos) << "no replan";
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 2);
  // The estimate is 0.8 m east of the truth, so the vehicle ends 0.8 m short of the viewpoint.
  EXPECT_LT((r.final_p_W + world.state_offset_W - mission.viewpoints.back().p_W).norm(), 0.2);
}

}  // namespace
}  // namespace executor_test
}  // namespace vantage
