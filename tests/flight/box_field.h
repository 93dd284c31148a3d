#pragma once
// An analytic distance field for the flight tests: a union of axis-aligned boxes.

#include <algorithm>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "core/flight/distance_field.h"

namespace vantage::testing {

/// Exact distance to a union of axis-aligned boxes (0 inside), capped at 5 m. The gradient is
/// zero unless `with_gradient` (then: away from the nearest box, zero inside and at the cap).
class BoxField final : public DistanceField {
 public:
  explicit BoxField(bool with_gradient = false) : with_gradient_(with_gradient) {}
  void Add(const Eigen::Vector3d& min, const Eigen::Vector3d& max) { boxes_.push_back({min, max}); }
  double Distance(const Eigen::Vector3d& p_W, Eigen::Vector3d* grad_W) const override {
    double best = 5.0;
    Eigen::Vector3d grad = Eigen::Vector3d::Zero();
    for (const auto& [min, max] : boxes_) {
      const Eigen::Vector3d q = p_W.cwiseMax(min).cwiseMin(max);
      const double d = (p_W - q).norm();
      if (d < best) {
        best = d;
        grad = d > 0.0 ? Eigen::Vector3d((p_W - q) / d) : Eigen::Vector3d::Zero();
      }
    }
    if (grad_W != nullptr) {
      if (with_gradient_) {
        *grad_W = grad;
      } else {
        grad_W->setZero();
      }
    }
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
  bool with_gradient_ = false;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> boxes_;
};

}  // namespace vantage::testing
