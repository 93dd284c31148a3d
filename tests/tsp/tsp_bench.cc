// Benchmark of SolveTsp against the 2-opt + Or-opt baseline on TSPLIB instances.
// Usage: tsp_bench <tsplib folder> [--csv] [--seconds S] [--threads T] [--seed K] [--only a,b]
// The folder must hold OPTIMA.txt ("name optimum type dimension source" lines) and the
// <name>.tsp / <name>.atsp files. Node order is shuffled with a fixed seed before solving
// (pr2392.tsp is stored in optimal order).
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <numeric>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/common/errors.h"
#include "core/tsp/tsp_solver.h"
#include "formats/tsplib.h"

namespace {

struct Entry {
  std::string name;
  double optimum = 0.0;
};

std::vector<Entry> ReadOptima(const std::string& folder) {
  std::ifstream in(folder + "/OPTIMA.txt");
  if (!in) throw vantage::InputError(folder + "/OPTIMA.txt", "cannot open the optima list");
  std::vector<Entry> entries;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    Entry e;
    if (fields >> e.name >> e.optimum) entries.push_back(e);
  }
  return entries;
}

bool Exists(const std::string& path) { return std::ifstream(path).good(); }

// Fixed-seed Fisher-Yates with a portable generator.
std::vector<int> Shuffled(int n, uint64_t seed) {
  std::vector<int> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  uint64_t state = seed;
  for (int i = n - 1; i > 0; --i) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    const int j = static_cast<int>((state >> 33) % static_cast<uint64_t>(i + 1));
    std::swap(perm[i], perm[j]);
  }
  return perm;
}

}  // namespace

int main(int argc, char** argv) {
  std::string folder;
  bool csv = false;
  double seconds = 2.0;
  int threads = 2;
  uint64_t seed = 1;
  std::set<std::string> only;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    auto value = [&]() -> std::string {
      if (a + 1 >= argc) {
        std::fprintf(stderr, "tsp_bench: %s needs a value\n", arg.c_str());
        std::exit(2);
      }
      return argv[++a];
    };
    if (arg == "--csv") {
      csv = true;
    } else if (arg == "--seconds") {
      seconds = std::atof(value().c_str());
    } else if (arg == "--threads") {
      threads = std::atoi(value().c_str());
    } else if (arg == "--seed") {
      seed = std::strtoull(value().c_str(), nullptr, 10);
    } else if (arg == "--only") {
      std::istringstream names(value());
      std::string name;
      while (std::getline(names, name, ',')) only.insert(name);
    } else if (folder.empty()) {
      folder = arg;
    } else {
      std::fprintf(stderr, "tsp_bench: unexpected argument '%s'\n", arg.c_str());
      return 2;
    }
  }
  if (folder.empty()) {
    std::fprintf(stderr,
                 "usage: tsp_bench <tsplib folder> [--csv] [--seconds S] [--threads T] "
                 "[--seed K] [--only a,b]\n");
    return 2;
  }
  try {
    const std::vector<Entry> entries = ReadOptima(folder);
    if (csv) {
      std::printf("solver,name,n,optimum,cost,gap_pct,seconds\n");
    } else {
      std::printf("budget %.2f s per solver and instance, %d threads, seed %llu\n", seconds,
                  threads, static_cast<unsigned long long>(seed));
      std::printf(
          "| instance | n | optimum | solver | cost | gap %% | seconds | to best s | "
          "trials |\n|---|---:|---:|---|---:|---:|---:|---:|---:|\n");
    }
    for (const Entry& e : entries) {
      if (!only.empty() && !only.count(e.name)) continue;
      std::string path = folder + "/" + e.name + ".tsp";
      if (!Exists(path)) path = folder + "/" + e.name + ".atsp";
      if (!Exists(path)) {
        std::fprintf(stderr, "tsp_bench: skipping %s (no .tsp or .atsp file)\n", e.name.c_str());
        continue;
      }
      const vantage::TsplibInstance inst = vantage::ReadTsplib(path);
      const vantage::CostMatrix original = inst.ToCostMatrix();
      const int n = original.size();
      const std::vector<int> perm = Shuffled(n, 12345);
      vantage::CostMatrix costs(n);
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) costs.at(i, j) = original.at(perm[i], perm[j]);
      }
      vantage::TspOptions options;
      options.time_budget_s = seconds;
      options.max_trials = std::numeric_limits<int>::max();
      options.num_threads = threads;
      options.seed = seed;
      for (int s = 0; s < 2; ++s) {
        const bool ours = s == 0;
        const vantage::TspSummary r =
            ours ? vantage::SolveTsp(costs, options) : vantage::SolveTspBaseline(costs, options);
        const double gap = 100.0 * (r.cost - e.optimum) / e.optimum;
        const char* solver = ours ? "vantage" : "baseline";
        if (csv) {
          std::printf("%s,%s,%d,%.0f,%.0f,%.4f,%.3f\n", solver, e.name.c_str(), n, e.optimum,
                      r.cost, gap, r.seconds);
        } else {
          std::printf("| %s | %d | %.0f | %s | %.0f | %.3f | %.2f | %.2f | %d |\n", e.name.c_str(),
                      n, e.optimum, solver, r.cost, gap, r.seconds, r.seconds_to_best, r.trials);
        }
        std::fflush(stdout);
      }
    }
  } catch (const vantage::InputError& error) {
    std::fprintf(stderr, "tsp_bench: error: %s: %s\n", error.file().c_str(), error.what());
    return 2;
  }
  return 0;
}
