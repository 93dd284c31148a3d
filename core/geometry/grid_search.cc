#include "core/geometry/grid_search.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

namespace vantage {
namespace {

struct Move {
  Eigen::Vector3i delta;
  double length;  // in cells
};

const std::vector<Move>& Moves() {
  static const std::vector<Move> moves = [] {
    std::vector<Move> m;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          m.push_back(
              {Eigen::Vector3i(dx, dy, dz), std::sqrt(double(dx * dx + dy * dy + dz * dz))});
        }
    return m;
  }();
  return moves;
}

}  // namespace

FlightGraph::FlightGraph(const VoxelLattice& lattice, std::vector<uint8_t> flyable)
    : lattice_(lattice), flyable_(std::move(flyable)) {
  // The outermost layer of cells is never flyable, so that every neighbour of a flyable cell
  // lies inside the lattice and searches can step by precomputed linear offsets.
  const Eigen::Vector3i d = lattice_.dims();
  for (int64_t i = 0; i < lattice_.cell_count(); ++i) {
    const Eigen::Vector3i c = lattice_.Unlinear(i);
    if (c.x() == 0 || c.y() == 0 || c.z() == 0 || c.x() == d.x() - 1 || c.y() == d.y() - 1 ||
        c.z() == d.z() - 1) {
      flyable_[static_cast<size_t>(i)] = 0;
    }
  }
  for (const Move& m : Moves()) neighbour_offsets_.push_back(lattice_.Linear(m.delta));
}

int64_t FlightGraph::FlyableCount() const {
  return std::count(flyable_.begin(), flyable_.end(), uint8_t{1});
}

std::vector<int32_t> FlightGraph::ComponentLabels() const {
  const int64_t n = lattice_.cell_count();
  std::vector<int32_t> label(static_cast<size_t>(n), -1);
  int32_t next_label = 0;
  std::vector<int64_t> stack;
  for (int64_t start = 0; start < n; ++start) {
    if (!flyable_[static_cast<size_t>(start)] || label[static_cast<size_t>(start)] >= 0) continue;
    label[static_cast<size_t>(start)] = next_label;
    stack.push_back(start);
    while (!stack.empty()) {
      const int64_t cur = stack.back();
      stack.pop_back();
      for (int64_t off : neighbour_offsets_) {
        const int64_t li = cur + off;
        if (!flyable_[static_cast<size_t>(li)] || label[static_cast<size_t>(li)] >= 0) continue;
        label[static_cast<size_t>(li)] = next_label;
        stack.push_back(li);
      }
    }
    ++next_label;
  }
  return label;
}

std::vector<Eigen::Vector3i> FlightGraph::ShortestPath(const Eigen::Vector3i& from,
                                                       const Eigen::Vector3i& to) const {
  if (!IsFlyable(from) || !IsFlyable(to)) return {};
  if (from == to) return {from};
  const int64_t goal = lattice_.Linear(to);
  const int64_t start = lattice_.Linear(from);
  // Dense per-thread bookkeeping, reset lazily through a stamp.
  struct AStarScratch {
    std::vector<float> g;
    std::vector<int64_t> parent;
    std::vector<uint32_t> stamp;
    uint32_t current = 0;
  };
  thread_local AStarScratch scratch;
  const size_t n = static_cast<size_t>(lattice_.cell_count());
  if (scratch.g.size() != n) {
    scratch.g.assign(n, 0.0f);
    scratch.parent.assign(n, -1);
    scratch.stamp.assign(n, 0);
    scratch.current = 0;
  }
  if (++scratch.current == 0) {
    std::fill(scratch.stamp.begin(), scratch.stamp.end(), 0);
    scratch.current = 1;
  }
  const uint32_t stamp = scratch.current;
  const Eigen::Vector3d goal_c = to.cast<double>();
  auto heuristic = [&](int64_t li) {
    return (lattice_.Unlinear(li).cast<double>() - goal_c).norm();
  };
  scratch.g[static_cast<size_t>(start)] = 0.0f;
  scratch.parent[static_cast<size_t>(start)] = -1;
  scratch.stamp[static_cast<size_t>(start)] = stamp;
  const auto& moves = Moves();
  bool reached = false;
  BestFirstSearch(
      start, heuristic(start),
      [&](double f, int64_t cur) {
        if (cur == goal) {
          reached = true;
          return SearchStep::kStop;
        }
        const double g = scratch.g[static_cast<size_t>(cur)];
        return f - heuristic(cur) > g + 1e-4 ? SearchStep::kSkip  // stale entry
                                             : SearchStep::kExpand;
      },
      [&](int64_t cur, const auto& push) {
        const double g = scratch.g[static_cast<size_t>(cur)];
        for (size_t k = 0; k < moves.size(); ++k) {
          const int64_t li = cur + neighbour_offsets_[k];
          const size_t ui = static_cast<size_t>(li);
          if (!flyable_[ui]) continue;
          const float ng = static_cast<float>(g + moves[k].length);
          if (scratch.stamp[ui] == stamp && scratch.g[ui] <= ng) continue;
          scratch.stamp[ui] = stamp;
          scratch.g[ui] = ng;
          scratch.parent[ui] = cur;
          push(ng + heuristic(li), li);
        }
      });
  if (!reached) return {};
  std::vector<Eigen::Vector3i> path;
  for (int64_t cur = goal; cur != -1; cur = scratch.parent[static_cast<size_t>(cur)])
    path.push_back(lattice_.Unlinear(cur));
  std::reverse(path.begin(), path.end());
  return path;
}

