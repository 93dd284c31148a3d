// Runs `vantage plan` on every bundled sample and on shared maps, and checks the missions
// against the reference map independently of the planner's own grid.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "core/common/angles.h"
#include "core/planning/planner_options.h"
#include "core/planning/reference_surface.h"
#include "formats/atomic_file.h"
#include "formats/map_reader.h"
#include "formats/mission_json.h"
#include "tests/schema/ajv.h"
#include "tests/support/shared_data.h"
#include "tests/system/run_binary.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

const std::string kVantage = std::string(VANTAGE_BINARY_DIR) + "/cli/vantage";
const std::string kSource = VANTAGE_SOURCE_DIR;
const std::string kShared = VANTAGE_SHARED_DIR;

using system_test::RunResult;

RunResult RunVantage(const std::string& args) { return system_test::RunBinary(kVantage, args); }

// Every mission the suite writes passes the published schema (ajv-cli, an independent
// validator) and `vantage validate` with its map.
void ExpectValidMission(const std::string& mission, const std::string& map) {
  const std::string why = schema_test::AjvUnavailableReason();
  if (why.empty()) {
    const schema_test::AjvResult ajv =
        schema_test::AjvValidate(kSource + "/docs/mission.schema.json", {mission});
    EXPECT_TRUE(ajv.valid.count(mission) && ajv.valid.at(mission)) << ajv.output;
  } else if (schema_test::InCi()) {
    ADD_FAILURE() << "the schema validator is required in CI: " << why;
  }
  const RunResult v = RunVantage("validate " + mission + " --map " + map);
  EXPECT_EQ(v.exit_code, 0) << v.output;
}

