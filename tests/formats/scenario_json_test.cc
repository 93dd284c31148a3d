#include "formats/scenario_json.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/common/errors.h"
#include "tests/support/shared_data.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

// A valid scenario whose map is this test's own source file (the reader only checks that the
// map file exists).
std::string Valid(const std::string& extra = "") {
  return R"({"format": "vantage.scenario", "version": 1, "name": "t",
    "reference_map": "scenario_json_test.cc", "start": [0, 0, 1],
    "static_obstacles": [{"center": [3, 0, 0.5], "size": [1, 1, 1], "yaw": 0.1}],
    "dynamic_obstacles": [{"size": [0.5, 0.5, 1.8], "speed": 0.5,
                           "waypoints": [[0, 3, 0], [4, 3, 0]], "loop": false}])" +
         extra + "}";
}

const std::string kFile = std::string(VANTAGE_SOURCE_DIR) + "/tests/formats/scenario.json";

std::string ErrorOf(const std::string& text, const ScenarioCheckOptions& o = {}) {
  try {
    ScenarioFromJson(text, kFile, o);
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), kFile);
    return e.what();
  }
  return "";
}

TEST(ScenarioJsonTest, ParsesTheFormatKeys) {
  const Scenario s = ScenarioFromJson(Valid(), kFile);
  EXPECT_EQ(s.name, "t");
  EXPECT_EQ(fs::path(s.reference_map_path).filename(), "scenario_json_test.cc");
  EXPECT_TRUE(s.start_W.isApprox(Eigen::Vector3d(0, 0, 1)));
  ASSERT_EQ(s.static_obstacles.size(), 1u);
  EXPECT_DOUBLE_EQ(s.static_obstacles[0].yaw_rad, 0.1);
  ASSERT_EQ(s.dynamic_obstacles.size(), 1u);
  EXPECT_EQ(s.dynamic_obstacles[0].waypoints_W.size(), 2u);
  EXPECT_FALSE(s.dynamic_obstacles[0].loop);
  EXPECT_EQ(s.ceiling_mode, CeilingMode::kTopOfMap);
  EXPECT_EQ(s.seed, 1u);
}

TEST(ScenarioJsonTest, OptionalKeys) {
  Scenario s = ScenarioFromJson(Valid(R"(, "ceiling": null, "seed": 42,
      "lidar": {"horizontal_beams": 100, "max_range_m": 20, "range_noise_m": 0},
      "perception": {"position_noise_m": 0, "line_of_sight": false},
      "vehicle": {"odometry_position_noise_m": 0.05})"),
                                kFile);
  EXPECT_EQ(s.ceiling_mode, CeilingMode::kOpenSky);
  EXPECT_EQ(s.seed, 42u);
  EXPECT_EQ(s.lidar.horizontal_beams, 100);
  EXPECT_DOUBLE_EQ(s.lidar.max_range_m, 20.0);
  EXPECT_EQ(s.lidar.seed, 42u);
  EXPECT_FALSE(s.perception.require_line_of_sight);
  EXPECT_DOUBLE_EQ(s.perception.position_noise_m, 0.0);
  EXPECT_DOUBLE_EQ(s.perception.velocity_noise_mps, 0.23);
  EXPECT_DOUBLE_EQ(s.vehicle.odometry_position_noise_m, 0.05);
  s = ScenarioFromJson(Valid(R"(, "ceiling": 2.5)"), kFile);
  EXPECT_EQ(s.ceiling_mode, CeilingMode::kHeight);
  EXPECT_DOUBLE_EQ(s.ceiling_z_m, 2.5);
}

TEST(ScenarioJsonTest, RefusesMalformedScenarios) {
  EXPECT_NE(ErrorOf("{").find("not valid JSON"), std::string::npos);
  std::string t = Valid();
  EXPECT_NE(ErrorOf(std::string(t).replace(t.find("\"start\": [0, 0, 1],"), 19, ""))
                .find("missing the key \"start\""),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(t).replace(t.find("\"version\": 1"), 12, "\"version\": 2"))
                .find("unknown scenario \"version\" 2"),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(t).replace(t.find("vantage.scenario"), 16, "vantage.mission"))
                .find("\"format\""),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(t).replace(t.find("[1, 1, 1]"), 9, "[1, -1, 1]"))
                .find("static_obstacles[0].size must hold three positive"),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(t).replace(t.find("[0.5, 0.5, 1.8]"), 15, "[0.5, 0, 1.8]"))
                .find("dynamic_obstacles[0].size"),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(t).replace(t.find("\"speed\": 0.5"), 12, "\"speed\": -1"))
                .find("speed must be >= 0"),
            std::string::npos);
  // nlohmann refuses numbers beyond double range while parsing, so infinities never get in.
  EXPECT_NE(ErrorOf(std::string(t).replace(t.find("[3, 0, 0.5]"), 11, "[1e999, 0, 0.5]"))
                .find("number overflow"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Valid(R"(, "ceilng": 3)")).find("unknown key \"ceilng\""), std::string::npos);
  EXPECT_NE(ErrorOf(std::string(t).replace(t.find("scenario_json_test.cc"), 21, "nope.ply"))
                .find("does not exist"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Valid(R"(, "lidar": {"vertical_beams": 0})")).find("vertical_beams"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Valid(R"(, "ceiling": 0.5)")).find("above the start"), std::string::npos);
}

