#include "core/sim/report.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/common/angles.h"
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

TEST(ReportTest, CollisionMonitorSplitsClearanceAndContactsByKind) {
  WorldDescription d = testing::Room();
  d.static_boxes.push_back({{5.0, 1.0, 0.5}, {1.0, 1.0, 1.0}, 0.0});  // x 4.5..5.5, y 0.5..1.5
  MovingBox person;
  person.speed_mps = 0.0;  // Stands still with its base centre at (5, 4); x 4.75..5.25.
  person.waypoints_W = {{5.0, 4.0, 0.0}};
  d.moving_boxes.push_back(person);
  World world;
  ASSERT_TRUE(World::Build(d, &world).ok());
  CollisionMonitor monitor(0.3);
  // At (5, 2.5, 1): 1.0 m to the box's north face, 1.25 m to the person, 2.0 m to the ceiling
  // and 2.5 m to the south wall (the floor is 1 m below, so the structure is 1.0 m away).
  EXPECT_FALSE(monitor.Update(world, 0.0, {5.0, 2.5, 1.0}));
  EXPECT_NEAR(monitor.min_clearance_by_kind().box_m, 0.7, 1e-9);
  EXPECT_NEAR(monitor.min_clearance_by_kind().person_m, 0.95, 1e-9);
  EXPECT_NEAR(monitor.min_clearance_by_kind().wall_m, 0.7, 1e-9);
  // Into the person (0.1 m from its south face), out, into the box.
  EXPECT_TRUE(monitor.Update(world, 1.0, {5.0, 3.65, 1.0}));
  EXPECT_FALSE(monitor.Update(world, 2.0, {5.0, 2.5, 1.5}));
  EXPECT_TRUE(monitor.Update(world, 3.0, {5.0, 1.7, 0.5}));
  ASSERT_EQ(monitor.events().size(), 2u);
  EXPECT_EQ(monitor.events()[0].object, WorldObject::kMovingBox);
  EXPECT_EQ(monitor.events()[1].object, WorldObject::kStaticBox);
  EXPECT_NEAR(monitor.min_clearance_by_kind().person_m, 0.1 - 0.3, 1e-9);
  EXPECT_NEAR(monitor.min_clearance_by_kind().box_m, 0.2 - 0.3, 1e-9);
  EXPECT_NEAR(monitor.min_clearance_by_kind().wall_m, 0.5 - 0.3, 1e-9);  // The floor at z 0.5.
  // The overall minimum is the smallest of the three.
  EXPECT_NEAR(monitor.min_clearance_m(), 0.1 - 0.3, 1e-9);

  SimRecord rec;
  rec.collisions = monitor.events();
  rec.collisions.push_back({4.0, {0.1, 3.0, 1.0}, WorldObject::kReferenceMap, 0, 0.1});
  rec.collisions.push_back({5.0, {5.0, 3.0, 2.9}, WorldObject::kCeiling, -1, 0.1});
  rec.min_clearance_by_kind = monitor.min_clearance_by_kind();
  const SimReport r = MakeSimReport(rec, CoverageResult());
  EXPECT_EQ(r.collisions, 4);
  EXPECT_EQ(r.collisions_person, 1);
  EXPECT_EQ(r.collisions_box, 1);
  EXPECT_EQ(r.collisions_wall, 2);  // The reference map and the ceiling.
  EXPECT_DOUBLE_EQ(r.min_clearance_by_kind.person_m, monitor.min_clearance_by_kind().person_m);
  EXPECT_EQ(r.outcome, SimOutcome::kCollision);
}

TEST(ReportTest, ClearanceOfAKindNeverSeenIsInfinite) {
  World world;
  ASSERT_TRUE(World::Build(testing::Room(), &world).ok());
  CollisionMonitor monitor(0.3, kLayerAll & ~kLayerFloorCeiling);
  monitor.Update(world, 0.0, {5.0, 3.0, 1.0});
  EXPECT_TRUE(std::isinf(monitor.min_clearance_by_kind().person_m));
  EXPECT_TRUE(std::isinf(monitor.min_clearance_by_kind().box_m));
  // Floor and ceiling are ignored: the nearest wall is 3 m away.
  EXPECT_NEAR(monitor.min_clearance_by_kind().wall_m, 2.7, 1e-9);
}

TEST(ReportTest, OutcomeIsExactlyOneWithCollisionFirstThenTimeOut) {
  EXPECT_EQ(ClassifySimOutcome(0, false, 0), SimOutcome::kCompleted);
  EXPECT_EQ(ClassifySimOutcome(0, false, 3), SimOutcome::kCompletedWithSkips);
  EXPECT_EQ(ClassifySimOutcome(0, true, 0), SimOutcome::kTimeOut);
  EXPECT_EQ(ClassifySimOutcome(0, true, 3), SimOutcome::kTimeOut);
  EXPECT_EQ(ClassifySimOutcome(1, true, 3), SimOutcome::kCollision);
  EXPECT_EQ(ClassifySimOutcome(2, false, 0), SimOutcome::kCollision);
  EXPECT_STREQ(SimOutcomeName(SimOutcome::kCompleted), "completed");
  EXPECT_STREQ(SimOutcomeName(SimOutcome::kCompletedWithSkips), "completed_with_skips");
  EXPECT_STREQ(SimOutcomeName(SimOutcome::kCollision), "collision");
  EXPECT_STREQ(SimOutcomeName(SimOutcome::kTimeOut), "time_out");
  EXPECT_STREQ(ContactKindName(ContactKindOf(WorldObject::kMovingBox)), "person");
  EXPECT_STREQ(ContactKindName(ContactKindOf(WorldObject::kStaticBox)), "box");
  EXPECT_STREQ(ContactKindName(ContactKindOf(WorldObject::kFloor)), "wall");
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
  rec.skipped = {{ViewpointId(2), "blocked: no free pose within 1 m"}};
  rec.timed_out = true;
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
  EXPECT_NEAR(r.mean_abs_yaw_change_rad, (3.0 + (2 * kPi - 6.0)) / 2.0, 1e-12);
  EXPECT_EQ(r.viewpoints_visited, 2);
  EXPECT_EQ(r.viewpoints_blocked, 0);
  EXPECT_EQ(r.viewpoints_skipped, 1);
  ASSERT_EQ(r.skipped.size(), 1u);
  EXPECT_EQ(r.skipped[0].id, ViewpointId(2));
  EXPECT_EQ(r.skipped[0].reason, "blocked: no free pose within 1 m");
  EXPECT_TRUE(r.timed_out);
  // One collision of kind kNone (a default event) counts as a wall; a collision beats the
  // time-out.
  EXPECT_EQ(r.collisions_wall, 1);
  EXPECT_EQ(r.outcome, SimOutcome::kCollision);
  EXPECT_DOUBLE_EQ(r.planner_timing.p50_ms, 2.0);
  EXPECT_NEAR(r.real_time_factor, 20.0, 1e-12);
}

}  // namespace
}  // namespace vantage
