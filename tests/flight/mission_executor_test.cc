// Mission executor tests, the state machine over whole flights: a clear corridor, take-off,
// return home and landing (beside unforeseen boxes too), the watchdog, a repeatable log,
// invalid options. The worlds are scripted in code (executor_test_world.h).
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

TEST(MissionExecutorTest, FliesAClearCorridorAndCapturesEveryViewpoint) {
  World world;
  world.reference = CorridorWalls();
  const Mission mission = CorridorMission({{3.0, 0.0, 1.2}, {6.0, -0.2, 1.2}, {9.0, 0.2, 1.2}},
                                          {kPi / 2, -kPi / 2, kPi / 2});
  const RunResult r = Fly(world, mission, TestOptions(), 120.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 3);
  EXPECT_EQ(r.summary.viewpoints_skipped, 0);
  EXPECT_EQ(r.summary.viewpoints_blocked, 0);
  EXPECT_GE(r.summary.replans, 3);
  EXPECT_EQ(r.summary.fallbacks, 0);
  EXPECT_GT(r.summary.scans_inserted, 10);
  EXPECT_GT(r.summary.camera_frames, 10);
  EXPECT_GT(r.summary.mpc_ms.count, 0);
  EXPECT_GT(r.summary.bspline_ms.count, 0);
  for (const ViewpointRecord& v : r.summary.viewpoints) {
    EXPECT_EQ(v.outcome, ViewpointOutcome::kVisited);
  }
  // The vehicle ends at the last viewpoint, facing its yaw.
  EXPECT_LT((r.final_p_W - mission.viewpoints.back().p_W).norm(), 0.2);
  EXPECT_NE(r.log.find("\"event\":\"captured\""), std::string::npos);
  EXPECT_NE(r.log.find("\"type\":\"camera\""), std::string::npos);
}

// The same trolley, standing for good, with the leg time-out lifted: nothing the executor
// knows of ends the wait, so the watchdog lands it (issue 15: "no stuck state").
TEST(MissionExecutorTest, TheWatchdogLandsAVehicleThatMakesNoProgress) {
  const World world = CorridorWithTrolley(1e9);
  const Mission mission = CorridorMission({{8.0, 0.0, 1.2}}, {kPi / 2});
  MissionExecutorOptions options = TestOptions();
  options.land_at_end = true;
  options.leg_timeout_extra_s = 1e6;
  options.watchdog_s = 20.0;
  const RunResult r = Fly(world, mission, options, 120.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_GT(r.min_person_distance_m, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.watchdog_landings, 1);
  EXPECT_NE(r.log.find("watchdog: no progress for 20 s (transit"), std::string::npos);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 0);
  // Landed at the landing height, home's (this test starts in the air at 1 m).
  EXPECT_NE(r.log.find("\"detail\":\"landed\""), std::string::npos);
  EXPECT_LT(r.final_p_W.z(), 1.1);
  EXPECT_LT(r.final_p_W.x(), 4.0 - 0.3);  // Short of the trolley.
}

TEST(MissionExecutorTest, TakesOffReturnsHomeAndLands) {
  World world;
  world.reference = CorridorWalls();
  world.vehicle_start_z = 0.35;  // Standing on its legs, 0.35 m above the floor.
  Mission mission = CorridorMission({{3.0, 0.0, 1.2}}, {kPi / 2});
  mission.return_to_start = true;
  mission.start_p_W = Eigen::Vector3d(0.0, 0.0, 1.0);
  MissionExecutorOptions options = TestOptions();
  options.land_at_end = true;
  const RunResult r = Fly(world, mission, options, 90.0);
  ExpectSafe(r, 0.3);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 1);
  // Back where it took off from.
  EXPECT_LT((r.final_p_W - Eigen::Vector3d(0.0, 0.0, 0.35)).norm(), 0.2);
  EXPECT_NE(r.log.find("\"detail\":\"takeoff\""), std::string::npos);
  EXPECT_NE(r.log.find("\"detail\":\"take-off, duration"), std::string::npos);
  EXPECT_NE(r.log.find("\"detail\":\"return_home\""), std::string::npos);
  EXPECT_NE(r.log.find("\"detail\":\"landed\""), std::string::npos);
}

