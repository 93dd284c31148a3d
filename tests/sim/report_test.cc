#include "core/sim/report.h"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/sim/test_worlds.h"

// The simulator is wired to the flight stack: its headers must coexist with these (no clashing
// names such as VehicleState, SurfaceSample or RayHit).
#include "core/flight/occupancy_map.h"
#include "core/flight/vehicle_interface.h"
#include "core/flight/view_angle_planner.h"

namespace vantage {
namespace {

TEST(ReportTest, PercentilesNearestRank) {
  std::vector<double> v;
  for (int i = 100; i >= 1; --i) v.push_back(i);
  const TimingPercentiles p = ComputePercentiles(v);
  EXPECT_EQ(p.count, 100);
  EXPECT_DOUBLE_EQ(p.p50_ms, 50.0);
  EXPECT_DOUBLE_EQ(p.p90_ms, 90.0);
  EXPECT_DOUBLE_EQ(p.p99_ms, 99.0);
  EXPECT_DOUBLE_EQ(p.max_ms, 100.0);
  EXPECT_EQ(ComputePercentiles({}).count, 0);
}

TEST(ReportTest, CollisionMonitorCountsEachContactOnce) {
  World world;
  ASSERT_TRUE(World::Build(testing::Room(), &world).ok());
  CollisionMonitor monitor(0.3);
  // Fly west along y = 3 into the west wall (inner face x = 0), back out, and in again.
  int started = 0;
  const double xs[] = {2.0, 1.0, 0.5, 0.25, 0.1, 0.2, 1.0, 0.2, 1.0};
  for (int k = 0; k < 9; ++k) started += monitor.Update(world, k, {xs[k], 3.0, 1.0});
  EXPECT_EQ(started, 2);
  ASSERT_EQ(monitor.events().size(), 2u);
  EXPECT_EQ(monitor.events()[0].object, WorldObject::kReferenceMap);
  EXPECT_DOUBLE_EQ(monitor.events()[0].t_s, 3.0);
  EXPECT_NEAR(monitor.events()[0].distance_m, 0.25, 1e-9);
  EXPECT_NEAR(monitor.min_clearance_m(), 0.1 - 0.3, 1e-9);
}

TEST(ReportTest, MakeSimReportFromARecord) {
  SimRecord rec;
  for (int k = 0; k <= 10; ++k) {
    SimVehicleState s;
    s.t_s = 0.5 * k;
    s.p_W = {0.3 * k, 0.0, 1.0};
    rec.states.push_back(s);
  }
  rec.frames = {{0.0, {0, 0, 1}, 0.0}, {0.2, {0, 0, 1}, 3.0}, {0.4, {0, 0, 1}, -3.0}};
  rec.collisions.resize(1);
  rec.min_clearance_m = 0.42;
  rec.viewpoints_visited = {ViewpointId(0), ViewpointId(1)};
  rec.viewpoints_skipped = {ViewpointId(2)};
  rec.planner_cycle_ms = {1.0, 2.0, 3.0};
  rec.wall_time_s = 0.25;
  CoverageResult cov;
  cov.coverage = 0.9;
  cov.target_samples = 100;
  cov.excluded_samples = 10;
  cov.covered_samples = 81;
  const SimReport r = MakeSimReport(rec, cov);
  EXPECT_DOUBLE_EQ(r.coverage, 0.9);
  EXPECT_EQ(r.coverage_excluded_samples, 10);
  EXPECT_EQ(r.collisions, 1);
  EXPECT_DOUBLE_EQ(r.min_clearance_m, 0.42);
  EXPECT_NEAR(r.flight_time_s, 5.0, 1e-12);
  EXPECT_NEAR(r.path_length_m, 3.0, 1e-12);
  // |3 - 0| = 3 and |wrap(-3 - 3)| = 2 pi - 6 = 0.283.
  EXPECT_NEAR(r.mean_abs_yaw_change_rad, (3.0 + (2 * M_PI - 6.0)) / 2.0, 1e-12);
  EXPECT_EQ(r.viewpoints_visited, 2);
  EXPECT_EQ(r.viewpoints_blocked, 0);
  EXPECT_EQ(r.viewpoints_skipped, 1);
  EXPECT_DOUBLE_EQ(r.planner_timing.p50_ms, 2.0);
  EXPECT_NEAR(r.real_time_factor, 20.0, 1e-12);
}

}  // namespace
}  // namespace vantage
