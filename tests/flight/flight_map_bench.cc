// Benchmark of the onboard occupancy map and the view-angle planner (issue 4, parts 1 and 4).
// Scenes are built in code with fixed seeds, so runs on different machines compare.
//
//   flight_map_bench [--json] [--repeats N]
//
// Prints median and p99 (ms) of: inserting a 20,000-point LiDAR scan (including the
// distance-field update), view-angle selection over 72 yaws, blocked-viewpoint checks and
// MarkScanned; plus the peak resident set size.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <time.h>

#include "core/common/angles.h"
#include "core/common/percentiles.h"
#include "core/flight/occupancy_map.h"
#include "core/flight/view_angle_planner.h"

namespace vantage {
namespace {

// Scans at the start of the insertion run, into unknown space, kept out of the median/p99.
constexpr int kWarmupScans = 5;

// Room of about 12 m x 10 m x 3 m with one unforeseen box. The wall planes run through voxel
// centres of the 0.1 m map, so that range noise keeps returns in the reference voxels.
const Eigen::Vector3d kRoomMin(-6.05, -5.05, -0.05);
const Eigen::Vector3d kRoomMax(6.05, 5.05, 3.05);
const Eigen::Vector3d kBoxMin(2.0, 1.0, 0.0);
const Eigen::Vector3d kBoxMax(3.0, 2.0, 2.0);

struct Stats {
  double median_ms = 0.0;
  double p99_ms = 0.0;
};

Stats Summarize(std::vector<double> ms) {
  Stats s;
  if (ms.empty()) return s;
  const std::vector<double> q = NearestRankPercentiles(std::move(ms), {0.5, 0.99});
  s.median_ms = q[0];
  s.p99_ms = q[1];
  return s;
}

double PeakRssMb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::atof(line.c_str() + 6) / 1024.0;
  }
  return 0.0;
}

// Distance along the unit ray to where it leaves the room (the origin is inside).
double ExitDistance(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (d[a] > 1e-12) t = std::min(t, (kRoomMax[a] - o[a]) / d[a]);
    if (d[a] < -1e-12) t = std::min(t, (kRoomMin[a] - o[a]) / d[a]);
  }
  return t;
}

