#include "formats/mission_check.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "formats/atomic_file.h"
#include "formats/mission_json.h"

namespace vantage {
namespace {

// Two viewpoints in a 10 x 4 x 10 m box with the altitude band capped at 3.2 m.
Mission TwoViewpoints() {
  Mission m;
  m.start_p_W = {1, 2, 1};
  m.bounds_min_W = {0, 0, 0};
  m.bounds_max_W = {10, 4, 10};
  m.planner_options_json = R"({"altitude_max_m": 3.2, "floor_clearance_m": 0.5})";
  Segment s;
  s.id = SegmentId(0);
  m.segments.push_back(s);
  Eigen::Vector3d prev = m.start_p_W;
  ViewpointId prev_id;
  for (int i = 0; i < 2; ++i) {
    Viewpoint v;
    v.id = ViewpointId(10 + i);
    v.segment = SegmentId(0);
    v.cluster = ClusterId(0);
    v.p_W = {3.0 + 3 * i, 2, 1.5};
    m.viewpoints.push_back(v);
    Leg l;
    l.from = prev_id;
    l.to = v.id;
    l.path_W = {prev, v.p_W};
    l.length_m = (v.p_W - prev).norm();
    m.legs.push_back(l);
    m.stats.path_length_m += l.length_m;
    prev = v.p_W;
    prev_id = v.id;
  }
  return m;
}

std::vector<std::string> Strings(const std::vector<MissionProblem>& ps) {
  std::vector<std::string> out;
  for (const auto& p : ps) out.push_back(p.ToString());
  return out;
}

TEST(MissionCheckTest, AConsistentMissionHasNoProblem) {
  EXPECT_TRUE(CheckMissionSemantics(TwoViewpoints()).empty());
  const AltitudeBand band = MissionAltitudeBand(TwoViewpoints());
  EXPECT_DOUBLE_EQ(band.min_z_m, 0.5);
  EXPECT_DOUBLE_EQ(band.max_z_m, 3.2);
}

TEST(MissionCheckTest, PositionAboveTheAltitudeBandNamesTheCoordinate) {
  Mission m = TwoViewpoints();
  m.viewpoints[1].p_W.z() = 5.1;
  m.legs[1].path_W.back().z() = 5.1;
  m.legs[1].length_m = (m.legs[1].path_W[1] - m.legs[1].path_W[0]).norm();
  m.stats.path_length_m = m.legs[0].length_m + m.legs[1].length_m;
  const auto p = Strings(CheckMissionSemantics(m));
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0], "viewpoints[1].position[2]: 5.10 m is above the altitude band's top 3.20 m");
  EXPECT_EQ(p[1], "legs[1].path[1][2]: 5.10 m is above the altitude band's top 3.20 m");
}

TEST(MissionCheckTest, IdsFlightOrderAndLegEnds) {
  Mission m = TwoViewpoints();
  m.viewpoints[1].id = m.viewpoints[0].id;  // duplicate
  auto p = Strings(CheckMissionSemantics(m));
  EXPECT_EQ(
      p[0],
      "viewpoints[1].id: 10 is already the id of viewpoints[0] (each viewpoint is flown once)");
  EXPECT_EQ(p[1], "legs[1].to: 11, but viewpoints[1] is 10 (legs[i] ends at viewpoints[i])");

  m = TwoViewpoints();
  m.legs[1].path_W.back().x() += 0.5;
  m.legs[1].length_m += 0.5;
  m.stats.path_length_m += 0.5;
  p = Strings(CheckMissionSemantics(m));
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(
      p[0],
      "legs[1].path[1]: [6.50, 2.00, 1.50] is 0.50 m from viewpoint 11 at [6.00, 2.00, 1.50]; a "
      "leg ends at its pose");

  m = TwoViewpoints();
  m.legs.pop_back();
  p = Strings(CheckMissionSemantics(m));
  ASSERT_GE(p.size(), 1u);
  EXPECT_EQ(p[0], "legs: 1 legs for 2 viewpoints; expected 2");

  m = TwoViewpoints();
  m.legs[0].length_m = 9.0;
  m.viewpoints[0].segment = SegmentId(4);
  m.stats.viewpoints_repair = 1;
  p = Strings(CheckMissionSemantics(m));
  ASSERT_EQ(p.size(), 4u);
  EXPECT_EQ(p[0], "viewpoints[0].segment: segment 4 does not exist");
  EXPECT_EQ(p[1], "legs[0].length: 9.00 m but the path is 2.06 m long");
  EXPECT_EQ(p[2], "stats.viewpoints_repair: 1 but 0 viewpoints are marked repair");
  EXPECT_EQ(p[3], "stats.path_length: 5.06 m but the legs add up to 12.00 m");
}

