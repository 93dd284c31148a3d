#include "core/tsp/tsp_solver.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "formats/tsplib.h"
#include "tests/support/shared_data.h"

namespace vantage {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

CostMatrix RandomEuclidean(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<double> x(n), y(n);
  for (int i = 0; i < n; ++i) {
    x[i] = static_cast<double>(rng() % 1000);
    y[i] = static_cast<double>(rng() % 1000);
  }
  return CostMatrix::FromFunction(
      n, [&](int i, int j) { return std::hypot(x[i] - x[j], y[i] - y[j]); });
}

CostMatrix RandomAsymmetric(int n, unsigned seed) {
  std::mt19937 rng(seed);
  return CostMatrix::FromFunction(n, [&](int, int) { return 1.0 + rng() % 100; });
}

bool IsPermutation(const std::vector<int>& order, int n) {
  if (static_cast<int>(order.size()) != n) return false;
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < n; ++i) {
    if (sorted[i] != i) return false;
  }
  return true;
}

// Exact optimum by Held-Karp dynamic programming over subsets (n <= 12).
double HeldKarp(const CostMatrix& c, const TspOptions& o) {
  const int n = c.size();
  const int full = 1 << n;
  std::vector<double> dp(static_cast<size_t>(full) * n, kInf);
  dp[(1u << o.start) * n + o.start] = 0.0;
  for (int mask = 1; mask < full; ++mask) {
    if (!(mask & (1 << o.start))) continue;
    for (int j = 0; j < n; ++j) {
      const double v = dp[static_cast<size_t>(mask) * n + j];
      if (v == kInf) continue;
      for (int k = 0; k < n; ++k) {
        if (mask & (1 << k)) continue;
        double& next = dp[static_cast<size_t>(mask | (1 << k)) * n + k];
        next = std::min(next, v + c.at(j, k));
      }
    }
  }
  double best = kInf;
  for (int j = 0; j < n; ++j) {
    const double v = dp[static_cast<size_t>(full - 1) * n + j];
    if (o.kind == TourKind::kClosed) best = std::min(best, v + (n > 1 ? c.at(j, o.start) : 0.0));
    if (o.kind == TourKind::kOpenFixedStart) best = std::min(best, v);
    if (o.kind == TourKind::kOpenFixedStartEnd && j == o.end) best = v;
  }
  return best;
}

TspOptions Options(TourKind kind, int start, int end) {
  TspOptions o;
  o.kind = kind;
  o.start = start;
  o.end = kind == TourKind::kOpenFixedStartEnd ? end : -1;
  o.max_trials = 3000;
  return o;
}

void CheckAgainstHeldKarp(const CostMatrix& c, const std::string& label) {
  const int n = c.size();
  const TourKind kinds[] = {TourKind::kClosed, TourKind::kOpenFixedStart,
                            TourKind::kOpenFixedStartEnd};
  for (TourKind kind : kinds) {
    const TspOptions o = Options(kind, 1, n - 1);
    const double optimum = HeldKarp(c, o);
    for (int solver = 0; solver < 2; ++solver) {
      const TspSummary r = solver == 0 ? SolveTsp(c, o) : SolveTspBaseline(c, o);
      const std::string what = label + " kind " + std::to_string(static_cast<int>(kind)) +
                               (solver == 0 ? " vantage" : " baseline");
      ASSERT_TRUE(r.status.ok()) << what << ": " << r.status.ToString();
      ASSERT_TRUE(IsPermutation(r.order, n)) << what;
      EXPECT_EQ(r.order.front(), o.start) << what;
      if (kind == TourKind::kOpenFixedStartEnd) {
        EXPECT_EQ(r.order.back(), o.end) << what;
      }
      EXPECT_NEAR(r.cost, TourCost(c, r.order, kind == TourKind::kClosed), 1e-9) << what;
      EXPECT_NEAR(r.cost, optimum, 1e-6) << what;
    }
  }
}

TEST(TspSolverTest, MatchesHeldKarpOnSmallSymmetricInstances) {
  for (int n = 4; n <= 12; ++n) {
    for (unsigned seed = 1; seed <= 3; ++seed) {
      CheckAgainstHeldKarp(RandomEuclidean(n, 100 * n + seed),
                           "euclidean n=" + std::to_string(n) + " seed=" + std::to_string(seed));
    }
  }
}

TEST(TspSolverTest, MatchesHeldKarpOnSmallAsymmetricInstances) {
  for (int n = 4; n <= 12; ++n) {
    for (unsigned seed = 1; seed <= 3; ++seed) {
      CheckAgainstHeldKarp(RandomAsymmetric(n, 100 * n + seed),
                           "asymmetric n=" + std::to_string(n) + " seed=" + std::to_string(seed));
    }
  }
}