// Distance along the ray to where it enters the box, or +inf.
double BoxEntry(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t0 = 0.0;
  double t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < kBoxMin[a] || o[a] > kBoxMax[a]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double ta = (kBoxMin[a] - o[a]) / d[a];
    double tb = (kBoxMax[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1 ? t0 : std::numeric_limits<double>::infinity();
}

// A spinning LiDAR with 40 rings over +-30 deg and 500 columns: 20,000 returns in the sensor
// frame, with 1 cm range noise.
std::vector<Eigen::Vector3d> LidarScan(const Eigen::Isometry3d& T_WS, std::mt19937* rng) {
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<Eigen::Vector3d> points_S;
  points_S.reserve(20000);
  const Eigen::Vector3d o = T_WS.translation();
  for (int ring = 0; ring < 40; ++ring) {
    const double elevation = (-30.0 + 60.0 * ring / 39.0) * kPi / 180.0;
    for (int col = 0; col < 500; ++col) {
      const double azimuth = 2.0 * kPi * col / 500.0;
      const Eigen::Vector3d d_S(std::cos(elevation) * std::cos(azimuth),
                                std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
      const Eigen::Vector3d d_W = T_WS.linear() * d_S;
      const double t = std::min(ExitDistance(o, d_W), BoxEntry(o, d_W)) + noise(*rng);
      points_S.push_back(d_S * t);
    }
  }
  return points_S;
}

std::vector<Eigen::Vector3d> RoomReference() {
  std::vector<Eigen::Vector3d> points;
  const double h = 0.1;
  for (double x = kRoomMin.x(); x <= kRoomMax.x() + 1e-9; x += h) {
    for (double y = kRoomMin.y(); y <= kRoomMax.y() + 1e-9; y += h) {
      points.emplace_back(x, y, kRoomMin.z());
      points.emplace_back(x, y, kRoomMax.z());
    }
    for (double z = kRoomMin.z(); z <= kRoomMax.z() + 1e-9; z += h) {
      points.emplace_back(x, kRoomMin.y(), z);
      points.emplace_back(x, kRoomMax.y(), z);
    }
  }
  for (double y = kRoomMin.y(); y <= kRoomMax.y() + 1e-9; y += h) {
    for (double z = kRoomMin.z(); z <= kRoomMax.z() + 1e-9; z += h) {
      points.emplace_back(kRoomMin.x(), y, z);
      points.emplace_back(kRoomMax.x(), y, z);
    }
  }
  return points;
}

std::vector<SurfaceSample> WallSamples() {
  std::vector<SurfaceSample> samples;
  const double h = 0.1;
  for (double z = 0.05; z < kRoomMax.z(); z += h) {
    for (double x = kRoomMin.x() + 0.05; x < kRoomMax.x(); x += h) {
      samples.push_back({Eigen::Vector3d(x, kRoomMin.y() + 0.05, z), Eigen::Vector3d::UnitY()});
      samples.push_back({Eigen::Vector3d(x, kRoomMax.y() - 0.05, z), -Eigen::Vector3d::UnitY()});
    }
    for (double y = kRoomMin.y() + 0.05; y < kRoomMax.y(); y += h) {
      samples.push_back({Eigen::Vector3d(kRoomMin.x() + 0.05, y, z), Eigen::Vector3d::UnitX()});
      samples.push_back({Eigen::Vector3d(kRoomMax.x() - 0.05, y, z), -Eigen::Vector3d::UnitX()});
    }
  }
  return samples;
}

Eigen::Isometry3d SensorPose(int i) {
  // A slow loop around the room centre at 1.5 m height, turning as it goes.
  const double s = 0.1 * i;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(-1.0 + 2.0 * std::cos(s), -1.0 + 1.5 * std::sin(s), 1.5);
  T.linear() = Eigen::AngleAxisd(0.3 * s, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

double Ms(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// CPU time of this thread, ms: unlike wall time it does not count the time other processes
// on the shared machine hold the core.
double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * ts.tv_sec + 1e-6 * ts.tv_nsec;
}

// With `json_fields` non-null, stores the JSON members (no braces, no peak RSS) there instead
// of printing; the merged flight_bench uses that.
int Run(bool json, int repeats, std::string* json_fields) {
  using Clock = std::chrono::steady_clock;
  OccupancyMapOptions map_options;
  map_options.bounds_min_W = kRoomMin - Eigen::Vector3d::Constant(0.5);
  map_options.bounds_max_W = kRoomMax + Eigen::Vector3d::Constant(0.5);
  std::unique_ptr<OccupancyMap> map;
  const auto t_create = Clock::now();
  const Status status = OccupancyMap::CreateFromPoints(map_options, RoomReference(), &map);
  const double create_ms = Ms(t_create, Clock::now());
  if (!status.ok()) {
    std::fprintf(stderr, "flight_map_bench: %s\n", status.ToString().c_str());
    return 1;
  }

  // Map insertion: scans from a moving sensor, each 20,000 returns.
  std::mt19937 rng(42);
  std::vector<double> insert_ms;
  std::vector<double> insert_cpu_ms;
  std::vector<double> warmup_ms;
  std::vector<double> warmup_cpu_ms;
  ScanInsertSummary last;
  for (int i = 0; i < repeats + kWarmupScans; ++i) {
    const Eigen::Isometry3d T_WS = SensorPose(i);
    const std::vector<Eigen::Vector3d> scan = LidarScan(T_WS, &rng);
    const double c0 = ThreadCpuMs();
    const auto t0 = Clock::now();
    last = map->InsertScan(scan, T_WS, {});
    const double wall = Ms(t0, Clock::now());
    const double cpu = ThreadCpuMs() - c0;
    // The first scans create the octree's free space; they are reported on their own.
    if (i < kWarmupScans) {
      warmup_ms.push_back(wall);
      warmup_cpu_ms.push_back(cpu);
    } else {
      insert_ms.push_back(wall);
      insert_cpu_ms.push_back(cpu);
    }
  }

  // Per-point tracing (no discretization), for comparison.
  OccupancyMapOptions raw_options = map_options;
  raw_options.discretize_scan = false;
  std::unique_ptr<OccupancyMap> raw_map;
  OccupancyMap::CreateFromPoints(raw_options, RoomReference(), &raw_map);
  std::mt19937 rng_raw(42);
  std::vector<double> raw_insert_ms;
  for (int i = 0; i < std::min(repeats, 30) + kWarmupScans; ++i) {
    const Eigen::Isometry3d T_WS = SensorPose(i);
    const std::vector<Eigen::Vector3d> scan = LidarScan(T_WS, &rng_raw);
    const auto t0 = Clock::now();
    raw_map->InsertScan(scan, T_WS, {});
    if (i >= kWarmupScans) raw_insert_ms.push_back(Ms(t0, Clock::now()));
  }

  // Distance queries.
  std::uniform_real_distribution<double> ux(-5.5, 5.5), uy(-4.5, 4.5), uz(0.3, 2.7);
  std::vector<Eigen::Vector3d> probes;
  for (int i = 0; i < 100000; ++i) probes.emplace_back(ux(rng), uy(rng), uz(rng));
  double checksum = 0.0;
  const auto t_dist = Clock::now();
  for (const Eigen::Vector3d& p : probes) {
    Eigen::Vector3d g;
    checksum += map->Distance(p, &g);
  }
  const double distance_us = 1000.0 * Ms(t_dist, Clock::now()) / probes.size();

  // View angle.
  ViewAnglePlanner planner(ViewAnglePlannerOptions(), CameraModel(), WallSamples());
  if (!planner.status().ok()) {
    std::fprintf(stderr, "flight_map_bench: %s\n", planner.status().ToString().c_str());
    return 1;
  }
  std::vector<Viewpoint> viewpoints;
  for (int i = 0; i < 20; ++i) {
    Viewpoint v;
    v.id = ViewpointId(i);
    const double a = 2.0 * kPi * i / 20.0;
    v.p_W = Eigen::Vector3d(3.5 * std::cos(a), 3.0 * std::sin(a), 1.5);
    v.yaw_rad = a;  // Facing the nearest wall outward.
    viewpoints.push_back(v);
  }
  const auto t_blocked = Clock::now();
  const std::vector<BlockedViewpoint> blocked = planner.UpdateBlockedViewpoints(*map, viewpoints);
  const double blocked_ms_per_viewpoint = Ms(t_blocked, Clock::now()) / viewpoints.size();

  std::vector<double> select_ms;
  std::vector<double> select_cpu_ms;
  std::vector<double> mark_ms;
  ViewAngleSummary summary;
  int rays = 0;
  for (int i = 0; i < repeats; ++i) {
    // At the viewpoints (1.5-2.5 m from the walls), where the executor adapts the view angle.
    const Eigen::Vector3d p =
        viewpoints[i % viewpoints.size()].p_W + Eigen::Vector3d(0.05 * (i % 7), 0.0, 0.0);
    const double nominal = 0.37 * i;
    const double c0 = ThreadCpuMs();
    auto t0 = Clock::now();
    summary = planner.SelectYaw(*map, p, nominal);
    select_ms.push_back(Ms(t0, Clock::now()));
    select_cpu_ms.push_back(ThreadCpuMs() - c0);
    rays += summary.rays_cast;
    t0 = Clock::now();
    planner.MarkScanned(*map, p, summary.yaw_rad);
    mark_ms.push_back(Ms(t0, Clock::now()));
  }

  const Stats insert = Summarize(insert_ms);
  const Stats insert_cpu = Summarize(insert_cpu_ms);
  const double warmup_max_ms = *std::max_element(warmup_ms.begin(), warmup_ms.end());
  const double warmup_max_cpu_ms = *std::max_element(warmup_cpu_ms.begin(), warmup_cpu_ms.end());
  const Stats select_cpu = Summarize(select_cpu_ms);
  double load1 = 0.0;
  if (FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &load1) != 1) load1 = 0.0;
    std::fclose(f);
  }
  const Stats raw_insert = Summarize(raw_insert_ms);
  const Stats select = Summarize(select_ms);
  const Stats mark = Summarize(mark_ms);
  const double rss = PeakRssMb();
  if (json_fields != nullptr) {
    char buffer[2048];
    std::snprintf(buffer, sizeof(buffer),
                  "\"map_insert_ms\": {\"median\": %.3f, \"p99\": %.3f}, "
                  "\"map_insert_cpu_ms\": {\"median\": %.3f, \"p99\": %.3f}, "
                  "\"map_insert_warmup_max_ms\": %.3f, "
                  "\"view_angle_ms\": {\"median\": %.3f, \"p99\": %.3f}, "
                  "\"view_angle_cpu_ms\": {\"median\": %.3f, \"p99\": %.3f}, "
                  "\"mark_scanned_ms\": {\"median\": %.3f, \"p99\": %.3f}, "
                  "\"blocked_check_ms_per_viewpoint\": %.3f, \"distance_query_us\": %.4f, "
                  "\"map_create_ms\": %.1f, \"map_repeats\": %d",
                  insert.median_ms, insert.p99_ms, insert_cpu.median_ms, insert_cpu.p99_ms,
                  warmup_max_ms, select.median_ms, select.p99_ms, select_cpu.median_ms,
                  select_cpu.p99_ms, mark.median_ms, mark.p99_ms, blocked_ms_per_viewpoint,
                  distance_us, create_ms, repeats);
    *json_fields = buffer;
  } else if (json) {
    std::printf(
        "{\"map_insert_ms\": {\"median\": %.3f, \"p99\": %.3f}, "
        "\"map_insert_cpu_ms\": {\"median\": %.3f, \"p99\": %.3f}, "
        "\"map_insert_warmup_max_ms\": %.3f, \"map_insert_warmup_max_cpu_ms\": %.3f, "
        "\"map_insert_undiscretized_ms\": {\"median\": %.3f, \"p99\": %.3f}, "
        "\"view_angle_ms\": {\"median\": %.3f, \"p99\": %.3f}, "
        "\"view_angle_cpu_ms\": {\"median\": %.3f, \"p99\": %.3f}, "
        "\"mark_scanned_ms\": {\"median\": %.3f, \"p99\": %.3f}, "
        "\"blocked_check_ms_per_viewpoint\": %.3f, \"distance_query_us\": %.4f, "
        "\"map_create_ms\": %.1f, \"scan_points\": 20000, \"candidate_yaws\": 72, "
        "\"repeats\": %d, \"load_average_1min\": %.2f, \"peak_rss_mb\": %.1f}\n",
        insert.median_ms, insert.p99_ms, insert_cpu.median_ms, insert_cpu.p99_ms, warmup_max_ms,
        warmup_max_cpu_ms, raw_insert.median_ms, raw_insert.p99_ms, select.median_ms, select.p99_ms,
        select_cpu.median_ms, select_cpu.p99_ms, mark.median_ms, mark.p99_ms,
        blocked_ms_per_viewpoint, distance_us, create_ms, repeats, load1, rss);
  } else {
    std::printf("flight_map_bench (%d repeats, single thread)\n", repeats);
    std::printf("  map create (room reference, %d voxels): %.1f ms\n",
                map->ReferenceOccupiedCount(), create_ms);
    std::printf("  map insert 20,000-point scan, discretized: median %.2f ms, p99 %.2f ms\n",
                insert.median_ms, insert.p99_ms);
    std::printf("    thread CPU time: median %.2f ms, p99 %.2f ms\n", insert_cpu.median_ms,
                insert_cpu.p99_ms);
    std::printf(
        "    first %d scans (into unknown space, not in the above): max %.2f ms wall, "
        "%.2f ms CPU\n",
        kWarmupScans, warmup_max_ms, warmup_max_cpu_ms);
    std::printf("    last scan: %d free updates, %d occupied updates, %d new voxels\n",
                last.free_updates, last.occupied_updates, last.new_occupied_voxels);
    std::printf("  map insert 20,000-point scan, per point:   median %.2f ms, p99 %.2f ms\n",
                raw_insert.median_ms, raw_insert.p99_ms);
    std::printf("  distance + gradient query: %.3f us (checksum %.1f)\n", distance_us, checksum);
    std::printf(
        "  view angle, 72 yaws over %d samples in %d cells: median %.3f ms, p99 %.3f ms "
        "(%.0f rays/call)\n",
        planner.sample_count(), planner.cell_count(), select.median_ms, select.p99_ms,
        static_cast<double>(rays) / repeats);
    std::printf("    thread CPU time: median %.3f ms, p99 %.3f ms\n", select_cpu.median_ms,
                select_cpu.p99_ms);
    std::printf("  mark scanned: median %.3f ms, p99 %.3f ms\n", mark.median_ms, mark.p99_ms);
    std::printf("  blocked-viewpoint check: %.3f ms per viewpoint (%zu of %zu blocked)\n",
                blocked_ms_per_viewpoint, blocked.size(), viewpoints.size());
    std::printf("  peak RSS: %.1f MB; 1-min load average at the end %.2f on this machine\n", rss,
                load1);
  }
  return 0;
}

}  // namespace

// Entry point for the merged bench (tests/flight/flight_bench.cc).
std::string FlightMapBenchJsonFields(int repeats) {
  std::string fields;
  Run(true, repeats, &fields);
  return fields;
}

}  // namespace vantage

#ifndef VANTAGE_FLIGHT_BENCH_MERGED
int main(int argc, char** argv) {
  bool json = false;
  int repeats = 100;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--json") == 0) {
      json = true;
    } else if (std::strcmp(argv[i], "--repeats") == 0 && i + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr, "usage: flight_map_bench [--json] [--repeats N]\n");
      return 2;
    }
  }
  return vantage::Run(json, repeats, nullptr);
}
#endif  // VANTAGE_FLIGHT_BENCH_MERGED
