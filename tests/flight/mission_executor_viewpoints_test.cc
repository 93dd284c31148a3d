// Mission executor tests, the viewpoints in turn (mission_executor_viewpoints.cc): a blocked
// line of sight adapts the view angle (Alg. 2), a viewpoint inside an unforeseen obstacle is
// relocated or skipped. The worlds are scripted in code (executor_test_world.h).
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

TEST(MissionExecutorTest, AdaptsTheViewAngleWhenABoxBlocksTheLineOfSight) {
  World world;
  world.reference = CorridorWalls();
  // A box 0.5 m in front of the south wall, right where viewpoint 1 looks.
  world.unforeseen = {{{5.3, -1.5, 0.0}, {6.7, -0.9, 2.6}}};
  const Mission mission = CorridorMission({{3.0, 0.0, 1.2}, {6.0, 0.4, 1.2}}, {kPi / 2, -kPi / 2});
  const RunResult r = Fly(world, mission, TestOptions(), 120.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 2);
  EXPECT_GE(r.summary.viewpoints_blocked, 1);
  const ViewpointRecord& v = r.summary.viewpoints[1];
  EXPECT_EQ(v.outcome, ViewpointOutcome::kAdapted) << v.reason;
  EXPECT_FALSE(v.reason.empty());
  EXPECT_GT(std::abs(WrapAngle(v.yaw_rad + kPi / 2)), 0.1);
  EXPECT_NE(r.log.find("\"event\":\"view_angle_adapted\""), std::string::npos);
  // The adapted view comes after the nominal one, which is captured as planned: capture
  // frames of viewpoint 1 at the nominal yaw, then at the adapted yaw.
  EXPECT_NE(r.log.find("one more view after the nominal capture"), std::string::npos);
  int nominal_frames = 0;
  int adapted_frames = 0;
  std::istringstream lines(r.log);
  for (std::string line; std::getline(lines, line);) {
    if (line.find("\"type\":\"camera\"") == std::string::npos ||
        line.find("\"viewpoint\":1,\"capturing\":true") == std::string::npos) {
      continue;
    }
    const size_t at = line.find("\"yaw\":");
    ASSERT_NE(at, std::string::npos) << line;
    const double yaw = std::atof(line.c_str() + at + 6);
    if (std::abs(WrapAngle(yaw + kPi / 2)) < 0.05) {
      ++nominal_frames;
      EXPECT_EQ(adapted_frames, 0) << "a nominal frame after the adapted view: " << line;
    } else if (std::abs(WrapAngle(yaw - v.yaw_rad)) < 0.05) {
      ++adapted_frames;
    }
  }
  EXPECT_GT(nominal_frames, 0);
  EXPECT_GT(adapted_frames, 0);
}

TEST(MissionExecutorTest, RelocatesAViewpointInsideAnUnforeseenObstacle) {
  World world;
  world.reference = CorridorWalls();
  // A pillar around viewpoint 1: its position is inside the new obstacle.
  world.unforeseen = {{{5.7, -0.3, 0.0}, {6.3, 0.3, 3.0}}};
  const Mission mission = CorridorMission({{3.0, 0.0, 1.2}, {6.0, 0.0, 1.2}, {9.0, 0.0, 1.2}},
                                          {kPi / 2, kPi / 2, -kPi / 2});
  const RunResult r = Fly(world, mission, TestOptions(), 150.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 3);
  EXPECT_GE(r.summary.viewpoints_relocated, 1);
  const ViewpointRecord& v = r.summary.viewpoints[1];
  EXPECT_EQ(v.outcome, ViewpointOutcome::kRelocated) << v.reason;
  // The capture pose is free (clearance to the true pillar) and within the search radius.
  EXPECT_GE(world.TrueDistance(v.p_W, 0.0), mission.limits.clearance_m() - 0.1);
  EXPECT_LE((v.p_W - mission.viewpoints[1].p_W).norm(), 1.0 + 1e-9);
  // The pose it was moved to is kept while it stays free: the goal does not follow every scan
  // of the pillar.
  int relocations = 0;
  for (size_t at = r.log.find("\"event\":\"relocated\""); at != std::string::npos;
       at = r.log.find("\"event\":\"relocated\"", at + 1)) {
    ++relocations;
  }
  EXPECT_GE(relocations, 1);
  EXPECT_LE(relocations, 2) << r.log;
}

TEST(MissionExecutorTest, DoesNotDescendIntoAnUnforeseenBoxWhoseTopItCannotSee) {
  // The straight tunnel's case: a LiDAR that looks at most 7 deg down sees a box's front face
  // from a low viewpoint, never its top from above; the next viewpoint is above the box and the
  // last one inside it, 0.6 m behind the seen face (farther than the blocked distances). The
  // space behind the face is a shadow, so that viewpoint is found blocked and relocated
  // instead of being flown into from above. (With shadow_depth_m = 0 the vehicle descends into
  // the box top: checked by hand when this test was written.)
  World world;
  world.reference = CorridorWalls();
  world.min_elevation_deg = -7.0;
  world.unforeseen = {{{6.0, -0.35, 0.0}, {7.2, 0.35, 1.6}}};
  const Mission mission =
      CorridorMission({{3.0, 0.0, 0.6}, {3.0, 0.0, 2.6}, {6.6, 0.0, 2.6}, {6.6, 0.0, 0.6}},
                      {kPi / 2, kPi / 2, kPi / 2, kPi / 2});
  const RunResult r = Fly(world, mission, TestOptions(), 150.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 4);
  const ViewpointRecord& v = r.summary.viewpoints[3];
  EXPECT_EQ(v.outcome, ViewpointOutcome::kRelocated) << v.reason;
  EXPECT_GE(world.TrueDistance(v.p_W, 0.0), mission.limits.clearance_m() - 0.1);
}

TEST(MissionExecutorTest, SkipsAViewpointWithNoFreePoseAndOneBehindAWall) {
  World world;
  world.reference = CorridorWalls();
  // A pillar swallows viewpoint 1 and the search radius is too small to leave it (a free pose
  // needs 0.8 m), and a reference wall closes the corridor at x = 7.5, so viewpoint 2 behind
  // it is unreachable.
  world.unforeseen = {{{5.7, -0.3, 0.0}, {6.3, 0.3, 3.0}}};
  world.reference.push_back({{7.5, -1.6, 0.0}, {7.7, 1.6, 3.0}});
  const Mission mission = CorridorMission({{2.0, 0.0, 1.2}, {6.0, 0.0, 1.2}, {9.0, 0.0, 1.2}},
                                          {kPi / 2, kPi / 2, -kPi / 2});
  MissionExecutorOptions options = TestOptions();
  options.relocate_radius_m = 0.3;
  const RunResult r = Fly(world, mission, options, 120.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 1);
  EXPECT_EQ(r.summary.viewpoints_skipped, 2);
  EXPECT_EQ(r.summary.viewpoints[1].outcome, ViewpointOutcome::kSkipped);
  EXPECT_NE(r.summary.viewpoints[1].reason.find("no reachable free pose"), std::string::npos)
      << r.summary.viewpoints[1].reason;
  EXPECT_EQ(r.summary.viewpoints[2].outcome, ViewpointOutcome::kSkipped);
  EXPECT_NE(r.summary.viewpoints[2].reason.find("unreachable"), std::string::npos)
      << r.summary.viewpoints[2].reason;
  EXPECT_NE(r.log.find("\"event\":\"skipped\""), std::string::npos);
}

}  // namespace
}  // namespace executor_test
}  // namespace vantage
