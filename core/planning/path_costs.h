#pragma once

#include <vector>

#include <Eigen/Core>

#include "core/common/progress.h"
#include "core/common/status.h"
#include "core/planning/free_space.h"
#include "core/planning/planner_options.h"
#include "core/tsp/tsp_solver.h"

namespace vantage {

/// Travel lengths between all pairs of `nodes_W` (all reachable), metres.
///
/// Geodesic: from every node a bounded Dijkstra over the flight graph settles its
/// `neighbours` nearest nodes by path length; those exact lengths form a sparse graph, which is
/// made connected by linking each stray component to its nearest node outside it, and the
/// remaining pairs take the shortest route through that graph. A route through the graph is
/// itself collision-free, so no cost ever corresponds to a straight line through a wall.
/// Straight-line: Euclidean distances, walls ignored (the baseline). `progress` may be null.
Status ComputePathLengths(const FreeSpace& space, const std::vector<Eigen::Vector3d>& nodes_W,
                          CostModel model, int neighbours, ProgressSink* progress,
                          CostMatrix* lengths_m);

/// TSP costs in seconds: max(length / max_speed, |delta yaw| / max_yaw_rate).
CostMatrix TravelTimeCosts(const CostMatrix& lengths_m, const std::vector<double>& yaw_rad,
                           double max_speed_mps, double max_yaw_rate_radps);

}  // namespace vantage
