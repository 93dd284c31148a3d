#pragma once
// An analytic distance field for the flight tests: a union of axis-aligned boxes.

#include <algorithm>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "core/flight/distance_field.h"

namespace vantage::testing {

/// Exact distance to a union of axis-aligned boxes (0 inside), capped at 5 m; no gradient.
class BoxField final : public DistanceField {
 public:
  void Add(const Eigen::Vector3d& min, const Eigen::Vector3d& max) { boxes_.push_back({min, max}); }
  double Distance(const Eigen::Vector3d& p_W, Eigen::Vector3d* grad_W) const override {
    double best = 5.0;
    for (const auto& [min, max] : boxes_) {
      best = std::min(best, (min - p_W).cwiseMax(p_W - max).cwiseMax(0.0).norm());
    }
    if (grad_W != nullptr) grad_W->setZero();
    return best;
  }
  /// Whether the segment a-b stays out of every box (sampled every 2 cm).
  bool LineOfSight(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
    const int n = std::max(1, static_cast<int>((b - a).norm() / 0.02));
    for (int k = 0; k <= n; ++k) {
      if (Distance(a + (b - a) * (static_cast<double>(k) / n), nullptr) <= 0.0) return false;
    }
    return true;
  }

 private:
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> boxes_;
};

}  // namespace vantage::testing
