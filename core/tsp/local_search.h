#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/tsp/tour_array.h"

namespace vantage {
namespace tsp_internal {

using Clock = std::chrono::steady_clock;

/// The problem as the search sees it: a dense finite cost matrix (forbidden edges already
/// replaced by a large penalty), candidate lists and edges that no move may remove.
/// Shared read-only by all worker threads. Internal to core/tsp.
struct SearchGraph {
  /// Nodes: the user's 0..user_n-1, plus the dummy user_n when n == user_n + 1.
  int n = 0;
  int user_n = 0;
  bool symmetric = true;
  /// The user's row-major user_n x user_n costs (not owned); +inf entries cost `penalty`.
  const double* user_costs = nullptr;
  /// Cost of a forbidden edge: more than any tour of allowed edges.
  double penalty = 0.0;
  /// Costs into and out of the dummy node, per user node.
  std::vector<double> to_dummy;
  std::vector<double> from_dummy;
  /// candidates[i]: the best successors of i, cheapest first.
  std::vector<std::vector<int>> candidates;
  /// candidate_costs[i][k] = Cost(i, candidates[i][k]), kept to save a matrix read.
  std::vector<std::vector<double>> candidate_costs;
  /// Up to two fixed partners per node (-1 = none); a fixed edge stays in every tour.
  std::vector<int> fixed_a;
  std::vector<int> fixed_b;
  /// Gains at or below eps count as zero.
  double eps = 1e-9;

  double Cost(int i, int j) const {
    if (i < user_n && j < user_n) {
      const double c = user_costs[static_cast<size_t>(i) * user_n + j];
      return c < penalty ? c : penalty;
    }
    if (i == j) return penalty;
    return i == user_n ? from_dummy[j] : to_dummy[i];
  }
  bool IsFixed(int i, int j) const { return fixed_a[i] == j || fixed_b[i] == j; }
};

enum class SearchMethod {
  kLinKernighan,  ///< LK chains (symmetric) + or-3opt; or-3opt only for asymmetric costs.
  kTwoOptOrOpt,   ///< 2-opt (symmetric only) + Or-opt with segments of 1..3 nodes.
};

/// splitmix64: small, fast and identical on every platform (unlike std distributions).
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  uint64_t Next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, bound), bound > 0.
  int Uniform(int bound) { return static_cast<int>(Next() % static_cast<uint64_t>(bound)); }

 private:
  uint64_t state_;
};

/// One worker: a tour plus the local search and the iterated (kick) search around it.
class LocalSearch {
 public:
  LocalSearch(const SearchGraph* graph, SearchMethod method);

  /// Sets the current and the best tour (a permutation of 0..n-1 containing every fixed edge).
  void SetTour(const std::vector<int>& order);
  /// The current tour of the walk and its cost under graph->w (tracked incrementally).
  const std::vector<int>& order() const { return tour_.order(); }
  double cost() const { return cost_; }
  /// The best tour seen since SetTour.
  const std::vector<int>& best_order() const { return best_order_; }
  double best_cost() const { return best_cost_; }

  /// Runs the local search until no move improves, starting with every node active.
  void Optimize();

  /// Runs up to `max_trials` trials of kick + local search, keeping a trial only when it does
  /// not make the tour worse; a walk that stalls restarts from a strongly perturbed tour.
  /// Stops early at `deadline` when `has_deadline`. Returns the number of trials run;
  /// `last_improvement` is set to the time the best tour last improved. The walk state
  /// carries over between calls.
  int RunTrials(int max_trials, bool has_deadline, Clock::time_point deadline, uint64_t seed,
                Clock::time_point* last_improvement);

 private:
  void Push(int city);
  void RunQueue();
  bool ImproveCity(int t1);
  bool TryLinKernighan(int t1);
  bool LkStep(int level, int t1, int t2, double gain);
  bool TryOr3(int a);
  bool TryOrOpt(int t1);
  bool Kick(Rng* rng, bool global);
  bool InChainAdded(int a, int b) const;

  const SearchGraph* graph_;
  SearchMethod method_;
  TourArray tour_;
  double cost_ = 0.0;
  std::vector<int> best_order_;
  double best_cost_ = 0.0;
  int64_t trials_total_ = 0;
  int64_t last_gain_trial_ = 0;
  int max_depth_ = 1;
  std::vector<int> breadth_;

  std::vector<int> queue_;
  size_t queue_head_ = 0;
  size_t queue_size_ = 0;
  std::vector<char> in_queue_;

  std::vector<int> added_;    // endpoints of edges added by the current LK chain, pairwise
  std::vector<int> touched_;  // endpoints of changed edges, to re-activate after a gain
};

}  // namespace tsp_internal
}  // namespace vantage
