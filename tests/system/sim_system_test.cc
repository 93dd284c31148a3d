// Plans a small room with the real `vantage plan` binary and flies it with `vantage sim` in the
// three settings of issue 5 (static world, unforeseen boxes, boxes and a walking person); also
// checks that bad scenarios are refused with exit code 2 and no output folder.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/system/box_world.h"
#include "tests/system/run_binary.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

const std::string kVantage = std::string(VANTAGE_BINARY_DIR) + "/cli/vantage";

using system_test::ReadText;
using system_test::RunResult;

RunResult RunVantage(const std::string& args) { return system_test::RunBinary(kVantage, args); }

using system_test::Box;
using system_test::BoxesPly;
using system_test::WriteText;

// A closed 8 m x 6 m room with 0.2 m walls, 2.5 m high (walls only, like the shared floor
// plans), and the scenarios flown in it.
class SimSystemTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("vantage_sim_system_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_ / "maps");
    const std::vector<Box> room = {{-0.2, -0.2, 0.0, 8.2, 0.0, 2.5},
                                   {-0.2, 6.0, 0.0, 8.2, 6.2, 2.5},
                                   {-0.2, 0.0, 0.0, 0.0, 6.0, 2.5},
                                   {8.0, 0.0, 0.0, 8.2, 6.0, 2.5}};
    WriteText(*dir_ / "maps" / "room.ply", BoxesPly(room));
    std::vector<Box> other = room;
    other[3].x1 = 8.4;  // A different map: the east wall is thicker.
    WriteText(*dir_ / "maps" / "other_room.ply", BoxesPly(other));
    plan_ = new RunResult(RunVantage("plan " + (*dir_ / "maps" / "room.ply").string() + " -o " +
                                     (*dir_ / "room.mission.json").string() +
                                     " --start 4 4 1 --quiet"));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete plan_;
  }

  void SetUp() override {
    ASSERT_EQ(plan_->exit_code, 0) << plan_->output;
    ASSERT_TRUE(fs::exists(*dir_ / "room.mission.json"));
  }

  // Writes a scenario beside the maps folder and returns its path.
  static fs::path Scenario(const std::string& name, const std::string& map,
                           const std::string& statics, const std::string& dynamics) {
    const fs::path path = *dir_ / (name + ".json");
    WriteText(path, "{\"format\": \"vantage.scenario\", \"version\": 1, \"name\": \"" + name +
                        "\", \"reference_map\": \"maps/" + map +
                        "\", \"start\": [4.0, 4.0, 1.0], \"static_obstacles\": [" + statics +
                        "], \"dynamic_obstacles\": [" + dynamics + "]}");
    return path;
  }

  static RunResult Sim(const fs::path& scenario, const fs::path& out, const std::string& extra) {
    return RunVantage("sim " + (*dir_ / "room.mission.json").string() + " --scenario " +
                      scenario.string() + " -o " + out.string() + " -q " + extra);
  }

  static nlohmann::json FlyAndCheck(const std::string& name, const std::string& statics,
                                    const std::string& dynamics) {
    const fs::path scenario = Scenario(name, "room.ply", statics, dynamics);
    const fs::path out = *dir_ / ("out_" + name);
    const RunResult r = Sim(scenario, out, "--seed 7");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    for (const char* file : {"report.json", "trajectory.csv", "flight_log.jsonl", "top_down.png",
                             "top_down.svg", "coverage.ply"}) {
      EXPECT_TRUE(fs::exists(out / file)) << file;
    }
    const std::string csv = ReadText(out / "trajectory.csv");
    EXPECT_EQ(csv.rfind("t,x,y,z,yaw\n", 0), 0u);
    nlohmann::json report = nlohmann::json::parse(ReadText(out / "report.json"));
    std::printf(
        "[%s] coverage %.4f excluded %d collisions %d min clearance %.3f m flight %.1f s "
        "path %.1f m visited %d blocked %d skipped %d rtf %.1f\n",
        name.c_str(), report["coverage"].get<double>(),
        report["coverage_excluded_samples"].get<int>(), report["collisions"].get<int>(),
        report["min_clearance_m"].get<double>(), report["flight_time_s"].get<double>(),
        report["path_length_m"].get<double>(), report["viewpoints_visited"].get<int>(),
        report["viewpoints_blocked"].get<int>(), report["viewpoints_skipped"].get<int>(),
        report["real_time_factor"].get<double>());
    // Camera frames at >= 5 Hz over the whole flight.
    const int lines = static_cast<int>(std::count(csv.begin(), csv.end(), '\n')) - 1;
    EXPECT_GE(lines, static_cast<int>(5.0 * report["flight_time_s"].get<double>()));
    return report;
  }

  static fs::path* dir_;
  static RunResult* plan_;
};

