#include "core/tsp/tsp_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <thread>

#include "core/tsp/candidates.h"
#include "core/tsp/local_search.h"

namespace vantage {
namespace {

using tsp_internal::Clock;
using tsp_internal::LocalSearch;
using tsp_internal::Rng;
using tsp_internal::SearchGraph;
using tsp_internal::SearchMethod;

// Candidate successors kept per node: by cost (baseline, asymmetric) or by alpha-nearness.
constexpr int kNumCandidates = 8;
constexpr int kNumAlphaCandidates = 6;
// Subgradient steps before alpha-nearness is computed.
constexpr int kAscentIterations = 100;
// With several threads, walks that fell behind restart from the overall best tour after every
// max(kMinEpochTrials, kEpochTrialsPerNode * n) trials of their own. Long epochs keep the walks
// diverse; syncing every n / 2 trials measured worse.
constexpr int kMinEpochTrials = 5000;
constexpr int kEpochTrialsPerNode = 4;
// Instances with at most this many nodes are solved exactly by enumeration.
constexpr int kMaxEnumerated = 8;
constexpr double kInf = std::numeric_limits<double>::infinity();

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

uint64_t MixSeed(uint64_t seed, uint64_t a, uint64_t b) {
  Rng rng(seed ^ (a * 0xD1B54A32D192ED03ULL) ^ (b * 0x8CB92BA72F3D8DD7ULL));
  rng.Next();
  return rng.Next();
}

// The search problem over n user nodes plus, for open paths, one dummy node that closes the
// path into a cycle through fixed edges. Forbidden edges get a finite penalty that is larger
// than any tour made of allowed edges.
struct Problem {
  SearchGraph graph;
  int n = 0;
  int dummy = -1;
};

Problem BuildProblem(const CostMatrix& costs, const TspOptions& options, SearchMethod method) {
  Problem problem;
  const int n = costs.size();
  problem.n = n;
  const bool open = options.kind != TourKind::kClosed;
  const int big_n = n + (open ? 1 : 0);
  SearchGraph& g = problem.graph;
  g.n = big_n;
  g.symmetric = costs.IsSymmetric();

  double max_abs = 0.0;
  const std::vector<double>& values = costs.values();
  for (int i = 0; i < n; ++i) {
    const double* row = &values[static_cast<size_t>(i) * n];
    for (int j = 0; j < n; ++j) {
      if (j != i && std::isfinite(row[j])) max_abs = std::max(max_abs, std::abs(row[j]));
    }
  }
  const double scale = max_abs > 0.0 ? max_abs : 1.0;
  const double penalty = (2.0 * (big_n + 1) + 1.0) * scale;
  g.user_n = n;
  g.user_costs = values.data();
  g.penalty = penalty;
  g.eps = 1e-10 * scale;
  g.fixed_a.assign(big_n, -1);
  g.fixed_b.assign(big_n, -1);
  auto fix = [&g](int a, int b) {
    (g.fixed_a[a] < 0 ? g.fixed_a[a] : g.fixed_b[a]) = b;
    (g.fixed_a[b] < 0 ? g.fixed_a[b] : g.fixed_b[b]) = a;
  };
  if (open) {
    const int d = n;
    problem.dummy = d;
    g.to_dummy.assign(n, penalty);
    g.from_dummy.assign(n, penalty);
    const int s = options.start;
    if (options.kind == TourKind::kOpenFixedStart) {
      // Any node may end the path: every edge into the dummy is free.
      std::fill(g.to_dummy.begin(), g.to_dummy.end(), 0.0);
      if (g.symmetric) std::fill(g.from_dummy.begin(), g.from_dummy.end(), 0.0);
      g.from_dummy[s] = 0.0;
      fix(d, s);
    } else {
      const int e = options.end;
      g.from_dummy[s] = 0.0;
      g.to_dummy[e] = 0.0;
      if (g.symmetric) {
        g.to_dummy[s] = 0.0;
        g.from_dummy[e] = 0.0;
      }
      fix(d, s);
      fix(e, d);
    }
  }

  // Candidate lists over the user nodes; the dummy is nobody's candidate.
  const int n_alpha = std::min(kNumAlphaCandidates, n - 1);
  const int n_near = std::min(kNumCandidates, n - 1);
  if (method == SearchMethod::kLinKernighan && g.symmetric) {
    g.candidates = tsp_internal::AlphaCandidates(values, n, n, n_alpha, penalty, kAscentIterations);
  } else {
    g.candidates = tsp_internal::NearestCandidates(values, n, n, n_near, penalty);
  }
  g.candidates.resize(big_n);
  g.candidate_costs.resize(big_n);
  for (int i = 0; i < big_n; ++i) {
    for (int j : g.candidates[i]) g.candidate_costs[i].push_back(g.Cost(i, j));
  }
  return problem;
}

// Nearest-neighbour construction. Open paths start dummy -> start and keep `end` for last.
std::vector<int> NearestNeighbourTour(const Problem& problem, const TspOptions& options) {
  const SearchGraph& g = problem.graph;
  const int big_n = g.n;
  std::vector<char> used(big_n, 0);
  std::vector<int> order;
  order.reserve(big_n);
  int reserved = -1;
  int current;
  if (problem.dummy >= 0) {
    order.push_back(problem.dummy);
    used[problem.dummy] = 1;
    current = options.start;
    if (options.kind == TourKind::kOpenFixedStartEnd) reserved = options.end;
  } else {
    Rng rng(MixSeed(options.seed, 0x5eed, 0));
    current = rng.Uniform(problem.n);
  }
  order.push_back(current);
  used[current] = 1;
  if (reserved >= 0) used[reserved] = 1;
  while (static_cast<int>(order.size()) < big_n - (reserved >= 0 ? 1 : 0)) {
    int next = -1;
    for (int c : g.candidates[current]) {
      if (!used[c]) {
        next = c;
        break;
      }
    }
    if (next < 0) {
      double best = kInf;
      for (int j = 0; j < problem.n; ++j) {
        if (!used[j] && g.Cost(current, j) < best) {
          best = g.Cost(current, j);
          next = j;
        }
      }
    }
    order.push_back(next);
    used[next] = 1;
    current = next;
  }
  if (reserved >= 0) order.push_back(reserved);
  return order;
}

// Exact answer by enumerating all orders (n <= kMaxEnumerated), on the penalised costs.
std::vector<int> EnumerateBest(const Problem& problem, const TspOptions& options) {
  const SearchGraph& g = problem.graph;
  const int n = problem.n;
  const bool closed = options.kind == TourKind::kClosed;
  std::vector<int> middle;
  for (int i = 0; i < n; ++i) {
    if (i == options.start) continue;
    if (options.kind == TourKind::kOpenFixedStartEnd && i == options.end) continue;
    middle.push_back(i);
  }
  std::vector<int> best;
  double best_cost = kInf;
  std::vector<int> order;
  do {
    order.assign(1, options.start);
    order.insert(order.end(), middle.begin(), middle.end());
    if (options.kind == TourKind::kOpenFixedStartEnd && n > 1) order.push_back(options.end);
    double c = 0.0;
    for (int p = 0; p + 1 < n; ++p) c += g.Cost(order[p], order[p + 1]);
    if (closed && n > 1) c += g.Cost(order[n - 1], order[0]);
    if (c < best_cost - g.eps) {
      best_cost = c;
      best = order;
    }
  } while (std::next_permutation(middle.begin(), middle.end()));
  return best;
}

// Internal cycle -> user order as documented in TspSummary.
std::vector<int> ToUserOrder(const Problem& problem, const TspOptions& options,
                             const std::vector<int>& cycle) {
  const int big_n = static_cast<int>(cycle.size());
  std::vector<int> pos(big_n);
  for (int p = 0; p < big_n; ++p) pos[cycle[p]] = p;
  std::vector<int> order;
  order.reserve(problem.n);
  if (problem.dummy < 0) {
    const int p0 = pos[options.start];
    for (int k = 0; k < big_n; ++k) order.push_back(cycle[(p0 + k) % big_n]);
    return order;
  }
  const int pd = pos[problem.dummy];
  const bool forward = cycle[(pd + 1) % big_n] == options.start;
  for (int k = 1; k < big_n; ++k) {
    order.push_back(forward ? cycle[(pd + k) % big_n] : cycle[(pd - k + big_n) % big_n]);
  }
  return order;
}

Status ValidateCosts(const CostMatrix& costs) {
  const int n = costs.size();
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (i == j) continue;
      const double c = costs.at(i, j);
      if (std::isnan(c) || c == -kInf) {
        return Status::InvalidArgument("costs: entry (" + std::to_string(i) + ", " +
                                       std::to_string(j) +
                                       ") is NaN or -infinity; use a finite cost, or +infinity "
                                       "for a forbidden edge");
      }
    }
  }
  return Status::Ok();
}

