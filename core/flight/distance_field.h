#pragma once

#include <Eigen/Core>

namespace vantage {

/// Distance to the nearest occupied space, as seen by the trajectory optimizers.
/// The occupancy map implements it; tests implement it analytically.
class DistanceField {
 public:
  virtual ~DistanceField() = default;
  /// Euclidean distance from p_W to the nearest obstacle, metres, capped at some maximum
  /// (implementations document theirs). Where `grad_W` is non-null it receives the gradient
  /// of the distance with respect to p_W (unit length where defined, zero where flat).
  /// Never returns NaN; points outside the mapped volume count as free at the cap distance
  /// unless the implementation says otherwise.
  virtual double Distance(const Eigen::Vector3d& p_W, Eigen::Vector3d* grad_W) const = 0;
};

}  // namespace vantage