TEST(TspSolverTest, RespectsFixedStartAndEnd) {
  const CostMatrix sym = RandomEuclidean(120, 7);
  const CostMatrix asym = RandomAsymmetric(90, 8);
  for (const CostMatrix* c : {&sym, &asym}) {
    const int n = c->size();
    TspOptions o = Options(TourKind::kOpenFixedStartEnd, 17, 42);
    const TspSummary r = SolveTsp(*c, o);
    ASSERT_TRUE(r.status.ok());
    ASSERT_TRUE(IsPermutation(r.order, n));
    EXPECT_EQ(r.order.front(), 17);
    EXPECT_EQ(r.order.back(), 42);
    EXPECT_NEAR(r.cost, TourCost(*c, r.order, false), 1e-9);

    o = Options(TourKind::kOpenFixedStart, 5, -1);
    const TspSummary s = SolveTsp(*c, o);
    ASSERT_TRUE(IsPermutation(s.order, n));
    EXPECT_EQ(s.order.front(), 5);
    EXPECT_NEAR(s.cost, TourCost(*c, s.order, false), 1e-9);

    o = Options(TourKind::kClosed, 9, -1);
    const TspSummary t = SolveTsp(*c, o);
    ASSERT_TRUE(IsPermutation(t.order, n));
    EXPECT_EQ(t.order.front(), 9);
    EXPECT_NEAR(t.cost, TourCost(*c, t.order, true), 1e-9);
  }
}

TEST(TspSolverTest, OpenPathCostsNoMoreThanClosedTourMinusLongestEdge) {
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const CostMatrix c = RandomEuclidean(80, seed);
    const TspSummary closed = SolveTsp(c, Options(TourKind::kClosed, 0, -1));
    const int n = c.size();
    // Dropping the longer of the two closed-tour edges at `start` leaves a path from start.
    const int start = closed.order[0];
    const double longest_at_start = std::max(c.at(closed.order[0], closed.order[1]),
                                             c.at(closed.order[n - 1], closed.order[0]));
    const TspSummary open = SolveTsp(c, Options(TourKind::kOpenFixedStart, start, -1));
    EXPECT_LE(open.cost, closed.cost - longest_at_start + 1e-9) << "seed " << seed;
  }
}

TEST(TspSolverTest, SameSeedGivesSameResult) {
  const CostMatrix c = RandomEuclidean(300, 3);
  for (int threads : {1, 2}) {
    TspOptions o = Options(TourKind::kClosed, 0, -1);
    o.num_threads = threads;
    o.seed = 42;
    o.max_trials = 1500;
    const TspSummary a = SolveTsp(c, o);
    const TspSummary b = SolveTsp(c, o);
    EXPECT_EQ(a.order, b.order) << threads << " threads";
    EXPECT_EQ(a.cost, b.cost);
    EXPECT_EQ(a.trials, 1500);
    EXPECT_EQ(a.trials, b.trials);
    EXPECT_EQ(a.termination, "max_trials reached");
    o.seed = 43;
    const TspSummary other = SolveTsp(c, o);
    EXPECT_TRUE(IsPermutation(other.order, 300));
  }
}

TEST(TspSolverTest, SameSeedGivesSameResultOverSeveralThreadEpochs) {
  // 2 threads exchange their best tours every 5000 trials each: 22000 trials = 3 epochs.
  const CostMatrix c = RandomEuclidean(60, 4);
  TspOptions o = Options(TourKind::kOpenFixedStart, 7, -1);
  o.num_threads = 2;
  o.seed = 9;
  o.max_trials = 22000;
  const TspSummary a = SolveTsp(c, o);
  const TspSummary b = SolveTsp(c, o);
  EXPECT_EQ(a.trials, 22000);
  EXPECT_EQ(a.order, b.order);
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_TRUE(IsPermutation(a.order, 60));
  EXPECT_EQ(a.order.front(), 7);
}

TEST(TspSolverTest, DegenerateSizes) {
  for (int n = 1; n <= 3; ++n) {
    const CostMatrix sym = RandomEuclidean(n, 11);
    const CostMatrix asym = RandomAsymmetric(n, 12);
    for (const CostMatrix* c : {&sym, &asym}) {
      for (TourKind kind :
           {TourKind::kClosed, TourKind::kOpenFixedStart, TourKind::kOpenFixedStartEnd}) {
        const TspOptions o = Options(kind, 0, n - 1);
        const TspSummary r = SolveTsp(*c, o);
        ASSERT_TRUE(r.status.ok()) << r.status.ToString();
        ASSERT_TRUE(IsPermutation(r.order, n));
        EXPECT_EQ(r.order.front(), 0);
        if (kind == TourKind::kOpenFixedStartEnd) {
          EXPECT_EQ(r.order.back(), n - 1);
        }
        EXPECT_NEAR(r.cost, HeldKarp(*c, o), 1e-9);
      }
    }
  }
  const TspSummary one = SolveTsp(CostMatrix(1), TspOptions());
  EXPECT_EQ(one.order, std::vector<int>{0});
  EXPECT_EQ(one.cost, 0.0);
}

TEST(TspSolverTest, AllPointsEqual) {
  const CostMatrix c(40);  // every cost 0
  for (TourKind kind :
       {TourKind::kClosed, TourKind::kOpenFixedStart, TourKind::kOpenFixedStartEnd}) {
    const TspSummary r = SolveTsp(c, Options(kind, 3, 4));
    ASSERT_TRUE(r.status.ok());
    EXPECT_TRUE(IsPermutation(r.order, 40));
    EXPECT_EQ(r.cost, 0.0);
  }
}

