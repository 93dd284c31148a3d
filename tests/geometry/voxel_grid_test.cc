#include "core/geometry/voxel_grid.h"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

namespace vantage {
namespace {

TEST(VoxelLatticeTest, CellRoundTrip) {
  const VoxelLattice lat = VoxelLattice::Covering({-1, -2, 0}, {1, 2, 1}, 0.1, 2);
  EXPECT_EQ(lat.dims(), Eigen::Vector3i(25, 45, 15));
  const Eigen::Vector3i c(3, 7, 11);
  EXPECT_EQ(lat.Unlinear(lat.Linear(c)), c);
  EXPECT_EQ(lat.CellOf(lat.CenterOf(c)), c);
  EXPECT_FALSE(lat.Contains({-1, 0, 0}));
  EXPECT_FALSE(lat.Contains({25, 0, 0}));
}

TEST(DistanceTransformTest, MatchesBruteForce) {
  VoxelLattice lat({0, 0, 0}, 0.2, {12, 9, 7});
  OccupancyGrid grid(lat);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> ux(0, 11), uy(0, 8), uz(0, 6);
  std::vector<Eigen::Vector3i> occ;
  for (int i = 0; i < 10; ++i) {
    occ.emplace_back(ux(rng), uy(rng), uz(rng));
    grid.Set(occ.back(), true);
  }
  const std::vector<float> dt = ComputeDistanceTransform(grid);
  for (int64_t i = 0; i < lat.cell_count(); ++i) {
    const Eigen::Vector3i c = lat.Unlinear(i);
    double best = std::numeric_limits<double>::infinity();
    for (const auto& o : occ) best = std::min(best, (c - o).cast<double>().norm() * 0.2);
    ASSERT_NEAR(dt[static_cast<size_t>(i)], best, 1e-4) << "cell " << c.transpose();
  }
}

TEST(DistanceTransformTest, EmptyGridIsInfinite) {
  OccupancyGrid grid(VoxelLattice({0, 0, 0}, 0.1, {4, 4, 4}));
  for (float d : ComputeDistanceTransform(grid)) EXPECT_TRUE(std::isinf(d));
}

TEST(OccupancyGridTest, SegmentBlockedByWallButNotByTargetVoxel) {
  VoxelLattice lat({0, 0, 0}, 0.1, {40, 10, 10});
  OccupancyGrid grid(lat);
  // A wall plane at x in [2.0, 2.1).
  for (int y = 0; y < 10; ++y)
    for (int z = 0; z < 10; ++z) grid.Set({20, y, z}, true);
  EXPECT_FALSE(grid.SegmentIsFree({0.55, 0.5, 0.5}, {3.55, 0.5, 0.5}, 0.0));
  EXPECT_TRUE(grid.SegmentIsFree({0.55, 0.5, 0.5}, {1.95, 0.5, 0.5}, 0.0));
  // Aimed at a sample inside the wall voxel: the target voxel itself is ignored.
  EXPECT_TRUE(grid.SegmentIsFree({0.55, 0.5, 0.5}, {2.05, 0.5, 0.5}, 0.15));
  // Parallel to the wall, in front of it.
  EXPECT_TRUE(grid.SegmentIsFree({1.85, 0.05, 0.05}, {1.85, 0.95, 0.95}, 0.0));
}

}  // namespace
}  // namespace vantage
