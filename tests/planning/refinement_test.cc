#include "core/planning/refinement.h"

#include <cmath>

#include <gtest/gtest.h>

namespace vantage {
namespace {

// Viewpoints on a line: viewpoint i sits at x = position[i].
struct Line {
  std::vector<double> x;
  double operator()(int a, int b) const {
    const double xa = a < 0 ? 0.0 : x[static_cast<size_t>(a)];
    const double xb = b < 0 ? 0.0 : x[static_cast<size_t>(b)];
    return std::abs(xa - xb);
  }
};

std::vector<SegmentId> Segs(std::initializer_list<int> s) {
  std::vector<SegmentId> out;
  for (int v : s) out.push_back(SegmentId(v));
  return out;
}

TEST(RemapTest, GroupsConsecutiveViewpointsOfOneSegment) {
  const auto seg = Segs({0, 0, 1, 1, 0, 2});
  const auto clusters = Remap({0, 1, 2, 3, 4, 5}, seg);
  ASSERT_EQ(clusters.size(), 4u);
  EXPECT_EQ(clusters[0].segment, SegmentId(0));
  EXPECT_EQ(clusters[0].members, (std::vector<int>{0, 1}));
  EXPECT_EQ(clusters[1].members, (std::vector<int>{2, 3}));
  EXPECT_EQ(clusters[2].members, (std::vector<int>{4}));
  EXPECT_EQ(clusters[3].members, (std::vector<int>{5}));
  EXPECT_EQ(Flatten(clusters), (std::vector<int>{0, 1, 2, 3, 4, 5}));
}

TEST(MergeOutliersTest, SingletonJoinsNearestSameSegmentClusterAtNearEnd) {
  // Order: A A B B A(outlier, at x=2.1) C. Segment A's big cluster ends at x = 2.
  Line line{{1.0, 2.0, 5.0, 6.0, 2.1, 9.0}};
  const auto seg = Segs({0, 0, 1, 1, 0, 2});
  auto clusters = Remap({0, 1, 2, 3, 4, 5}, seg);
  clusters = MergeOutliers(clusters, 2, line, 10.0);
  ASSERT_EQ(clusters.size(), 3u);
  EXPECT_EQ(clusters[0].members, (std::vector<int>{0, 1, 4}));  // appended at the near end
  EXPECT_EQ(clusters[1].members, (std::vector<int>{2, 3}));
  EXPECT_EQ(clusters[2].members, (std::vector<int>{5}));  // no other cluster of segment 2
}

TEST(MergeOutliersTest, ThresholdDecidesWhichClustersAreOutliers) {
  Line line{{1.0, 2.0, 5.0, 6.0, 2.1, 9.0}};
  const auto seg = Segs({0, 0, 1, 1, 0, 2});
  const auto clusters = Remap({0, 1, 2, 3, 4, 5}, seg);
  // tau = 1: no cluster has fewer than one member, nothing changes.
  EXPECT_EQ(MergeOutliers(clusters, 1, line, 10.0).size(), 4u);
  // Too far: the outlier stays.
  EXPECT_EQ(MergeOutliers(clusters, 2, line, 0.05).size(), 4u);
}

TEST(MergeOutliersTest, RemovingAnOutlierRejoinsItsNeighbours) {
  // B A B: when the lone A leaves, the two B clusters become adjacent and join.
  Line line{{0.0, 1.0, 10.0, 2.0, 11.0}};
  const auto seg = Segs({1, 1, 0, 1, 0});
  // Order 0 1 | 2 | 3 | 4 : clusters B(0,1) A(2) B(3) A(4)
  auto clusters = Remap({0, 1, 2, 3, 4}, seg);
  ASSERT_EQ(clusters.size(), 4u);
  clusters = MergeOutliers(clusters, 2, line, 100.0);
  ASSERT_EQ(clusters.size(), 2u);
  EXPECT_EQ(clusters[0].segment, SegmentId(1));
  // A(2) at x = 10 moved into A(4) at x = 11; the two B clusters then joined.
  EXPECT_EQ(clusters[0].members, (std::vector<int>{0, 1, 3}));
  EXPECT_EQ(clusters[1].segment, SegmentId(0));
  EXPECT_EQ(clusters[1].members, (std::vector<int>{4, 2}));  // equal distance: appended
}

TEST(MergeOutliersTest, RisingTauMergesLargerOutliers) {
  // A A A B B A A C: the pair of A at the end needs tau = 3.
  Line line{{0, 1, 2, 5, 6, 3, 4, 9}};
  const auto seg = Segs({0, 0, 0, 1, 1, 0, 0, 2});
  auto clusters = Remap({0, 1, 2, 3, 4, 5, 6, 7}, seg);
  EXPECT_EQ(MergeOutliers(clusters, 2, line, 100.0).size(), 4u);
  for (int tau = 1; tau <= 3; ++tau) clusters = MergeOutliers(clusters, tau, line, 100.0);
  ASSERT_EQ(clusters.size(), 3u);
  EXPECT_EQ(clusters[0].members, (std::vector<int>{0, 1, 2, 5, 6}));
}

// Brute-force open-path solver over all permutations of 1..n-1 with node 0 first.
std::vector<int> BruteForcePath(int n, const std::function<double(int, int)>& cost) {
  std::vector<int> rest;
  for (int i = 1; i < n; ++i) rest.push_back(i);
  std::vector<int> best;
  double best_cost = 1e300;
  do {
    double c = 0;
    int prev = 0;
    for (int v : rest) {
      c += cost(prev, v);
      prev = v;
    }
    if (c < best_cost) {
      best_cost = c;
      best = rest;
    }
  } while (std::next_permutation(rest.begin(), rest.end()));
  best.insert(best.begin(), 0);
  return best;
}

TEST(LocalReorderTest, ReordersInsideClustersAndKeepsClusterOrder) {
  // Cluster A visits x = 3, 1, 2 (zig-zag); cluster B visits 7, 5, 6.
  Line line{{3, 1, 2, 7, 5, 6}};
  const auto seg = Segs({0, 0, 0, 1, 1, 1});
  auto clusters = Remap({0, 1, 2, 3, 4, 5}, seg);
  clusters = LocalReorder(clusters, line, BruteForcePath);
  ASSERT_EQ(clusters.size(), 2u);
  EXPECT_EQ(clusters[0].members, (std::vector<int>{1, 2, 0}));  // 1, 2, 3 from the start at 0
  EXPECT_EQ(clusters[1].members, (std::vector<int>{4, 5, 3}));  // 5, 6, 7
}

TEST(LocalReorderTest, KeepsOrderWhenReorderWouldCostMoreOverall) {
  // A solver that returns a worse path must not be accepted.
  Line line{{1, 2, 3}};
  const auto seg = Segs({0, 0, 0});
  auto clusters = Remap({0, 1, 2}, seg);
  const PathSolver bad = [](int n, const std::function<double(int, int)>&) {
    std::vector<int> p{0};
    for (int i = n - 1; i >= 1; --i) p.push_back(i);
    return p;
  };
  clusters = LocalReorder(clusters, line, bad);
  EXPECT_EQ(clusters[0].members, (std::vector<int>{0, 1, 2}));
}

}  // namespace
}  // namespace vantage
