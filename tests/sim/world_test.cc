#include "core/sim/world.h"

#include <gtest/gtest.h>

#include "tests/sim/test_worlds.h"

namespace vantage {
namespace {

TEST(WorldTest, RayHitsRoomWallsFloorAndCeiling) {
  World world;
  ASSERT_TRUE(World::Build(testing::Room(), &world).ok());
  const Eigen::Vector3d p(2.0, 3.0, 1.0);
  auto hit = world.CastRay(p, Eigen::Vector3d::UnitX(), 50.0, 0.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance_m, 8.0, 1e-9);
  EXPECT_EQ(hit->object, WorldObject::kReferenceMap);
  hit = world.CastRay(p, -Eigen::Vector3d::UnitZ(), 50.0, 0.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->object, WorldObject::kFloor);
  EXPECT_NEAR(hit->distance_m, 1.0, 1e-9);
  // Default ceiling: the top of the map (3 m). The wall tops are at 3 m too; either is right,
  // so check the distance only.
  hit = world.CastRay(p, Eigen::Vector3d::UnitZ(), 50.0, 0.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance_m, 2.0, 1e-9);
  // Out of range: nothing.
  EXPECT_FALSE(world.CastRay(p, Eigen::Vector3d::UnitX(), 7.5, 0.0).has_value());
  // Direction need not be unit length.
  hit = world.CastRay(p, Eigen::Vector3d(0.0, -5.0, 0.0), 50.0, 0.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance_m, 3.0, 1e-9);
}

TEST(WorldTest, OpenSkyAndExplicitCeiling) {
  WorldDescription d = testing::Room();
  d.open_sky = true;
  World world;
  ASSERT_TRUE(World::Build(d, &world).ok());
  EXPECT_FALSE(world.ceiling_z_m().has_value());
  EXPECT_FALSE(world.CastRay({2, 3, 1}, Eigen::Vector3d::UnitZ(), 50.0, 0.0).has_value());
  d.open_sky = false;
  d.ceiling_z_m = 2.5;
  ASSERT_TRUE(World::Build(d, &world).ok());
  const auto hit = world.CastRay({2, 3, 1}, Eigen::Vector3d::UnitZ(), 50.0, 0.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->object, WorldObject::kCeiling);
  EXPECT_NEAR(hit->distance_m, 1.5, 1e-9);
}

TEST(WorldTest, StaticYawedBoxRayAndDistance) {
  WorldDescription d = testing::Room();
  OrientedBox box;
  box.center_W = {5.0, 3.0, 0.75};
  box.size_m = {2.0, 1.0, 1.5};
  box.yaw_rad = M_PI / 2;  // Now 1 m along x, 2 m along y.
  d.static_boxes.push_back(box);
  World world;
  ASSERT_TRUE(World::Build(d, &world).ok());
  const auto hit = world.CastRay({2.0, 3.0, 1.0}, Eigen::Vector3d::UnitX(), 50.0, 0.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->object, WorldObject::kStaticBox);
  EXPECT_EQ(hit->index, 0);
  EXPECT_NEAR(hit->distance_m, 2.5, 1e-9);
  // Above the box the ray passes to the east wall.
  const auto over = world.CastRay({2.0, 3.0, 2.0}, Eigen::Vector3d::UnitX(), 50.0, 0.0);
  ASSERT_TRUE(over.has_value());
  EXPECT_EQ(over->object, WorldObject::kReferenceMap);
  EXPECT_NEAR(over->distance_m, 8.0, 1e-9);
  // Distance: 0.5 m west of the box's west face, 1.0 above the floor, 2.5 from the west wall.
  const WorldDistance dist = world.Distance({4.0, 3.0, 1.0}, 0.0);
  EXPECT_EQ(dist.object, WorldObject::kStaticBox);
  EXPECT_NEAR(dist.distance_m, 0.5, 1e-9);
  // Inside the box the distance is 0.
  EXPECT_NEAR(world.Distance({5.0, 3.0, 0.5}, 0.0).distance_m, 0.0, 1e-12);
  // The reference layers alone do not see the box.
  const WorldDistance ref = world.Distance({4.0, 3.0, 1.0}, 0.0, kLayerReference);
  EXPECT_EQ(ref.object, WorldObject::kFloor);
  EXPECT_NEAR(ref.distance_m, 1.0, 1e-9);
}

TEST(WorldTest, DistanceToWallsMatchesGeometry) {
  World world;
  ASSERT_TRUE(World::Build(testing::Room(), &world).ok());
  // 0.25 m from the west wall's inner face, mid-height, far from floor and ceiling.
  const WorldDistance d = world.Distance({0.25, 3.0, 1.5}, 0.0);
  EXPECT_EQ(d.object, WorldObject::kReferenceMap);
  EXPECT_NEAR(d.distance_m, 0.25, 1e-9);
  // A corner: sqrt(0.3^2 + 0.4^2) = 0.5 to the overlapping walls' inner edge... the walls meet
  // at (0, 0), so the nearest surface point is the inner face of either wall: min(0.3, 0.4).
  EXPECT_NEAR(world.Distance({0.3, 0.4, 1.5}, 0.0).distance_m, 0.3, 1e-9);
  EXPECT_TRUE(world.SegmentIsFree({1, 1, 1}, {9, 5, 2}, 0.0));
  EXPECT_FALSE(world.SegmentIsFree({1, 1, 1}, {11, 1, 1}, 0.0));
}

TEST(WorldTest, MovingBoxBlocksRaysOnlyWhereItIs) {
  WorldDescription d = testing::Room();
  MovingBox person;
  person.size_m = {0.5, 0.5, 1.8};
  person.speed_mps = 1.0;
  person.waypoints_W = {{5.0, 1.0, 0.0}, {5.0, 5.0, 0.0}};
  d.moving_boxes.push_back(person);
  World world;
  ASSERT_TRUE(World::Build(d, &world).ok());
  // At t = 2 s the person stands at (5, 3).
  auto hit = world.CastRay({2.0, 3.0, 1.0}, Eigen::Vector3d::UnitX(), 50.0, 2.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->object, WorldObject::kMovingBox);
  EXPECT_NEAR(hit->distance_m, 2.75, 1e-9);
  // At t = 0 it is at (5, 1): the ray at y = 3 goes through to the wall.
  hit = world.CastRay({2.0, 3.0, 1.0}, Eigen::Vector3d::UnitX(), 50.0, 0.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->object, WorldObject::kReferenceMap);
  EXPECT_NEAR(world.Distance({5.0, 3.0, 2.3}, 2.0).distance_m, 0.5, 1e-9);
}

TEST(WorldTest, VoxelsBecomeExposedFacesOnly) {
  WorldDescription d;
  d.voxel_size_m = 0.5;
  // A 2 x 1 x 1 bar of voxels: 10 exposed faces, the shared face is dropped.
  d.voxel_centers_W = {{1.25, 1.25, 1.25}, {1.75, 1.25, 1.25}};
  World world;
  ASSERT_TRUE(World::Build(d, &world).ok());
  EXPECT_EQ(world.triangles().size(), 20u);
  const auto hit = world.CastRay({0.0, 1.25, 1.25}, Eigen::Vector3d::UnitX(), 10.0, 0.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance_m, 1.0, 1e-9);
  // Outward normal of the hit face (-x) from the winding.
  const Eigen::Vector3i t = world.triangles()[hit->index];
  const auto& v = world.vertices_W();
  const Eigen::Vector3d n = (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]).normalized();
  EXPECT_NEAR(n.x(), -1.0, 1e-9);
  EXPECT_NEAR(world.Distance({2.5, 1.25, 1.25}, 0.0, kLayerReferenceMap).distance_m, 0.5, 1e-9);
}

TEST(WorldTest, ValidateNamesBrokenField) {
  WorldDescription d = testing::Room();
  d.triangles.push_back({0, 1, 999});
  World world;
  Status s = World::Build(d, &world);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("triangles["), std::string::npos);
  d = testing::Room();
  OrientedBox b;
  b.size_m = {1.0, -1.0, 1.0};
  d.static_boxes.push_back(b);
  s = World::Build(d, &world);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("static_boxes[0]"), std::string::npos);
  d = testing::Room();
  d.moving_boxes.push_back(MovingBox());
  s = World::Build(d, &world);
  EXPECT_NE(s.message().find("waypoints_W is empty"), std::string::npos);
}

