#include "core/sim/lidar.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/common/angles.h"

namespace vantage {
namespace {

// Only a box whose west face is the plane x = 5 for |y| <= 1, |z| <= 1; no floor, open sky.
World BoxWorld() {
  WorldDescription d;
  d.floor = false;
  d.open_sky = true;
  OrientedBox box;
  box.center_W = {5.5, 0.0, 0.0};
  box.size_m = {1.0, 2.0, 2.0};
  d.static_boxes.push_back(box);
  World world;
  EXPECT_TRUE(World::Build(d, &world).ok());
  return world;
}

LidarOptions FlatRing() {
  LidarOptions o;
  o.horizontal_beams = 360;  // 1 degree apart, beam 0 along +x.
  o.vertical_beams = 1;
  o.min_elevation_rad = 0.0;
  o.max_elevation_rad = 0.0;
  o.range_noise_m = 0.0;
  return o;
}

TEST(LidarTest, HitsKnownBoxAtKnownRanges) {
  const World world = BoxWorld();
  LidarModel lidar(FlatRing());
  const LidarScan scan = lidar.Scan(world, Eigen::Vector3d::Zero(), 0.0, 0.0);
  // The face spans azimuths |a| <= atan(1 / 5) = 11.31 deg: beams -11 .. +11.
  ASSERT_EQ(scan.points_S.size(), 23u);
  for (const Eigen::Vector3d& p : scan.points_S) {
    EXPECT_NEAR(p.x(), 5.0, 1e-9);
    EXPECT_LE(std::abs(p.y()), 1.0);
    EXPECT_NEAR(p.z(), 0.0, 1e-12);
  }
  // The straight-ahead beam reads exactly 5 m; beam 10 deg reads 5 / cos(10 deg).
  bool found_0 = false, found_10 = false;
  for (const Eigen::Vector3d& p : scan.points_S) {
    const double az = std::atan2(p.y(), p.x());
    if (std::abs(az) < 1e-9) {
      found_0 = true;
      EXPECT_NEAR(p.norm(), 5.0, 1e-9);
    }
    if (std::abs(az - 10.0 * kPi / 180.0) < 1e-9) {
      found_10 = true;
      EXPECT_NEAR(p.norm(), 5.0 / std::cos(10.0 * kPi / 180.0), 1e-9);
    }
  }
  EXPECT_TRUE(found_0);
  EXPECT_TRUE(found_10);
}

TEST(LidarTest, PointsAreInTheSensorFrame) {
  const World world = BoxWorld();
  LidarModel lidar(FlatRing());
  // Sensor 2 m west of the face, looking north: the box is on its right (-y in S).
  const LidarScan scan = lidar.Scan(world, Eigen::Vector3d(3.0, 0.0, 0.0), kPi / 2, 1.5);
  ASSERT_FALSE(scan.points_S.empty());
  EXPECT_DOUBLE_EQ(scan.t_s, 1.5);
  for (const Eigen::Vector3d& p_S : scan.points_S) {
    EXPECT_NEAR(p_S.y(), -2.0, 1e-9);
    const Eigen::Vector3d p_W = scan.T_W_S * p_S;
    EXPECT_NEAR(p_W.x(), 5.0, 1e-9);
  }
}

TEST(LidarTest, RangeLimitAndVerticalBeams) {
  const World world = BoxWorld();
  LidarOptions o = FlatRing();
  o.max_range_m = 4.9;
  EXPECT_TRUE(LidarModel(o).Scan(world, Eigen::Vector3d::Zero(), 0.0, 0.0).points_S.empty());
  // Three rows at -30, 0, +30 deg: the +-30 deg rows pass over / under the face
  // (|z| = 5 tan 30 = 2.9 > 1).
  o = FlatRing();
  o.vertical_beams = 3;
  o.min_elevation_rad = -kPi / 6;
  o.max_elevation_rad = kPi / 6;
  LidarModel lidar(o);
  EXPECT_EQ(lidar.directions_S().size(), 3u * 360u);
  EXPECT_EQ(lidar.Scan(world, Eigen::Vector3d::Zero(), 0.0, 0.0).points_S.size(), 23u);
}

TEST(LidarTest, NoiseIsSeededAndOfTheRightSize) {
  const World world = BoxWorld();
  LidarOptions o = FlatRing();
  o.range_noise_m = 0.05;
  o.seed = 7;
  LidarModel a(o), b(o);
  double sum_sq = 0.0;
  int n = 0;
  for (int k = 0; k < 50; ++k) {
    const LidarScan sa = a.Scan(world, Eigen::Vector3d::Zero(), 0.0, 0.1 * k);
    const LidarScan sb = b.Scan(world, Eigen::Vector3d::Zero(), 0.0, 0.1 * k);
    ASSERT_EQ(sa.points_S.size(), sb.points_S.size());
    for (size_t i = 0; i < sa.points_S.size(); ++i) {
      EXPECT_EQ(sa.points_S[i], sb.points_S[i]);
      const double truth = 5.0 / std::cos(std::atan2(sa.points_S[i].y(), sa.points_S[i].x()));
      sum_sq += std::pow(sa.points_S[i].norm() - truth, 2);
      ++n;
    }
  }
  const double sigma = std::sqrt(sum_sq / n);
  EXPECT_NEAR(sigma, 0.05, 0.01);
  o.seed = 8;
  LidarModel c(o);
  EXPECT_NE(c.Scan(world, Eigen::Vector3d::Zero(), 0.0, 0.0).points_S[0],
            LidarModel(FlatRing()).Scan(world, Eigen::Vector3d::Zero(), 0.0, 0.0).points_S[0]);
}

TEST(LidarTest, ThreadedScanEqualsSequentialScanBitForBit) {
  // A room with map walls, a rotated static box, two walking persons, floor and ceiling.
  WorldDescription d;
  const Eigen::Vector3d corners[4] = {{0, 0, 0}, {12, 0, 0}, {12, 8, 0}, {0, 8, 0}};
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d& a = corners[k];
    const Eigen::Vector3d& b = corners[(k + 1) % 4];
    const int v = static_cast<int>(d.vertices_W.size());
    d.vertices_W.insert(d.vertices_W.end(),
                        {a, b, b + Eigen::Vector3d(0, 0, 3), a + Eigen::Vector3d(0, 0, 3)});
    d.triangles.emplace_back(v, v + 1, v + 2);
    d.triangles.emplace_back(v, v + 2, v + 3);
  }
  OrientedBox box;
  box.center_W = {7.0, 2.0, 0.6};
  box.size_m = {1.2, 1.2, 1.2};
  box.yaw_rad = 0.3;
  d.static_boxes.push_back(box);
  MovingBox person;
  person.waypoints_W = {{3, 4, 0}, {10, 4, 0}};
  d.moving_boxes.push_back(person);
  person.loop = true;
  person.waypoints_W = {{2, 6, 0}, {6, 6, 0}, {6, 5, 0}};
  d.moving_boxes.push_back(person);
  World world;
  ASSERT_TRUE(World::Build(d, &world).ok());
  LidarOptions o;  // Defaults: 5,760 beams, noise on.
  o.threads = 1;
  LidarModel sequential(o);
  o.threads = 2;
  LidarModel two(o);
  o.threads = 3;
  LidarModel three(o);
  for (int k = 0; k < 5; ++k) {
    const Eigen::Vector3d p(2.0 + 1.5 * k, 4.2, 1.0 + 0.1 * k);
    const double yaw = 0.7 * k, t_s = 0.1 * k;
    const LidarScan a = sequential.Scan(world, p, yaw, t_s);
    const LidarScan b = two.Scan(world, p, yaw, t_s);
    const LidarScan c = three.Scan(world, p, yaw, t_s);
    ASSERT_GT(a.points_S.size(), 4000u);
    ASSERT_EQ(a.points_S.size(), b.points_S.size());
    ASSERT_EQ(a.points_S.size(), c.points_S.size());
    for (size_t i = 0; i < a.points_S.size(); ++i) {
      ASSERT_EQ(a.points_S[i], b.points_S[i]) << "scan " << k << " point " << i;
      ASSERT_EQ(a.points_S[i], c.points_S[i]) << "scan " << k << " point " << i;
    }
  }
}

TEST(LidarTest, ValidateNamesBrokenField) {
  LidarOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.vertical_beams = 0;
  EXPECT_NE(o.Validate().message().find("vertical_beams"), std::string::npos);
  o = LidarOptions();
  o.max_range_m = -1.0;
  EXPECT_NE(o.Validate().message().find("max_range_m"), std::string::npos);
  o = LidarOptions();
  EXPECT_EQ(o.threads, 2);
  o.threads = 0;
  EXPECT_NE(o.Validate().message().find("threads"), std::string::npos);
  o.threads = 65;
  EXPECT_NE(o.Validate().message().find("threads"), std::string::npos);
  // Defaults: 16 x 360 beams per scan at 10 Hz, 40 m.
  EXPECT_EQ(LidarModel(LidarOptions()).directions_S().size(), 5760u);
  EXPECT_EQ(LidarOptions().rate_hz, 10.0);
  EXPECT_EQ(LidarOptions().max_range_m, 40.0);
}

}  // namespace
}  // namespace vantage