fs::path TempDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("vantage_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Dense points on the reference surface, independent of the planner's sampling.
std::vector<Eigen::Vector3d> DenseSurface(const SurfaceMap& map) {
  if (map.triangles.empty()) return map.points_W;
  ReferenceSurface r;
  r.points_W = map.points_W;
  r.triangles = map.triangles;
  return SampleMesh(r, 0.03).p_W;
}

struct PlanCase {
  std::string name;    // test name
  std::string map;     // path
  std::string config;  // path
  double min_coverage;
};

class PlanSystemTest : public ::testing::TestWithParam<PlanCase> {};

TEST_P(PlanSystemTest, MissionIsSafeCompleteAndDeterministic) {
  const PlanCase& c = GetParam();
  if (!fs::exists(c.map))
    VANTAGE_SHARED_MISSING("map not found: " << c.map << " (shared data absent)");
  const fs::path dir = TempDir(c.name);
  fs::create_directories(dir / "run1");
  fs::create_directories(dir / "run2");
  const std::string out1 = (dir / "run1" / "mission.json").string();
  const std::string out2 = (dir / "run2" / "mission.json").string();
  const std::string common = "plan " + c.map + " --config " + c.config + " -q -o ";
  const RunResult r1 = RunVantage(common + out1);
  ASSERT_EQ(r1.exit_code, 0) << r1.output;
  const RunResult r2 = RunVantage(common + out2);
  ASSERT_EQ(r2.exit_code, 0) << r2.output;

  // Byte-identical missions and reference OctoMaps.
  const std::string a = ReadFileToString(out1), b = ReadFileToString(out2);
  EXPECT_TRUE(a == b) << "two runs gave different missions";
  EXPECT_TRUE(ReadFileToString((dir / "run1" / "mission.reference.bt").string()) ==
              ReadFileToString((dir / "run2" / "mission.reference.bt").string()))
      << "two runs gave different reference OctoMaps";

  const Mission m = MissionFromJson(a, out1);
  ExpectValidMission(out1, c.map);
  ASSERT_FALSE(m.viewpoints.empty());
  ASSERT_EQ(m.legs.size(), m.viewpoints.size() + (m.return_to_start ? 1 : 0));
  EXPECT_GE(m.stats.predicted_coverage, c.min_coverage);
  EXPECT_EQ(m.stats.legs_through_walls, 0);
  ASSERT_TRUE(m.reference_octomap.has_value());

  const SurfaceMap map = ReadSurfaceMap(c.map);
  const PointIndex surface(DenseSurface(map));
  const double clearance = m.limits.clearance_m();
  // Viewpoints: the full clearance, to within the spacing of the dense check points.
  for (const Viewpoint& v : m.viewpoints) {
    EXPECT_GE(surface.NearestDistance(v.p_W), clearance - 0.03)
        << "viewpoint " << v.id << " at " << v.p_W.transpose();
    EXPECT_TRUE((v.p_W.array() >= m.bounds_min_W.array()).all() &&
                (v.p_W.array() <= m.bounds_max_W.array()).all())
        << "viewpoint " << v.id << " outside the geofence";
  }
  // Legs: every point, sampled every 5 cm, keeps the drone radius plus at least half the
  // margin (the rest is the planning grid's discretization, see docs/planner.md).
  double worst = std::numeric_limits<double>::infinity();
  for (const Leg& leg : m.legs) {
    ASSERT_GE(leg.path_W.size(), 2u);
    for (size_t k = 1; k < leg.path_W.size(); ++k) {
      const Eigen::Vector3d p = leg.path_W[k - 1], q = leg.path_W[k];
      const int n = std::max(1, static_cast<int>(std::ceil((q - p).norm() / 0.05)));
      for (int s = 0; s <= n; ++s)
        worst = std::min(worst, surface.NearestDistance(p + (q - p) * (double(s) / n)));
    }
  }
  EXPECT_GE(worst, m.limits.drone_radius_m + 0.5 * m.limits.safety_margin_m)
      << "closest approach of a leg to the reference surface";
  fs::remove_all(dir);
}

std::vector<PlanCase> Cases() {
  std::vector<PlanCase> cases;
  for (const char* s : {"tunnel_bend", "office_floor", "column_hall", "column_hall_cloud"}) {
    cases.push_back(
        {s, kSource + "/samples/" + s + ".ply", kSource + "/samples/configs/" + s + ".json", 0.98});
  }
  cases.push_back({"shared_floorplan1", kShared + "/maps/floorplan1.ply",
                   kSource + "/samples/shared_maps/floorplan1.json", 0.98});
  cases.push_back({"shared_office_surface", kShared + "/maps/office_surface.pcd",
                   kSource + "/samples/shared_maps/office_surface.json", 0.95});
  cases.push_back({"shared_tunnel_bt", kShared + "/maps/tunnel.bt",
                   kSource + "/samples/shared_maps/tunnel_bt.json", 0.95});
  return cases;
}

INSTANTIATE_TEST_SUITE_P(Maps, PlanSystemTest, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<PlanCase>& param_info) {
                           return param_info.param.name;
                         });

// The defaults `vantage plan --help` shows are the planner's own, and the names it lists are
// the ones the config file takes.
TEST(PlanHelpSystemTest, ShowsThePlannersDefaultsAndNames) {
  const RunResult help = RunVantage("plan --help");
  ASSERT_EQ(help.exit_code, 0) << help.output;
  const PlannerOptions d;
  auto shown = [&](const std::string& text, double value) {
    char buffer[64];
    std::snprintf(buffer, sizeof(buffer), "%s (default %g", text.c_str(), value);
    EXPECT_NE(help.output.find(buffer), std::string::npos) << buffer << "\n" << help.output;
  };
  shown("Viewpoint distance from the surface [m]", d.standoff_m);
  shown("Camera horizontal field of view [deg]", d.camera.horizontal_fov_rad * 180.0 / kPi);
  shown("Cruise speed for costs and estimates [m/s]", d.limits.max_speed_mps);
  shown("TSP iterated-search trials", d.tsp_trials);
  EXPECT_NE(help.output.find(std::string("default ") + CostModelName(d.cost_model)),
            std::string::npos);
  EXPECT_NE(help.output.find("straight_line"), std::string::npos);
}

