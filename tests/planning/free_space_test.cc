#include "core/planning/free_space.h"

#include <gtest/gtest.h>

#include "core/planning/inspection_targets.h"
#include "tests/planning/test_worlds.h"

namespace vantage {
namespace {

std::unique_ptr<FreeSpace> RoomSpace(PlannerOptions o) {
  const auto pts = testing::RoomPoints(6, 4, 2.5, 0.05);
  std::unique_ptr<FreeSpace> fs;
  const Status s = FreeSpace::Build(pts, {0, 0, 0}, {6, 4, 2.5}, o, &fs);
  EXPECT_TRUE(s.ok()) << s.ToString();
  return fs;
}

TEST(FreeSpaceTest, DefaultBandAndClearance) {
  PlannerOptions o;
  o.start_p_W = Eigen::Vector3d(3, 2, 1);
  const auto fs = RoomSpace(o);
  ASSERT_TRUE(fs);
  EXPECT_DOUBLE_EQ(fs->altitude_min_m(), 0.5);        // floor + 0.5
  EXPECT_DOUBLE_EQ(fs->altitude_max_m(), 2.5 - 0.5);  // top - radius - margin
  EXPECT_TRUE(fs->IsValidPose({3, 2, 1}));
  EXPECT_TRUE(fs->IsValidPose({0.55, 2, 1}));   // 0.55 m from the wall
  EXPECT_FALSE(fs->IsValidPose({0.45, 2, 1}));  // inside the clearance
  EXPECT_FALSE(fs->IsValidPose({3, 2, 2.2}));   // above the band
  EXPECT_FALSE(fs->IsValidPose({7, 2, 1}));     // outside the geofence
}

TEST(FreeSpaceTest, DefaultStartIsNearTheCentre) {
  const auto fs = RoomSpace(PlannerOptions());
  ASSERT_TRUE(fs);
  EXPECT_LT((fs->start_p_W().head<2>() - Eigen::Vector2d(3, 2)).norm(), 0.3);
  EXPECT_TRUE(fs->IsValidPose(fs->start_p_W()));
}

TEST(FreeSpaceTest, BlockedStartIsRefusedWithTheReason) {
  PlannerOptions o;
  o.start_p_W = Eigen::Vector3d(0.2, 2, 1);
  std::unique_ptr<FreeSpace> fs;
  const Status s =
      FreeSpace::Build(testing::RoomPoints(6, 4, 2.5, 0.05), {0, 0, 0}, {6, 4, 2.5}, o, &fs);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("start"), std::string::npos);
  EXPECT_NE(s.message().find("clearance"), std::string::npos) << s.message();
}

TEST(FreeSpaceTest, LineOfSightStopsAtWallsButNotAtTheTarget) {
  PlannerOptions o;
  o.start_p_W = Eigen::Vector3d(3, 2, 1);
  const auto fs = RoomSpace(o);
  ASSERT_TRUE(fs);
  // The wall point at x = 0 is visible from inside; a point beyond the wall is not.
  EXPECT_TRUE(fs->SurfaceVisibleFrom({2, 2, 1}, {0, 2, 1}, {1, 0, 0}));
  EXPECT_FALSE(fs->SurfaceVisibleFrom({2, 2, 1}, {-1.5, 2, 1}, {1, 0, 0}));
}

// The straight tunnel's case: its floor skin lies 0.01 m above the map's lowest point, so the
// lattice layer at the band's floor (lowest point + 0.5 m) is within the clearance of the
// floor everywhere. A pose clamped into the band must still land in a reachable layer, or no
// probe sees the lowest strip of the walls.
TEST(FreeSpaceTest, ClampedAltitudesLandInReachableLayers) {
  PlannerOptions o;
  o.start_p_W = Eigen::Vector3d(3, 2, 1);
  std::vector<Eigen::Vector3d> pts = testing::RoomPoints(6, 4, 2.5, 0.05);
  const auto room = RoomSpace(o);
  ASSERT_TRUE(room);
  for (double x = 0; x <= 6 + 1e-9; x += 0.05) {
    for (double y = 0; y <= 4 + 1e-9; y += 0.05) pts.emplace_back(x, y, 0.01);
  }
  pts.emplace_back(0, 0, 0);  // The map's lowest point, under the floor skin.
  std::unique_ptr<FreeSpace> tunnel;
  ASSERT_TRUE(FreeSpace::Build(pts, {0, 0, 0}, {6, 4, 2.5}, o, &tunnel).ok());
  EXPECT_DOUBLE_EQ(tunnel->altitude_min_m(), 0.5);
  EXPECT_FALSE(tunnel->IsReachable({3, 2, 0.5}));
  EXPECT_NEAR(tunnel->ClampAltitude(0.0), 0.7, 1e-9);  // The next layer up.
  EXPECT_TRUE(tunnel->IsReachable({3, 2, tunnel->ClampAltitude(0.0)}));
  // Where the layer at the band's floor is reachable, the band's floor stays.
  EXPECT_DOUBLE_EQ(room->ClampAltitude(0.0), 0.5);
  EXPECT_TRUE(room->IsReachable({3, 2, room->ClampAltitude(0.0)}));
  // The top: the band ends at 2.0 m, on a layer boundary; the layer above is outside it.
  EXPECT_TRUE(room->IsReachable({3, 2, room->ClampAltitude(2.4)}));
  EXPECT_LE(room->ClampAltitude(2.4), room->altitude_max_m());
  // And so a wall's lowest strip is a target again.
  const CameraModel camera;
  EXPECT_TRUE(SideIsVisible(*tunnel, camera, 1.5, {0, 2, 0.2}, {1, 0, 0}));
  EXPECT_TRUE(SideIsVisible(*room, camera, 1.5, {0, 2, 0.2}, {1, 0, 0}));
}

}  // namespace
}  // namespace vantage
