#include "core/sim/perception.h"

#include <gtest/gtest.h>

#include "tests/sim/test_worlds.h"

namespace vantage {
namespace {

// The room with an inner wall along x = 5 from y = 0 to y = 4, and one person standing in the
// east half at (8, 2) (zero speed) and one walking in the west half.
World RoomWithPersons() {
  WorldDescription d = testing::Room();
  testing::AddBoxMesh({4.9, 0.0, 0.0}, {5.1, 4.0, 3.0}, &d);
  MovingBox still;
  still.speed_mps = 0.0;
  still.waypoints_W = {{8.0, 2.0, 0.0}};
  MovingBox walker;
  walker.speed_mps = 0.5;
  walker.waypoints_W = {{2.0, 1.0, 0.0}, {2.0, 5.0, 0.0}};
  d.moving_boxes = {still, walker};
  World world;
  EXPECT_TRUE(World::Build(d, &world).ok());
  return world;
}

PerceptionOptions Exact() {
  PerceptionOptions o;
  o.position_noise_m = 0.0;
  o.velocity_noise_mps = 0.0;
  return o;
}

TEST(PerceptionTest, ReportsOnlyObstaclesInLineOfSight) {
  const World world = RoomWithPersons();
  ObstaclePerception perception(Exact());
  // From (3, 2, 1) the inner wall hides the person at (8, 2); the walker is visible.
  auto tracks = perception.Perceive(world, {3.0, 2.0, 1.0}, 2.0);
  ASSERT_EQ(tracks.size(), 1u);
  EXPECT_EQ(tracks[0].track_id, 1);
  EXPECT_TRUE(tracks[0].center_W.isApprox(Eigen::Vector3d(2.0, 2.0, 0.9)));
  EXPECT_TRUE(tracks[0].velocity_W.isApprox(Eigen::Vector3d(0.0, 0.5, 0.0)));
  EXPECT_TRUE(tracks[0].half_size_m.isApprox(Eigen::Vector3d(0.25, 0.25, 0.9)));
  // From (5, 5, 1), above the inner wall's end, both are seen.
  tracks = perception.Perceive(world, {5.0, 5.0, 1.0}, 2.0);
  EXPECT_EQ(tracks.size(), 2u);
  // Without the line-of-sight rule the hidden one is reported too.
  PerceptionOptions all = Exact();
  all.require_line_of_sight = false;
  ObstaclePerception blind(all);
  EXPECT_EQ(blind.Perceive(world, {3.0, 2.0, 1.0}, 2.0).size(), 2u);
}

TEST(PerceptionTest, RangeLimit) {
  const World world = RoomWithPersons();
  PerceptionOptions o = Exact();
  o.range_m = 2.0;
  ObstaclePerception perception(o);
  const auto tracks = perception.Perceive(world, {6.0, 5.0, 1.0}, 0.0);
  // (8, 2, 0.9) is 3.6 m away, the walker at (2, 1, 0.9) 5.7 m.
  EXPECT_TRUE(tracks.empty());
}

TEST(PerceptionTest, NoiseHasTheConfiguredSpread) {
  const World world = RoomWithPersons();
  PerceptionOptions o;  // Defaults 0.11 m, 0.23 m/s.
  o.require_line_of_sight = false;
  ObstaclePerception perception(o);
  double sp = 0.0, sv = 0.0;
  int n = 0;
  for (int k = 0; k < 2000; ++k) {
    for (const auto& t : perception.Perceive(world, {5.0, 5.0, 1.0}, 0.0)) {
      if (t.track_id != 0) continue;
      sp += (t.center_W - Eigen::Vector3d(8.0, 2.0, 0.9)).squaredNorm();
      sv += t.velocity_W.squaredNorm();
      ++n;
    }
  }
  ASSERT_EQ(n, 2000);
  EXPECT_NEAR(std::sqrt(sp / (3 * n)), 0.11, 0.01);
  EXPECT_NEAR(std::sqrt(sv / (3 * n)), 0.23, 0.02);
}

}  // namespace
}  // namespace vantage
