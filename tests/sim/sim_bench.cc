// Timings of the simulator's world queries and coverage metric on the shared maps, and the
// review pictures of one scenario. Not a test: prints numbers for docs/coverage.md and
// docs/benchmarks.md.
//   sim_bench [output_dir] [--lidar-only] [--scans N] [--map NAME]...
// --lidar-only times the LiDAR scans only (no distance queries, coverage or pictures); --scans
// sets the scans per timing (default 20); --map keeps only the named shared maps and the
// scenarios on them (e.g. --map tunnel.bt; for instruction counts under valgrind).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "core/common/angles.h"
#include "core/render/render.h"
#include "core/sim/coverage.h"
#include "core/sim/lidar.h"
#include "core/sim/world.h"
#include "formats/map_reader.h"
#include "formats/picture_files.h"
#include "formats/scenario_json.h"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace vantage {
namespace {

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// The two densities timed: the default 360 x 16 = 5,760 beams and the Livox Mid-360's 20,000
// points per scan as 625 x 32.
struct Density {
  int horizontal_beams;
  int vertical_beams;
};
constexpr Density kDensities[] = {{360, 16}, {625, 32}};

// Mean time of one LiDAR scan [s] of `density` with `threads` threads over `scans` scans from p
// (turning 0.1 rad and 0.1 s per scan); *points gets the mean number of returns.
int g_scans = 20;

double ScanSeconds(const World& world, const Eigen::Vector3d& p, const Density& density,
                   int threads, int scans, double* points) {
  LidarOptions options;
  options.horizontal_beams = density.horizontal_beams;
  options.vertical_beams = density.vertical_beams;
  options.threads = threads;
  LidarModel lidar(options);
  size_t total = 0;
  const auto t0 = Clock::now();
  for (int k = 0; k < scans; ++k) total += lidar.Scan(world, p, 0.1 * k, 0.1 * k).points_S.size();
  *points = static_cast<double>(total) / scans;
  return Seconds(t0, Clock::now()) / scans;
}

// Prints the scan times of both densities with 1 and 2 threads from p, and flags a thread-count
// mismatch in the number of returns.
void BenchScans(const std::string& label, const World& world, const Eigen::Vector3d& p) {
  const int scans = g_scans;
  for (const Density& density : kDensities) {
    double points_1 = 0.0, points_2 = 0.0;
    const double scan_1_s = ScanSeconds(world, p, density, 1, scans, &points_1);
    const double scan_2_s = ScanSeconds(world, p, density, 2, scans, &points_2);
    const int beams = density.horizontal_beams * density.vertical_beams;
    std::printf(
        "%-28s lidar %5d beams: 1 thread %.2f ms/scan (%.2f Mrays/s), 2 threads %.2f ms/scan, "
        "%.0f pts/scan%s\n",
        label.c_str(), beams, 1e3 * scan_1_s, beams / scan_1_s / 1e6, 1e3 * scan_2_s, points_1,
        points_1 == points_2 ? "" : " MISMATCH between 1 and 2 threads");
  }
}

void BenchWorld(const std::string& label, const World& world, const Eigen::Vector3d& p,
                bool lidar_only) {
  std::printf("%-28s tris %8zu nodes %8d\n", label.c_str(), world.triangles().size(),
              world.bvh_node_count());
  BenchScans(label, world, p);
  if (lidar_only) return;
  const auto t1 = Clock::now();
  const int queries = 20000;
  double sum = 0.0;
  for (int k = 0; k < queries; ++k) {
    const Eigen::Vector3d q =
        p + Eigen::Vector3d(std::sin(k * 0.37) * 5.0, std::cos(k * 0.23) * 5.0, 0.5 * std::sin(k));
    sum += world.Distance(q, 0.0).distance_m;
  }
  const auto t2 = Clock::now();
  std::printf("%-28s distance %.2f us/query (checksum %.1f)\n", label.c_str(),
              1e6 * Seconds(t1, t2) / queries, sum);
}

// Whether `name` is one of `maps` (all names when `maps` is empty).
bool Selected(const std::vector<std::string>& maps, const std::string& name) {
  return maps.empty() || std::find(maps.begin(), maps.end(), name) != maps.end();
}

}  // namespace
}  // namespace vantage

