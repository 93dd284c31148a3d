#include "core/tsp/candidates.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <queue>
#include <utility>

namespace vantage {
namespace tsp_internal {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Nearest neighbours per node in the sparse graph of the subgradient ascent.
constexpr int kAscentNeighbours = 10;

// Dense Prim over nodes 0..n-1 except `skip` (-1: none) under cost(i, j) + pi[i] + pi[j].
// Returns parent[] (-1 at the root and at `skip`) and the tree's nodes in insertion order.
void DensePrim(const std::vector<double>& w, int stride, int n, double forbidden,
               const std::vector<double>& pi, int skip, std::vector<int>* parent,
               std::vector<int>* order) {
  parent->assign(n, -1);
  order->clear();
  std::vector<double> key(n, kInf);
  std::vector<char> done(n, 0);
  const int root = skip == 0 ? 1 : 0;
  if (skip >= 0) done[skip] = 1;
  key[root] = 0.0;
  int current = root;
  for (;;) {
    done[current] = 1;
    order->push_back(current);
    const double* row = &w[static_cast<size_t>(current) * stride];
    int next = -1;
    double best = kInf;
    for (int j = 0; j < n; ++j) {
      if (done[j]) continue;
      const double c = std::min(row[j], forbidden) + pi[current] + pi[j];
      if (c < key[j]) {
        key[j] = c;
        (*parent)[j] = current;
      }
      if (key[j] < best) {
        best = key[j];
        next = j;
      }
    }
    if (next < 0) break;
    current = next;
  }
}

struct SparseGraph {
  // Adjacency in CSR form with the raw edge costs.
  std::vector<int> begin;
  std::vector<int> to;
  std::vector<double> cost;
};

SparseGraph BuildSparseGraph(const std::vector<double>& w, int stride, int n, double forbidden) {
  std::vector<std::pair<int, int>> edges;
  const std::vector<std::vector<int>> near =
      NearestCandidates(w, stride, n, std::min(kAscentNeighbours, n - 1), forbidden);
  for (int i = 0; i < n; ++i) {
    for (int j : near[i]) edges.push_back({std::min(i, j), std::max(i, j)});
  }
  // A spanning tree of the raw costs keeps the graph connected (clustered inputs).
  std::vector<int> parent;
  std::vector<int> order;
  DensePrim(w, stride, n, forbidden, std::vector<double>(n, 0.0), -1, &parent, &order);
  for (int j = 0; j < n; ++j) {
    if (parent[j] >= 0) edges.push_back({std::min(j, parent[j]), std::max(j, parent[j])});
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  SparseGraph g;
  g.begin.assign(n + 1, 0);
  for (const auto& e : edges) {
    ++g.begin[e.first + 1];
    ++g.begin[e.second + 1];
  }
  for (int i = 0; i < n; ++i) g.begin[i + 1] += g.begin[i];
  g.to.resize(g.begin[n]);
  g.cost.resize(g.begin[n]);
  std::vector<int> fill(g.begin.begin(), g.begin.end() - 1);
  for (const auto& e : edges) {
    const double c = std::min(w[static_cast<size_t>(e.first) * stride + e.second], forbidden);
    g.to[fill[e.first]] = e.second;
    g.cost[fill[e.first]++] = c;
    g.to[fill[e.second]] = e.first;
    g.cost[fill[e.second]++] = c;
  }
  return g;
}

// Minimum 1-tree on the sparse graph under the pi transform: spanning tree over nodes 1..n-1
// (heap Prim) plus the two cheapest edges of node 0. Fills degrees; returns the tree cost
// (+inf when the sparse graph cannot give a 1-tree).
double SparseOneTree(const SparseGraph& g, int n, const std::vector<double>& pi,
                     std::vector<int>* degree) {
  degree->assign(n, 0);
  std::vector<double> key(n, kInf);
  std::vector<int> parent(n, -1);
  std::vector<char> done(n, 0);
  done[0] = 1;
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  key[1] = 0.0;
  heap.push({0.0, 1});
  double total = 0.0;
  int added = 0;
  while (!heap.empty()) {
    const auto [k, u] = heap.top();
    heap.pop();
    if (done[u] || k > key[u]) continue;
    done[u] = 1;
    ++added;
    if (parent[u] >= 0) {
      total += k;
      ++(*degree)[u];
      ++(*degree)[parent[u]];
    }
    for (int e = g.begin[u]; e < g.begin[u + 1]; ++e) {
      const int v = g.to[e];
      if (done[v]) continue;
      const double c = g.cost[e] + pi[u] + pi[v];
      if (c < key[v]) {
        key[v] = c;
        parent[v] = u;
        heap.push({c, v});
      }
    }
  }
  if (added != n - 1) return kInf;
  double first = kInf;
  double second = kInf;
  int first_node = -1;
  int second_node = -1;
  for (int e = g.begin[0]; e < g.begin[1]; ++e) {
    const double c = g.cost[e] + pi[0] + pi[g.to[e]];
    if (c < first) {
      second = first;
      second_node = first_node;
      first = c;
      first_node = g.to[e];
    } else if (c < second) {
      second = c;
      second_node = g.to[e];
    }
  }
  if (second_node < 0) return kInf;
  ++(*degree)[0];
  ++(*degree)[0];
  ++(*degree)[first_node];
  ++(*degree)[second_node];
  return total + first + second;
}

double NearestNeighbourTourCost(const std::vector<double>& w, int stride, int n, double forbidden) {
  std::vector<char> used(n, 0);
  int current = 0;
  used[0] = 1;
  double total = 0.0;
  for (int step = 1; step < n; ++step) {
    int next = -1;
    double best = kInf;
    for (int j = 0; j < n; ++j) {
      const double c = std::min(w[static_cast<size_t>(current) * stride + j], forbidden);
      if (!used[j] && c < best) {
        best = c;
        next = j;
      }
    }
    used[next] = 1;
    total += best;
    current = next;
  }
  return total + std::min(w[static_cast<size_t>(current) * stride], forbidden);
}

// Held-Karp subgradient ascent; returns the best pi found.
std::vector<double> Ascent(const std::vector<double>& w, int stride, int n, double forbidden,
                           int iterations) {
  std::vector<double> pi(n, 0.0);
  if (iterations <= 0 || n < 4) return pi;
  const SparseGraph g = BuildSparseGraph(w, stride, n, forbidden);
  const double upper = NearestNeighbourTourCost(w, stride, n, forbidden);
  std::vector<double> best_pi = pi;
  std::vector<int> degree;
  std::vector<int> previous(n, 0);
  double best_bound = -kInf;
  double lambda = 2.0;
  int since_gain = 0;
  for (int it = 0; it < iterations; ++it) {
    double pi_sum = 0.0;
    for (double p : pi) pi_sum += p;
    const double tree = SparseOneTree(g, n, pi, &degree);
    if (!std::isfinite(tree)) break;
    const double bound = tree - 2.0 * pi_sum;
    if (bound > best_bound) {
      best_bound = bound;
      best_pi = pi;
      since_gain = 0;
    } else if (++since_gain >= 5) {
      lambda *= 0.5;
      since_gain = 0;
    }
    double norm = 0.0;
    for (int i = 0; i < n; ++i) {
      const int v = degree[i] - 2;
      norm += static_cast<double>(v) * v;
    }
    if (norm == 0.0) break;  // the 1-tree is a tour: optimal
    const double step = lambda * std::max(upper - bound, 1e-9 * std::abs(upper)) / norm;
    for (int i = 0; i < n; ++i) {
      const int v = degree[i] - 2;
      pi[i] += step * (0.7 * v + 0.3 * previous[i]);
      previous[i] = v;
    }
  }
  return best_pi;
}

// Keeps the k smallest (key, tie, node) triples seen, in ascending order.
class TopK {
 public:
  explicit TopK(int k) : k_(k) { items_.reserve(k + 1); }
  void Clear() { items_.clear(); }
  void Offer(double key, double tie, int node) {
    if (static_cast<int>(items_.size()) == k_ && !Less({key, tie, node}, items_.back())) return;
    Item item{key, tie, node};
    auto it = std::upper_bound(items_.begin(), items_.end(), item, Less);
    items_.insert(it, item);
    if (static_cast<int>(items_.size()) > k_) items_.pop_back();
  }
  std::vector<int> Nodes() const {
    std::vector<int> nodes;
    for (const Item& item : items_) nodes.push_back(item.node);
    return nodes;
  }

 private:
  struct Item {
    double key;
    double tie;
    int node;
  };
  static bool Less(const Item& a, const Item& b) {
    if (a.key != b.key) return a.key < b.key;
    if (a.tie != b.tie) return a.tie < b.tie;
    return a.node < b.node;
  }
  int k_;
  std::vector<Item> items_;
};

}  // namespace

std::vector<std::vector<int>> NearestCandidates(const std::vector<double>& w, int stride, int n,
                                                int k, double forbidden) {
  std::vector<std::vector<int>> candidates(n);
  TopK top(k);
  for (int i = 0; i < n; ++i) {
    const double* row = &w[static_cast<size_t>(i) * stride];
    top.Clear();
    for (int j = 0; j < n; ++j) {
      if (j != i && row[j] < forbidden) top.Offer(row[j], 0.0, j);
    }
    candidates[i] = top.Nodes();
  }
  return candidates;
}

std::vector<std::vector<int>> AlphaCandidates(const std::vector<double>& w, int stride, int n,
                                              int k, double forbidden, int ascent_iterations) {
  if (n < 5) return NearestCandidates(w, stride, n, k, forbidden);
  const std::vector<double> pi = Ascent(w, stride, n, forbidden, ascent_iterations);
  auto cost = [&](int i, int j) {
    return std::min(w[static_cast<size_t>(i) * stride + j], forbidden) + pi[i] + pi[j];
  };

  // Minimum spanning tree over nodes 1..n-1; node 0 is the special node of the 1-tree.
  std::vector<int> parent;
  std::vector<int> order;
  DensePrim(w, stride, n, forbidden, pi, 0, &parent, &order);
  // Tree edge cost above every node (order[] lists parents before children).
  std::vector<double> up_cost(n, 0.0);
  for (int j = 1; j < n; ++j) {
    if (parent[j] >= 0) up_cost[j] = cost(j, parent[j]);
  }
  double second_at_0 = kInf;
  {
    double first = kInf;
    for (int j = 1; j < n; ++j) {
      const double c = cost(0, j);
      if (c < first) {
        second_at_0 = first;
        first = c;
      } else if (c < second_at_0) {
        second_at_0 = c;
      }
    }
  }

  std::vector<std::vector<int>> candidates(n);
  std::vector<double> beta(n, 0.0);
  std::vector<int> mark(n, -1);
  TopK top(k);
  for (int i = 0; i < n; ++i) {
    const double* row = &w[static_cast<size_t>(i) * stride];
    top.Clear();
    if (i == 0) {
      for (int j = 1; j < n; ++j) {
        if (row[j] < forbidden) top.Offer(std::max(0.0, cost(0, j) - second_at_0), row[j], j);
      }
    } else {
      // beta[j] = largest edge on the tree path i -> j (Helsgaun's O(n) sweep): first the path
      // from i up to the root, then every other node from its parent, top-down.
      beta[i] = -kInf;
      mark[i] = i;
      for (int j = i; parent[j] >= 0; j = parent[j]) {
        beta[parent[j]] = std::max(beta[j], up_cost[j]);
        mark[parent[j]] = i;
      }
      for (int j : order) {
        if (mark[j] != i) beta[j] = std::max(beta[parent[j]], up_cost[j]);
      }
      for (int j = 1; j < n; ++j) {
        if (j != i && row[j] < forbidden) top.Offer(row[j] + pi[i] + pi[j] - beta[j], row[j], j);
      }
      if (row[0] < forbidden) top.Offer(std::max(0.0, cost(i, 0) - second_at_0), row[0], 0);
    }
    candidates[i] = top.Nodes();
    // The search walks candidate lists cheapest first and stops at the first edge that is too
    // long, so order the chosen few by cost.
    std::sort(candidates[i].begin(), candidates[i].end(),
              [row](int a, int b) { return row[a] < row[b] || (row[a] == row[b] && a < b); });
  }
  return candidates;
}

}  // namespace tsp_internal
}  // namespace vantage
