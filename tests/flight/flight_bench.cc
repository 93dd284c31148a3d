// Merged bench of the onboard flight stack (issue 4): runs the scenes of
// flight_control_bench.cc (MPC at N = 30 with 5 people, walls and pillars; B-spline replans of
// 10 m past pillars) and flight_map_bench.cc (20,000-point scans into the room map; view-angle
// selection over 72 yaws) in one process, single-threaded, and reports the figures of
// docs/benchmarks.md. Both files are compiled into this target with
// VANTAGE_FLIGHT_BENCH_MERGED, which leaves out their own main().
//
//   flight_bench [--json] [--repeats N]
//
// With --json it prints one JSON object with mpc_solve_ms, bspline_replan_ms, view_angle_ms and
// map_insert_ms (each {"median", "p99"} in wall milliseconds, with CPU-time twins) and
// peak_rss_mb (VmHWM of the whole process, i.e. both scenes' maps and solvers).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

namespace vantage {
// Defined in flight_control_bench.cc and flight_map_bench.cc.
std::string FlightControlBenchJsonFields();
std::string FlightMapBenchJsonFields(int repeats);
}  // namespace vantage

namespace {

double PeakRssMb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::atof(line.c_str() + 6) / 1024.0;
  }
  return 0.0;
}

double LoadAverage() {
  double load1 = 0.0;
  if (FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &load1) != 1) load1 = 0.0;
    std::fclose(f);
  }
  return load1;
}

}  // namespace

int main(int argc, char** argv) {
  bool json = false;
  int repeats = 100;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--json") == 0) {
      json = true;
    } else if (std::strcmp(argv[i], "--repeats") == 0 && i + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr, "usage: flight_bench [--json] [--repeats N]\n");
      return 2;
    }
  }
  const double load_before = LoadAverage();
  const std::string control = vantage::FlightControlBenchJsonFields();
  const std::string map = vantage::FlightMapBenchJsonFields(repeats);
  const double rss = PeakRssMb();
  const double load_after = LoadAverage();
  if (json) {
    std::printf("{%s, %s, \"load_average_1min\": [%.2f, %.2f], \"peak_rss_mb\": %.1f}\n",
                control.c_str(), map.c_str(), load_before, load_after, rss);
  } else {
    std::printf("flight_bench (single thread)\n  %s\n  %s\n  load %.2f -> %.2f, peak RSS %.1f MB\n",
                control.c_str(), map.c_str(), load_before, load_after, rss);
  }
  return 0;
}
