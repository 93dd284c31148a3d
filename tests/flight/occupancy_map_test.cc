// The onboard occupancy map (core/flight/occupancy_map.h): options, creation from reference
// points and OctoMap files, the distance field and its gradient, ray casts, new obstacles.
// Scan insertion is in occupancy_map_scan_test.cc.
#include "core/flight/occupancy_map.h"

#include <cmath>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include "core/common/angles.h"
#include "tests/flight/occupancy_map_test_util.h"
#include "tests/support/shared_data.h"

namespace vantage {
namespace {

using namespace occupancy_map_test;

TEST(OccupancyMapOptionsTest, DefaultsAreTheAuthorsSensorModel) {
  const OccupancyMapOptions options;
  EXPECT_TRUE(options.Validate().ok());
  EXPECT_DOUBLE_EQ(options.resolution_m, 0.1);
  EXPECT_DOUBLE_EQ(options.prob_hit, 0.70);
  EXPECT_DOUBLE_EQ(options.prob_miss, 0.35);
  EXPECT_DOUBLE_EQ(options.clamping_min, 0.12);
  EXPECT_DOUBLE_EQ(options.clamping_max, 0.97);
  EXPECT_DOUBLE_EQ(options.occupancy_threshold, 0.80);
}

TEST(OccupancyMapOptionsTest, ValidateNamesTheBrokenField) {
  OccupancyMapOptions options;
  options.prob_miss = 0.6;
  const Status status = options.Validate();
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find("prob_miss"), std::string::npos) << status.message();

  options = OccupancyMapOptions();
  options.occupancy_threshold = 0.99;
  EXPECT_NE(options.Validate().message().find("occupancy_threshold"), std::string::npos);

  options = OccupancyMapOptions();
  options.shadow_depth_m = -0.5;
  EXPECT_NE(options.Validate().message().find("shadow_depth_m"), std::string::npos);
}

TEST(OccupancyMapTest, EmptyReferenceNeedsBounds) {
  std::unique_ptr<OccupancyMap> map;
  const Status status = OccupancyMap::CreateFromPoints(OccupancyMapOptions(), {}, &map);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("bounds"), std::string::npos);
  EXPECT_EQ(map, nullptr);
}

TEST(OccupancyMapTest, MissingOctomapFileIsNotFound) {
  std::unique_ptr<OccupancyMap> map;
  const Status status = OccupancyMap::CreateFromOctomapFile(
      SmallRoomOptions(), "/nonexistent/vantage/reference.bt", &map);
  EXPECT_EQ(status.code(), StatusCode::kNotFound);
  EXPECT_EQ(map, nullptr);
}

TEST(OccupancyMapTest, OversizedDistanceFieldIsRejected) {
  OccupancyMapOptions options;
  options.bounds_min_W = Eigen::Vector3d(-100.0, -100.0, -1.0);
  options.bounds_max_W = Eigen::Vector3d(100.0, 100.0, 10.0);
  std::unique_ptr<OccupancyMap> map;
  const Status status = OccupancyMap::CreateFromPoints(options, {}, &map);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("max_distance_field_voxels"), std::string::npos);
}

TEST(OccupancyMapTest, ReferenceWithinLooksAroundAPointForReferenceVoxels) {
  auto map = MapWithReference(WallPoints(3.0));  // Wall voxels centred at x = 3.05.
  ASSERT_NE(map, nullptr);
  EXPECT_TRUE(map->ReferenceWithin(Eigen::Vector3d(3.0, 0.0, 1.0), 0.1));
  EXPECT_TRUE(map->ReferenceWithin(Eigen::Vector3d(2.9, 0.0, 1.0), 0.2));
  EXPECT_FALSE(map->ReferenceWithin(Eigen::Vector3d(2.5, 0.0, 1.0), 0.2));
  EXPECT_TRUE(map->ReferenceWithin(Eigen::Vector3d(2.5, 0.0, 1.0), 0.6));
  EXPECT_FALSE(map->ReferenceWithin(Eigen::Vector3d(3.0, 0.0, 1.0), 0.0));
  EXPECT_FALSE(map->ReferenceWithin(Eigen::Vector3d(NAN, 0.0, 1.0), 0.2));
}