fs::path* SimSystemTest::dir_ = nullptr;
RunResult* SimSystemTest::plan_ = nullptr;

// Two boxes standing in front of the south and north walls, which the map does not show.
const char* kBoxes =
    "{\"center\": [2.5, 0.5, 0.6], \"size\": [0.8, 0.6, 1.2], \"yaw\": 0.0},"
    "{\"center\": [6.0, 5.5, 0.75], \"size\": [1.0, 0.6, 1.5], \"yaw\": 0.3}";
// A person walking back and forth across the room.
const char* kPerson =
    "{\"size\": [0.5, 0.5, 1.8], \"speed\": 0.5, \"waypoints\": [[1.5, 2.5, 0.0], [6.5, 2.5, "
    "0.0]], \"loop\": false}";

TEST_F(SimSystemTest, StaticWorldIsCoveredWithoutCollisions) {
  const nlohmann::json r = FlyAndCheck("static", "", "");
  EXPECT_EQ(r["collisions"].get<int>(), 0);
  EXPECT_GT(r["min_clearance_m"].get<double>(), 0.0);
  EXPECT_EQ(r["coverage_excluded_samples"].get<int>(), 0);
  EXPECT_GE(r["coverage"].get<double>(), 0.98);
  EXPECT_EQ(r["viewpoints_skipped"].get<int>(), 0);
}

TEST_F(SimSystemTest, UnforeseenBoxesAreAvoided) {
  const nlohmann::json r = FlyAndCheck("boxes", kBoxes, "");
  EXPECT_EQ(r["collisions"].get<int>(), 0);
  EXPECT_GT(r["min_clearance_m"].get<double>(), 0.0);
  EXPECT_GT(r["coverage_excluded_samples"].get<int>(), 0);
  EXPECT_GE(r["coverage"].get<double>(), 0.95);
}

TEST_F(SimSystemTest, BoxesAndAWalkingPersonAreAvoided) {
  const nlohmann::json r = FlyAndCheck("people", kBoxes, kPerson);
  EXPECT_EQ(r["collisions"].get<int>(), 0);
  EXPECT_GT(r["min_clearance_m"].get<double>(), 0.0);
  EXPECT_GE(r["coverage"].get<double>(), 0.95);
}

// Measured on this room with seed 7: coverage 1.0000 static, 0.9834 with the boxes and with
// boxes + person; the floors above leave a margin for numeric differences between machines.

TEST_F(SimSystemTest, AblationFlagsReachTheFlightStack) {
  const fs::path scenario = Scenario("ablation", "room.ply", kBoxes, kPerson);
  const fs::path out = *dir_ / "out_ablation";
  const RunResult r = Sim(scenario, out, "--no-view-adapt --no-dynamic-avoidance --max-time 15");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("time limit"), std::string::npos) << r.output;
  const std::string log = ReadText(out / "flight_log.jsonl");
  const std::string header = log.substr(0, log.find('\n'));
  EXPECT_NE(header.find("\"view_angle_adaptation\":false"), std::string::npos) << header;
  EXPECT_NE(header.find("\"dynamic_avoidance\":false"), std::string::npos) << header;
  const nlohmann::json report = nlohmann::json::parse(ReadText(out / "report.json"));
  EXPECT_EQ(report["seed"].get<int>(), 1);  // The scenario's default seed.
  EXPECT_LE(report["flight_time_s"].get<double>(), 15.1);
}

