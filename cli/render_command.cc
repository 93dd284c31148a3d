// `vantage render MISSION [--map MAP] -o PICTURE.png`: a top-down picture of a mission for review.
// With `--diff OTHER`: MISSION drawn over OTHER (the mission it changes), coloured by what
// changed (formats/mission_diff.h).
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli/commands.h"
#include "core/common/errors.h"
#include "core/common/help_text.h"
#include "core/render/render.h"
#include "formats/atomic_file.h"
#include "formats/map_reader.h"
#include "formats/mission_check.h"
#include "formats/mission_diff.h"
#include "formats/mission_json.h"
#include "formats/sha256.h"

namespace vantage {
namespace {

struct RenderArgs {
  std::string mission_path;
  std::string map_path;
  std::string output_path;
  std::string diff_path;
  double pixels_per_m = RenderOptions().pixels_per_m;
};

std::string Note(const char* format, double a, double b) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), format, a, b);
  return buf;
}

// The review layers: `mission` is the new one, `other` the one it changes.
void AddDiffLayers(const Mission& other, const Mission& mission, RenderScene* scene) {
  const MissionDiff d = DiffMissions(other, mission);
  scene->viewpoints.clear();
  scene->title = "Mission diff " + mission.provenance.input_file;
  for (const auto& m : d.matches) {
    if (m.moved) {
      scene->diff.moved.push_back({{m.old_p_W, m.old_yaw_rad}, {m.new_p_W, m.new_yaw_rad}});
    } else {
      scene->diff.unchanged.push_back({m.new_p_W, m.new_yaw_rad});
    }
  }
  for (const auto& v : d.added) scene->diff.added.push_back({v.p_W, v.yaw_rad});
  for (const auto& v : d.removed) scene->diff.removed.push_back({v.p_W, v.yaw_rad});
  for (const Leg& leg : other.legs) {
    for (const auto& p : leg.path_W) {
      if (scene->diff.old_path_W.empty() || !scene->diff.old_path_W.back().isApprox(p))
        scene->diff.old_path_W.push_back(p);
    }
  }
  auto& n = scene->diff.notes;
  n.push_back(Note("+%.0f ADDED -%.0f REMOVED", double(d.added.size()), double(d.removed.size())));
  n.push_back(
      Note("%.0f MOVED %.0f REORDERED", double(d.moved_count()), double(d.order_moves.size())));
  for (const StatChange& s : d.stats) {
    if (s.name == "path_length") n.push_back(Note("PATH %.1f -> %.1f M", s.old_value, s.new_value));
    if (s.name == "flight_time_estimate")
      n.push_back(Note("TIME %.0f -> %.0f S", s.old_value, s.new_value));
    if (s.name == "predicted_coverage")
      n.push_back(Note("COVER %.1f -> %.1f%%", 100 * s.old_value, 100 * s.new_value));
  }
  n.push_back(std::to_string(d.option_changes.size()) + " OPTIONS CHANGED");
}

int RunRender(const RenderArgs& args) {
  RefuseOutputOverInput(args.output_path, {args.mission_path, args.map_path, args.diff_path}, "-o");
  RefuseMissingOutputFolder(args.output_path, "-o");
  const Mission mission = MissionFromJson(ReadFileToString(args.mission_path), args.mission_path);
  // A review tool: it draws a hand-edited, inconsistent mission too, but says so.
  if (const std::string why = InconsistencyMessage(mission, args.mission_path); !why.empty()) {
    std::fprintf(stderr, "vantage: warning: %s: %s\n", args.mission_path.c_str(), why.c_str());
  }
  std::vector<Eigen::Vector3i> triangles;
  std::vector<Eigen::Vector3d> vertices;
  if (!args.map_path.empty()) {
    if (!mission.provenance.input_sha256.empty() &&
        Sha256OfFile(args.map_path) != mission.provenance.input_sha256) {
      throw InputError(args.map_path, "this is not the map the mission was planned on (" +
                                          mission.provenance.input_file +
                                          " by its SHA-256); pass that map with --map");
    }
    SurfaceMap map = ReadSurfaceMap(args.map_path);
    triangles = map.triangles;
    vertices = map.points_W;
    if (triangles.empty()) {
      // A cloud or voxel map: draw every point as a small square seen from above.
      const double h = 0.05;
      vertices.clear();
      for (const auto& p : map.points_W) {
        const int base = static_cast<int>(vertices.size());
        vertices.emplace_back(p.x() - h, p.y() - h, p.z());
        vertices.emplace_back(p.x() + h, p.y() - h, p.z());
        vertices.emplace_back(p.x() + h, p.y() + h, p.z());
        vertices.emplace_back(p.x() - h, p.y() + h, p.z());
        triangles.emplace_back(base, base + 1, base + 2);
        triangles.emplace_back(base, base + 2, base + 3);
      }
    }
  }
  RenderScene scene = SceneFromMission(mission, vertices, triangles);
  if (!args.diff_path.empty()) {
    const Mission other = MissionFromJson(ReadFileToString(args.diff_path), args.diff_path);
    AddDiffLayers(other, mission, &scene);
  }
  RenderOptions options;
  options.pixels_per_m = args.pixels_per_m;
  options.band_min_z_m = mission.bounds_min_W.z();
  options.band_max_z_m = mission.bounds_max_W.z();
  if (Status s = options.Validate(); !s.ok()) throw InputError("", s.message());
  const std::string ext = std::filesystem::path(args.output_path).extension().string();
  if (ext == ".svg") {
    WriteFileAtomically(args.output_path, RenderTopDownSvg(scene, options));
  } else if (ext == ".png") {
    WriteFileAtomically(args.output_path, EncodePng(RenderTopDown(scene, options)));
  } else {
    throw InputError(args.output_path, "the picture must end in .png or .svg");
  }
  std::printf("picture: %s (%zu viewpoints, %zu legs)\n", args.output_path.c_str(),
              mission.viewpoints.size(), mission.legs.size());
  return 0;
}

}  // namespace

CommandRunner AddRenderCommand(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand(
      "render",
      "Draw a mission top-down (map, viewpoints with their yaw, legs) as PNG or SVG; with "
      "--diff, the changes from another mission.");
  cmd->add_option("mission", args->mission_path, "Mission file written by 'vantage plan'")
      ->required();
  cmd->add_option("--map", args->map_path,
                  "The reference map the mission was planned on (without it, the picture shows "
                  "the mission alone)");
  cmd->add_option("-o,--output", args->output_path, "Picture to write: .png or .svg")->required();
  cmd->add_option("--diff", args->diff_path,
                  "Draw the changes from this mission (the old one) to MISSION: unchanged "
                  "viewpoints grey, removed red, added green, moved as orange arrows");
  cmd->add_option("--pixels-per-m", args->pixels_per_m,
                  WithDefault("Scale", RenderOptions().pixels_per_m, "; large maps shrink to fit"));
  return [cmd, args]() -> int { return cmd->parsed() ? RunRender(*args) : -1; };
}

}  // namespace vantage