int main(int argc, char** argv) {
  using namespace vantage;
  const fs::path shared(VANTAGE_SHARED_DIR);
  fs::path out = "sim_bench_out";
  bool lidar_only = false;
  std::vector<std::string> maps;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--lidar-only") {
      lidar_only = true;
    } else if (arg == "--scans" && i + 1 < argc) {
      g_scans = std::max(1, std::atoi(argv[++i]));
    } else if (arg == "--map" && i + 1 < argc) {
      maps.push_back(argv[++i]);
    } else {
      out = argv[i];
    }
  }
  if (!lidar_only) fs::create_directories(out);
  // World queries on every shared map.
  for (const char* name : {"floorplan1.ply", "floorplan2.ply", "tunnel_straight.ply", "tunnel.bt",
                           "office_surface.pcd", "mocap.stl"}) {
    const fs::path path = shared / "maps" / name;
    if (!fs::exists(path) || !Selected(maps, name)) continue;
    const auto t0 = Clock::now();
    const SurfaceMap map = ReadSurfaceMap(path.string());
    const WorldDescription d = WorldFromMap(map, Scenario(), 0.1);
    const auto t1 = Clock::now();
    World world;
    if (!World::Build(d, &world).ok()) return 1;
    const auto t2 = Clock::now();
    std::printf("%-28s read+voxelise %.3f s, BVH build %.3f s\n", name, Seconds(t0, t1),
                Seconds(t1, t2));
    const Eigen::Vector3d mid = 0.5 * (world.map_min_W() + world.map_max_W());
    BenchWorld(name, world, Eigen::Vector3d(mid.x(), mid.y(), 1.0), lidar_only);
  }
  // Coverage metric on each scenario with a synthetic camera track: a 360 deg turn at the start
  // (72 frames), then the same at 4 points 3 m away. Only for timing and for the pictures.
  for (const auto& entry : fs::directory_iterator(shared / "scenarios")) {
    if (entry.path().extension() != ".json") continue;
    const Scenario s = ReadScenario(entry.path().string());
    if (!Selected(maps, fs::path(s.reference_map_path).filename().string())) continue;
    const SurfaceMap map = ReadSurfaceMap(s.reference_map_path);
    const WorldDescription d = WorldFromMap(map, s, 0.1);
    World world;
    if (!World::Build(d, &world).ok()) return 1;
    // LiDAR scans of the scenario world (map, static and moving boxes) from the start.
    BenchScans(s.name + " (start)", world, s.start_W);
    if (lidar_only) continue;
    const CameraModel camera;
    const CoverageOptions options;
    const auto t0 = Clock::now();
    const auto samples = SampleReferenceSurface(world, options.sample_spacing_m);
    const auto t1 = Clock::now();
    const CoverageTargets targets = FindCoverageTargets(world, samples, s.start_W, camera, options);
    const auto t2 = Clock::now();
    std::vector<CameraFrame> frames;
    const Eigen::Vector3d offsets[] = {{0, 0, 0}, {3, 0, 0}, {-3, 0, 0}, {0, 3, 0}, {0, -3, 0}};
    double t = 0.0;
    for (const auto& o : offsets) {
      for (int k = 0; k < 72; ++k, t += 0.2) frames.push_back({t, s.start_W + o, k * kPi / 36});
    }
    const CoverageResult r = EvaluateCoverage(world, samples, targets, frames, camera, options);
    const auto t3 = Clock::now();
    std::printf(
        "%-28s samples %7zu (%.3f s) | targets %7d, reachable voxels %7d (%.3f s) | %zu frames "
        "%.3f s (%.2f ms/frame): covered %d excluded %d coverage %.4f zbuffer %.4f\n",
        s.name.c_str(), samples.size(), Seconds(t0, t1), targets.target_count,
        targets.reachable_voxels, Seconds(t1, t2), frames.size(), Seconds(t2, t3),
        1e3 * Seconds(t2, t3) / frames.size(), r.covered_samples, r.excluded_samples, r.coverage,
        r.zbuffer_coverage);
    if (s.name == "floorplan1_dynamic_6" || s.name == "tunnel_straight_dynamic_5") {
      RenderScene scene;
      scene.title = s.name + " (synthetic camera track)";
      scene.map_vertices_W = world.vertices_W();
      scene.map_triangles = world.triangles();
      scene.static_boxes = s.static_obstacles;
      scene.moving_boxes = s.dynamic_obstacles;
      for (const auto& f : frames) scene.flown_path_W.push_back(f.p_W);
      scene.planned_path_W = {s.start_W, s.start_W + Eigen::Vector3d(3, 0, 0)};
      scene.viewpoints = {{s.start_W + Eigen::Vector3d(3, 0, 0), 0.0},
                          {s.start_W + Eigen::Vector3d(0, 3, 0), kPi / 2}};
      scene.samples = samples;
      scene.sample_states = r.state;
      scene.has_start = true;
      scene.start_W = s.start_W;
      const auto r0 = Clock::now();
      WriteTopDownPng((out / (s.name + ".png")).string(), scene);
      WriteTopDownSvg((out / (s.name + ".svg")).string(), scene);
      WriteCoveragePly((out / (s.name + "_coverage.ply")).string(), samples, r.state);
      std::printf("%-28s pictures written in %.3f s to %s\n", s.name.c_str(),
                  Seconds(r0, Clock::now()), out.string().c_str());
    }
  }
  return 0;
}
