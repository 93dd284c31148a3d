// Mission executor tests, following the reference (mission_executor_tracking.cc): MPC time-outs
// and runs of injected solver failures fall back without a NaN or a collision. The worlds are
// scripted in code (executor_test_world.h).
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

TEST(MissionExecutorTest, SolverTimeOutsNeverGiveANaNOrACollision) {
  World world;
  world.reference = CorridorWalls();
  world.unforeseen = {{{4.0, -0.5, 0.0}, {4.6, 0.1, 2.5}}};
  const Mission mission = CorridorMission({{6.0, 0.0, 1.2}}, {kPi / 2});
  MissionExecutorOptions options = TestOptions();
  options.deterministic = false;
  options.mpc.max_solver_time_s = 1e-9;  // Every MPC solve runs out of time.
  const RunResult r = Fly(world, mission, options, 20.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_GT(r.summary.mpc_fallbacks, 0);
  EXPECT_EQ(r.summary.mpc_fallbacks, r.summary.mpc_ms.count);
  EXPECT_NE(r.log.find("mpc braking"), std::string::npos);
}

TEST(MissionExecutorTest, ARunOfInjectedSolverFailuresIsRiddenOut) {
  World world;
  world.reference = CorridorWalls();
  world.inject_failures_at_s = 3.0;
  world.mpc_failures = 20;
  world.planner_failures = 2;
  const Mission mission = CorridorMission({{4.0, 0.0, 1.2}, {8.0, 0.0, 1.2}}, {kPi / 2, -kPi / 2});
  const RunResult r = Fly(world, mission, TestOptions(), 120.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_GE(r.summary.mpc_fallbacks, 20);
  EXPECT_NE(r.log.find("injected solver failure"), std::string::npos);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 2);
  EXPECT_EQ(r.summary.state_jumps, 0);
}

}  // namespace
}  // namespace executor_test
}  // namespace vantage