TEST(TspSolverTest, AvoidsForbiddenEdges) {
  const int n = 60;
  CostMatrix c = RandomEuclidean(n, 21);
  // Forbid about half of the edges, but keep one Hamiltonian cycle allowed.
  std::mt19937 rng(5);
  std::vector<int> cycle(n);
  std::iota(cycle.begin(), cycle.end(), 0);
  std::shuffle(cycle.begin(), cycle.end(), rng);
  std::vector<char> keep(static_cast<size_t>(n) * n, 0);
  for (int p = 0; p < n; ++p) {
    const int a = cycle[p];
    const int b = cycle[(p + 1) % n];
    keep[a * n + b] = keep[b * n + a] = 1;
  }
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if (!keep[i * n + j] && rng() % 2 == 0) c.at(i, j) = c.at(j, i) = kInf;
    }
  }
  for (TourKind kind : {TourKind::kClosed, TourKind::kOpenFixedStart}) {
    const TspSummary r = SolveTsp(c, Options(kind, 0, -1));
    ASSERT_TRUE(r.status.ok()) << r.status.ToString();
    ASSERT_TRUE(IsPermutation(r.order, n));
    EXPECT_TRUE(std::isfinite(r.cost));
  }

  // Node 0 cannot be left: no feasible tour exists.
  CostMatrix stuck = RandomEuclidean(20, 2);
  for (int j = 1; j < 20; ++j) stuck.at(0, j) = kInf;
  const TspSummary r = SolveTsp(stuck, Options(TourKind::kClosed, 0, -1));
  EXPECT_EQ(r.status.code(), StatusCode::kInfeasible);
  EXPECT_TRUE(IsPermutation(r.order, 20));
  EXPECT_EQ(r.cost, kInf);
}

TEST(TspSolverTest, RejectsInvalidOptionsAndCosts) {
  const CostMatrix c = RandomEuclidean(10, 1);
  TspOptions o;
  o.start = 10;
  EXPECT_NE(SolveTsp(c, o).status.message().find("start"), std::string::npos);
  o = TspOptions();
  o.kind = TourKind::kOpenFixedStartEnd;
  o.end = 0;
  EXPECT_NE(o.Validate(10).message().find("end"), std::string::npos);
  o.end = -1;
  EXPECT_NE(o.Validate(10).message().find("end"), std::string::npos);
  o = TspOptions();
  o.end = 3;
  EXPECT_NE(o.Validate(10).message().find("end"), std::string::npos);
  o = TspOptions();
  o.num_threads = 0;
  EXPECT_NE(o.Validate(10).message().find("num_threads"), std::string::npos);
  o = TspOptions();
  o.time_budget_s = -1.0;
  EXPECT_NE(o.Validate(10).message().find("time_budget_s"), std::string::npos);
  o = TspOptions();
  o.max_trials = -5;
  EXPECT_NE(o.Validate(10).message().find("max_trials"), std::string::npos);
  EXPECT_EQ(TspOptions().Validate(0).code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(TspOptions().Validate(10).ok());

  CostMatrix bad = c;
  bad.at(2, 3) = std::nan("");
  const TspSummary r = SolveTsp(bad, TspOptions());
  EXPECT_EQ(r.status.code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(r.order.empty());
}

TEST(TspSolverTest, CostMatrixSymmetry) {
  CostMatrix c = RandomEuclidean(5, 1);
  EXPECT_TRUE(c.IsSymmetric());
  c.at(1, 2) = kInf;
  EXPECT_FALSE(c.IsSymmetric());
  c.at(2, 1) = kInf;
  EXPECT_TRUE(c.IsSymmetric());
  c.at(0, 4) += 1e-3;
  EXPECT_FALSE(c.IsSymmetric());
  EXPECT_TRUE(c.IsSymmetric(1e-2));
}

TEST(TspSolverTest, FindsOptimaOfSmallTsplibInstances) {
  const std::string dir = std::string(VANTAGE_SHARED_DIR) + "/tsplib/";
  struct Case {
    const char* file;
    double optimum;
  };
  const Case cases[] = {{"eil51.tsp", 426},     {"berlin52.tsp", 7542}, {"att48.tsp", 10628},
                        {"kroA100.tsp", 21282}, {"br17.atsp", 39},      {"ftv33.atsp", 1286},
                        {"ry48p.atsp", 14422}};
  for (const Case& k : cases) {
    if (!std::ifstream(dir + k.file).good()) {
      VANTAGE_SHARED_MISSING(dir << k.file << " is absent (shared TSPLIB data not installed)");
    }
    const CostMatrix c = ReadTsplib(dir + k.file).ToCostMatrix();
    TspOptions o;
    o.max_trials = 5000;
    const TspSummary r = SolveTsp(c, o);
    EXPECT_EQ(r.cost, k.optimum) << k.file;
  }
}

}  // namespace
}  // namespace vantage
