#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "core/geometry/voxel_grid.h"

namespace vantage {

/// What a best-first search does with an entry it has popped (BestFirstSearch).
enum class SearchStep {
  kSkip,    ///< A stale entry (the node was reached more cheaply since): pop the next one.
  kExpand,  ///< Hand the node to `expand` to push its neighbours.
  kStop,    ///< End the search (the goal is reached, or a budget is spent).
};

/// The project's one best-first grid search: Dijkstra, or A* with the heuristic in the
/// priority. A min-heap of (priority, node) entries, the lower node first on equal priorities;
/// `visit(priority, node)` says what to do with each entry popped, and `expand(node, push)`
/// pushes the node's neighbours through `push(priority, node)`. The costs, the parents, the
/// admission predicate and the stale-entry tolerance stay with the caller: the flight graph's
/// searches (below), the executor's guide search and the refuge search keep their own
/// arithmetic and share the frontier and its order. The frontier is a binary heap, the same as
/// std::priority_queue with std::greater, so that entries pop in the same order as there.
template <typename Visit, typename Expand>
void BestFirstSearch(int64_t start, double start_priority, Visit&& visit, Expand&& expand) {
  using Entry = std::pair<double, int64_t>;
  std::vector<Entry> open;
  const auto push = [&open](double priority, int64_t node) {
    open.emplace_back(priority, node);
    std::push_heap(open.begin(), open.end(), std::greater<Entry>());
  };
  push(start_priority, start);
  while (!open.empty()) {
    std::pop_heap(open.begin(), open.end(), std::greater<Entry>());
    const Entry top = open.back();
    open.pop_back();
    const SearchStep step = visit(top.first, top.second);
    if (step == SearchStep::kStop) return;
    if (step == SearchStep::kExpand) expand(top.second, push);
  }
}

/// The cells a vehicle centre may occupy (clear of obstacles by the required clearance and
/// inside the altitude band and geofence), with searches over them. 26-connected; a move
/// costs its Euclidean length.
class FlightGraph {
 public:
  FlightGraph(const VoxelLattice& lattice, std::vector<uint8_t> flyable);

  const VoxelLattice& lattice() const { return lattice_; }
  bool IsFlyable(const Eigen::Vector3i& c) const {
    return lattice_.Contains(c) && flyable_[static_cast<size_t>(lattice_.Linear(c))] != 0;
  }
  bool IsFlyable(const Eigen::Vector3d& p_W) const { return IsFlyable(lattice_.CellOf(p_W)); }
  int64_t FlyableCount() const;

  /// Labels the 26-connected components of the flyable cells: label >= 0 for flyable cells
  /// (numbered in order of their lowest linear index), -1 otherwise.
  std::vector<int32_t> ComponentLabels() const;

  /// A* between two flyable cells. Empty when no path exists or an end is not flyable.
  std::vector<Eigen::Vector3i> ShortestPath(const Eigen::Vector3i& from,
                                            const Eigen::Vector3i& to) const;

  /// True when every point of the segment, sampled at a quarter cell, lies in a flyable cell.
  bool SegmentIsFlyable(const Eigen::Vector3d& a_W, const Eigen::Vector3d& b_W) const;

  /// Turns a cell path into a shorter polyline by greedy line-of-sight shortcuts. The end
  /// points are replaced by `from_W` and `to_W` (which must see their neighbouring path
  /// cells). The result is never longer than the cell path.
  std::vector<Eigen::Vector3d> Shortcut(const std::vector<Eigen::Vector3i>& cells,
                                        const Eigen::Vector3d& from_W,
                                        const Eigen::Vector3d& to_W) const;

  /// Dijkstra from `source` over flyable cells; reports the first `k` distinct targets it
  /// settles (as (target id, path length in metres)) within `max_length_m`. `targets_by_cell`
  /// maps a linear cell index to a target id via `TargetIndex`. Thread-safe when each thread
  /// passes its own `scratch`.
  struct TargetIndex {
    std::vector<int32_t> first;  ///< Per cell: first target id in the cell, or -1.
    std::vector<int32_t> next;   ///< Per target: next target in the same cell, or -1.
  };
  struct Scratch {
    std::vector<float> dist;
    std::vector<uint32_t> stamp;
    uint32_t current = 0;
  };
  TargetIndex IndexTargets(const std::vector<Eigen::Vector3i>& target_cells) const;
  std::vector<std::pair<int32_t, double>> NearestTargets(const Eigen::Vector3i& source,
                                                         const TargetIndex& targets, int k,
                                                         double max_length_m,
                                                         Scratch* scratch) const;

 private:
  VoxelLattice lattice_;
  std::vector<uint8_t> flyable_;
  std::vector<int64_t> neighbour_offsets_;
};

}  // namespace vantage