TEST(MovingBoxTest, PingPongWalksBackAndForth) {
  MovingBox m;
  m.speed_mps = 0.5;
  m.waypoints_W = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}};  // Path length 3 m: 6 s one way.
  m.loop = false;
  EXPECT_TRUE(MovingBoxBaseAt(m, 0.0).isApprox(Eigen::Vector3d(0, 0, 0)));
  EXPECT_TRUE(MovingBoxBaseAt(m, 2.0).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(MovingBoxBaseAt(m, 5.0).isApprox(Eigen::Vector3d(2, 0.5, 0)));
  EXPECT_TRUE(MovingBoxBaseAt(m, 6.0).isApprox(Eigen::Vector3d(2, 1, 0)));
  // Coming back.
  EXPECT_TRUE(MovingBoxBaseAt(m, 7.0).isApprox(Eigen::Vector3d(2, 0.5, 0)));
  EXPECT_TRUE(MovingBoxBaseAt(m, 10.0).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(MovingBoxVelocityAt(m, 10.0).isApprox(Eigen::Vector3d(-0.5, 0, 0)));
  EXPECT_TRUE(MovingBoxVelocityAt(m, 7.0).isApprox(Eigen::Vector3d(0, -0.5, 0)));
  // Period 12 s.
  EXPECT_LT((MovingBoxBaseAt(m, 12.0) - Eigen::Vector3d(0, 0, 0)).norm(), 1e-9);
  EXPECT_TRUE(MovingBoxBaseAt(m, 14.0).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(MovingBoxCenterAt(m, 14.0).isApprox(Eigen::Vector3d(1, 0, 0.9)));
}

TEST(MovingBoxTest, LoopCyclesThroughTheFirstWaypoint) {
  MovingBox m;
  m.speed_mps = 1.0;
  m.waypoints_W = {{0, 0, 0}, {3, 0, 0}, {3, 4, 0}};  // Closing leg 5 m: period 12 s.
  m.loop = true;
  EXPECT_TRUE(MovingBoxBaseAt(m, 3.0).isApprox(Eigen::Vector3d(3, 0, 0)));
  EXPECT_TRUE(MovingBoxBaseAt(m, 5.0).isApprox(Eigen::Vector3d(3, 2, 0)));
  // On the closing leg from (3, 4) back to (0, 0).
  EXPECT_TRUE(MovingBoxBaseAt(m, 9.5).isApprox(Eigen::Vector3d(1.5, 2, 0)));
  EXPECT_TRUE(MovingBoxVelocityAt(m, 9.5).isApprox(Eigen::Vector3d(-0.6, -0.8, 0)));
  EXPECT_TRUE(MovingBoxBaseAt(m, 15.0).isApprox(Eigen::Vector3d(3, 0, 0)));
}

TEST(MovingBoxTest, SingleWaypointOrZeroSpeedStandsStill) {
  MovingBox m;
  m.waypoints_W = {{1, 2, 0}};
  EXPECT_TRUE(MovingBoxBaseAt(m, 100.0).isApprox(Eigen::Vector3d(1, 2, 0)));
  EXPECT_TRUE(MovingBoxVelocityAt(m, 100.0).isZero());
  m.waypoints_W.push_back({5, 2, 0});
  m.speed_mps = 0.0;
  EXPECT_TRUE(MovingBoxBaseAt(m, 100.0).isApprox(Eigen::Vector3d(1, 2, 0)));
}

}  // namespace
}  // namespace vantage