TEST(ScenarioJsonTest, DwellTimesAreOptionalPerWaypoint) {
  const std::string t = Valid();
  const std::string loop = R"("loop": false)";
  Scenario s = ScenarioFromJson(
      std::string(t).replace(t.find(loop), loop.size(), loop + R"(, "dwell_s": [0, 12.5])"), kFile);
  ASSERT_EQ(s.dynamic_obstacles[0].dwell_s.size(), 2u);
  EXPECT_DOUBLE_EQ(s.dynamic_obstacles[0].dwell_s[1], 12.5);
  EXPECT_TRUE(ScenarioFromJson(t, kFile).dynamic_obstacles[0].dwell_s.empty());
  std::string msg =
      ErrorOf(std::string(t).replace(t.find(loop), loop.size(), loop + R"(, "dwell_s": [1])"));
  EXPECT_NE(msg.find("dynamic_obstacles[0].dwell_s must be an array with one standing time"),
            std::string::npos)
      << msg;
  msg = ErrorOf(std::string(t).replace(t.find(loop), loop.size(), loop + R"(, "dwell_s": 3)"));
  EXPECT_NE(msg.find("dwell_s must be an array"), std::string::npos) << msg;
  msg =
      ErrorOf(std::string(t).replace(t.find(loop), loop.size(), loop + R"(, "dwell_s": [1, -2])"));
  EXPECT_NE(msg.find("dynamic_obstacles[0].dwell_s[1] must be >= 0"), std::string::npos) << msg;
  msg =
      ErrorOf(std::string(t).replace(t.find(loop), loop.size(), loop + R"(, "dwell_s": [1, "a"])"));
  EXPECT_NE(msg.find("dwell_s[1] must be a number"), std::string::npos) << msg;
}

TEST(ScenarioJsonTest, WriterRoundTripsAndIsDeterministic) {
  Scenario s = ScenarioFromJson(Valid(R"(, "ceiling": 2.75, "seed": 7,
      "lidar": {"horizontal_beams": 120}, "vehicle": {"lag_s": 0.2})"),
                                kFile);
  s.dynamic_obstacles[0].dwell_s = {3.0, 0.0};
  MovingBox loop;
  loop.size_m = {0.5, 0.5, 1.75};
  loop.speed_mps = 1.25;
  loop.waypoints_W = {{1, 4, 0}, {3, 4, 0}, {3, 6, 0}};
  loop.loop = true;
  s.dynamic_obstacles.push_back(loop);
  const std::string text = ScenarioToJson(s);
  EXPECT_EQ(text, ScenarioToJson(s));
  const Scenario r = ScenarioFromJson(text, kFile);
  EXPECT_EQ(ScenarioToJson(r), text);
  EXPECT_EQ(r.name, s.name);
  EXPECT_TRUE(r.start_W.isApprox(s.start_W));
  ASSERT_EQ(r.static_obstacles.size(), 1u);
  EXPECT_DOUBLE_EQ(r.static_obstacles[0].yaw_rad, 0.1);
  ASSERT_EQ(r.dynamic_obstacles.size(), 2u);
  EXPECT_EQ(r.dynamic_obstacles[0].dwell_s, (std::vector<double>{3.0, 0.0}));
  EXPECT_TRUE(r.dynamic_obstacles[1].loop);
  EXPECT_TRUE(r.dynamic_obstacles[1].dwell_s.empty());
  EXPECT_DOUBLE_EQ(r.dynamic_obstacles[1].speed_mps, 1.25);
  EXPECT_EQ(r.ceiling_mode, CeilingMode::kHeight);
  EXPECT_DOUBLE_EQ(r.ceiling_z_m, 2.75);
  EXPECT_EQ(r.seed, 7u);
  EXPECT_EQ(r.lidar.horizontal_beams, 120);
  EXPECT_DOUBLE_EQ(r.vehicle.lag_s, 0.2);
  // Defaults stay out of the file; an open sky is written as null.
  EXPECT_EQ(text.find("perception"), std::string::npos);
  EXPECT_EQ(text.find("vertical_beams"), std::string::npos);
  s.ceiling_mode = CeilingMode::kOpenSky;
  EXPECT_NE(ScenarioToJson(s).find("\"ceiling\": null"), std::string::npos);
  s.ceiling_mode = CeilingMode::kTopOfMap;
  EXPECT_EQ(ScenarioToJson(s).find("ceiling"), std::string::npos);
}

