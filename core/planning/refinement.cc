#include "core/planning/refinement.h"

#include <algorithm>
#include <cstdlib>
#include <limits>

namespace vantage {

std::vector<ViewpointCluster> Remap(const std::vector<int>& order,
                                    const std::vector<SegmentId>& segment_of) {
  std::vector<ViewpointCluster> clusters;
  for (int v : order) {
    const SegmentId s = segment_of[static_cast<size_t>(v)];
    if (clusters.empty() || clusters.back().segment != s) clusters.push_back({s, {}});
    clusters.back().members.push_back(v);
  }
  return clusters;
}

std::vector<int> Flatten(const std::vector<ViewpointCluster>& clusters) {
  std::vector<int> order;
  for (const auto& c : clusters) order.insert(order.end(), c.members.begin(), c.members.end());
  return order;
}

namespace {

// Joins neighbouring clusters of the same segment.
std::vector<ViewpointCluster> Rejoin(std::vector<ViewpointCluster> clusters) {
  std::vector<ViewpointCluster> out;
  for (auto& c : clusters) {
    if (c.members.empty()) continue;
    if (!out.empty() && out.back().segment == c.segment) {
      out.back().members.insert(out.back().members.end(), c.members.begin(), c.members.end());
    } else {
      out.push_back(std::move(c));
    }
  }
  return out;
}

}  // namespace

std::vector<ViewpointCluster> MergeOutliers(std::vector<ViewpointCluster> clusters, int tau,
                                            const std::function<double(int, int)>& distance,
                                            double max_distance) {
  bool changed = true;
  while (changed) {
    changed = false;
    for (size_t i = 0; i < clusters.size(); ++i) {
      if (static_cast<int>(clusters[i].members.size()) >= tau) continue;
      double best = std::numeric_limits<double>::infinity();
      size_t best_j = clusters.size();
      bool best_front = false;
      for (size_t j = 0; j < clusters.size(); ++j) {
        if (j == i || clusters[j].segment != clusters[i].segment) continue;
        const auto& target = clusters[j].members;
        double to_front = std::numeric_limits<double>::infinity(), to_back = to_front;
        for (int m : clusters[i].members) {
          to_front = std::min(to_front, distance(m, target.front()));
          to_back = std::min(to_back, distance(m, target.back()));
        }
        const double d = std::min(to_front, to_back);
        const auto gap = [&](size_t k) { return std::labs(long(k) - long(i)); };
        if (d < best || (d == best && best_j < clusters.size() && gap(j) < gap(best_j))) {
          best = d;
          best_j = j;
          best_front = to_front < to_back;
        }
      }
      if (best_j == clusters.size() || best > max_distance) continue;
      auto& target = clusters[best_j].members;
      const auto& moving = clusters[i].members;
      if (best_front) {
        target.insert(target.begin(), moving.begin(), moving.end());
      } else {
        target.insert(target.end(), moving.begin(), moving.end());
      }
      clusters[i].members.clear();
      clusters = Rejoin(std::move(clusters));
      changed = true;
      break;
    }
  }
  return clusters;
}

std::vector<ViewpointCluster> LocalReorder(std::vector<ViewpointCluster> clusters,
                                           const std::function<double(int, int)>& cost,
                                           const PathSolver& solve_path) {
  int entry = -1;
  for (size_t c = 0; c < clusters.size(); ++c) {
    auto& members = clusters[c].members;
    const int next = c + 1 < clusters.size() ? clusters[c + 1].members.front() : -2;
    auto path_cost = [&](const std::vector<int>& order) {
      double total = 0.0;
      int prev = entry;
      for (int v : order) {
        total += cost(prev, v);
        prev = v;
      }
      if (next != -2) total += cost(prev, next);
      return total;
    };
    if (members.size() >= 2) {
      // Local problem: node 0 is the entry, nodes 1..m the members.
      const int m = static_cast<int>(members.size());
      auto local = [&](int a, int b) {
        const int va = a == 0 ? entry : members[static_cast<size_t>(a - 1)];
        const int vb = b == 0 ? entry : members[static_cast<size_t>(b - 1)];
        return cost(va, vb);
      };
      const std::vector<int> path = solve_path(m + 1, local);
      std::vector<int> candidate;
      for (size_t k = 1; k < path.size(); ++k)
        candidate.push_back(members[static_cast<size_t>(path[k] - 1)]);
      if (candidate.size() == members.size() && path_cost(candidate) < path_cost(members) - 1e-9) {
        members = std::move(candidate);
      }
    }
    entry = members.back();
  }
  return clusters;
}

}  // namespace vantage
