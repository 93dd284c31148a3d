#include "core/planning/path_costs.h"

#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "core/common/angles.h"
#include "core/planning/free_space.h"
#include "tests/planning/test_worlds.h"

namespace vantage {
namespace {

// An 8 x 5 m room, 2.5 m high, split at x = 4 by a partition from y = 0 to y = 3: the two halves
// meet only through the 2 m gap at y = 3..5.
std::unique_ptr<FreeSpace> PartitionedRoom() {
  std::vector<Eigen::Vector3d> pts = testing::RoomPoints(8, 5, 2.5, 0.05);
  for (double z = 0; z <= 2.5 + 1e-9; z += 0.05) {
    for (double y = 0; y <= 3.0 + 1e-9; y += 0.05) {
      pts.emplace_back(3.95, y, z);
      pts.emplace_back(4.05, y, z);
    }
  }
  PlannerOptions o;
  o.start_p_W = Eigen::Vector3d(2, 1, 1);
  std::unique_ptr<FreeSpace> space;
  const Status s = FreeSpace::Build(pts, {0, 0, 0}, {8, 5, 2.5}, o, &space);
  EXPECT_TRUE(s.ok()) << s.ToString();
  return space;
}

TEST(PathCostsTest, StraightLineLengthsAreEuclidean) {
  const auto space = PartitionedRoom();
  ASSERT_TRUE(space);
  const std::vector<Eigen::Vector3d> nodes = {{2, 1, 1}, {6, 1, 1}, {2, 4, 1.5}};
  CostMatrix lengths;
  ASSERT_TRUE(
      ComputePathLengths(*space, nodes, CostModel::kStraightLine, 8, nullptr, &lengths).ok());
  ASSERT_EQ(lengths.size(), 3);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(lengths.at(i, j), (nodes[i] - nodes[j]).norm(), 1e-9) << i << " " << j;
    }
  }
}

TEST(PathCostsTest, GeodesicLengthsGoRoundTheWallAndNeverUnderTheStraightLine) {
  const auto space = PartitionedRoom();
  ASSERT_TRUE(space);
  // 0 and 1 face each other through the partition; 2 is in the gap's half of the left room.
  const std::vector<Eigen::Vector3d> nodes = {{2, 1, 1}, {6, 1, 1}, {2, 4, 1}, {6, 4, 1}};
  CostMatrix lengths;
  const Status s = ComputePathLengths(*space, nodes, CostModel::kGeodesic, 8, nullptr, &lengths);
  ASSERT_TRUE(s.ok()) << s.ToString();
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(lengths.at(i, i), 0.0, 1e-9);
    for (int j = 0; j < 4; ++j) {
      // Never shorter than the straight line (a grid path may cut no corner below it).
      EXPECT_GE(lengths.at(i, j), (nodes[i] - nodes[j]).norm() - 1e-6) << i << " " << j;
      EXPECT_NEAR(lengths.at(i, j), lengths.at(j, i), 0.05) << i << " " << j;
    }
  }
  // Through the wall the line is 4 m; round its end at y = 3 plus the 0.5 m clearance the
  // shortest way is 2 * sqrt(2^2 + 2.5^2) = 6.4 m.
  EXPECT_GT(lengths.at(0, 1), 6.2);
  EXPECT_LT(lengths.at(0, 1), 7.5);
  // Across the open gap the path is nearly straight.
  EXPECT_LT(lengths.at(2, 3), 4.0 * 1.1);
}

TEST(PathCostsTest, TravelTimeIsTheSlowerOfFlyingAndTurning) {
  CostMatrix lengths(3);
  lengths.at(0, 1) = lengths.at(1, 0) = 3.0;
  lengths.at(0, 2) = lengths.at(2, 0) = 0.3;
  lengths.at(1, 2) = lengths.at(2, 1) = 3.0;
  const double rate = 60.0 * kPi / 180.0;
  // 0 -> 1 is a fly (2 s at 1.5 m/s) with a quarter turn (1.5 s); 0 -> 2 a short hop with a
  // half turn (3 s). Then headings 3 and -3 rad: the short way round is 2 pi - 6 = 0.28 rad.
  const CostMatrix t = TravelTimeCosts(lengths, {0.0, kPi / 2, kPi}, 1.5, rate);
  EXPECT_NEAR(t.at(0, 1), 2.0, 1e-9);
  EXPECT_NEAR(t.at(0, 2), kPi / rate, 1e-9);
  const CostMatrix wrapped = TravelTimeCosts(lengths, {3.0, 0.0, -3.0}, 1.5, rate);
  EXPECT_NEAR(wrapped.at(0, 2), std::max(0.3 / 1.5, (2.0 * kPi - 6.0) / rate), 1e-9);
  EXPECT_NEAR(wrapped.at(0, 2), wrapped.at(2, 0), 1e-12);
}

}  // namespace
}  // namespace vantage
