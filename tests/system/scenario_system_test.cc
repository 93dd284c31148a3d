// Runs `vantage scenario generate` for every kind, reads what it wrote back with the scenario
// and map readers, plans the world with `vantage plan` and default options from the scenario's
// start, and checks that bad arguments exit with code 2 and leave nothing behind.
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "formats/atomic_file.h"
#include "formats/map_reader.h"
#include "formats/mission_json.h"
#include "formats/scenario_json.h"
#include "tests/system/run_binary.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

const std::string kVantage = std::string(VANTAGE_BINARY_DIR) + "/cli/vantage";

using system_test::RunResult;

RunResult RunVantage(const std::string& args) { return system_test::RunBinary(kVantage, args); }

fs::path TempDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("vantage_scenario_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

struct GenerateCase {
  std::string kind;
  std::string size;  // --size-m, small to keep the plan quick
};

void PrintTo(const GenerateCase& c, std::ostream* os) { *os << c.kind << " --size-m " << c.size; }

class ScenarioGenerateTest : public ::testing::TestWithParam<GenerateCase> {};

TEST_P(ScenarioGenerateTest, GeneratesReadsBackAndPlans) {
  const GenerateCase& c = GetParam();
  const fs::path dir = TempDir(c.kind);
  const fs::path a = dir / "a", b = dir / "b";
  const std::string args = "scenario generate --kind " + c.kind + " --seed 7 --size-m " + c.size;
  const RunResult r1 = RunVantage(args + " -o " + a.string());
  ASSERT_EQ(r1.exit_code, 0) << r1.output;
  EXPECT_NE(r1.output.find("plan it: vantage plan"), std::string::npos) << r1.output;
  const RunResult r2 = RunVantage(args + " -q -o " + b.string());
  ASSERT_EQ(r2.exit_code, 0) << r2.output;
  EXPECT_EQ(r2.output, "");
  for (const char* f : {"map.ply", "scenario.json", "static.json", "world.json"}) {
    EXPECT_EQ(ReadFileToString((a / f).string()), ReadFileToString((b / f).string()))
        << f << " differs between two runs";
  }
  // The readers take every file.
  const Scenario s = ReadScenario((a / "scenario.json").string());
  EXPECT_EQ(s.name, c.kind + "-7");
  EXPECT_EQ(fs::path(s.reference_map_path).filename(), "map.ply");
  EXPECT_EQ(s.ceiling_mode, CeilingMode::kHeight);
  const Scenario baseline = ReadScenario((a / "static.json").string());
  EXPECT_EQ(baseline.name, c.kind + "-7-static");
  EXPECT_TRUE(baseline.static_obstacles.empty());
  EXPECT_TRUE(baseline.dynamic_obstacles.empty());
  EXPECT_EQ(baseline.start_W, s.start_W);
  const SurfaceMap map = ReadSurfaceMap((a / "map.ply").string());
  const nlohmann::json w = nlohmann::json::parse(ReadFileToString((a / "world.json").string()));
  EXPECT_EQ(w["format"], "vantage.generated_world");
  EXPECT_EQ(w["kind"], c.kind);
  EXPECT_EQ(map.triangles.size(), w["mesh"]["triangles"].get<size_t>());
  EXPECT_EQ(map.points_W.size(), w["mesh"]["vertices"].get<size_t>());
  EXPECT_EQ(w["parameters"]["boxes"], std::to_string(s.static_obstacles.size()));
  EXPECT_EQ(w["parameters"]["people"], std::to_string(s.dynamic_obstacles.size()));
  EXPECT_NEAR(map.max_W.z(), s.ceiling_z_m, 1e-4);

  // Planned with default options from the scenario's start.
  const std::string mission = (a / "mission.json").string();
  const RunResult plan = RunVantage(
      "plan " + (a / "map.ply").string() + " --start " + std::to_string(s.start_W.x()) + " " +
      std::to_string(s.start_W.y()) + " " + std::to_string(s.start_W.z()) + " -q -o " + mission);
  ASSERT_EQ(plan.exit_code, 0) << plan.output;
  const Mission m = MissionFromJson(ReadFileToString(mission), mission);
  EXPECT_GE(m.viewpoints.size(), 40u);
  EXPECT_LE(m.viewpoints.size(), 400u);
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Kinds, ScenarioGenerateTest,
                         ::testing::Values(GenerateCase{"office", "15"},
                                           GenerateCase{"tunnel", "20"},
                                           GenerateCase{"hall", "15"}),
                         [](const ::testing::TestParamInfo<GenerateCase>& p) {
                           return p.param.kind;
                         });

TEST(ScenarioGenerateErrorsTest, BadArgumentsExitWithTwoAndWriteNothing) {
  const fs::path dir = TempDir("bad");
  const std::string out = " -o " + dir.string();
  const std::vector<std::string> bad = {"scenario generate --kind castle --seed 1",
                                        "scenario generate --kind office --seed 1 --boxes 9",
                                        "scenario generate --kind hall --seed 1 --people 11",
                                        "scenario generate --kind office --seed 1 --size-m 50",
                                        "scenario generate --kind tunnel --seed -3",
                                        "scenario generate --seed 1"};
  for (const std::string& args : bad) {
    const RunResult r = RunVantage(args + out);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("vantage: error:"), std::string::npos) << args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(dir)) << args;
  }
  const RunResult size = RunVantage("scenario generate --kind office --seed 1 --size-m 50" + out);
  EXPECT_NE(size.output.find("between 15 and 40"), std::string::npos) << size.output;
  // An output path that is a file.
  fs::create_directories(dir);
  WriteFileAtomically((dir / "file").string(), "x");
  const RunResult file =
      RunVantage("scenario generate --kind hall --seed 1 -o " + (dir / "file").string());
  EXPECT_EQ(file.exit_code, 2) << file.output;
  EXPECT_NE(file.output.find("is not a folder"), std::string::npos) << file.output;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vantage
