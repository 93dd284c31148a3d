#pragma once

#include <functional>
#include <vector>

#include "core/common/typed_id.h"

namespace vantage {

/// A run of consecutive viewpoints of one segment in the flight order. `members` are
/// indices into the caller's viewpoint list, in flight order.
struct ViewpointCluster {
  SegmentId segment;
  std::vector<int> members;
};

/// Alg. 1 line 8: groups a flight order into clusters of consecutive viewpoints of the same
/// segment. `segment_of[i]` is the segment of viewpoint i.
std::vector<ViewpointCluster> Remap(const std::vector<int>& order,
                                    const std::vector<SegmentId>& segment_of);

/// The order the clusters spell out.
std::vector<int> Flatten(const std::vector<ViewpointCluster>& clusters);

/// Alg. 1 lines 9-14, one pass at threshold `tau`: every cluster with fewer than `tau`
/// members is an outlier. It moves into the nearest other cluster of the same segment
/// (nearest: the smallest distance from any outlier member to that cluster's first or last
/// member; ties go to the cluster closer in sequence, then the earlier one), joining at the
/// end it is nearest to, provided that distance is at most `max_distance`. Removing the
/// outlier can make two clusters of one segment adjacent; they are then joined, so the
/// result is again a valid Remap of its flattened order. Outliers with no same-segment
/// cluster within reach stay where they are. Repeats until no outlier can move.
std::vector<ViewpointCluster> MergeOutliers(std::vector<ViewpointCluster> clusters, int tau,
                                            const std::function<double(int, int)>& distance,
                                            double max_distance);

/// Alg. 1 line 15: reorders the members inside each cluster, keeping the order of the
/// clusters. Each cluster becomes an open path that starts next to the previous cluster's
/// exit (`entry` for the first one); a new order is kept only when it does not raise the
/// cost of the cluster plus the link into the next cluster. `cost(a, b)` takes viewpoint
/// indices, and `entry` as a = -1. `solve_path(matrix_size, cost, start)` returns an open
/// path order over 0..matrix_size-1 beginning at `start`.
using PathSolver = std::function<std::vector<int>(int, const std::function<double(int, int)>&)>;
std::vector<ViewpointCluster> LocalReorder(std::vector<ViewpointCluster> clusters,
                                           const std::function<double(int, int)>& cost,
                                           const PathSolver& solve_path);

}  // namespace vantage