TEST(MissionCheckTest, ReferenceOctomapMustBeBesideTheMissionWithItsSha) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "vantage_check_bt";
  std::filesystem::create_directories(dir);
  WriteFileAtomically((dir / "m.bt").string(), "not really an octomap");
  Mission m = TwoViewpoints();
  m.reference_octomap = ReferenceOctomap{"m.bt", std::string(64, '0'), 0.1};
  const std::string mission_file = (dir / "m.json").string();
  auto p = CheckReferenceOctomap(m, mission_file);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].path, "reference_octomap.sha256");
  m.reference_octomap->sha256 = "e7fdb0d7d82d28d1c66bb3d0c0b3bfc33a6b7d7cc97aee5f25ab3ec5e0a47ecb";
  m.reference_octomap->file = "other.bt";
  p = CheckReferenceOctomap(m, mission_file);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].path, "reference_octomap.file");
  std::filesystem::remove_all(dir);
}

TEST(MissionCheckTest, PointTriangleDistanceInEveryRegion) {
  const Eigen::Vector3d a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);
  EXPECT_NEAR(PointTriangleDistance({0.5, 0.5, 1.0}, a, b, c), 1.0, 1e-12);         // face
  EXPECT_NEAR(PointTriangleDistance({-1, -1, 0}, a, b, c), std::sqrt(2.0), 1e-12);  // vertex a
  EXPECT_NEAR(PointTriangleDistance({3, 0, 0}, a, b, c), 1.0, 1e-12);               // vertex b
  EXPECT_NEAR(PointTriangleDistance({1, -1, 0}, a, b, c), 1.0, 1e-12);              // edge ab
  EXPECT_NEAR(PointTriangleDistance({2, 2, 0}, a, b, c), std::sqrt(2.0), 1e-12);    // edge bc
  EXPECT_NEAR(PointTriangleDistance({-0.5, 1, 0}, a, b, c), 0.5, 1e-12);            // edge ac
}

TEST(MissionCheckTest, ClearanceFindsAViewpointAndALegTooCloseToAWall) {
  // A wall in the plane x = 4.5, y 0..4, z 0..3: the second leg goes through it.
  ReferenceGeometry wall;
  wall.vertices_W = {{4.5, 0, 0}, {4.5, 4, 0}, {4.5, 4, 3}, {4.5, 0, 3}};
  wall.triangles = {{0, 1, 2}, {0, 2, 3}};
  Mission m = TwoViewpoints();
  auto p = CheckMissionClearance(m, wall);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].path, "legs[1].path[1]");
  EXPECT_NE(p[0].message.find("passes 0.000 m from the reference surface at [4.50, 2.00, 1.50] "
                              "(through it)"),
            std::string::npos)
      << p[0].message;
  // A viewpoint 0.45 m from a wall at x = 6.45 (needs 0.5 m, 2 cm tolerance).
  wall.vertices_W = {{6.45, 0, 0}, {6.45, 4, 0}, {6.45, 4, 3}, {6.45, 0, 3}};
  p = CheckMissionClearance(m, wall);
  ASSERT_EQ(p.size(), 1u);  // the leg keeps radius + half the margin, 0.40 m
  EXPECT_EQ(p[0].ToString(),
            "viewpoints[1].position: 0.450 m from the reference surface; it needs the drone radius "
            "plus margin 0.50 m");
  MissionCheckOptions strict;
  strict.leg_margin_fraction = 1.0;
  p = CheckMissionClearance(m, wall, strict);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[1].path, "legs[1].path[1]");
  // The same wall as points only (a cloud): the points are sparse, so only the close ones count.
  ReferenceGeometry cloud;
  cloud.vertices_W = {{6.45, 2, 1.5}};
  p = CheckMissionClearance(m, cloud);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].path, "viewpoints[1].position");
}

TEST(MissionCheckTest, OptionsValidateNamesTheField) {
  MissionCheckOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.leg_margin_fraction = 1.5;
  EXPECT_NE(o.Validate().message().find("leg_margin_fraction"), std::string::npos);
  o = MissionCheckOptions();
  o.leg_sample_step_m = 0;
  EXPECT_NE(o.Validate().message().find("leg_sample_step_m"), std::string::npos);
}

TEST(MissionCheckTest, ValidateMissionTextRunsEveryStage) {
  const std::string text = MissionToJson(TwoViewpoints());
  MissionValidation v = ValidateMissionText(text, "m.json", nullptr);
  EXPECT_TRUE(v.ok()) << (v.problems.empty() ? "" : v.problems[0].ToString());
  EXPECT_TRUE(v.structure_ok);
  EXPECT_FALSE(v.map_checked);
  EXPECT_EQ(v.viewpoints, 2);
  std::string bad = text;
  bad.replace(bad.find("\"viewpoints\":2"), 14, "\"viewpoints\":3");
  v = ValidateMissionText(bad, "m.json", nullptr);
  ASSERT_EQ(v.problems.size(), 1u);
  EXPECT_EQ(v.problems[0].ToString(), "stats.viewpoints: 3 but the mission has 2 viewpoints");
}

}  // namespace
}  // namespace vantage