// Report and logs without the wall-clock measurements: report.json without "planner_timing"
// and "real_time_factor", the flight log without its timing records, and the trajectory.
std::string DeterministicOutput(const fs::path& out) {
  nlohmann::json report = nlohmann::json::parse(ReadText(out / "report.json"));
  report.erase("planner_timing");
  report.erase("real_time_factor");
  std::istringstream log(ReadText(out / "flight_log.jsonl"));
  std::string kept, line;
  while (std::getline(log, line)) {
    if (line.find("\"type\":\"timing") == std::string::npos) kept += line + "\n";
  }
  return report.dump(1) + "\n" + kept + ReadText(out / "trajectory.csv") +
         ReadText(out / "coverage.ply");
}

// The same seed gives the same report, flight log, trajectory and coverage run to run and with
// one or two LiDAR threads (boxes and a walking person, so that every ray-casting layer is in).
TEST_F(SimSystemTest, SameSeedGivesTheSameRunAtAnyLidarThreadCount) {
  std::vector<std::string> outputs;
  for (const int threads : {1, 2, 2}) {
    const fs::path scenario = *dir_ / ("threads_" + std::to_string(threads) + "_" +
                                       std::to_string(outputs.size()) + ".json");
    WriteText(scenario,
              "{\"format\": \"vantage.scenario\", \"version\": 1, \"name\": \"threads\", "
              "\"reference_map\": \"maps/room.ply\", \"start\": [4.0, 4.0, 1.0], "
              "\"static_obstacles\": [" +
                  std::string(kBoxes) + "], \"dynamic_obstacles\": [" + kPerson +
                  "], \"lidar\": {\"threads\": " + std::to_string(threads) + "}}");
    const fs::path out = *dir_ / ("out_threads_" + std::to_string(outputs.size()));
    const RunResult r = Sim(scenario, out, "--seed 7 --max-time 20");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    outputs.push_back(DeterministicOutput(out));
  }
  EXPECT_GT(outputs[0].size(), 1000u);
  EXPECT_TRUE(outputs[0] == outputs[1]) << "1 and 2 LiDAR threads differ";
  EXPECT_TRUE(outputs[1] == outputs[2]) << "two runs with 2 LiDAR threads differ";
}

// Fault injection (issue 15): each fault is logged with where it was put, the report lists
// them, and the executor's reaction is in the log.
TEST_F(SimSystemTest, InjectedFaultsAreLoggedAndRiddenOut) {
  const fs::path scenario = Scenario("faults", "room.ply", kBoxes, kPerson);
  const fs::path out = *dir_ / "out_faults";
  const RunResult r = Sim(scenario, out,
                          "--seed 7 --max-time 60 --fault lidar-nan@10:2 --fault odom-jump@20:0.4 "
                          "--fault mpc-fail@30:10 --fault door-closes@40 "
                          "--fault tracks-lost@45:5 --fault state-invalid@999:1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("fault lidar-nan@10:2: until t = 12 s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("fault state-invalid@999:1: did not start"), std::string::npos)
      << r.output;
  const nlohmann::json report = nlohmann::json::parse(ReadText(out / "report.json"));
  ASSERT_EQ(report["faults"].size(), 6u);
  EXPECT_EQ(report["faults"][0]["fault"], "lidar-nan@10:2");
  EXPECT_TRUE(report["faults"][0]["started"].get<bool>());
  EXPECT_FALSE(report["faults"][5]["started"].get<bool>());
  EXPECT_EQ(report["collisions"].get<int>(), 0) << r.output;
  const std::string log = ReadText(out / "flight_log.jsonl");
  EXPECT_NE(log.find("\"type\":\"fault\",\"t\":10.000,\"fault\":\"lidar-nan@10:2\",\"what\":"
                     "\"start\""),
            std::string::npos);
  EXPECT_NE(log.find("\"fault\":\"lidar-nan@10:2\",\"what\":\"end\""), std::string::npos);
  EXPECT_NE(log.find("lidar scan refused"), std::string::npos);
  EXPECT_NE(log.find("state estimate jumped by 0.4"), std::string::npos);
  EXPECT_NE(log.find("injected solver failure"), std::string::npos);
  EXPECT_NE(log.find("a panel 3 m wide closes across the route"), std::string::npos);
  // A run without faults has no "faults" key, so reports of earlier runs keep their bytes.
  const RunResult plain = Sim(scenario, *dir_ / "out_no_faults", "--seed 7 --max-time 5");
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  EXPECT_FALSE(
      nlohmann::json::parse(ReadText(*dir_ / "out_no_faults" / "report.json")).contains("faults"));
}

