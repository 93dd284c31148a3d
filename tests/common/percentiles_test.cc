#include "core/common/percentiles.h"

#include <vector>

#include <gtest/gtest.h>

namespace vantage {
namespace {

TEST(PercentilesTest, NearestRankOnASmallSample) {
  const std::vector<double> v = {5.0, 1.0, 4.0, 2.0, 3.0};
  EXPECT_EQ(NearestRankPercentile(v, 0.5), 3.0);
  EXPECT_EQ(NearestRankPercentile(v, 0.2), 1.0);
  EXPECT_EQ(NearestRankPercentile(v, 0.21), 2.0);
  EXPECT_EQ(NearestRankPercentile(v, 0.99), 5.0);
  EXPECT_EQ(NearestRankPercentile(v, 0.0), 1.0);
  EXPECT_EQ(NearestRankPercentile(v, 1.0), 5.0);
  EXPECT_EQ(NearestRankPercentile(v, 7.0), 5.0);  // Clamped.
}

TEST(PercentilesTest, TheMedianOfAnEvenCountIsTheLowerMiddleValue) {
  EXPECT_EQ(NearestRankPercentile({4.0, 1.0, 3.0, 2.0}, 0.5), 2.0);
}

TEST(PercentilesTest, P99OfAHundredIsTheNinetyNinthValue) {
  std::vector<double> v;
  for (int i = 100; i >= 1; --i) v.push_back(i);
  const std::vector<double> q = NearestRankPercentiles(v, {0.5, 0.99, 1.0});
  EXPECT_EQ(q[0], 50.0);
  EXPECT_EQ(q[1], 99.0);
  EXPECT_EQ(q[2], 100.0);
}

TEST(PercentilesTest, EmptyGivesZeros) {
  EXPECT_EQ(NearestRankPercentile({}, 0.5), 0.0);
  EXPECT_EQ(NearestRankPercentiles({}, {0.5, 0.9}), std::vector<double>({0.0, 0.0}));
}

}  // namespace
}  // namespace vantage