TEST(OccupancyMapTest, ReferencePointsAreOccupiedFromTakeOff) {
  auto map = MapWithReference(WallPoints(3.0));
  ASSERT_NE(map, nullptr);
  EXPECT_EQ(map->State(Eigen::Vector3d(3.0, 0.0, 1.0)), VoxelState::kOccupied);
  EXPECT_TRUE(map->InReference(Eigen::Vector3d(3.0, 0.5, 1.0)));
  EXPECT_EQ(map->State(Eigen::Vector3d(1.0, 0.0, 1.0)), VoxelState::kUnknown);
  EXPECT_EQ(map->NewOccupiedCount(), 0);
  EXPECT_GT(map->ReferenceOccupiedCount(), 1000);
}

// The cube lookup (many new voxels) and the walk over every new voxel (few) give the answer of
// DistanceToNewOccupied, on points around an unforeseen wall of about 1,000 voxels.
TEST(OccupancyMapTest, NewOccupiedWithinAgreesWithTheDistanceToNewVoxels) {
  auto map = MapWithReference({Eigen::Vector3d(-2.5, -2.5, 0.0)});
  const Eigen::Isometry3d T_WS = Pose(Eigen::Vector3d(0.0, 0.0, 1.0), 0.0);
  for (int i = 0; i < 2; ++i) map->InsertScan(ToSensor(WallPoints(3.0), T_WS), T_WS, {});
  ASSERT_GT(map->NewOccupiedCount(), 729);  // More than the 9^3 cube of a 0.3 m radius.
  EXPECT_FALSE(map->NewOccupiedWithin(Eigen::Vector3d(0.0, 0.0, 1.0), 0.5));
  int near = 0;
  for (double x = 2.0; x <= 3.6; x += 0.037) {
    for (double y = -2.6; y <= 2.6; y += 0.31) {
      for (double r : {0.05, 0.3, 0.75}) {
        const Eigen::Vector3d p(x, y, 1.03);
        const bool within = map->NewOccupiedWithin(p, r);
        EXPECT_EQ(within, map->DistanceToNewOccupied(p) < r) << p.transpose() << " r " << r;
        near += within;
      }
    }
  }
  EXPECT_GT(near, 100);
  auto empty = MapWithReference(WallPoints(3.0));
  EXPECT_FALSE(empty->NewOccupiedWithin(Eigen::Vector3d(2.9, 0.0, 1.0), 1.0));
}

TEST(OccupancyMapTest, DistanceNearKnownWall) {
  auto map = MapWithReference(WallPoints(3.0));
  // The wall's voxel centres are at x = 3.05 (voxel [3.0, 3.1)).
  for (double x : {1.5, 2.0, 2.5, 2.8}) {
    const double d = map->Distance(Eigen::Vector3d(x, 0.02, 1.03), nullptr);
    EXPECT_NEAR(d, 3.05 - x, 0.06) << "x = " << x;
  }
  Eigen::Vector3d grad;
  const double d = map->Distance(Eigen::Vector3d(2.3, 0.02, 1.03), &grad);
  EXPECT_NEAR(d, 0.75, 0.06);
  EXPECT_NEAR(grad.x(), -1.0, 0.05);
  EXPECT_NEAR(grad.y(), 0.0, 0.05);
  EXPECT_NEAR(grad.z(), 0.0, 0.05);
  // Far from the wall the field is capped and flat.
  EXPECT_DOUBLE_EQ(map->Distance(Eigen::Vector3d(-2.0, 0.0, 1.0), &grad), 2.0);
  EXPECT_EQ(grad, Eigen::Vector3d::Zero());
  // Outside the distance-field volume: solid, minus the distance to the volume, with the
  // gradient pointing back into it, so that no optimizer tunnels through a boundary layer.
  const double d50 = map->Distance(Eigen::Vector3d(50.0, 0.0, 1.0), &grad);
  EXPECT_LT(d50, 0.0);
  EXPECT_NEAR(grad.x(), -1.0, 1e-12);
  EXPECT_NEAR(grad.y(), 0.0, 1e-12);
  EXPECT_NEAR(grad.z(), 0.0, 1e-12);
  EXPECT_NEAR(map->Distance(Eigen::Vector3d(51.0, 0.0, 1.0), nullptr), d50 - 1.0, 1e-9);
  const double below = map->Distance(Eigen::Vector3d(0.0, 0.0, -20.0), &grad);
  EXPECT_LT(below, 0.0);
  EXPECT_NEAR(grad.z(), 1.0, 1e-12);
  // Inside the wall.
  EXPECT_LT(map->Distance(Eigen::Vector3d(3.05, 0.05, 1.05), nullptr), 1e-6);
  // Never NaN.
  const double nan = std::nan("");
  EXPECT_FALSE(std::isnan(map->Distance(Eigen::Vector3d(nan, 0.0, 0.0), &grad)));
  EXPECT_TRUE(grad.allFinite());
}