// vantage-fly's help shows the defaults it really flies with: the setpoint rate it states is
// the one a dry run without --rate-hz writes into its flight log's header.
TEST(FlyHelpSystemTest, ShowsTheDefaultsItFliesWith) {
  const std::string fly = std::string(VANTAGE_BINARY_DIR) + "/runtime/vantage-fly";
  const RunResult help = system_test::RunBinary(fly, "--help");
  ASSERT_EQ(help.exit_code, 0) << help.output;
  for (const char* option : {"--max-start-distance-m", "--prearm-timeout-s", "--rate-hz"}) {
    const size_t at = help.output.find(option);
    ASSERT_NE(at, std::string::npos) << option;
    const size_t end = help.output.find('\n', help.output.find("FLOAT", at));
    const size_t next = help.output.find("\n  -", at);
    EXPECT_NE(help.output.substr(at, next - at).find("(default "), std::string::npos)
        << option << "\n"
        << help.output.substr(at, end - at);
  }
  const std::string key = "Setpoint rate, Hz (default ";
  const size_t at = help.output.find(key);
  ASSERT_NE(at, std::string::npos) << help.output;
  const double shown_hz = std::atof(help.output.c_str() + at + key.size());
  ASSERT_GT(shown_hz, 0.0);

  const fs::path dir = TempDir("fly_help");
  const std::string log = (dir / "flight.jsonl").string();
  const RunResult flown = system_test::RunBinary(
      fly,
      kSource +
          "/samples/missions/office_floor.mission.json --dry-run --quiet --max-time-s 2 --log " +
          log);
  ASSERT_TRUE(fs::exists(log)) << flown.output;
  std::ifstream in(log);
  std::string header;
  std::getline(in, header);
  const std::string field = "\"setpoint_rate_hz\":";
  const size_t f = header.find(field);
  ASSERT_NE(f, std::string::npos) << header;
  EXPECT_DOUBLE_EQ(std::atof(header.c_str() + f + field.size()), shown_hz) << header;
  fs::remove_all(dir);
}

