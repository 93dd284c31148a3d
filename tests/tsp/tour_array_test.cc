#include "core/tsp/tour_array.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <set>
#include <utility>
#include <vector>

namespace vantage {
namespace tsp_internal {
namespace {

std::vector<int> CycleFrom(const TourArray& t, int city) {
  std::vector<int> out;
  int c = city;
  for (int k = 0; k < t.size(); ++k, c = t.Next(c)) out.push_back(c);
  return out;
}

std::set<std::pair<int, int>> UndirectedEdges(const std::vector<int>& cycle) {
  std::set<std::pair<int, int>> edges;
  const int n = static_cast<int>(cycle.size());
  for (int p = 0; p < n; ++p) {
    const int a = cycle[p];
    const int b = cycle[(p + 1) % n];
    edges.insert({std::min(a, b), std::max(a, b)});
  }
  return edges;
}

TEST(TourArrayTest, NavigationAndOffsets) {
  TourArray t;
  t.Assign({3, 1, 4, 0, 2});
  EXPECT_EQ(t.Next(3), 1);
  EXPECT_EQ(t.Next(2), 3);
  EXPECT_EQ(t.Prev(3), 2);
  EXPECT_EQ(t.Offset(4, 3), 3);
  EXPECT_EQ(t.Offset(3, 3), 0);
  EXPECT_EQ(t.PosOf(0), 3);
  EXPECT_EQ(t.CityAt(2), 4);
}

TEST(TourArrayTest, ReversePathMatchesReferenceAndRollsBack) {
  std::mt19937 rng(1);
  const int n = 37;
  std::vector<int> start(n);
  std::iota(start.begin(), start.end(), 0);
  std::shuffle(start.begin(), start.end(), rng);
  TourArray t;
  t.Assign(start);
  for (int trial = 0; trial < 300; ++trial) {
    const int from = static_cast<int>(rng() % n);
    const int to = static_cast<int>(rng() % n);
    // Reference: reverse the path from..to in the cycle read from `from`.
    std::vector<int> expected = CycleFrom(t, from);
    const int len = t.Offset(from, to) + 1;
    std::reverse(expected.begin(), expected.begin() + len);
    t.ReversePath(from, to);
    EXPECT_EQ(UndirectedEdges(CycleFrom(t, 0)), UndirectedEdges(expected));
  }
  t.RollBack(0);
  EXPECT_EQ(t.order(), start);
}

TEST(TourArrayTest, SwapSegmentsMatchesReferenceAndRollsBack) {
  std::mt19937 rng(2);
  const int n = 41;
  std::vector<int> start(n);
  std::iota(start.begin(), start.end(), 0);
  std::shuffle(start.begin(), start.end(), rng);
  TourArray t;
  t.Assign(start);
  for (int trial = 0; trial < 300; ++trial) {
    const int a = static_cast<int>(rng() % n);
    // Pick offsets 1 <= ob < oc <= n - 1 of b and c after a.
    const int ob = 1 + static_cast<int>(rng() % (n - 2));
    const int oc = ob + 1 + static_cast<int>(rng() % (n - 1 - ob));
    std::vector<int> cycle = CycleFrom(t, a);  // a, a' .. b, b' .. c, c' ..
    const int b = cycle[ob];
    const int c = cycle[oc];
    std::vector<int> expected = {a};
    expected.insert(expected.end(), cycle.begin() + ob + 1, cycle.begin() + oc + 1);
    expected.insert(expected.end(), cycle.begin() + 1, cycle.begin() + ob + 1);
    expected.insert(expected.end(), cycle.begin() + oc + 1, cycle.end());
    t.SwapSegments(a, b, c);
    EXPECT_EQ(CycleFrom(t, a), expected) << "trial " << trial;
  }
  const size_t mark = t.Mark();
  const std::vector<int> before = t.order();
  t.SwapSegments(t.CityAt(0), t.CityAt(5), t.CityAt(20));
  t.ReversePath(t.CityAt(3), t.CityAt(30));
  t.RollBack(mark);
  EXPECT_EQ(t.order(), before);
  t.RollBack(0);
  EXPECT_EQ(t.order(), start);
}

}  // namespace
}  // namespace tsp_internal
}  // namespace vantage