TEST(OccupancyMapTest, GradientMatchesNumericalDerivative) {
  // A corner of two walls, so that the field is not a function of one coordinate only.
  std::vector<Eigen::Vector3d> reference = WallPoints(3.0);
  for (double x = 0.0; x <= 3.0; x += 0.05) {
    for (double z = 0.0; z <= 2.5; z += 0.05) reference.emplace_back(x, 2.0, z);
  }
  auto map = MapWithReference(reference);
  const double h = 1e-5;
  const std::vector<Eigen::Vector3d> probes = {
      {2.13, 0.37, 1.21}, {1.71, 1.12, 0.83}, {2.48, 1.43, 1.66}, {1.26, 0.54, 2.07}};
  for (const Eigen::Vector3d& p : probes) {
    Eigen::Vector3d grad;
    map->Distance(p, &grad);
    for (int a = 0; a < 3; ++a) {
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(a) * h;
      const double numeric =
          (map->Distance(p + e, nullptr) - map->Distance(p - e, nullptr)) / (2 * h);
      EXPECT_NEAR(grad[a], numeric, 1e-4) << "axis " << a << " at " << p.transpose();
    }
    EXPECT_GT(grad.norm(), 0.5);
    EXPECT_LT(grad.norm(), 1.2);
  }
}

TEST(OccupancyMapTest, DistanceFieldFollowsScans) {
  auto map = MapWithReference(WallPoints(5.0));
  const Eigen::Vector3d probe(1.5, 0.0, 1.0);
  EXPECT_DOUBLE_EQ(map->Distance(probe, nullptr), 2.0);
  const Eigen::Isometry3d T_WS = Pose(Eigen::Vector3d(0.0, 0.0, 1.0), 0.0);
  for (int i = 0; i < 2; ++i) map->InsertScan(ToSensor(WallPoints(2.5), T_WS), T_WS, {});
  EXPECT_NEAR(map->Distance(probe, nullptr), 1.05, 0.06);
}

TEST(OccupancyMapTest, CastRayFindsFirstOccupiedVoxel) {
  auto map = MapWithReference(WallPoints(3.0));
  const RayHit hit = map->CastRay(Eigen::Vector3d(0.0, 0.0, 1.0), Eigen::Vector3d(5.0, 0.0, 1.0));
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.p_W.x(), 3.05, 1e-6);
  EXPECT_NEAR(hit.distance_m, 3.0, 1e-6);
  EXPECT_TRUE(hit.in_reference);
  // A segment ending before the wall does not hit.
  EXPECT_FALSE(map->CastRay(Eigen::Vector3d(0.0, 0.0, 1.0), Eigen::Vector3d(2.9, 0.0, 1.0)).hit);
  // A segment passing beside the wall does not hit.
  EXPECT_FALSE(map->CastRay(Eigen::Vector3d(0.0, 2.5, 1.0), Eigen::Vector3d(5.0, 2.5, 1.0)).hit);
  // Starting inside the wall is a hit at distance 0.
  const RayHit inside =
      map->CastRay(Eigen::Vector3d(3.05, 0.0, 1.0), Eigen::Vector3d(0.0, 0.0, 1.0));
  EXPECT_TRUE(inside.hit);
  EXPECT_DOUBLE_EQ(inside.distance_m, 0.0);
  // A degenerate segment is a point query.
  EXPECT_FALSE(map->CastRay(Eigen::Vector3d(1.0, 0.0, 1.0), Eigen::Vector3d(1.0, 0.0, 1.0)).hit);
}

