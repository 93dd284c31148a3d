// Times ReadSurfaceMap on every shared map, SHA-256 throughput and the OctoMap writer.
// Not run by CTest. Usage: formats_maps_bench [repetitions]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "core/common/errors.h"
#include "formats/map_reader.h"
#include "formats/octomap_writer.h"
#include "formats/sha256.h"

namespace {

template <typename Fn>
double MedianMs(int repetitions, Fn&& fn) {
  std::vector<double> ms;
  for (int r = 0; r < repetitions; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    fn();
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  const std::string dir = std::string(VANTAGE_SHARED_DIR) + "/maps/";
  const char* files[] = {
      "office_surface.pcd", "MBS.pcd",        "pipe.pcd",       "dronearena_static_map.pcd",
      "mocap.stl",          "floorplan1.ply", "floorplan2.ply", "tunnel_straight.ply",
      "tunnel.bt"};
  std::printf("%-28s %10s %10s %12s %12s\n", "file", "points", "triangles", "read ms", "sha256 ms");
  for (const char* name : files) {
    const std::string path = dir + name;
    if (!std::filesystem::exists(path)) {
      std::printf("%-28s missing\n", name);
      continue;
    }
    vantage::SurfaceMap map;
    const double read_ms = MedianMs(repetitions, [&] { map = vantage::ReadSurfaceMap(path); });
    const double sha_ms = MedianMs(repetitions, [&] { vantage::Sha256OfFile(path); });
    std::printf("%-28s %10zu %10zu %12.2f %12.2f\n", name, map.points_W.size(),
                map.triangles.size(), read_ms, sha_ms);
  }

  const std::string tunnel = dir + "tunnel.bt";
  if (std::filesystem::exists(tunnel)) {
    const vantage::SurfaceMap map = vantage::ReadSurfaceMap(tunnel);
    const std::string out =
        (std::filesystem::temp_directory_path() / "vantage_bench_tunnel_copy.bt").string();
    int64_t voxels = 0;
    const double write_ms = MedianMs(repetitions, [&] {
      voxels = vantage::WriteOccupancyOctomap(map.points_W, out, vantage::OctomapWriteOptions());
    });
    std::printf("WriteOccupancyOctomap(tunnel.bt voxels): %lld voxels, %.2f ms\n",
                static_cast<long long>(voxels), write_ms);
    std::filesystem::remove(out);
  }
  return 0;
}
