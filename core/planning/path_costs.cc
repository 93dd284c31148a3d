#include "core/planning/path_costs.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <queue>
#include <thread>

#include "core/common/angles.h"
#include "core/geometry/camera_view.h"

namespace vantage {
namespace {

struct Edge {
  int to;
  double length;
};

int Find(std::vector<int>& parent, int x) {
  while (parent[static_cast<size_t>(x)] != x) {
    parent[static_cast<size_t>(x)] = parent[static_cast<size_t>(parent[static_cast<size_t>(x)])];
    x = parent[static_cast<size_t>(x)];
  }
  return x;
}

void AddEdge(std::vector<std::vector<Edge>>& adj, int a, int b, double len) {
  for (Edge& e : adj[static_cast<size_t>(a)]) {
    if (e.to == b) {
      e.length = std::min(e.length, len);
      for (Edge& f : adj[static_cast<size_t>(b)])
        if (f.to == a) f.length = e.length;
      return;
    }
  }
  adj[static_cast<size_t>(a)].push_back({b, len});
  adj[static_cast<size_t>(b)].push_back({a, len});
}

}  // namespace

Status ComputePathLengths(const FreeSpace& space, const std::vector<Eigen::Vector3d>& nodes_W,
                          CostModel model, int neighbours, ProgressSink* progress,
                          CostMatrix* lengths_m) {
  const int n = static_cast<int>(nodes_W.size());
  *lengths_m = CostMatrix(n);
  if (model == CostModel::kStraightLine) {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) lengths_m->at(i, j) = (nodes_W[i] - nodes_W[j]).norm();
    return Status::Ok();
  }
  NullProgress quiet;
  if (progress == nullptr) progress = &quiet;
  const FlightGraph& graph = space.graph();
  std::vector<Eigen::Vector3i> cells(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    cells[static_cast<size_t>(i)] = graph.lattice().CellOf(nodes_W[static_cast<size_t>(i)]);
    if (!graph.IsFlyable(cells[static_cast<size_t>(i)]))
      return Status(StatusCode::kInternal, "cost node " + std::to_string(i) + " is not flyable");
  }
  const FlightGraph::TargetIndex index = graph.IndexTargets(cells);
  progress->BeginStage("path costs", n);
  // 1. Lengths to the nearest nodes (2 threads; each node's result is independent).
  std::vector<std::vector<std::pair<int32_t, double>>> near(static_cast<size_t>(n));
  const int k = std::min(n, neighbours + 1);
  std::atomic<int64_t> done{0};
  // A pair whose straight segment lies in flyable space needs no search: the segment is its
  // shortest path. Only a node with a blocked pair among its Euclidean-nearest neighbours runs
  // the bounded Dijkstra that settles its nearest nodes by path length.
  std::vector<std::vector<std::pair<int32_t, double>>> visible(static_cast<size_t>(n));
  auto work = [&](int t, int threads) {
    FlightGraph::Scratch scratch;
    std::vector<std::pair<double, int>> by_distance;
    for (int i = t; i < n; i += threads) {
      by_distance.clear();
      for (int j = 0; j < n; ++j) {
        if (j != i)
          by_distance.emplace_back(
              (nodes_W[static_cast<size_t>(i)] - nodes_W[static_cast<size_t>(j)]).squaredNorm(), j);
      }
      const size_t kk = std::min<size_t>(static_cast<size_t>(k - 1), by_distance.size());
      std::partial_sort(by_distance.begin(), by_distance.begin() + static_cast<std::ptrdiff_t>(kk),
                        by_distance.end());
      bool all_visible = true;
      for (size_t c = 0; c < kk; ++c) {
        const int j = by_distance[c].second;
        if (graph.SegmentIsFlyable(nodes_W[static_cast<size_t>(i)],
                                   nodes_W[static_cast<size_t>(j)])) {
          visible[static_cast<size_t>(i)].emplace_back(j, std::sqrt(by_distance[c].first));
        } else {
          all_visible = false;
        }
      }
      // Some neighbour is behind a wall: settle the nearest nodes by path length instead.
      if (!all_visible) {
        near[static_cast<size_t>(i)] =
            graph.NearestTargets(cells[static_cast<size_t>(i)], index, k,
                                 std::numeric_limits<double>::infinity(), &scratch);
      }
      const int64_t d = ++done;
      if (t == 0 && d % 64 == 0) progress->Update(d);
    }
  };
  {
    std::thread other(work, 1, 2);
    work(0, 2);
    other.join();
  }
  std::vector<std::vector<Edge>> adj(static_cast<size_t>(n));
  auto edge_length = [&](int a, int b, double grid_len) {
    return std::max(grid_len,
                    (nodes_W[static_cast<size_t>(a)] - nodes_W[static_cast<size_t>(b)]).norm());
  };
  for (int i = 0; i < n; ++i) {
    for (const auto& [j, len] : visible[static_cast<size_t>(i)]) AddEdge(adj, i, j, len);
    for (const auto& [j, len] : near[static_cast<size_t>(i)])
      if (j != i) AddEdge(adj, i, j, edge_length(i, j, len));
  }