bool FlightGraph::SegmentIsFlyable(const Eigen::Vector3d& a_W, const Eigen::Vector3d& b_W) const {
  const double step = 0.25 * lattice_.resolution_m();
  const double length = (b_W - a_W).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(length / step)));
  for (int i = 0; i <= n; ++i) {
    if (!IsFlyable(Eigen::Vector3d(a_W + (b_W - a_W) * (double(i) / n)))) return false;
  }
  return true;
}

std::vector<Eigen::Vector3d> FlightGraph::Shortcut(const std::vector<Eigen::Vector3i>& cells,
                                                   const Eigen::Vector3d& from_W,
                                                   const Eigen::Vector3d& to_W) const {
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(cells.size() + 2);
  pts.push_back(from_W);
  for (const auto& c : cells) pts.push_back(lattice_.CenterOf(c));
  pts.push_back(to_W);
  std::vector<Eigen::Vector3d> out{pts.front()};
  size_t anchor = 0;
  while (anchor + 1 < pts.size()) {
    // Farthest point visible from the anchor; the next point is always reachable.
    size_t best = anchor + 1;
    for (size_t j = pts.size() - 1; j > anchor + 1; --j) {
      if (SegmentIsFlyable(pts[anchor], pts[j])) {
        best = j;
        break;
      }
    }
    out.push_back(pts[best]);
    anchor = best;
  }
  return out;
}

FlightGraph::TargetIndex FlightGraph::IndexTargets(
    const std::vector<Eigen::Vector3i>& target_cells) const {
  TargetIndex index;
  index.first.assign(static_cast<size_t>(lattice_.cell_count()), -1);
  index.next.assign(target_cells.size(), -1);
  // Insert in reverse so that each cell's list is in increasing target order.
  for (int32_t t = static_cast<int32_t>(target_cells.size()) - 1; t >= 0; --t) {
    if (!lattice_.Contains(target_cells[t])) continue;
    const size_t li = static_cast<size_t>(lattice_.Linear(target_cells[t]));
    index.next[t] = index.first[li];
    index.first[li] = t;
  }
  return index;
}

std::vector<std::pair<int32_t, double>> FlightGraph::NearestTargets(const Eigen::Vector3i& source,
                                                                    const TargetIndex& targets,
                                                                    int k, double max_length_m,
                                                                    Scratch* scratch) const {
  std::vector<std::pair<int32_t, double>> found;
  if (!IsFlyable(source) || k <= 0) return found;
  const size_t n = static_cast<size_t>(lattice_.cell_count());
  if (scratch->dist.size() != n) {
    scratch->dist.assign(n, 0.0f);
    scratch->stamp.assign(n, 0);
    scratch->current = 0;
  }
  if (++scratch->current == 0) {
    std::fill(scratch->stamp.begin(), scratch->stamp.end(), 0);
    scratch->current = 1;
  }
  const uint32_t stamp = scratch->current;
  const double res = lattice_.resolution_m();
  const double max_cells = max_length_m / res;
  const int64_t s = lattice_.Linear(source);
  scratch->dist[static_cast<size_t>(s)] = 0.0f;
  scratch->stamp[static_cast<size_t>(s)] = stamp;
  const auto& moves = Moves();
  BestFirstSearch(
      s, 0.0,
      [&](double d, int64_t cur) {
        const size_t ci = static_cast<size_t>(cur);
        // Exact test: `d` is the float that was pushed, so only stale entries are larger.
        if (d > double(scratch->dist[ci])) return SearchStep::kSkip;
        if (d > max_cells) return SearchStep::kStop;
        for (int32_t t = targets.first[ci]; t >= 0; t = targets.next[t]) {
          found.emplace_back(t, d * res);
          if (static_cast<int>(found.size()) >= k) return SearchStep::kStop;
        }
        return SearchStep::kExpand;
      },
      [&](int64_t cur, const auto& push) {
        const double d = double(scratch->dist[static_cast<size_t>(cur)]);
        for (size_t m = 0; m < moves.size(); ++m) {
          const size_t li = static_cast<size_t>(cur + neighbour_offsets_[m]);
          if (!flyable_[li]) continue;
          const float nd = static_cast<float>(d + moves[m].length);
          if (scratch->stamp[li] == stamp && scratch->dist[li] <= nd) continue;
          scratch->stamp[li] = stamp;
          scratch->dist[li] = nd;
          push(nd, static_cast<int64_t>(li));
        }
      });
  return found;
}

}  // namespace vantage
