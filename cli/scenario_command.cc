// `vantage scenario generate --kind office|tunnel|hall --seed N -o DIR`: draws a world nobody
// tuned for (reference mesh, scenario with boxes and people, static baseline) and checks it for
// sanity first (docs/world-generator.md).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "core/common/errors.h"
#include "core/common/help_text.h"
#include "core/sim/world_generator.h"
#include "formats/atomic_file.h"
#include "formats/ply_writer.h"
#include "formats/scenario_json.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

constexpr const char* kMapFile = "map.ply";
constexpr const char* kScenarioFile = "scenario.json";
constexpr const char* kStaticFile = "static.json";
constexpr const char* kWorldFile = "world.json";

struct GenerateArgs {
  std::string kind;
  uint64_t seed = 1;
  std::string output_dir;
  std::optional<int> boxes;
  std::optional<int> people;
  std::optional<double> size_m;
  int max_attempts = WorldGeneratorOptions().max_attempts;
  bool quiet = false;
};

int RunGenerate(const GenerateArgs& args) {
  WorldGeneratorOptions options;
  const std::optional<WorldKind> kind = WorldKindFromName(args.kind);
  if (!kind) throw InputError("", "--kind must be office, tunnel or hall, got " + args.kind);
  options.kind = *kind;
  options.seed = args.seed;
  options.boxes = args.boxes;
  options.people = args.people;
  options.size_m = args.size_m;
  options.max_attempts = args.max_attempts;
  if (Status s = options.Validate(); !s.ok()) throw InputError("", s.message());
  GeneratedWorld world;
  if (Status s = GenerateWorld(options, &world); !s.ok()) {
    throw InputError("", s.message() + "; try another --seed");
  }
  // Everything is made in memory first; a failed write removes what this run wrote.
  const std::vector<std::pair<std::string, std::string>> files = {
      {kMapFile, MeshToBinaryPly(world.mesh.vertices_W, world.mesh.triangles, world.mesh_comments)},
      {kScenarioFile, ScenarioToJson(world.scenario)},
      {kStaticFile, ScenarioToJson(StaticScenario(world.scenario))},
      {kWorldFile, GeneratedWorldToJson(world, kMapFile, kScenarioFile, kStaticFile)},
  };
  const fs::path dir(args.output_dir);
  std::error_code ec;
  const bool created = !fs::exists(dir, ec);
  if (created && !fs::create_directories(dir, ec)) {
    throw InputError(args.output_dir, "cannot create the output folder: " + ec.message());
  }
  if (!fs::is_directory(dir, ec)) throw InputError(args.output_dir, "is not a folder");
  std::vector<fs::path> written;
  try {
    for (const auto& [name, contents] : files) {
      WriteFileAtomically((dir / name).string(), contents);
      written.push_back(dir / name);
    }
  } catch (...) {
    for (const fs::path& p : written) fs::remove(p, ec);
    if (created) fs::remove(dir, ec);
    throw;
  }
  if (!args.quiet) {
    const Scenario& s = world.scenario;
    std::printf("%s: %s, %zu boxes, %zu people (draw %d)\n", s.name.c_str(),
                world.mesh_comments.empty() ? "" : world.mesh_comments.front().c_str(),
                s.static_obstacles.size(), s.dynamic_obstacles.size(), world.attempts);
    std::printf("wrote %s/{%s, %s, %s, %s}\n", args.output_dir.c_str(), kMapFile, kScenarioFile,
                kStaticFile, kWorldFile);
    std::printf("plan it: vantage plan %s --start %.3f %.3f %.3f -o mission.json\n",
                (dir / kMapFile).string().c_str(), s.start_W.x(), s.start_W.y(), s.start_W.z());
  }
  return 0;
}

}  // namespace

CommandRunner AddScenarioCommand(CLI::App& app) {
  auto args = std::make_shared<GenerateArgs>();
  CLI::App* cmd = app.add_subcommand("scenario", "Make simulation scenarios.");
  cmd->require_subcommand(1);
  CLI::App* gen = cmd->add_subcommand(
      "generate",
      "Draw a world nobody tuned for and check it for sanity: a reference mesh (map.ply), a\n"
      "scenario v1 with unforeseen boxes and walking people (scenario.json), the same world\n"
      "without them for the static baseline (static.json) and what was drawn (world.json).\n"
      "The same --kind, --seed and overrides give the same bytes. Ranges "
      "(docs/world-generator.md):\n"
      "  office  15-40 m long, at most 380 m2; rooms 3-6 m deep on one or both sides of one or\n"
      "          two corridors 1.6-3.0 m wide; doors 0.9-1.6 m; walls 0.10-0.20 x 2.5-3.5 m\n"
      "  tunnel  3-10 m wide, 20-50 m long (35 when wider than 7 m), straight or 1-3 bends of\n"
      "          30-120 deg; side walls 2-3 m, arched or flat roof; closed at both ends\n"
      "  hall    15-30 x 10-20 m (at most 450 m2), walls 3-5 m high, a grid of square or round\n"
      "          columns 4.5-7.5 m apart\n"
      "  boxes   0-8: by walls, in corridors (a 1.2 m passage stays), in doorways (a room with\n"
      "          another door may lose one, else 1.0 m stays), by columns, in the open\n"
      "  people  0-10, 0.5 x 0.5 x 1.7-1.9 m, 0.3-1.5 m/s: along corridors, through doors (some\n"
      "          stop in the doorway), across rooms, in loops, some standing 20-120 s");
  gen->add_option("--kind", args->kind, "office, tunnel or hall")
      ->required()
      ->check(CLI::IsMember({"office", "tunnel", "hall"}));
  gen->add_option("--seed", args->seed, "The case (an integer >= 0)")
      ->required()
      ->check(CLI::Validator(
          [](const std::string& text) -> std::string {
            const bool digits = !text.empty() && text.size() <= 19 &&
                                text.find_first_not_of("0123456789") == std::string::npos;
            return digits ? "" : "must be an integer from 0 to 9999999999999999999, got " + text;
          },
          "SEED"));
  gen->add_option("-o,--output", args->output_dir, "Folder to write (created if absent)")
      ->required();
  gen->add_option("--boxes", args->boxes, "Number of unforeseen boxes (default: drawn 0-8)")
      ->check(CLI::Range(0, 8));
  gen->add_option("--people", args->people, "Number of people (default: drawn 0-10)")
      ->check(CLI::Range(0, 10));
  gen->add_option("--size-m", args->size_m,
                  "Main size [m]: office length 15-40, tunnel axis length 15-60, hall length "
                  "12-40 (default: drawn)");
  gen->add_option("--max-draws", args->max_attempts,
                  WithDefault("Draws tried before giving up", WorldGeneratorOptions().max_attempts))
      ->check(CLI::Range(1, 100000));
  gen->add_flag("-q,--quiet", args->quiet, "Print nothing on success");
  return [gen, args]() -> int { return gen->parsed() ? RunGenerate(*args) : -1; };
}

}  // namespace vantage
