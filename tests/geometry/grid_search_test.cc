#include "core/geometry/grid_search.h"

#include <gtest/gtest.h>

namespace vantage {
namespace {

// A 4 x 2 x 0.3 m slab world at 0.1 m with a wall at x = 2 from y = 0 to y = 1.6, leaving a
// gap at y > 1.6. The outer layer of cells is the geofence (never flyable), so the flyable
// slab is the middle layer z = 1.
FlightGraph WallWorld() {
  VoxelLattice lat({0, 0, 0}, 0.1, {40, 20, 3});
  std::vector<uint8_t> fly(static_cast<size_t>(lat.cell_count()), 1);
  for (int y = 0; y < 16; ++y)
    for (int z = 0; z < 3; ++z) fly[static_cast<size_t>(lat.Linear({20, y, z}))] = 0;
  return FlightGraph(lat, std::move(fly));
}

TEST(FlightGraphTest, ShortestPathGoesAroundWall) {
  const FlightGraph g = WallWorld();
  const auto path = g.ShortestPath({5, 2, 1}, {35, 2, 1});
  ASSERT_FALSE(path.empty());
  bool through_gap = false;
  for (const auto& c : path) {
    EXPECT_TRUE(g.IsFlyable(c));
    if (c.x() == 20) through_gap = c.y() >= 16;
  }
  EXPECT_TRUE(through_gap);
  const auto poly =
      g.Shortcut(path, g.lattice().CenterOf({5, 2, 1}), g.lattice().CenterOf({35, 2, 1}));
  double len = 0;
  for (size_t i = 1; i < poly.size(); ++i) {
    EXPECT_TRUE(g.SegmentIsFlyable(poly[i - 1], poly[i]));
    len += (poly[i] - poly[i - 1]).norm();
  }
  // Around the wall end at (2.0, 1.6): at least the two straight legs.
  EXPECT_GT(len, 2 * std::hypot(1.5, 1.4) - 0.05);
  EXPECT_LT(len, 2 * std::hypot(1.5, 1.4) + 0.4);
}

TEST(FlightGraphTest, NoPathThroughClosedWall) {
  VoxelLattice lat({0, 0, 0}, 0.1, {10, 5, 3});
  std::vector<uint8_t> fly(static_cast<size_t>(lat.cell_count()), 1);
  for (int y = 0; y < 5; ++y)
    for (int z = 0; z < 3; ++z) fly[static_cast<size_t>(lat.Linear({5, y, z}))] = 0;
  const FlightGraph g(lat, fly);
  EXPECT_TRUE(g.ShortestPath({1, 1, 1}, {8, 1, 1}).empty());
  const auto labels = g.ComponentLabels();
  EXPECT_NE(labels[static_cast<size_t>(lat.Linear({1, 1, 1}))],
            labels[static_cast<size_t>(lat.Linear({8, 1, 1}))]);
  EXPECT_EQ(labels[static_cast<size_t>(lat.Linear({5, 1, 1}))], -1);
  // The geofence layer is not flyable even where the input said so.
  EXPECT_EQ(labels[static_cast<size_t>(lat.Linear({0, 1, 1}))], -1);
  EXPECT_FALSE(g.SegmentIsFlyable({0.15, 0.15, 0.15}, {0.85, 0.15, 0.15}));
}

TEST(FlightGraphTest, NearestTargetsInPathOrder) {
  const FlightGraph g = WallWorld();
  // Target 0 just behind the wall (far by path), target 1 farther in the open, target 2 near.
  const std::vector<Eigen::Vector3i> targets{{22, 2, 1}, {10, 10, 1}, {7, 2, 1}};
  const auto index = g.IndexTargets(targets);
  FlightGraph::Scratch scratch;
  const auto found = g.NearestTargets({5, 2, 1}, index, 3, 100.0, &scratch);
  ASSERT_EQ(found.size(), 3u);
  EXPECT_EQ(found[0].first, 2);
  EXPECT_NEAR(found[0].second, 0.2, 1e-6);
  EXPECT_EQ(found[1].first, 1);
  EXPECT_EQ(found[2].first, 0);
  EXPECT_GT(found[2].second, 3.0);  // around the wall, not the 1.7 m straight line
  // A length cap stops the search early; the scratch buffers are reusable.
  const auto near = g.NearestTargets({5, 2, 1}, index, 3, 1.0, &scratch);
  ASSERT_EQ(near.size(), 1u);
  EXPECT_EQ(near[0].first, 2);
}

// The one search engine: entries pop lowest priority first, the lower node first on a tie,
// stale entries are skipped without expansion and kStop ends the search at once.
TEST(BestFirstSearchTest, PopsByPriorityThenNodeSkipsAndStops) {
  // A line of nodes 0..5 from node 2: each node pushes its neighbours at its own priority +
  // the step, so 1 and 3 tie (popped 1 first), and node 4 is pushed twice (the second entry,
  // from 3 via a shortcut, is cheaper; the first one becomes stale).
  std::vector<double> best(6, 1e9);
  best[2] = 0.0;
  std::vector<int64_t> order;
  int expanded = 0;
  BestFirstSearch(
      2, 0.0,
      [&](double priority, int64_t node) {
        if (priority > best[static_cast<size_t>(node)]) return SearchStep::kSkip;
        order.push_back(node);
        if (node == 5) return SearchStep::kStop;
        return SearchStep::kExpand;
      },
      [&](int64_t node, const auto& push) {
        ++expanded;
        auto relax = [&](int64_t to, double step) {
          if (to < 0 || to > 5) return;
          const double c = best[static_cast<size_t>(node)] + step;
          if (c < best[static_cast<size_t>(to)]) {
            best[static_cast<size_t>(to)] = c;
            push(c, to);
          }
        };
        relax(node - 1, 1.0);
        relax(node + 1, 1.0);
        if (node == 2) relax(4, 3.0);  // A dear way to 4, beaten by 2 -> 3 -> 4 (cost 2).
      });
  EXPECT_EQ(order, (std::vector<int64_t>{2, 1, 3, 0, 4, 5}));
  // The stale entry for 4 (cost 3) ties with 5 and pops first, and is skipped; node 5 stops
  // the search before it is expanded.
  EXPECT_EQ(expanded, 5);
  EXPECT_DOUBLE_EQ(best[4], 2.0);
  EXPECT_DOUBLE_EQ(best[5], 3.0);
}

}  // namespace
}  // namespace vantage
