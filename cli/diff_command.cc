// `vantage diff OLD NEW`: a semantic diff of two missions for review, and
// `vantage diff --git PATH OLD-FILE OLD-HEX OLD-MODE NEW-FILE NEW-HEX NEW-MODE` as git's
// diff.<driver>.command. Exit 0 when equivalent within the tolerances, 1 when they differ,
// 2 on error; with --git always 0 unless an error (git stops at a non-zero external diff).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli/review_commands.h"
#include "core/common/angles.h"
#include "core/common/errors.h"
#include "core/common/help_text.h"
#include "formats/atomic_file.h"
#include "formats/mission_diff.h"
#include "formats/mission_json.h"

namespace vantage {
namespace {

struct DiffArgs {
  std::vector<std::string> files;
  bool json = false;
  bool git = false;
  double position_tolerance_m = MissionDiffOptions().position_tolerance_m;
  double yaw_tolerance_deg = MissionDiffOptions().yaw_tolerance_rad * 180.0 / kPi;
};

// git passes /dev/null for the side of an added or deleted file: an empty mission.
Mission ReadMissionOrNothing(const std::string& path) {
  if (path == "/dev/null") return Mission();
  return MissionFromJson(ReadFileToString(path), path);
}

int RunDiff(const DiffArgs& args) {
  MissionDiffOptions options;
  options.position_tolerance_m = args.position_tolerance_m;
  options.yaw_tolerance_rad = args.yaw_tolerance_deg * kPi / 180.0;
  if (Status s = options.Validate(); !s.ok()) throw InputError("", s.message());
  std::string old_file, new_file, old_label, new_label;
  if (args.git) {
    if (args.files.size() != 7) {
      throw InputError("",
                       "--git takes git's seven external-diff arguments: path old-file "
                       "old-hex old-mode new-file new-hex new-mode (got " +
                           std::to_string(args.files.size()) + ")");
    }
    const std::string& path = args.files[0];
    old_file = args.files[1];
    new_file = args.files[4];
    old_label = old_file == "/dev/null" ? "/dev/null" : "a/" + path;
    new_label = new_file == "/dev/null" ? "/dev/null" : "b/" + path;
  } else {
    if (args.files.size() != 2) {
      throw InputError("", "diff takes two missions, OLD and NEW (got " +
                               std::to_string(args.files.size()) + "); see --git for git's form");
    }
    old_file = old_label = args.files[0];
    new_file = new_label = args.files[1];
  }
  const Mission old_mission = ReadMissionOrNothing(old_file);
  const Mission new_mission = ReadMissionOrNothing(new_file);
  const MissionDiff diff = DiffMissions(old_mission, new_mission, options);
  if (args.git) std::printf("diff --vantage %s %s\n", old_label.c_str(), new_label.c_str());
  const std::string text = args.json ? MissionDiffJson(diff, old_label, new_label, options)
                                     : MissionDiffText(diff, old_label, new_label);
  std::fwrite(text.data(), 1, text.size(), stdout);
  if (args.git) return 0;
  return diff.equivalent() ? 0 : 1;
}

}  // namespace

CommandRunner AddDiffCommand(CLI::App& app) {
  auto args = std::make_shared<DiffArgs>();
  CLI::App* cmd = app.add_subcommand(
      "diff",
      "Semantic diff of two missions: added, removed and moved viewpoints, flight-order moves, "
      "changed options and provenance, stats and segments that may have lost coverage. Exit 0 "
      "equivalent, 1 different, 2 error.");
  cmd->add_option("missions", args->files,
                  "OLD NEW, or with --git: path old-file old-hex old-mode new-file new-hex "
                  "new-mode")
      ->required()
      ->expected(2, 7);
  cmd->add_flag("--json", args->json, "Print the diff as JSON");
  cmd->add_flag("--git", args->git,
                "Take git's seven external-diff arguments (for diff.vantage.command); exits 0 "
                "unless an error");
  cmd->add_option("--position-tolerance", args->position_tolerance_m,
                  WithDefault("Metres within which a viewpoint has not moved",
                              DiffArgs().position_tolerance_m));
  cmd->add_option(
      "--yaw-tolerance-deg", args->yaw_tolerance_deg,
      WithDefault("Degrees within which a heading has not changed", DiffArgs().yaw_tolerance_deg));
  return [cmd, args]() -> int { return cmd->parsed() ? RunDiff(*args) : -1; };
}

}  // namespace vantage
