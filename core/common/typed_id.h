#pragma once

#include <cstdint>
#include <functional>
#include <ostream>

namespace vantage {

/// A strongly typed integer identifier. Two IDs of different tags do not convert into each
/// other, so a `SegmentId` can never be passed where a `ViewpointId` is expected.
/// A default-constructed ID is invalid (value -1).
template <typename Tag>
class TypedId {
 public:
  constexpr TypedId() = default;
  constexpr explicit TypedId(int32_t value) : value_(value) {}

  constexpr int32_t value() const { return value_; }
  constexpr bool is_valid() const { return value_ >= 0; }

  friend constexpr bool operator==(TypedId a, TypedId b) { return a.value_ == b.value_; }
  friend constexpr bool operator!=(TypedId a, TypedId b) { return a.value_ != b.value_; }
  friend constexpr bool operator<(TypedId a, TypedId b) { return a.value_ < b.value_; }
  friend std::ostream& operator<<(std::ostream& os, TypedId id) { return os << id.value_; }

 private:
  int32_t value_ = -1;
};

using ViewpointId = TypedId<struct ViewpointIdTag>;
using SegmentId = TypedId<struct SegmentIdTag>;
using ClusterId = TypedId<struct ClusterIdTag>;

}  // namespace vantage

template <typename Tag>
struct std::hash<vantage::TypedId<Tag>> {
  size_t operator()(vantage::TypedId<Tag> id) const noexcept {
    return std::hash<int32_t>()(id.value());
  }
};
