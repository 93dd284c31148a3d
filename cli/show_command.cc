// `vantage show MISSION`: the line-oriented text view for git's diff.vantage.textconv.
#include <cstdio>
#include <memory>
#include <string>

#include "cli/review_commands.h"
#include "core/common/errors.h"
#include "formats/atomic_file.h"
#include "formats/mission_json.h"
#include "formats/mission_problem.h"
#include "formats/mission_show.h"

namespace vantage {
namespace {

struct ShowArgs {
  std::string mission_path;
  bool fallback_raw = false;
};

int RunShow(const ShowArgs& args) {
  const std::string text = ReadFileToString(args.mission_path);
  if (args.fallback_raw && !CheckMissionStructure(text).empty()) {
    // Not a mission this tool reads (a broken or future file in history): show the bytes, so
    // that a textconv'd `git diff` still shows what changed.
    const std::string why = CheckMissionStructure(text).front().ToString();
    std::printf("# vantage show: not a valid version 1 mission (%s); its text follows\n",
                why.c_str());
    std::fwrite(text.data(), 1, text.size(), stdout);
    return 0;
  }
  const std::string view = MissionShowText(MissionFromJson(text, args.mission_path));
  std::fwrite(view.data(), 1, view.size(), stdout);
  return 0;
}

}  // namespace

CommandRunner AddShowCommand(CLI::App& app) {
  auto args = std::make_shared<ShowArgs>();
  CLI::App* cmd = app.add_subcommand(
      "show",
      "Print a mission as stable text, one line per option, stat, segment, viewpoint and leg "
      "(for git's diff.vantage.textconv).");
  cmd->add_option("mission", args->mission_path, "Mission file")->required();
  cmd->add_flag("--fallback-raw", args->fallback_raw,
                "When the file is not a valid mission, print its text instead of failing (for "
                "textconv)");
  return [cmd, args]() -> int { return cmd->parsed() ? RunShow(*args) : -1; };
}

}  // namespace vantage