TspSummary Solve(const CostMatrix& costs, const TspOptions& options, SearchMethod method) {
  const Clock::time_point start_time = Clock::now();
  TspSummary summary;
  summary.status = options.Validate(costs.size());
  if (summary.status.ok()) summary.status = ValidateCosts(costs);
  if (!summary.status.ok()) {
    summary.cost = kInf;
    summary.termination = "invalid input";
    summary.seconds = SecondsSince(start_time);
    return summary;
  }
  const bool has_deadline = options.time_budget_s > 0.0;
  const Clock::time_point deadline =
      start_time + std::chrono::duration_cast<Clock::duration>(
                       std::chrono::duration<double>(options.time_budget_s));
  const Problem problem = BuildProblem(costs, options, method);
  const bool closed = options.kind == TourKind::kClosed;

  if (problem.n <= kMaxEnumerated) {
    summary.order = EnumerateBest(problem, options);
    summary.termination = "solved exactly by enumeration (n <= 8)";
  } else {
    const SearchGraph& g = problem.graph;
    LocalSearch first(&g, method);
    first.SetTour(NearestNeighbourTour(problem, options));
    first.Optimize();
    std::vector<int> best = first.order();
    double best_cost = first.cost();
    Clock::time_point best_time = Clock::now();

    const int num_threads = options.num_threads;
    std::vector<LocalSearch> workers(num_threads, LocalSearch(&g, method));
    // Threads restart from the best tour of all threads after every epoch.
    const int epoch_trials = num_threads == 1
                                 ? options.max_trials
                                 : std::max(kMinEpochTrials, kEpochTrialsPerNode * g.n);
    int remaining = options.max_trials;
    summary.termination = "max_trials reached";
    for (uint64_t epoch = 0; remaining > 0; ++epoch) {
      if (has_deadline && Clock::now() >= deadline) break;
      const int per = static_cast<int>(std::min<int64_t>(
          epoch_trials, (static_cast<int64_t>(remaining) + num_threads - 1) / num_threads));
      std::vector<int> ran(num_threads, 0);
      std::vector<Clock::time_point> improved(num_threads, best_time);
      auto run = [&, per](int k) {
        // A walk whose best is behind the overall best starts again from the overall best.
        if (epoch == 0 || workers[k].best_cost() > best_cost + g.eps) workers[k].SetTour(best);
        const int count = static_cast<int>(std::min<int64_t>(
            per, std::max<int64_t>(0, remaining - static_cast<int64_t>(k) * per)));
        ran[k] = workers[k].RunTrials(count, has_deadline, deadline,
                                      MixSeed(options.seed, epoch + 1, k), &improved[k]);
      };
      std::vector<std::thread> threads;
      for (int k = 1; k < num_threads; ++k) threads.emplace_back(run, k);
      run(0);
      for (std::thread& t : threads) t.join();
      int ran_total = 0;
      for (int k = 0; k < num_threads; ++k) {
        ran_total += ran[k];
        if (workers[k].best_cost() < best_cost - g.eps) {
          best_cost = workers[k].best_cost();
          best = workers[k].best_order();
          best_time = improved[k];
        }
      }
      summary.trials += ran_total;
      remaining -= ran_total;
      if (ran_total == 0) {
        if (!(has_deadline && Clock::now() >= deadline)) {
          summary.termination = "no kick possible (fixed edges)";
        }
        break;
      }
    }
    if (has_deadline && Clock::now() >= deadline && remaining > 0) {
      summary.termination = "time budget reached";
    }
    summary.seconds_to_best = std::chrono::duration<double>(best_time - start_time).count();
    summary.order = ToUserOrder(problem, options, best);
  }
  summary.cost = TourCost(costs, summary.order, closed);
  if (!std::isfinite(summary.cost)) {
    summary.status = Status::Infeasible(
        "every tour found uses a forbidden (+infinity) edge; allow more edges or check the "
        "cost matrix");
  }
  summary.seconds = SecondsSince(start_time);
  if (problem.n <= kMaxEnumerated) summary.seconds_to_best = summary.seconds;
  return summary;
}

}  // namespace