// The event records of a flight log, one a line (for failure messages).
std::string EventLines(const std::string& log) {
  std::string out;
  size_t at = 0;
  while ((at = log.find("\"type\":\"event\"", at)) != std::string::npos) {
    const size_t end = log.find('\n', at);
    out += log.substr(at, end - at) + "\n";
    at = end;
  }
  return out;
}

// The last viewpoint stands above an unforeseen box and the mission ends there: the drone
// does not land straight down onto the box (the MPC flies take-off and landing without the
// map) but beside it. (Before the column check it came down onto the box: the grid's tunnel
// bend with people, t = 1255 s.)
TEST(MissionExecutorTest, LandsBesideAnUnforeseenBoxUnderTheLastViewpoint) {
  World world;
  world.reference = CorridorWalls();
  world.vehicle_start_z = 0.35;
  world.unforeseen = {{{5.6, -0.5, 0.0}, {6.4, 0.5, 1.0}}};
  const Mission mission = CorridorMission({{3.0, 0.0, 1.2}, {6.0, 0.0, 1.8}}, {kPi / 2, kPi / 2});
  MissionExecutorOptions options = TestOptions();
  options.land_at_end = true;
  const RunResult r = Fly(world, mission, options, 120.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_NE(r.log.find("the column below the drone is not clear"), std::string::npos)
      << EventLines(r.log);
  EXPECT_NE(r.log.find("\"detail\":\"landed\""), std::string::npos);
  EXPECT_LT(r.final_p_W.z(), 0.6);
  EXPECT_GE(world.TrueDistance(r.final_p_W, 0.0), mission.limits.drone_radius_m);
}

// The same with the box's faces inside voxels (not on their borders), so that the map reads
// the box up to half a voxel diagonal farther than it is: the landing column near the ground
// must keep the radius from the true box, not from the voxel centres. Six of the 168 layouts
// of a sweep (start height, box height, last viewpoint) where the drone landed 0.001-0.047 m
// into the box when the column kept only the radius (21 of the 168 did; none since). The
// grid's tunnel bend with people landed 0.041 m into a box this way, t = 1630 s.
TEST(MissionExecutorTest, LandsBesideABoxWhoseFacesLieInsideVoxels) {
  struct Layout {
    double start_z, box_top, x, y;
  };
  for (const Layout& l : {Layout{0.35, 0.39, 5.89, 0.0}, Layout{0.35, 0.39, 5.95, 0.0},
                          Layout{0.35, 0.39, 5.98, 0.0}, Layout{0.35, 0.39, 6.16, 0.25},
                          Layout{0.35, 0.39, 5.92, 0.4}, Layout{1.0, 1.19, 5.89, 0.0}}) {
    World world;
    world.reference = CorridorWalls();
    world.vehicle_start_z = l.start_z;
    world.unforeseen = {{{5.61, -0.49, 0.0}, {6.39, 0.49, l.box_top}}};
    const Mission mission = CorridorMission({{3.0, 0.0, 1.2}, {l.x, l.y, 1.8}}, {kPi / 2, kPi / 2});
    MissionExecutorOptions options = TestOptions();
    options.land_at_end = true;
    const RunResult r = Fly(world, mission, options, 120.0);
    SCOPED_TRACE(testing::Message() << "start z " << l.start_z << ", box top " << l.box_top
                                    << ", last viewpoint (" << l.x << ", " << l.y << ")");
    ExpectSafe(r, mission.limits.drone_radius_m);
    EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
    EXPECT_NE(r.log.find("the column below the drone is not clear"), std::string::npos)
        << EventLines(r.log);
    EXPECT_GE(world.TrueDistance(r.final_p_W, 0.0), mission.limits.drone_radius_m)
        << r.final_p_W.transpose() << "\n"
        << EventLines(r.log);
  }
}

TEST(MissionExecutorTest, SameInputGivesTheSameLogApartFromTimings) {
  World world;
  world.reference = CorridorWalls();
  world.unforeseen = {{{5.3, -1.5, 0.0}, {6.7, -0.9, 2.6}}};
  const Mission mission = CorridorMission({{6.0, 0.4, 1.2}}, {-kPi / 2});
  const RunResult a = Fly(world, mission, TestOptions(), 60.0);
  const RunResult b = Fly(world, mission, TestOptions(), 60.0);
  EXPECT_EQ(a.summary.phase, ExecutorPhase::kDone);
  EXPECT_GT(a.log.size(), 1000u);
  EXPECT_EQ(WithoutTimings(a.log), WithoutTimings(b.log));
}

TEST(MissionExecutorTest, InvalidOptionsAndMissionAreReportedAndStepHovers) {
  MissionExecutorOptions options;
  options.mpc_rate_hz = 0.0;
  EXPECT_NE(options.Validate().message().find("mpc_rate_hz"), std::string::npos);
  options = MissionExecutorOptions();
  options.mpc.horizon_steps = 0;
  EXPECT_NE(options.Validate().message().find("mpc."), std::string::npos);
  options = MissionExecutorOptions();
  options.plan_start_accel_fraction = 0.0;
  EXPECT_NE(options.Validate().message().find("plan_start_accel_fraction"), std::string::npos);
  options = MissionExecutorOptions();
  options.bspline.weight_feasibility = -1.0;
  EXPECT_NE(options.Validate().message().find("bspline.weight_feasibility"), std::string::npos);

  Mission mission = CorridorMission({{3.0, 0.0, 1.2}}, {0.0});
  mission.bounds_max_W = mission.bounds_min_W;  // Empty geofence.
  std::unique_ptr<OccupancyMap> map;
  ASSERT_TRUE(
      OccupancyMap::CreateFromPoints(OccupancyMapOptions(), VoxelPoints(CorridorWalls()), &map)
          .ok());
  MissionExecutor executor(MissionExecutorOptions(), mission, std::move(map), nullptr);
  EXPECT_FALSE(executor.status().ok());
  EXPECT_NE(executor.status().message().find("geofence"), std::string::npos);
  EXPECT_TRUE(executor.done());
  VehicleState state;
  state.p_W = Eigen::Vector3d(0, 0, 1);
  ExecutorInputs inputs;
  inputs.state = &state;
  const FlightSetpoint sp = executor.Step(0.0, inputs);
  EXPECT_TRUE(sp.p_W.isApprox(state.p_W));  // Holds where the vehicle is.
  EXPECT_EQ(sp.v_W.norm(), 0.0);
  EXPECT_EQ(sp.a_W.norm(), 0.0);
}

TEST(ViewpointStatusLineTest, WritesAndReadsBackEachOutcome) {
  ViewpointRecord skipped;
  skipped.id = ViewpointId(12);
  skipped.outcome = ViewpointOutcome::kSkipped;
  skipped.reason = "no plan after 3 attempts: static planner: infeasible";
  EXPECT_EQ(ViewpointStatusLine(skipped),
            "vantage: viewpoint 12 skipped: no plan after 3 attempts: static planner: infeasible");
  ViewpointRecord back;
  ASSERT_TRUE(ParseViewpointStatusLine(ViewpointStatusLine(skipped), &back));
  EXPECT_EQ(back.id, skipped.id);
  EXPECT_EQ(back.outcome, ViewpointOutcome::kSkipped);
  EXPECT_EQ(back.reason, skipped.reason);  // Colons inside the reason survive.
  for (ViewpointOutcome o :
       {ViewpointOutcome::kVisited, ViewpointOutcome::kAdapted, ViewpointOutcome::kRelocated}) {
    ViewpointRecord r;
    r.id = ViewpointId(0);
    r.outcome = o;
    ASSERT_TRUE(ParseViewpointStatusLine(ViewpointStatusLine(r), &back));
    EXPECT_EQ(back.outcome, o);
    EXPECT_EQ(back.reason, "");
  }
  ViewpointRecord pending;
  EXPECT_EQ(ViewpointStatusLine(pending), "");
  back.id = ViewpointId(99);
  for (const char* other : {"", "vantage: mission done: 3/4 viewpoints visited, 1 skipped",
                            "vantage: viewpoint x visited", "vantage: viewpoint 3 flown",
                            "vantage: viewpoint 3 skipped:reason", "PX4: armed"}) {
    EXPECT_FALSE(ParseViewpointStatusLine(other, &back)) << other;
  }
  EXPECT_EQ(back.id, ViewpointId(99));  // Unchanged.
}

}  // namespace
}  // namespace executor_test
}  // namespace vantage