TEST(ScenarioJsonTest, RefusesObstaclesAtTheStart) {
  const std::string t = Valid();
  // A box whose face is 0.2 m from the start (radius 0.3 m).
  const std::string box = R"("center": [3, 0, 0.5], "size": [1, 1, 1], "yaw": 0.1)";
  const std::string near = R"("center": [0.7, 0, 0.5], "size": [1, 1, 1], "yaw": 0.0)";
  std::string msg = ErrorOf(std::string(t).replace(t.find(box), box.size(), near));
  EXPECT_NE(msg.find("static_obstacles[0] is 0.200 m from the start"), std::string::npos) << msg;
  // A box around the start.
  msg = ErrorOf(std::string(t).replace(t.find("[3, 0, 0.5]"), 11, "[0, 0, 0.5]"));
  EXPECT_NE(msg.find("0.000 m from the start"), std::string::npos) << msg;
  // A person walking through the start.
  msg = ErrorOf(
      std::string(t).replace(t.find("[[0, 3, 0], [4, 3, 0]]"), 22, "[[0, 3, 0], [0, -3, 0]]"));
  EXPECT_NE(msg.find("dynamic_obstacles[0] passes 0.000 m from the start"), std::string::npos)
      << msg;
  // With a smaller drone the 0.2 m box is fine.
  ScenarioCheckOptions small;
  small.drone_radius_m = 0.1;
  EXPECT_EQ(ErrorOf(std::string(t).replace(t.find(box), box.size(), near), small), "");
}

TEST(ScenarioJsonTest, ReadsEverySharedScenario) {
  const fs::path dir = fs::path(VANTAGE_SHARED_DIR) / "scenarios";
  if (!fs::is_directory(dir)) VANTAGE_SHARED_MISSING("no shared scenarios at " << dir);
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".json") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_EQ(files.size(), 6u);
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    const Scenario s = ReadScenario(f.string());
    EXPECT_EQ(s.name, f.stem().string());
    EXPECT_TRUE(fs::is_regular_file(s.reference_map_path));
    EXPECT_DOUBLE_EQ(s.start_W.z(), 1.0);
    for (const auto& m : s.dynamic_obstacles) {
      EXPECT_TRUE(m.size_m.isApprox(Eigen::Vector3d(0.5, 0.5, 1.8)));
      EXPECT_DOUBLE_EQ(m.speed_mps, 0.5);
      EXPECT_GE(m.waypoints_W.size(), 2u);
    }
    if (s.name == "floorplan1_dynamic_6") {
      EXPECT_EQ(s.static_obstacles.size(), 6u);
      EXPECT_EQ(s.dynamic_obstacles.size(), 6u);
      EXPECT_DOUBLE_EQ(s.static_obstacles[5].yaw_rad, -0.5124);
    }
    if (s.name == "tunnel_straight_dynamic_5") {
      EXPECT_EQ(s.static_obstacles.size(), 10u);
      EXPECT_EQ(s.dynamic_obstacles.size(), 5u);
    }
    if (s.name == "floorplan1_static") {
      EXPECT_TRUE(s.static_obstacles.empty());
    }
  }
}

