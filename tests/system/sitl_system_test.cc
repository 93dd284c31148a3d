// `vantage sim --sitl` with `vantage-fly --connect` (issue 14): the two real binaries fly a
// bundled sample with people over loopback UDP in lockstep, and the flight must complete with
// zero collisions and coverage within 2 points of the in-process simulation of the same
// scenario and seed. docs/onboard.md.
//
// vantage-fly runs with --deterministic, as the in-process simulation does: with the solvers'
// wall-clock caps the pair's flight depends on the CPU load, so that a test run beside other
// tests is not the flight the test was written against (one CI run under ctest -j2 touched a
// person at t = 892 s, -0.002 m, where runs alone did not). With the caps lifted the lockstep
// flight repeats whatever the load; what the caps do to safety under load is measured in
// docs/onboard.md, "Repeatable SITL flights".
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/system/run_binary.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
const std::string kSource = VANTAGE_SOURCE_DIR;
const std::string kVantage = std::string(VANTAGE_BINARY_DIR) + "/cli/vantage";
const std::string kFly = std::string(VANTAGE_BINARY_DIR) + "/runtime/vantage-fly";

using system_test::ReadText;
using system_test::RunBinary;
using system_test::RunResult;

// Starts `command` in the background with its output in `log`; returns its pid.
pid_t Start(const std::string& command, const fs::path& log) {
  const std::string cmd = command + " > " + log.string() + " 2>&1";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

int Wait(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

nlohmann::json Report(const fs::path& out) {
  return nlohmann::json::parse(ReadText(out / "report.json"));
}

class SitlSystemTest : public ::testing::TestWithParam<const char*> {};

TEST_P(SitlSystemTest, ThePairFliesTheMissionAsTheInProcessSimulationDoes) {
  const std::string sample = GetParam();
  const fs::path dir =
      fs::temp_directory_path() / ("vantage_sitl_" + sample + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string mission = kSource + "/samples/missions/" + sample + ".mission.json";
  const std::string scenario = kSource + "/samples/scenarios/" + sample + "_people.json";

  // In-process reference, seed 1.
  const RunResult inproc = RunBinary(kVantage, "sim " + mission + " --scenario " + scenario +
                                                   " --seed 1 -q -o " + (dir / "inproc").string());
  ASSERT_EQ(inproc.exit_code, 0) << inproc.output;

  // The pair. A port from the pid, so that parallel test runs do not meet.
  const int port = 44000 + static_cast<int>(::getpid() % 900);  // Sensors at +1000.
  const pid_t sim =
      Start(kVantage + " sim " + mission + " --scenario " + scenario + " --seed 1 -q -o " +
                (dir / "sitl").string() + " --sitl 127.0.0.1:" + std::to_string(port),
            dir / "sim.txt");
  ::usleep(300 * 1000);  // vantage-fly may start first too; this only saves it a retry.
  const pid_t fly =
      Start(kFly + " " + mission + " --connect udp://127.0.0.1:" + std::to_string(port) +
                " --deterministic --quiet --log " + (dir / "fly.jsonl").string() + " --tlog " +
                (dir / "fly.tlog").string(),
            dir / "fly.txt");
  const int fly_exit = Wait(fly);
  const int sim_exit = Wait(sim);
  const std::string sim_out = ReadText(dir / "sim.txt");
  const std::string fly_out = ReadText(dir / "fly.txt");
  ASSERT_EQ(sim_exit, 0) << sim_out;
  EXPECT_EQ(fly_exit, 0) << fly_out;  // Mission done.
  EXPECT_NE(sim_out.find("vantage-fly landed after its mission"), std::string::npos) << sim_out;

  const nlohmann::json a = Report(dir / "inproc");
  const nlohmann::json b = Report(dir / "sitl");
  std::printf("[%s] in-process: coverage %.4f collisions %d flight %.1f s rtf %.1f\n",
              sample.c_str(), a["coverage"].get<double>(), a["collisions"].get<int>(),
              a["flight_time_s"].get<double>(), a["real_time_factor"].get<double>());
  std::printf("[%s] SITL pair:  coverage %.4f collisions %d flight %.1f s rtf %.1f\n",
              sample.c_str(), b["coverage"].get<double>(), b["collisions"].get<int>(),
              b["flight_time_s"].get<double>(), b["real_time_factor"].get<double>());
  EXPECT_EQ(b["collisions"].get<int>(), 0) << sim_out;
  EXPECT_NEAR(b["coverage"].get<double>(), a["coverage"].get<double>(), 0.02);
  // The same outputs as an in-process run.
  for (const char* file : {"report.json", "trajectory.csv", "flight_log.jsonl", "top_down.png",
                           "top_down.svg", "coverage.ply"}) {
    EXPECT_TRUE(fs::exists(dir / "sitl" / file)) << file;
  }
  // vantage-fly's own logs: the viewpoint outcomes, and every frame.
  const std::string fly_log = ReadText(dir / "fly.jsonl");
  const size_t at = fly_log.find("{\"type\":\"summary\"");
  ASSERT_NE(at, std::string::npos);
  const nlohmann::json fly_summary =
      nlohmann::json::parse(fly_log.substr(at, fly_log.find('\n', at) - at));
  // The report's viewpoint outcomes are the ones vantage-fly told the simulator in its status
  // lines (STATUSTEXT): the same counts as its own summary, each skip with its reason.
  EXPECT_EQ(b["viewpoints_visited"].get<int>(), fly_summary["visited"].get<int>());
  EXPECT_EQ(b["viewpoints_skipped"].get<int>(), fly_summary["skipped"].get<int>());
  EXPECT_EQ(b["skipped"].size(), fly_summary["skipped"].get<size_t>());
  for (const nlohmann::json& skip : b["skipped"]) {
    EXPECT_FALSE(skip["reason"].get<std::string>().empty()) << skip.dump();
  }
  EXPECT_GT(fs::file_size(dir / "fly.tlog"), 100000u);
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Samples, SitlSystemTest, ::testing::Values("column_hall"));

// --realtime paces the simulator to the wall clock instead of lockstep; the pair still flies
// (a few seconds; no timing is asserted, only that the flight ran and stopped at its limits).
TEST(SitlRealtimeTest, ThePairFliesPacedToTheWallClock) {
  const fs::path dir =
      fs::temp_directory_path() / ("vantage_sitl_realtime_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string mission = kSource + "/samples/missions/column_hall.mission.json";
  const std::string scenario = kSource + "/samples/scenarios/column_hall_people.json";
  const int port = 44950 + static_cast<int>(::getpid() % 40);
  const pid_t sim = Start(kVantage + " sim " + mission + " --scenario " + scenario +
                              " -q --max-time 6 --realtime -o " + (dir / "out").string() +
                              " --sitl 127.0.0.1:" + std::to_string(port),
                          dir / "sim.txt");
  const pid_t fly =
      Start(kFly + " " + mission + " --connect udp://127.0.0.1:" + std::to_string(port) +
                " --max-time-s 4 --quiet",
            dir / "fly.txt");
  const int fly_exit = Wait(fly);
  const int sim_exit = Wait(sim);
  const std::string sim_out = ReadText(dir / "sim.txt");
  EXPECT_EQ(fly_exit, 1) << ReadText(dir / "fly.txt");  // Its 4 s time limit.
  ASSERT_EQ(sim_exit, 0) << sim_out;
  EXPECT_NE(sim_out.find("real time"), std::string::npos) << sim_out;
  EXPECT_NE(sim_out.find("  SITL: "), std::string::npos) << sim_out;
  const nlohmann::json r = Report(dir / "out");
  EXPECT_EQ(r["collisions"].get<int>(), 0);
  EXPECT_GT(r["path_length_m"].get<double>(), 0.3);  // It flew: took off and went.
  fs::remove_all(dir);
}

TEST(SitlRefusalTest, RealtimeWithoutSitlIsRefused) {
  const fs::path dir =
      fs::temp_directory_path() / ("vantage_sitl_refusal_" + std::to_string(::getpid()));
  const RunResult r = RunBinary(
      kVantage, "sim " + kSource + "/samples/missions/column_hall.mission.json --scenario " +
                    kSource + "/samples/scenarios/column_hall_people.json -q --realtime -o " +
                    dir.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--realtime paces a --sitl run"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir));
  const RunResult bad = RunBinary(
      kVantage, "sim " + kSource + "/samples/missions/column_hall.mission.json --scenario " +
                    kSource + "/samples/scenarios/column_hall_people.json -q --sitl nowhere -o " +
                    dir.string());
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("expected HOST:PORT"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir));
}

}  // namespace
}  // namespace vantage
