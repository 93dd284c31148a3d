// `vantage validate MISSION [--map MAP] [--json]`: is this mission fit to fly? Checks the
// structure (docs/mission.schema.json), the semantics and, given the map, the clearance.
// Exit 0 valid, 1 invalid, 2 when a file cannot be read.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "cli/review_commands.h"
#include "core/common/errors.h"
#include "core/common/help_text.h"
#include "formats/atomic_file.h"
#include "formats/map_reader.h"
#include "formats/mission_check.h"
#include "formats/mission_json.h"
#include "formats/sha256.h"

namespace vantage {
namespace {

struct ValidateArgs {
  std::string mission_path;
  std::string map_path;
  bool json = false;
  MissionCheckOptions options;
};

int RunValidate(const ValidateArgs& args) {
  if (Status s = args.options.Validate(); !s.ok()) throw InputError("", s.message());
  const std::string text = ReadFileToString(args.mission_path);
  std::unique_ptr<ReferenceGeometry> reference;
  if (!args.map_path.empty()) {
    // The map must be the one the mission was planned on, else the check means nothing.
    const std::vector<MissionProblem> structure = CheckMissionStructure(text);
    if (structure.empty()) {
      const Mission m = MissionFromJson(text, args.mission_path);
      if (!m.provenance.input_sha256.empty() &&
          Sha256OfFile(args.map_path) != m.provenance.input_sha256) {
        throw InputError(args.map_path, "this is not the map the mission was planned on (" +
                                            m.provenance.input_file +
                                            " by its SHA-256); pass that map with --map");
      }
    }
    SurfaceMap map = ReadSurfaceMap(args.map_path);
    reference = std::make_unique<ReferenceGeometry>();
    reference->vertices_W = std::move(map.points_W);
    reference->triangles = std::move(map.triangles);
  }
  const MissionValidation v =
      ValidateMissionText(text, args.mission_path, reference.get(), args.options);
  if (args.json) {
    nlohmann::ordered_json j;
    j["format"] = "vantage.validation";
    j["version"] = 1;
    j["file"] = args.mission_path;
    j["valid"] = v.ok();
    j["structure_checked"] = true;
    j["semantics_checked"] = v.structure_ok;
    j["map_checked"] = v.map_checked;
    j["map"] = args.map_path.empty() ? nlohmann::ordered_json(nullptr)
                                     : nlohmann::ordered_json(args.map_path);
    j["problems"] = nlohmann::ordered_json::array();
    for (const auto& p : v.problems)
      j["problems"].push_back({{"path", p.path}, {"message", p.message}});
    std::printf("%s\n", j.dump(2).c_str());
  } else if (v.ok()) {
    std::printf("%s: valid (%d viewpoints, %d legs; structure, semantics, reference OctoMap%s)\n",
                args.mission_path.c_str(), v.viewpoints, v.legs,
                v.map_checked ? (", clearance against " + args.map_path).c_str() : "");
  } else {
    std::printf("%s: invalid, %zu problem%s%s\n", args.mission_path.c_str(), v.problems.size(),
                v.problems.size() == 1 ? "" : "s",
                v.structure_ok ? "" : " in its structure (semantics not checked)");
    for (const auto& p : v.problems) std::printf("%s\n", p.ToString().c_str());
  }
  return v.ok() ? 0 : 1;
}

}  // namespace

CommandRunner AddValidateCommand(CLI::App& app) {
  auto args = std::make_shared<ValidateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "validate",
      "Check a mission: its structure (docs/mission.schema.json), ids, flight order, legs, "
      "bounds and altitude band, the reference OctoMap's SHA-256 and, with --map, clearance "
      "from the map. Exit 0 valid, 1 invalid, 2 unreadable.");
  cmd->add_option("mission", args->mission_path, "Mission file")->required();
  cmd->add_option("--map", args->map_path,
                  "The reference map the mission was planned on: check that every viewpoint and "
                  "leg keeps clear of it");
  cmd->add_flag("--json", args->json, "Print the result as JSON");
  cmd->add_option("--leg-margin-fraction", args->options.leg_margin_fraction,
                  WithDefault("With --map: legs keep the drone radius plus this fraction of the "
                              "safety margin",
                              MissionCheckOptions().leg_margin_fraction,
                              ": the planning grid may use the rest"));
  return [cmd, args]() -> int { return cmd->parsed() ? RunValidate(*args) : -1; };
}

}  // namespace vantage