TEST(OccupancyMapTest, NewRelativeToReferenceFindsInsertedBox) {
  // Reference: the wall at x = 4. Scanned: the same wall plus a box 0.4 m wide at x = 2.
  const std::vector<Eigen::Vector3d> wall = WallPoints(4.0);
  auto map = MapWithReference(wall);
  std::vector<Eigen::Vector3d> scan_W;
  for (const Eigen::Vector3d& p : wall) {
    if (std::abs(p.y()) > 0.45 || p.z() > 1.25) scan_W.push_back(p);
  }
  // Front face of the box x = 2.0, y in [-0.4, 0.4], z in [0, 1.2].
  for (double y = -0.4; y <= 0.4 + 1e-9; y += 0.04) {
    for (double z = 0.0; z <= 1.2 + 1e-9; z += 0.04) scan_W.emplace_back(2.0, y, z);
  }
  const Eigen::Isometry3d T_WS = Pose(Eigen::Vector3d(0.0, 0.0, 1.0), 0.0);
  for (int i = 0; i < 3; ++i) map->InsertScan(ToSensor(scan_W, T_WS), T_WS, {});
  const std::vector<Eigen::Vector3d> fresh = map->NewOccupiedVoxels();
  ASSERT_FALSE(fresh.empty());
  EXPECT_EQ(static_cast<int>(fresh.size()), map->NewOccupiedCount());
  // Every new voxel is on the box's face; the reference wall contributes none.
  for (const Eigen::Vector3d& c : fresh) {
    EXPECT_NEAR(c.x(), 2.05, 1e-6);
    EXPECT_LE(std::abs(c.y()), 0.5);
    EXPECT_LE(c.z(), 1.3);
  }
  // The face is 9 x 13 voxels (y in [-0.4, 0.4], z in [0, 1.2]); allow for its rim.
  EXPECT_GE(fresh.size(), 80u);
  EXPECT_LE(fresh.size(), 140u);
  EXPECT_LT(map->DistanceToNewOccupied(Eigen::Vector3d(1.5, 0.0, 0.6)), 0.6);
  EXPECT_FALSE(map->InReference(Eigen::Vector3d(2.05, 0.0, 0.6)));
  const RayHit hit = map->CastRay(Eigen::Vector3d(0.0, 0.0, 0.6), Eigen::Vector3d(5.0, 0.0, 0.6));
  ASSERT_TRUE(hit.hit);
  EXPECT_FALSE(hit.in_reference);
}

TEST(OccupancyMapTest, LoadsReferenceOctomapFile) {
  const std::string path = std::string(VANTAGE_SHARED_DIR) + "/maps/tunnel.bt";
  if (!std::ifstream(path)) VANTAGE_SHARED_MISSING("shared map " << path << " is absent");
  OccupancyMapOptions options;
  // A slice of the tunnel keeps the distance field small.
  options.bounds_min_W = Eigen::Vector3d(-6.5, -2.0, -1.0);
  options.bounds_max_W = Eigen::Vector3d(6.5, 2.0, 6.5);
  std::unique_ptr<OccupancyMap> map;
  const Status status = OccupancyMap::CreateFromOctomapFile(options, path, &map);
  ASSERT_TRUE(status.ok()) << status.ToString();
  // The README counts 136,438 occupied leaves; pruned leaves expand to more voxels.
  EXPECT_GE(map->ReferenceOccupiedCount(), 136438);
  EXPECT_EQ(map->NewOccupiedCount(), 0);
  // The tunnel axis at 1 m height is free, with walls about 5 m to either side.
  const Eigen::Vector3d axis(0.0, 0.0, 1.0);
  EXPECT_NE(map->State(axis), VoxelState::kOccupied);
  // The floor (z about -0.2, with gaps in the scan) is the nearest surface.
  const double d_axis = map->Distance(axis, nullptr);
  EXPECT_GT(d_axis, 0.8);
  EXPECT_LT(d_axis, 1.4);
  const RayHit east = map->CastRay(axis, Eigen::Vector3d(8.0, 0.0, 1.0));
  ASSERT_TRUE(east.hit);
  EXPECT_GT(east.p_W.x(), 4.5);
  EXPECT_LT(east.p_W.x(), 6.0);
  EXPECT_TRUE(east.in_reference);
  EXPECT_LT(map->Distance(Eigen::Vector3d(east.p_W.x() - 0.5, 0.0, 1.0), nullptr), 0.7);
}

TEST(OccupancyMapTest, OctomapFileWithOtherResolutionIsRejected) {
  const std::string path = std::string(VANTAGE_SHARED_DIR) + "/maps/tunnel.bt";
  if (!std::ifstream(path)) VANTAGE_SHARED_MISSING("shared map " << path << " is absent");
  OccupancyMapOptions options;
  options.resolution_m = 0.2;
  std::unique_ptr<OccupancyMap> map;
  const Status status = OccupancyMap::CreateFromOctomapFile(options, path, &map);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("resolution"), std::string::npos);
}

}  // namespace
}  // namespace vantage
