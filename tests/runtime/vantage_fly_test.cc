// vantage-fly end to end: a tiny mission and its reference OctoMap written to a temporary
// folder (the corridor of executor_test_world.h), flown with --dry-run; a wrong reference hash
// and a missing vehicle are refused.
#include <sys/wait.h>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/common/mission.h"
#include "formats/atomic_file.h"
#include "formats/mission_json.h"
#include "formats/octomap_writer.h"
#include "formats/sha256.h"
#include "tests/support/executor_test_world.h"

namespace vantage {
namespace {

using executor_test::CorridorMission;
using executor_test::CorridorWalls;
using executor_test::VoxelPoints;
using executor_test::WithoutTimings;

// Writes a tiny corridor mission with its reference OctoMap into a fresh directory.
std::string WriteTinyMission(const std::string& name, bool corrupt_sha) {
  const std::string dir = ::testing::TempDir() + "/vantage_fly_" + name;
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str());
  const std::string bt = dir + "/mission.bt";
  WriteOccupancyOctomap(VoxelPoints(CorridorWalls()), bt, OctomapWriteOptions());
  Mission mission = CorridorMission({{3.0, 0.0, 1.2}, {6.0, 0.0, 1.2}}, {kPi / 2, -kPi / 2});
  mission.return_to_start = true;
  // Straight legs in the flight order, so that the mission is consistent (vantage-fly runs
  // validate's semantic checks before it flies).
  Eigen::Vector3d from = mission.start_p_W;
  ViewpointId from_id;
  for (size_t i = 0; i <= mission.viewpoints.size(); ++i) {
    const bool home = i == mission.viewpoints.size();
    Leg leg;
    leg.from = from_id;
    leg.to = home ? ViewpointId() : mission.viewpoints[i].id;
    leg.path_W = {from, home ? mission.start_p_W : mission.viewpoints[i].p_W};
    leg.length_m = (leg.path_W[1] - leg.path_W[0]).norm();
    mission.stats.path_length_m += leg.length_m;
    mission.legs.push_back(leg);
    if (!home) {
      from = mission.viewpoints[i].p_W;
      from_id = mission.viewpoints[i].id;
    }
  }
  ReferenceOctomap ref;
  ref.file = "mission.bt";
  ref.sha256 = corrupt_sha ? std::string(64, '0') : Sha256OfFile(bt);
  ref.resolution_m = 0.1;
  mission.reference_octomap = ref;
  WriteFileAtomically(dir + "/mission.json", MissionToJson(mission));
  return dir;
}

int RunFly(const std::string& args, const std::string& dir) {
  const std::string cmd = std::string("'") + VANTAGE_FLY_BINARY + "' " + args + " > '" + dir +
                          "/stdout.txt' 2> '" + dir + "/stderr.txt'";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(VantageFlyTest, DryRunFliesATinyMissionEndToEnd) {
  const std::string dir = WriteTinyMission("ok", false);
  ASSERT_EQ(RunFly("'" + dir + "/mission.json' --dry-run --log '" + dir + "/flight.jsonl'", dir), 0)
      << ReadFileToString(dir + "/stderr.txt") << ReadFileToString(dir + "/stdout.txt");
  const std::string out = ReadFileToString(dir + "/stdout.txt");
  EXPECT_NE(out.find("mission done"), std::string::npos) << out;
  EXPECT_NE(out.find("2/2 viewpoints visited"), std::string::npos) << out;
  const std::string log = ReadFileToString(dir + "/flight.jsonl");
  EXPECT_EQ(log.rfind("{\"type\":\"header\",\"format\":\"vantage.flight_log\"", 0), 0u);
  EXPECT_NE(log.find("\"type\":\"summary\""), std::string::npos);
  EXPECT_NE(log.find("\"visited\":2"), std::string::npos);
  EXPECT_NE(log.find("\"detail\":\"landed\""), std::string::npos);
  // A second run gives the same log apart from the timing records.
  ASSERT_EQ(
      RunFly("'" + dir + "/mission.json' --dry-run --quiet --log '" + dir + "/again.jsonl'", dir),
      0);
  EXPECT_EQ(WithoutTimings(log), WithoutTimings(ReadFileToString(dir + "/again.jsonl")));
  // --people-trails is accepted; with nobody about it flies the same.
  ASSERT_EQ(RunFly("'" + dir + "/mission.json' --dry-run --quiet --people-trails --log '" + dir +
                       "/trails.jsonl'",
                   dir),
            0);
  EXPECT_EQ(WithoutTimings(log), WithoutTimings(ReadFileToString(dir + "/trails.jsonl")));
}

TEST(VantageFlyTest, RejectsAReferenceMapWithTheWrongHash) {
  const std::string dir = WriteTinyMission("bad_sha", true);
  EXPECT_EQ(RunFly("'" + dir + "/mission.json' --dry-run", dir), 2);
  const std::string err = ReadFileToString(dir + "/stderr.txt");
  EXPECT_EQ(err.rfind("vantage-fly: error: ", 0), 0u) << err;
  EXPECT_NE(err.find("SHA-256"), std::string::npos) << err;
}

TEST(VantageFlyTest, WithoutAVehicleSaysWhichToGive) {
  const std::string dir = WriteTinyMission("no_vehicle", false);
  EXPECT_EQ(RunFly("'" + dir + "/mission.json'", dir), 2);
  const std::string err = ReadFileToString(dir + "/stderr.txt");
  EXPECT_NE(err.find("--dry-run"), std::string::npos) << err;
  EXPECT_NE(err.find("--connect URL"), std::string::npos) << err;
}

}  // namespace
}  // namespace vantage