CostMatrix::CostMatrix(int n) : n_(n), values_(static_cast<size_t>(n) * n, 0.0) {}

CostMatrix CostMatrix::FromFunction(int n, const std::function<double(int, int)>& cost) {
  CostMatrix m(n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (i != j) m.at(i, j) = cost(i, j);
    }
  }
  return m;
}

bool CostMatrix::IsSymmetric(double tol) const {
  // Tiled so that the transposed reads stay in cache.
  constexpr int kTile = 64;
  for (int bi = 0; bi < n_; bi += kTile) {
    for (int bj = bi; bj < n_; bj += kTile) {
      const int i_end = std::min(n_, bi + kTile);
      const int j_end = std::min(n_, bj + kTile);
      for (int i = bi; i < i_end; ++i) {
        for (int j = std::max(bj, i + 1); j < j_end; ++j) {
          const double a = at(i, j);
          const double b = at(j, i);
          if (a == b) continue;
          if (!(std::abs(a - b) <= tol)) return false;
        }
      }
    }
  }
  return true;
}

Status TspOptions::Validate(int n) const {
  if (n < 1) {
    return Status::InvalidArgument("costs: the matrix has no nodes; give at least one");
  }
  if (start < 0 || start >= n) {
    return Status::InvalidArgument("start = " + std::to_string(start) + " is outside [0, " +
                                   std::to_string(n) + ")");
  }
  if (kind == TourKind::kOpenFixedStartEnd) {
    if (end < 0 || end >= n) {
      return Status::InvalidArgument("end = " + std::to_string(end) + " is outside [0, " +
                                     std::to_string(n) + ") (kind is kOpenFixedStartEnd)");
    }
    if (end == start && n > 1) {
      return Status::InvalidArgument("end must differ from start for kOpenFixedStartEnd");
    }
  } else if (end != -1) {
    return Status::InvalidArgument("end = " + std::to_string(end) +
                                   " but must be -1 unless kind is kOpenFixedStartEnd");
  }
  if (!(time_budget_s >= 0.0) || !std::isfinite(time_budget_s)) {
    return Status::InvalidArgument("time_budget_s must be finite and >= 0 (0 = no limit)");
  }
  if (max_trials < 0) return Status::InvalidArgument("max_trials must be >= 0");
  if (num_threads < 1 || num_threads > 64) {
    return Status::InvalidArgument("num_threads must be in [1, 64]");
  }
  return Status::Ok();
}

double TourCost(const CostMatrix& costs, const std::vector<int>& order, bool closed) {
  const size_t n = order.size();
  double total = 0.0;
  for (size_t p = 0; p + 1 < n; ++p) total += costs.at(order[p], order[p + 1]);
  if (closed && n > 1) total += costs.at(order[n - 1], order[0]);
  return total;
}

TspSummary SolveTsp(const CostMatrix& costs, const TspOptions& options) {
  return Solve(costs, options, SearchMethod::kLinKernighan);
}

TspSummary SolveTspBaseline(const CostMatrix& costs, const TspOptions& options) {
  return Solve(costs, options, SearchMethod::kTwoOptOrOpt);
}

}  // namespace vantage
