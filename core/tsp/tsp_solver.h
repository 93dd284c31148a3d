#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/common/status.h"

namespace vantage {

/// What kind of route the solver builds over the n nodes.
enum class TourKind {
  kClosed,             ///< A cycle through all nodes; `order` is rotated to begin at `start`.
  kOpenFixedStart,     ///< A path that begins at `start` and ends wherever is cheapest.
  kOpenFixedStartEnd,  ///< A path that begins at `start` and ends at `end`.
};

/// Dense n x n cost matrix, row-major, at(i, j) = cost of travelling from node i to node j.
/// Costs may be integers or doubles, symmetric or not, and may be negative. +infinity marks a
/// forbidden edge. The diagonal is never read by the solvers.
class CostMatrix {
 public:
  CostMatrix() = default;
  /// An n x n matrix filled with zeros.
  explicit CostMatrix(int n);

  /// Fills an n x n matrix with cost(i, j) for every i != j (the diagonal is set to 0).
  static CostMatrix FromFunction(int n, const std::function<double(int, int)>& cost);

  int size() const { return n_; }
  double& at(int i, int j) { return values_[static_cast<size_t>(i) * n_ + j]; }
  double at(int i, int j) const { return values_[static_cast<size_t>(i) * n_ + j]; }

  /// True when |at(i, j) - at(j, i)| <= tol for every i != j (two infinities count as equal).
  bool IsSymmetric(double tol = 1e-9) const;

  /// Row-major values, n * n entries.
  const std::vector<double>& values() const { return values_; }

 private:
  int n_ = 0;
  std::vector<double> values_;
};

/// Settings for SolveTsp and SolveTspBaseline.
struct TspOptions {
  /// Closed tour or open path (see TourKind).
  TourKind kind = TourKind::kClosed;
  /// First node of the order. Must be in [0, n).
  int start = 0;
  /// Last node for kOpenFixedStartEnd (must differ from start when n > 1); -1 for other kinds.
  int end = -1;
  /// Wall-clock budget in seconds, including set-up. 0 = no time limit: stop after max_trials
  /// only, which makes the result deterministic (this is what the planner uses).
  double time_budget_s = 0.0;
  /// Number of kick + local-search trials after the first local search, summed over threads.
  int max_trials = 10000;
  /// Seed of the random kicks and of the start city of the construction heuristic.
  uint64_t seed = 1;
  /// Worker threads, in [1, 64]. The result is deterministic for a given seed and thread count
  /// when time_budget_s == 0.
  int num_threads = 1;

  /// Ok, or InvalidArgument naming the first broken field.
  Status Validate(int n) const;
};

/// The result of a solve.
struct TspSummary {
  /// OK; InvalidArgument when the options or costs are unusable (then `order` is empty);
  /// Infeasible when every tour found uses a forbidden (+infinity) edge (then `cost` is +inf).
  Status status;
  /// A permutation of 0..n-1. Open paths begin with `start` (and end with `end` for
  /// kOpenFixedStartEnd); closed tours begin with `start`.
  std::vector<int> order;
  /// Cost of `order` from the input matrix; excludes the closing edge for open paths.
  double cost = 0.0;
  /// Trials (kick + local search) run, over all threads.
  int trials = 0;
  /// Wall-clock time of the whole call, seconds.
  double seconds = 0.0;
  /// Wall-clock time after which the returned order was found, seconds.
  double seconds_to_best = 0.0;
  /// Why the search stopped, e.g. "max_trials reached" or "time budget reached".
  std::string termination;
};

/// The LKH-class solver: iterated Lin-Kernighan (sequential 2-opt-move chains of depth up to
/// 30 with breadth at the first levels) plus or-3opt segment moves, don't-look bits, candidate
/// lists and double-bridge kicks; asymmetric costs use reversal-free moves only. See docs/tsp.md.
TspSummary SolveTsp(const CostMatrix& costs, const TspOptions& options);

/// Plain baseline: iterated 2-opt + Or-opt with neighbour lists and the same kicks (Or-opt only
/// for asymmetric costs). For comparison in benchmarks.
TspSummary SolveTspBaseline(const CostMatrix& costs, const TspOptions& options);

/// Cost of `order` under `costs`; adds the closing edge when `closed`. +inf when a forbidden
/// edge is used.
double TourCost(const CostMatrix& costs, const std::vector<int>& order, bool closed);

}  // namespace vantage