// The soak mode (issue 15): missions back to back, each with a new onboard stack.
TEST_F(SimSystemTest, RepeatFliesTheMissionBackToBack) {
  const fs::path scenario = Scenario("repeat", "room.ply", "", "");
  const fs::path once = *dir_ / "out_once";
  const fs::path twice = *dir_ / "out_twice";
  const RunResult r1 = Sim(scenario, once, "--seed 7");
  const RunResult r2 = Sim(scenario, twice, "--seed 7 --repeat 2");
  ASSERT_EQ(r1.exit_code, 0) << r1.output;
  ASSERT_EQ(r2.exit_code, 0) << r2.output;
  EXPECT_NE(r2.output.find("2 of 2 flights done"), std::string::npos) << r2.output;
  const std::string log = ReadText(twice / "flight_log.jsonl");
  size_t done = 0;
  for (size_t at = log.find("\"event\":\"mission_done\""); at != std::string::npos;
       at = log.find("\"event\":\"mission_done\"", at + 1)) {
    ++done;
  }
  EXPECT_EQ(done, 2u);
  EXPECT_NE(log.find("\"type\":\"repeat\""), std::string::npos);
  const nlohmann::json a = nlohmann::json::parse(ReadText(once / "report.json"));
  const nlohmann::json b = nlohmann::json::parse(ReadText(twice / "report.json"));
  EXPECT_EQ(b["collisions"].get<int>(), 0);
  // Flight time and path length cover both flights (the states are not kept for a soak).
  EXPECT_GT(b["flight_time_s"].get<double>(), 1.8 * a["flight_time_s"].get<double>());
  EXPECT_GT(b["path_length_m"].get<double>(), 1.8 * a["path_length_m"].get<double>());
}

TEST_F(SimSystemTest, ABrokenFaultSpecIsRefusedWithoutOutput) {
  const fs::path scenario = Scenario("bad_fault", "room.ply", "", "");
  for (const char* spec : {"gps-loss@3:1", "lidar-dropout@10", "mpc-fail@1:2.5"}) {
    const fs::path out = *dir_ / "out_bad_fault";
    const RunResult r = Sim(scenario, out, std::string("--fault ") + spec);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("vantage: error: --fault '" + std::string(spec) + "'"),
              std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("KIND@T[:ARG]"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST_F(SimSystemTest, MalformedScenarioIsRefusedWithoutOutput) {
  const fs::path scenario = *dir_ / "malformed.json";
  WriteText(scenario,
            "{\"format\": \"vantage.scenario\", \"version\": 1, \"name\": \"bad\", "
            "\"reference_map\": \"maps/room.ply\", \"static_obstacles\": [], "
            "\"dynamic_obstacles\": []}");  // No "start".
  const fs::path out = *dir_ / "out_malformed";
  const RunResult r = Sim(scenario, out, "");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("vantage: error: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("start"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(SimSystemTest, ScenarioOnAnotherMapIsRefusedWithoutOutput) {
  const fs::path scenario = Scenario("mismatch", "other_room.ply", "", "");
  const fs::path out = *dir_ / "out_mismatch";
  const RunResult r = Sim(scenario, out, "");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("vantage: error: " + scenario.string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("not the map the mission was planned on"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  // Nothing staged is left behind either.
  for (const auto& entry : fs::directory_iterator(*dir_)) {
    EXPECT_EQ(entry.path().filename().string().find(".out_mismatch"), std::string::npos);
  }
}

}  // namespace
}  // namespace vantage