TEST(RenderSystemTest, DrawsASampleMissionAsPngAndSvg) {
  const fs::path dir = TempDir("render");
  const std::string mission = kSource + "/samples/missions/office_floor.mission.json";
  const std::string map = kSource + "/samples/office_floor.ply";
  const RunResult png =
      RunVantage("render " + mission + " --map " + map + " -o " + (dir / "m.png").string());
  ASSERT_EQ(png.exit_code, 0) << png.output;
  const std::string bytes = ReadFileToString((dir / "m.png").string());
  ASSERT_GT(bytes.size(), 1000u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  const RunResult svg =
      RunVantage("render " + mission + " --map " + map + " -o " + (dir / "m.svg").string());
  ASSERT_EQ(svg.exit_code, 0) << svg.output;
  EXPECT_NE(ReadFileToString((dir / "m.svg").string()).find("<svg"), std::string::npos);
  // The wrong map is refused, and nothing is written.
  const RunResult wrong = RunVantage("render " + mission + " --map " + kSource +
                                     "/samples/column_hall.ply -o " + (dir / "w.png").string());
  EXPECT_EQ(wrong.exit_code, 2) << wrong.output;
  EXPECT_FALSE(fs::exists(dir / "w.png"));
  fs::remove_all(dir);
}

// Every map in ../shared/maps plans with the config suited to it (samples/shared_maps).
class SharedMapTest : public ::testing::TestWithParam<std::pair<std::string, std::string>> {};

TEST_P(SharedMapTest, Plans) {
  const auto& [file, config] = GetParam();
  const std::string map = kShared + "/maps/" + file;
  if (!fs::exists(map)) VANTAGE_SHARED_MISSING("map not found: " << map << " (shared data absent)");
  const fs::path dir = TempDir("shared_" + config);
  const std::string out = (dir / "mission.json").string();
  const RunResult r = RunVantage("plan " + map + " --config " + kSource + "/samples/shared_maps/" +
                                 config + ".json -q -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Mission m = MissionFromJson(ReadFileToString(out), out);
  ExpectValidMission(out, map);
  EXPECT_GT(m.viewpoints.size(), 10u);
  EXPECT_GE(m.stats.predicted_coverage, 0.95);
  EXPECT_EQ(m.stats.legs_through_walls, 0);
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(
    AllSharedMaps, SharedMapTest,
    ::testing::Values(std::make_pair("floorplan2.ply", "floorplan2"),
                      std::make_pair("tunnel_straight.ply", "tunnel_straight"),
                      std::make_pair("dronearena_static_map.pcd", "dronearena_static_map"),
                      std::make_pair("mocap.stl", "mocap"), std::make_pair("MBS.pcd", "MBS"),
                      std::make_pair("pipe.pcd", "pipe")),
    [](const ::testing::TestParamInfo<std::pair<std::string, std::string>>& param_info) {
      return param_info.param.second;
    });

// ---- Bad input: exit code 2, a clear message, and no output file. ----

struct BadCase {
  std::string name;
  std::string file_contents;  // written to the map file; empty name means "missing file"
  std::string extension;
  std::string extra_args;
  std::string expect_in_message;
};

class BadInputTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadInputTest, ExitsTwoWithMessageAndNoOutput) {
  const BadCase& c = GetParam();
  const fs::path dir = TempDir("bad_" + c.name);
  const fs::path map = dir / ("map" + c.extension);
  if (c.name != "missing_file") {
    std::ofstream(map, std::ios::binary) << c.file_contents;
  }
  const fs::path out = dir / "mission.json";
  const RunResult r =
      RunVantage("plan " + map.string() + " -q -o " + out.string() + " " + c.extra_args);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("vantage: error: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(c.expect_in_message), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out)) << "a partial mission was left behind";
  EXPECT_FALSE(fs::exists(dir / "mission.reference.bt"));
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_EQ(e.path(), map) << "unexpected file " << e.path();
  }
  fs::remove_all(dir);
}

std::string BoxRoomPly(double size_x, double size_y, double height) {
  // Four 0.1 m thick walls around a size_x x size_y room, as an ASCII PLY of boxes.
  std::vector<std::array<double, 6>> boxes = {{0, 0, 0, size_x, 0.1, height},
                                              {0, size_y - 0.1, 0, size_x, size_y, height},
                                              {0, 0, 0, 0.1, size_y, height},
                                              {size_x - 0.1, 0, 0, size_x, size_y, height}};
  std::ostringstream v, f;
  int base = 0;
  for (const auto& b : boxes) {
    for (int i = 0; i < 8; ++i)
      v << (i & 1 ? b[3] : b[0]) << " " << (i & 2 ? b[4] : b[1]) << " " << (i & 4 ? b[5] : b[2])
        << "\n";
    const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                         {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& face : q) {
      f << "3 " << base + face[0] << " " << base + face[1] << " " << base + face[2] << "\n";
      f << "3 " << base + face[0] << " " << base + face[2] << " " << base + face[3] << "\n";
    }
    base += 8;
  }
  std::ostringstream ply;
  ply << "ply\nformat ascii 1.0\nelement vertex " << base
      << "\nproperty float x\nproperty float y\n"
      << "property float z\nelement face " << boxes.size() * 12
      << "\nproperty list uchar int vertex_indices\nend_header\n"
      << v.str() << f.str();
  return ply.str();
}

// Two horizontal planes (floor and ceiling) and no wall: nothing vertical to inspect.
std::string FloorAndCeilingPly() {
  return "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
         "property float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n"
         "0 0 0\n5 0 0\n5 5 0\n0 5 0\n0 0 3\n5 0 3\n5 5 3\n0 5 3\n"
         "3 0 1 2\n3 0 2 3\n3 4 6 5\n3 4 7 6\n";
}

std::vector<BadCase> BadCases() {
  const std::string room = BoxRoomPly(6, 4, 2.5);
  return {
      {"missing_file", "", ".ply", "", "map.ply"},
      {"unknown_extension", "hello", ".abc", "", "map.abc"},
      {"empty_file", "", ".ply", "", "map.ply"},
      {"truncated_ply", room.substr(0, room.size() / 2), ".ply", "", "map.ply"},
      {"nan_coordinates", "0 0 0\n1 nan 0\n2 2 2\n", ".xyz", "", "map.xyz"},
      {"degenerate_mesh",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty "
       "float z\n"
       "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n2 0 0\n3 "
       "0 1 2\n",
       ".ply", "", "map.ply"},
      {"start_inside_wall", room, ".ply", "--start 0.05 2 1", "start"},
      {"start_outside_band", room, ".ply", "--start 3 2 0.1", "start"},
      {"no_free_space", BoxRoomPly(0.9, 0.9, 2.5), ".ply", "", "free"},
      {"no_segment", FloorAndCeilingPly(), ".ply", "", "no segment found"},
      {"no_feasible_viewpoint", room, ".ply",
       "--no-repair --config " + kSource + "/tests/system/data/no_lattice.json",
       "no feasible viewpoint"},
      {"far_too_large", BoxRoomPly(6000, 4000, 2500), ".ply", "", "map.ply"},
      {"bad_option_value", room, ".ply", "--overlap 1.5", "overlap"},
      // Issue 15: it wrote "yaw": null into the mission.
      {"nan_start_yaw", room, ".ply", "--start-yaw-deg nan", "start_yaw_rad must be finite"},
      // Issue 15 / the fuzzers: our own PCD and OFF readers, PCL's PLY behind a header check.
      {"one_byte_pcd", "x", ".pcd", "", "not a PCD file"},
      {"lying_pcd_points",
       "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 9000\nHEIGHT 1\nPOINTS 9000\nDATA "
       "binary\n" +
           std::string(24, '\0'),
       ".pcd", "", "truncated"},
      {"ply_count_too_large",
       "ply\nformat ascii 1.0\nelement vertex 99999999999\nproperty float x\nend_header\n", ".ply",
       "", "count from 0 to"},
      {"off_count_not_whole", "OFF\n1e33 1 0\n", ".off", "", "not whole numbers"},
  };
}

// ---- No command overwrites its own input (issue 15: "inputs destroyed"). ----

using system_test::ReadText;

std::string Sha(const fs::path& p) { return fs::exists(p) ? ReadText(p) : std::string("<none>"); }

TEST(OutputSafetySystemTest, NoCommandOverwritesItsInput) {
  const fs::path dir = TempDir("output_safety");
  const fs::path map = dir / "room.ply";
  std::ofstream(map) << BoxRoomPly(6, 4, 2.5);
  const fs::path mission = dir / "m.json";
  const RunResult planned = RunVantage("plan " + map.string() + " -q -o " + mission.string());
  ASSERT_EQ(planned.exit_code, 0) << planned.output;
  const fs::path bt = dir / "m.reference.bt";
  ASSERT_TRUE(fs::exists(bt));
  const std::string map_text = ReadText(map), mission_text = ReadText(mission);
  const std::string bt_bytes = Sha(bt);

  struct Case {
    std::string what;
    std::string command;
    std::string expect;
  };
  const fs::path svg_mission = dir / "m.svg";  // A mission that happens to end in .svg.
  fs::copy_file(mission, svg_mission);
  // An earlier sim output that also holds the inputs.
  const fs::path run = dir / "run";
  fs::create_directories(run);
  std::ofstream(run / "report.json") << "{}";
  fs::copy_file(mission, run / "m.json");
  fs::copy_file(bt, run / "m.reference.bt");
  std::ofstream(run / "s.json")
      << "{\"format\": \"vantage.scenario\", \"version\": 1, \"name\": \"s\", \"reference_map\": \""
      << map.string() << "\", \"start\": [1, 1, 1], \"static_obstacles\": [], "
      << "\"dynamic_obstacles\": []}";
  const std::vector<Case> cases = {
      {"plan -o MAP", "plan " + map.string() + " -q -o " + map.string(), "is also an input"},
      {"plan X.reference.bt -o X.json", "plan " + bt.string() + " -q -o " + mission.string(),
       "is also an input"},
      {"render M -o M", "render " + svg_mission.string() + " -o " + svg_mission.string(),
       "is also an input"},
      {"sim -o DIR holding the mission",
       "sim " + (run / "m.json").string() + " --scenario " + (run / "s.json").string() + " -q -o " +
           run.string(),
       "holds an input"},
  };
  for (const Case& c : cases) {
    const std::string svg_before = ReadText(svg_mission);
    const RunResult r = RunVantage(c.command);
    EXPECT_EQ(r.exit_code, 2) << c.what << ": " << r.output;
    EXPECT_NE(r.output.find("vantage: error: "), std::string::npos) << c.what << ": " << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.what << ": " << r.output;
    EXPECT_EQ(ReadText(map), map_text) << c.what;
    EXPECT_EQ(ReadText(mission), mission_text) << c.what;
    EXPECT_EQ(Sha(bt), bt_bytes) << c.what;
    EXPECT_EQ(ReadText(svg_mission), svg_before) << c.what;
    EXPECT_TRUE(fs::exists(run / "m.json")) << c.what;
  }
  const std::string fly = std::string(VANTAGE_BINARY_DIR) + "/runtime/vantage-fly";
  for (const fs::path& log : {mission, bt}) {
    const RunResult r =
        system_test::RunBinary(fly, mission.string() + " --dry-run --log " + log.string());
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("is also an input"), std::string::npos) << r.output;
    EXPECT_EQ(ReadText(mission), mission_text);
    EXPECT_EQ(Sha(bt), bt_bytes);
  }

  // A plan that fails to write its mission (-o names a folder) leaves the reference OctoMap
  // of an earlier run beside it as it was: it used to be overwritten, then removed.
  fs::create_directories(dir / "folder");
  fs::copy_file(bt, dir / "folder.reference.bt");
  const RunResult failed =
      RunVantage("plan " + map.string() + " -q -o " + (dir / "folder").string());
  EXPECT_EQ(failed.exit_code, 2) << failed.output;
  EXPECT_EQ(Sha(dir / "folder.reference.bt"), bt_bytes);
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << "left behind: " << e.path();
  }
  fs::remove_all(dir);
}

