#include "core/common/typed_id.h"

#include <type_traits>
#include <unordered_set>

#include <gtest/gtest.h>

namespace vantage {
namespace {

TEST(TypedIdTest, DefaultIsInvalid) {
  EXPECT_FALSE(ViewpointId().is_valid());
  EXPECT_TRUE(ViewpointId(0).is_valid());
}

TEST(TypedIdTest, DistinctTagsDoNotConvert) {
  static_assert(!std::is_convertible_v<SegmentId, ViewpointId>);
  static_assert(!std::is_convertible_v<int, ViewpointId>);
  EXPECT_EQ(SegmentId(3), SegmentId(3));
  EXPECT_LT(SegmentId(2), SegmentId(3));
}

TEST(TypedIdTest, Hashable) {
  std::unordered_set<ViewpointId> ids{ViewpointId(1), ViewpointId(2), ViewpointId(1)};
  EXPECT_EQ(ids.size(), 2u);
}

}  // namespace
}  // namespace vantage