  // 2. Connect stray components to their nearest outside node.
  while (true) {
    std::vector<int> parent(static_cast<size_t>(n));
    std::iota(parent.begin(), parent.end(), 0);
    for (int i = 0; i < n; ++i)
      for (const Edge& e : adj[static_cast<size_t>(i)])
        parent[static_cast<size_t>(Find(parent, i))] = Find(parent, e.to);
    const int root0 = Find(parent, 0);
    int stray = -1;
    for (int i = 0; i < n; ++i)
      if (Find(parent, i) != root0) {
        stray = Find(parent, i);
        break;
      }
    if (stray < 0) break;
    std::vector<int> comp;
    for (int i = 0; i < n; ++i)
      if (Find(parent, i) == stray) comp.push_back(i);
    double best = std::numeric_limits<double>::infinity();
    int best_a = -1, best_b = -1;
    FlightGraph::Scratch scratch;
    for (int a : comp) {
      const auto found = graph.NearestTargets(cells[static_cast<size_t>(a)], index,
                                              static_cast<int>(comp.size()) + 1,
                                              std::numeric_limits<double>::infinity(), &scratch);
      // Targets settle in path order; among the first |comp| + 1 at least one lies outside
      // the component, and the first such is the nearest.
      for (const auto& [b, len] : found) {
        if (Find(parent, b) == stray) continue;
        if (len < best) {
          best = len;
          best_a = a;
          best_b = b;
        }
        break;
      }
      if (comp.size() > 16) break;  // large components: one search is representative enough
    }
    if (best_a < 0)
      return Status(StatusCode::kInternal, "a group of viewpoints has no path to the others");
    AddEdge(adj, best_a, best_b, edge_length(best_a, best_b, best));
  }

  // 3. All pairs through the sparse graph.
  auto dijkstra = [&](int src) {
    std::vector<double> dist(static_cast<size_t>(n), std::numeric_limits<double>::infinity());
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
    dist[static_cast<size_t>(src)] = 0.0;
    open.push({0.0, src});
    while (!open.empty()) {
      const auto [d, u] = open.top();
      open.pop();
      if (d > dist[static_cast<size_t>(u)]) continue;
      for (const Edge& e : adj[static_cast<size_t>(u)]) {
        const double nd = d + e.length;
        if (nd < dist[static_cast<size_t>(e.to)]) {
          dist[static_cast<size_t>(e.to)] = nd;
          open.push({nd, e.to});
        }
      }
    }
    for (int j = 0; j < n; ++j) lengths_m->at(src, j) = dist[static_cast<size_t>(j)];
  };
  {
    std::thread other([&] {
      for (int i = 1; i < n; i += 2) dijkstra(i);
    });
    for (int i = 0; i < n; i += 2) dijkstra(i);
    other.join();
  }
  // Exact symmetry (the two directions of a graph path have the same length).
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double m = std::min(lengths_m->at(i, j), lengths_m->at(j, i));
      lengths_m->at(i, j) = lengths_m->at(j, i) = m;
    }
  progress->EndStage(std::to_string(n) + " nodes");
  return Status::Ok();
}

CostMatrix TravelTimeCosts(const CostMatrix& lengths_m, const std::vector<double>& yaw_rad,
                           double max_speed_mps, double max_yaw_rate_radps) {
  const int n = lengths_m.size();
  CostMatrix c(n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      if (i == j) continue;
      const double dyaw =
          std::abs(WrapAngle(yaw_rad[static_cast<size_t>(j)] - yaw_rad[static_cast<size_t>(i)]));
      c.at(i, j) = std::max(lengths_m.at(i, j) / max_speed_mps, dyaw / max_yaw_rate_radps);
    }
  return c;
}

}  // namespace vantage
