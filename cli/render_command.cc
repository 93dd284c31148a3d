// `vantage render MISSION --map MAP -o PICTURE.png`: a top-down picture of a mission for review.
#include <filesystem>
#include <memory>

#include "cli/commands.h"
#include "core/common/errors.h"
#include "formats/atomic_file.h"
#include "formats/map_reader.h"
#include "formats/mission_json.h"
#include "formats/render.h"
#include "formats/sha256.h"

namespace vantage {
namespace {

struct RenderArgs {
  std::string mission_path;
  std::string map_path;
  std::string output_path;
  double pixels_per_m = 40.0;
};

int RunRender(const RenderArgs& args) {
  const Mission mission = MissionFromJson(ReadFileToString(args.mission_path), args.mission_path);
  if (!mission.provenance.input_sha256.empty() &&
      Sha256OfFile(args.map_path) != mission.provenance.input_sha256) {
    throw InputError(args.map_path, "this is not the map the mission was planned on (" +
                                        mission.provenance.input_file +
                                        " by its SHA-256); pass that map with --map");
  }
  SurfaceMap map = ReadSurfaceMap(args.map_path);
  std::vector<Eigen::Vector3i> triangles = map.triangles;
  std::vector<Eigen::Vector3d> vertices = map.points_W;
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
  RenderScene scene = SceneFromMission(mission, vertices, triangles);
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
      "render", "Draw a mission top-down (map, viewpoints with their yaw, legs) as PNG or SVG.");
  cmd->add_option("mission", args->mission_path, "Mission file written by 'vantage plan'")
      ->required();
  cmd->add_option("--map", args->map_path, "The reference map the mission was planned on")
      ->required();
  cmd->add_option("-o,--output", args->output_path, "Picture to write: .png or .svg")->required();
  cmd->add_option("--pixels-per-m", args->pixels_per_m,
                  "Scale (default 40; large maps shrink to fit)");
  return [cmd, args]() -> int { return cmd->parsed() ? RunRender(*args) : -1; };
}

}  // namespace vantage