TEST(ScenarioJsonTest, WorldFromMapKeepsMeshesAndVoxelisesClouds) {
  Scenario s = ScenarioFromJson(Valid(R"(, "ceiling": 2.5)"), kFile);
  SurfaceMap mesh;
  mesh.kind = MapKind::kMesh;
  mesh.points_W = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.triangles = {{0, 1, 2}};
  WorldDescription d = WorldFromMap(mesh, s);
  EXPECT_EQ(d.triangles.size(), 1u);
  EXPECT_EQ(d.static_boxes.size(), 1u);
  EXPECT_EQ(d.moving_boxes.size(), 1u);
  ASSERT_TRUE(d.ceiling_z_m.has_value());
  EXPECT_DOUBLE_EQ(*d.ceiling_z_m, 2.5);
  SurfaceMap cloud;
  cloud.kind = MapKind::kPointCloud;
  // Two points in the same 0.1 m cell, one in the next.
  cloud.points_W = {{0.01, 0.01, 0.01}, {0.09, 0.05, 0.02}, {0.15, 0.05, 0.02}};
  s.ceiling_mode = CeilingMode::kOpenSky;
  d = WorldFromMap(cloud, s, 0.1);
  ASSERT_EQ(d.voxel_centers_W.size(), 2u);
  EXPECT_TRUE(d.voxel_centers_W[0].isApprox(Eigen::Vector3d(0.05, 0.05, 0.05)));
  EXPECT_TRUE(d.voxel_centers_W[1].isApprox(Eigen::Vector3d(0.15, 0.05, 0.05)));
  EXPECT_TRUE(d.open_sky);
  World world;
  EXPECT_TRUE(World::Build(d, &world).ok());
  EXPECT_EQ(world.triangles().size(), 20u);  // Two voxels sharing one face.
}

TEST(SimReportJsonTest, DeterministicReportAndTrajectory) {
  SimReport r;
  r.coverage = 0.987654321;
  r.coverage_excluded_samples = 12;
  r.collisions = 0;
  r.min_clearance_m = std::numeric_limits<double>::infinity();
  r.flight_time_s = 123.4567;
  r.planner_timing.count = 3;
  r.planner_timing.p50_ms = 1.23456;
  SimRunInfo info;
  info.scenario_name = "floorplan1_static";
  info.seed = 5;
  const std::string a = SimReportToJson(r, info);
  EXPECT_EQ(a, SimReportToJson(r, info));
  EXPECT_NE(a.find("\"coverage\": 0.987654"), std::string::npos) << a;
  EXPECT_NE(a.find("\"coverage_excluded_samples\": 12"), std::string::npos);
  EXPECT_NE(a.find("\"min_clearance_m\": null"), std::string::npos);
  EXPECT_NE(a.find("\"p50_ms\":1.235"), std::string::npos) << a;
  for (const char* key : {"collisions", "flight_time_s", "path_length_m", "mean_abs_yaw_change_rad",
                          "viewpoints_visited", "viewpoints_blocked", "viewpoints_skipped",
                          "real_time_factor", "seed"}) {
    EXPECT_NE(a.find(std::string("\"") + key + "\""), std::string::npos) << key;
  }
  // The fields of the Monte-Carlo table (docs/montecarlo.md).
  EXPECT_NE(a.find("\"outcome\": \"completed\""), std::string::npos) << a;
  EXPECT_NE(a.find("\"timed_out\": false"), std::string::npos) << a;
  EXPECT_NE(a.find("\"collisions_by_kind\": {\"person\":0,\"box\":0,\"wall\":0}"),
            std::string::npos)
      << a;
  EXPECT_NE(a.find("\"min_clearance_person_m\": null"), std::string::npos) << a;
  EXPECT_NE(a.find("\"skipped\": []"), std::string::npos) << a;
  SimReport s = r;
  s.outcome = SimOutcome::kTimeOut;
  s.timed_out = true;
  s.collisions_person = 2;
  s.min_clearance_by_kind.person_m = -0.123456;
  s.skipped = {{ViewpointId(7), "blocked: no free pose"}, {ViewpointId(3), "unreachable"}};
  const std::string b = SimReportToJson(s, info);
  EXPECT_NE(b.find("\"outcome\": \"time_out\""), std::string::npos) << b;
  EXPECT_NE(b.find("\"timed_out\": true"), std::string::npos) << b;
  EXPECT_NE(b.find("\"person\":2"), std::string::npos) << b;
  EXPECT_NE(b.find("\"min_clearance_person_m\": -0.1235"), std::string::npos) << b;
  // One skipped viewpoint per line, in the executor's order.
  EXPECT_NE(b.find("\"skipped\": [\n    {\"id\":7,\"reason\":\"blocked: no free pose\"},\n"
                   "    {\"id\":3,\"reason\":\"unreachable\"}\n  ]"),
            std::string::npos)
      << b;
  const std::string csv =
      TrajectoryToCsv({{0.0, {1.0, 2.0, 1.0}, 0.5}, {0.2, {1.123456, -2.0, 1.0}, -3.14159265}});
  EXPECT_EQ(csv,
            "t,x,y,z,yaw\n0.0000,1.0000,2.0000,1.0000,0.50000\n"
            "0.2000,1.1235,-2.0000,1.0000,-3.14159\n");
}

}  // namespace
}  // namespace vantage