// Ctrl-C (SIGINT) during a long simulation or dry-run flight: exit 128 + 2, with no output,
// no staging folder and no "<log>.tmp" left behind.
TEST(OutputSafetySystemTest, AnInterruptedRunLeavesNothingBehind) {
  const fs::path dir = TempDir("interrupt");
  for (const char* name : {"office_floor.mission.json", "office_floor.mission.reference.bt"}) {
    fs::copy_file(kSource + "/samples/missions/" + name, dir / name);
  }
  const std::string mission = (dir / "office_floor.mission.json").string();
  // The bundled mission flies for about 1900 s simulated: far longer than 3 s of wall time.
  const std::string interrupt = "timeout --preserve-status -s INT 3 ";
  const RunResult sim = system_test::RunBinary(
      interrupt + kVantage, "sim " + mission + " --scenario " + kSource +
                                "/samples/scenarios/office_floor_people.json -q -o " +
                                (dir / "out").string());
  EXPECT_EQ(sim.exit_code, 130) << sim.output;
  EXPECT_NE(sim.output.find("vantage: interrupted"), std::string::npos) << sim.output;
  // The dry run is not paced: the bundled mission flies in about a second of wall time, so a
  // fixed delay cannot be relied on to land mid-flight. SIGINT goes as soon as the flight log
  // is open ("<log>.tmp" exists), i.e. while the executor is flying.
  const std::string fly = std::string(VANTAGE_BINARY_DIR) + "/runtime/vantage-fly";
  const std::string log = (dir / "log.jsonl").string();
  // (vantage-fly replaces the shell, keeping its pid, in the foreground: a background job of a
  // non-interactive shell would ignore SIGINT.)
  const RunResult flown = system_test::RunBinary(
      "sh -c '( i=0; while [ ! -e " + log + ".tmp ] && [ $i -lt 2000 ]; do sleep 0.005; " +
          "i=$((i+1)); done; kill -INT $$ ) & exec " + fly + " " + mission +
          " --dry-run --quiet --log " + log + "'",
      "");
  EXPECT_EQ(flown.exit_code, 130) << flown.output;
  EXPECT_NE(flown.output.find("vantage-fly: interrupted"), std::string::npos) << flown.output;
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir)) left.push_back(e.path().filename().string());
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{"office_floor.mission.json",
                                            "office_floor.mission.reference.bt"}));
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Plan, BadInputTest, ::testing::ValuesIn(BadCases()),
                         [](const ::testing::TestParamInfo<BadCase>& param_info) {
                           return param_info.param.name;
                         });

}  // namespace
}  // namespace vantage
