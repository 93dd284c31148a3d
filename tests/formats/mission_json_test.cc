#include "formats/mission_json.h"

#include <gtest/gtest.h>

#include "core/common/errors.h"
#include "formats/options_json.h"

namespace vantage {
namespace {

Mission SmallMission() {
  Mission m;
  m.provenance = {"room.ply", std::string(64, 'a'), "vantage 0.1.0"};
  m.start_p_W = {1, 2, 1};
  m.bounds_max_W = {6, 4, 2.5};
  Segment s;
  s.id = SegmentId(0);
  s.normal_W = {0, 1, 0};
  s.area_m2 = 12.5;
  s.sample_count = 1250;
  m.segments.push_back(s);
  for (int i = 0; i < 2; ++i) {
    Viewpoint v;
    v.id = ViewpointId(i);
    v.segment = SegmentId(0);
    v.cluster = ClusterId(0);
    v.p_W = {1.0 + i + 1e-7, 1.5, 1.0};  // the 1e-7 is rounded away
    v.yaw_rad = -1.5707963267948966;
    m.viewpoints.push_back(v);
    Leg l;
    l.from = i == 0 ? ViewpointId() : ViewpointId(i - 1);
    l.to = ViewpointId(i);
    l.path_W = {i == 0 ? m.start_p_W : m.viewpoints[0].p_W, v.p_W};
    l.length_m = (l.path_W[1] - l.path_W[0]).norm();
    m.legs.push_back(l);
  }
  m.planner_options_json = PlannerOptionsToJson(PlannerOptions());
  return m;
}

TEST(MissionJsonTest, RoundTripsAndRoundsForDeterminism) {
  const std::string text = MissionToJson(SmallMission());
  EXPECT_EQ(text.rfind("{\n  \"format\": \"vantage.mission\",\n  \"version\": 1,", 0), 0u);
  EXPECT_NE(text.find("\"position\":[1.0,1.5,1.0]"), std::string::npos) << text;
  EXPECT_NE(text.find("\"from\":\"start\""), std::string::npos);
  const Mission back = MissionFromJson(text, "m.json");
  ASSERT_EQ(back.viewpoints.size(), 2u);
  EXPECT_EQ(back.viewpoints[1].id, ViewpointId(1));
  EXPECT_NEAR(back.viewpoints[0].yaw_rad, -1.5708, 1e-9);
  EXPECT_FALSE(back.legs[0].from.is_valid());
  EXPECT_EQ(back.legs[1].from, ViewpointId(0));
  // Writing what was read gives the same bytes.
  EXPECT_EQ(MissionToJson(back), text);
}

TEST(MissionJsonTest, RefusesOtherFormatsAndVersionsWithTheField) {
  EXPECT_THROW(MissionFromJson("{\"format\": \"x\"}", "m.json"), InputError);
  EXPECT_THROW(MissionFromJson("{\"format\": \"vantage.mission\", \"version\": 2}", "m.json"),
               InputError);
  EXPECT_THROW(MissionFromJson("not json", "m.json"), InputError);
  std::string text = MissionToJson(SmallMission());
  text.replace(text.find("\"camera\""), 8, "\"kamera\"");
  try {
    MissionFromJson(text, "m.json");
    FAIL() << "accepted a mission without a camera";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "m.json");
    EXPECT_NE(std::string(e.what()).find("camera"), std::string::npos);
  }
}

TEST(OptionsJsonTest, ConfigAppliesKnownKeysAndRefusesUnknownOnes) {
  PlannerOptions o;
  ApplyPlannerOptionsJson(
      R"({"standoff_m": 2.5, "camera": {"max_range_m": 6}, "start": [1, 2, 3], "targets": "all"})",
      "c.json", &o);
  EXPECT_DOUBLE_EQ(o.standoff_m, 2.5);
  EXPECT_DOUBLE_EQ(o.camera.max_range_m, 6.0);
  ASSERT_TRUE(o.start_p_W.has_value());
  EXPECT_EQ(*o.start_p_W, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(o.targets, TargetSurfaces::kAll);
  EXPECT_THROW(ApplyPlannerOptionsJson(R"({"standof_m": 2})", "c.json", &o), InputError);
  EXPECT_THROW(ApplyPlannerOptionsJson(R"({"camera": {"fov": 1}})", "c.json", &o), InputError);
  EXPECT_THROW(ApplyPlannerOptionsJson(R"({"standoff_m": "far"})", "c.json", &o), InputError);
  // The echo reads back to the same options.
  PlannerOptions p;
  ApplyPlannerOptionsJson(PlannerOptionsToJson(o), "echo", &p);
  EXPECT_EQ(PlannerOptionsToJson(p), PlannerOptionsToJson(o));
}

}  // namespace
}  // namespace vantage
