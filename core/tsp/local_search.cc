#include "core/tsp/local_search.h"

#include <algorithm>

namespace vantage {
namespace tsp_internal {
namespace {

// LK chain shape: alternatives tried at each level (the last entry repeats) and maximum depth.
constexpr int kLkBreadth[] = {5, 5, 3, 1};
constexpr int kLkMaxDepth = 30;
// Segment lengths of the double-bridge kick are drawn from [1, kKickMaxSegment].
constexpr int kKickMaxSegment = 50;
constexpr int kMaxBreadth = 16;
// A walk that has not improved for max(kMinStallTrials, kStallTrialsPerNode * n) trials
// restarts from a tour perturbed by 1 + n / kRestartNodesPerKick global double bridges.
constexpr int kMinStallTrials = 200;
constexpr int kStallTrialsPerNode = 1;
constexpr int kRestartNodesPerKick = 50;

}  // namespace

LocalSearch::LocalSearch(const SearchGraph* graph, SearchMethod method)
    : graph_(graph), method_(method) {
  if (method_ == SearchMethod::kLinKernighan) {
    max_depth_ = kLkMaxDepth;
    breadth_.assign(std::begin(kLkBreadth), std::end(kLkBreadth));
  } else {
    // Plain 2-opt: one level, every candidate.
    max_depth_ = 1;
    breadth_.assign(1, kMaxBreadth);
  }
  queue_.assign(graph_->n, 0);
  in_queue_.assign(graph_->n, 0);
}

void LocalSearch::SetTour(const std::vector<int>& order) {
  tour_.Assign(order);
  const int n = tour_.size();
  cost_ = 0.0;
  for (int p = 0; p < n; ++p) cost_ += graph_->Cost(order[p], order[(p + 1) % n]);
  best_order_ = order;
  best_cost_ = cost_;
  last_gain_trial_ = trials_total_;
}

void LocalSearch::Push(int city) {
  if (in_queue_[city]) return;
  in_queue_[city] = 1;
  size_t tail = queue_head_ + queue_size_;
  if (tail >= queue_.size()) tail -= queue_.size();
  queue_[tail] = city;
  ++queue_size_;
}

void LocalSearch::Optimize() {
  for (int p = 0; p < tour_.size(); ++p) Push(tour_.CityAt(p));
  RunQueue();
  tour_.ClearJournal();
  if (cost_ < best_cost_) {
    best_cost_ = cost_;
    best_order_ = tour_.order();
  }
}

void LocalSearch::RunQueue() {
  while (queue_size_ > 0) {
    const int t1 = queue_[queue_head_];
    if (++queue_head_ == queue_.size()) queue_head_ = 0;
    --queue_size_;
    in_queue_[t1] = 0;
    touched_.clear();
    if (ImproveCity(t1)) {
      Push(t1);
      for (int c : touched_) Push(c);
    }
  }
}

bool LocalSearch::ImproveCity(int t1) {
  if (method_ == SearchMethod::kLinKernighan) {
    if (graph_->symmetric && TryLinKernighan(t1)) return true;
    if (TryOr3(t1) || TryOr3(tour_.Prev(t1))) return true;
    // Or-opt adds little to LK on symmetric costs but helps the reversal-free search.
    return !graph_->symmetric && TryOrOpt(t1);
  }
  if (graph_->symmetric && TryLinKernighan(t1)) return true;
  return TryOrOpt(t1);
}

bool LocalSearch::InChainAdded(int a, int b) const {
  for (size_t k = 0; k + 1 < added_.size(); k += 2) {
    if ((added_[k] == a && added_[k + 1] == b) || (added_[k] == b && added_[k + 1] == a)) {
      return true;
    }
  }
  return false;
}

bool LocalSearch::TryLinKernighan(int t1) {
  const int neighbours[2] = {tour_.Next(t1), tour_.Prev(t1)};
  for (int t2 : neighbours) {
    if (graph_->IsFixed(t1, t2)) continue;
    added_.clear();
    if (LkStep(0, t1, t2, graph_->Cost(t1, t2))) {
      touched_.push_back(t2);
      return true;
    }
  }
  return false;
}

// One level of the LK chain. The tour currently contains the edge (t1, t2), which is thought of
// as removed; `gain` = removed - added cost so far, counting (t1, t2) as removed. Each level adds
// (t2, t3), removes (t3, t4) and closes with (t4, t1), realised as one 2-opt reversal.
bool LocalSearch::LkStep(int level, int t1, int t2, double gain) {
  struct Alternative {
    int t3;
    int t4;
    double gain;
  };
  const SearchGraph& g = *graph_;
  const int breadth = std::min<int>(
      kMaxBreadth, breadth_[std::min<size_t>(static_cast<size_t>(level), breadth_.size() - 1)]);
  Alternative alts[kMaxBreadth];
  int count = 0;
  const bool t2_is_next = tour_.Next(t1) == t2;
  const std::vector<int>& cands = g.candidates[t2];
  const std::vector<double>& cand_costs = g.candidate_costs[t2];
  for (size_t k3 = 0; k3 < cands.size(); ++k3) {
    const int t3 = cands[k3];
    const double g1 = gain - cand_costs[k3];
    if (g1 <= g.eps) break;  // candidates are sorted: no later one can do better
    if (t3 == t1) continue;
    const int t4 = t2_is_next ? tour_.Prev(t3) : tour_.Next(t3);
    if (t4 == t2 || g.IsFixed(t3, t4) || InChainAdded(t3, t4)) continue;
    const double g2 = g1 + g.Cost(t3, t4);
    // Keep the `breadth` best by g2, in descending order.
    int k = count < breadth ? count++ : breadth;
    if (k == breadth && !(g2 > alts[breadth - 1].gain)) continue;
    if (k == breadth) k = breadth - 1;
    while (k > 0 && alts[k - 1].gain < g2) {
      alts[k] = alts[k - 1];
      --k;
    }
    alts[k] = {t3, t4, g2};
  }
  for (int a = 0; a < count; ++a) {
    const Alternative alt = alts[a];
    const double closed_gain = alt.gain - g.Cost(alt.t4, t1);
    const bool improves = closed_gain > g.eps;
    if (!improves && level + 1 >= max_depth_) continue;
    const size_t mark = tour_.Mark();
    if (t2_is_next) {
      tour_.ReversePath(t2, alt.t4);
    } else {
      tour_.ReversePath(alt.t4, t2);
    }
    if (improves) {
      cost_ -= closed_gain;
      touched_.push_back(alt.t3);
      touched_.push_back(alt.t4);
      return true;
    }
    {
      added_.push_back(t2);
      added_.push_back(alt.t3);
      if (LkStep(level + 1, t1, alt.t4, alt.gain)) {
        touched_.push_back(alt.t3);
        touched_.push_back(alt.t4);
        return true;
      }
      added_.resize(added_.size() - 2);
    }
    tour_.RollBack(mark);
  }
  return false;
}

// or-3opt: a -> [a'..b] -> [b'..c] -> c' becomes a -> [b'..c] -> [a'..b] -> c'. Sequential
// search: add (a, b'), remove (b, b'), add (b, c'), remove (c, c'), close with (c, a').
bool LocalSearch::TryOr3(int a) {
  const SearchGraph& g = *graph_;
  const int a1 = tour_.Next(a);
  if (g.IsFixed(a, a1)) return false;
  const double removed_a = g.Cost(a, a1);
  const std::vector<int>& cands_a = g.candidates[a];
  for (size_t kb = 0; kb < cands_a.size(); ++kb) {
    const int b1 = cands_a[kb];
    const double g1 = removed_a - g.candidate_costs[a][kb];
    if (g1 <= g.eps) break;
    if (b1 == a1) continue;
    const int b = tour_.Prev(b1);
    if (b == a || g.IsFixed(b, b1)) continue;
    const double g2 = g1 + g.Cost(b, b1);
    const int offset_b1 = tour_.Offset(a, b1);
    const std::vector<int>& cands_b = g.candidates[b];
    for (size_t kc = 0; kc < cands_b.size(); ++kc) {
      const int c1 = cands_b[kc];
      const double g3 = g2 - g.candidate_costs[b][kc];
      if (g3 <= g.eps) break;
      // c' must lie after b' and no later than a.
      if (c1 != a && tour_.Offset(a, c1) <= offset_b1) continue;
      const int c = tour_.Prev(c1);
      if (g.IsFixed(c, c1)) continue;
      const double gain = g3 + g.Cost(c, c1) - g.Cost(c, a1);
      if (gain > g.eps) {
        tour_.SwapSegments(a, b, c);
        cost_ -= gain;
        const int changed[] = {a, a1, b, b1, c, c1};
        touched_.insert(touched_.end(), std::begin(changed), std::end(changed));
        return true;
      }
    }
  }
  return false;
}

// Or-opt: moves a segment of 1..3 nodes that begins or ends at t1 between two other adjacent
// nodes, reversed or not (not reversed only, for asymmetric costs).
bool LocalSearch::TryOrOpt(int t1) {
  const SearchGraph& g = *graph_;
  const int n = tour_.size();
  for (int len = 1; len <= 3 && len + 3 <= n; ++len) {
    for (int side = 0; side < 2; ++side) {
      int s1 = t1;
      int s2 = t1;
      for (int k = 1; k < len; ++k) {
        if (side == 0) {
          s2 = tour_.Next(s2);
        } else {
          s1 = tour_.Prev(s1);
        }
      }
      const int p = tour_.Prev(s1);
      const int nx = tour_.Next(s2);
      if (g.IsFixed(p, s1) || g.IsFixed(s2, nx)) continue;
      const double removal = g.Cost(p, s1) + g.Cost(s2, nx) - g.Cost(p, nx);
      if (removal <= g.eps) continue;
      const int ends[2] = {s1, s2};
      for (int end : ends) {
        for (int c : g.candidates[end]) {
          if (tour_.Offset(s1, c) < len) continue;  // inside the segment
          const int edges[2][2] = {{c, tour_.Next(c)}, {tour_.Prev(c), c}};
          for (const auto& edge : edges) {
            const int u = edge[0];
            const int v = edge[1];
            if (tour_.Offset(s1, u) < len || tour_.Offset(s1, v) < len) continue;
            if (g.IsFixed(u, v)) continue;
            const double base = removal + g.Cost(u, v);
            const double forward = base - g.Cost(u, s1) - g.Cost(s2, v);
            const double reversed = g.symmetric ? base - g.Cost(u, s2) - g.Cost(s1, v) : -1.0;
            if (forward <= g.eps && reversed <= g.eps) continue;
            // p -> [nx .. u] -> [s1 .. s2] -> v.
            tour_.SwapSegments(p, s2, u);
            if (forward >= reversed) {
              cost_ -= forward;
            } else {
              tour_.ReversePath(s1, s2);
              cost_ -= reversed;
            }
            const int changed[] = {p, nx, s1, s2, u, v};
            touched_.insert(touched_.end(), std::begin(changed), std::end(changed));
            return true;
          }
        }
      }
    }
  }
  return false;
}

// Double bridge: a -> X -> Y -> rest becomes a -> Y -> X -> rest. On large tours X and Y are
// short runs after a random city (a local "segment" kick); on small tours the three cut points
// are anywhere, so that the kicks can reach every part of the tour space.
bool LocalSearch::Kick(Rng* rng, bool global) {
  const SearchGraph& g = *graph_;
  const int n = tour_.size();
  for (int attempt = 0; attempt < 20; ++attempt) {
    const int pa = rng->Uniform(n);
    int len_x;
    int len_y;
    if (!global && n > 3 * kKickMaxSegment) {
      len_x = 1 + rng->Uniform(kKickMaxSegment);
      len_y = 1 + rng->Uniform(kKickMaxSegment);
    } else {
      len_x = 1 + rng->Uniform(n - 2);
      len_y = 1 + rng->Uniform(n - 1 - len_x);
    }
    const int a = tour_.CityAt(pa);
    const int b = tour_.CityAt((pa + len_x) % n);
    const int c = tour_.CityAt((pa + len_x + len_y) % n);
    const int a1 = tour_.Next(a);
    const int b1 = tour_.Next(b);
    const int c1 = tour_.Next(c);
    if (g.IsFixed(a, a1) || g.IsFixed(b, b1) || g.IsFixed(c, c1)) continue;
    const double delta = g.Cost(a, b1) + g.Cost(c, a1) + g.Cost(b, c1) - g.Cost(a, a1) -
                         g.Cost(b, b1) - g.Cost(c, c1);
    tour_.SwapSegments(a, b, c);
    cost_ += delta;
    const int changed[] = {a, a1, b, b1, c, c1};
    for (int city : changed) Push(city);
    return true;
  }
  return false;
}

int LocalSearch::RunTrials(int max_trials, bool has_deadline, Clock::time_point deadline,
                           uint64_t seed, Clock::time_point* last_improvement) {
  Rng rng(seed ^ static_cast<uint64_t>(trials_total_));
  int trials = 0;
  if (tour_.size() < 8) return 0;
  const int n = tour_.size();
  const int stall_limit = std::max(kMinStallTrials, kStallTrialsPerNode * n);
  while (trials < max_trials) {
    if (has_deadline && Clock::now() >= deadline) break;
    ++trials;
    ++trials_total_;
    tour_.ClearJournal();
    if (trials_total_ - last_gain_trial_ > stall_limit) {
      // Stuck in a deep local optimum: jump away with several global double bridges and start
      // a new walk from there. The best tour stays in best_order_.
      const int kicks = 1 + n / kRestartNodesPerKick;
      for (int k = 0; k < kicks; ++k) Kick(&rng, true);
      RunQueue();
      tour_.ClearJournal();
      last_gain_trial_ = trials_total_;
      continue;
    }
    const double before = cost_;
    if (!Kick(&rng, false)) break;  // every candidate kick would remove a fixed edge
    RunQueue();
    if (cost_ < before - graph_->eps) {
      last_gain_trial_ = trials_total_;
      if (cost_ < best_cost_ - graph_->eps) {
        best_cost_ = cost_;
        best_order_ = tour_.order();
        *last_improvement = Clock::now();
      }
    } else if (cost_ > before + graph_->eps) {
      tour_.RollBack(0);
      cost_ = before;
    }
  }
  tour_.ClearJournal();
  return trials;
}

}  // namespace tsp_internal
}  // namespace vantage
