// Times every planner stage on the shared indoor maps and compares the default planner with
// the paper-prototype baseline in the same run. Not a test: numbers go to docs/benchmarks.md.
//   plan_bench [--repeat N] [map.ply config.json ...]
#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "core/planning/global_planner.h"
#include "formats/atomic_file.h"
#include "formats/map_reader.h"
#include "formats/options_json.h"

namespace {

using namespace vantage;

struct Row {
  std::string map, preset;
  double path_m = 0, coverage = 0, seconds = 0;
  int viewpoints = 0, through_walls = 0;
  std::vector<StageTiming> stages;
};

ReferenceSurface Load(const std::string& path) {
  SurfaceMap m = ReadSurfaceMap(path);
  ReferenceSurface r;
  r.points_W = std::move(m.points_W);
  r.triangles = std::move(m.triangles);
  r.normals_W = std::move(m.normals_W);
  r.voxel_size_m = m.voxel_size_m;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 3;
  std::vector<std::pair<std::string, std::string>> maps;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeat" && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else if (i + 1 < argc) {
      maps.emplace_back(a, argv[++i]);
    }
  }
  if (maps.empty()) {
    const std::string shared = VANTAGE_SHARED_DIR, src = VANTAGE_SOURCE_DIR;
    for (const char* m : {"floorplan1", "floorplan2", "tunnel_straight"})
      maps.emplace_back(shared + "/maps/" + m + ".ply",
                        src + "/samples/shared_maps/" + m + ".json");
    maps.emplace_back(shared + "/maps/office_surface.pcd",
                      src + "/samples/shared_maps/office_surface.json");
    maps.emplace_back(shared + "/maps/tunnel.bt", src + "/samples/shared_maps/tunnel_bt.json");
  }
  std::vector<Row> rows;
  for (const auto& [map_path, config] : maps) {
    const ReferenceSurface ref = Load(map_path);
    for (const std::string preset : {"default", "paper-baseline"}) {
      PlannerOptions o = preset == "default" ? PlannerOptions() : PlannerOptions::PaperBaseline();
      ApplyPlannerOptionsJson(ReadFileToString(config), config, &o);
      if (preset != "default") {
        // The baseline keeps its own method settings; only the map's camera, start and bounds
        // come from the config.
        const PlannerOptions b = PlannerOptions::PaperBaseline();
        o.cost_model = b.cost_model;
        o.fixed_step_horizontal_m = b.fixed_step_horizontal_m;
        o.fixed_step_vertical_m = b.fixed_step_vertical_m;
        o.both_sides = b.both_sides;
        o.coverage_repair = b.coverage_repair;
      }
      std::vector<std::pair<double, std::vector<StageTiming>>> runs;
      Row row;
      row.map = map_path.substr(map_path.find_last_of('/') + 1);
      row.preset = preset;
      for (int r = 0; r < repeat; ++r) {
        Mission m;
        const PlanSummary s = PlanMission(ref, o, nullptr, &m, nullptr);
        if (!s.status.ok()) {
          std::fprintf(stderr, "%s (%s): %s\n", row.map.c_str(), preset.c_str(),
                       s.status.ToString().c_str());
          break;
        }
        runs.emplace_back(s.total_seconds, s.timings);
        row.path_m = m.stats.path_length_m;
        row.coverage = m.stats.predicted_coverage;
        row.viewpoints = static_cast<int>(m.viewpoints.size());
        row.through_walls = m.stats.legs_through_walls;
      }
      if (runs.empty()) continue;
      std::sort(runs.begin(), runs.end(),
                [](const auto& a, const auto& b) { return a.first < b.first; });
      row.seconds = runs[runs.size() / 2].first;
      row.stages = runs[runs.size() / 2].second;
      rows.push_back(row);
    }
  }
  std::printf(
      "| map | preset | viewpoints | path [m] | predicted coverage | legs through walls | plan "
      "time [s] (median of %d) |\n",
      repeat);
  std::printf("|---|---|---:|---:|---:|---:|---:|\n");
  for (const Row& r : rows)
    std::printf("| %s | %s | %d | %.1f | %.4f | %d | %.2f |\n", r.map.c_str(), r.preset.c_str(),
                r.viewpoints, r.path_m, r.coverage, r.through_walls, r.seconds);
  std::printf("\nStage times of the default preset (the median run of %d), seconds:\n\n| map |",
              repeat);
  const Row* first = nullptr;
  for (const Row& r : rows)
    if (r.preset == "default") {
      first = &r;
      break;
    }
  if (first) {
    for (const auto& st : first->stages) std::printf(" %s |", st.stage.c_str());
    std::printf("\n|---|");
    for (size_t k = 0; k < first->stages.size(); ++k) std::printf("---:|");
    std::printf("\n");
    for (const Row& r : rows) {
      if (r.preset != "default") continue;
      std::printf("| %s |", r.map.c_str());
      for (const auto& st : r.stages) std::printf(" %.3f |", st.seconds);
      std::printf("\n");
    }
  }
  return 0;
}
