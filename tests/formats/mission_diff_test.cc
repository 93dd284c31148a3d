#include "formats/mission_diff.h"

#include <gtest/gtest.h>

#include "formats/mission_json.h"

namespace vantage {
namespace {

// Ten viewpoints on a line, ids 0..9, straight legs.
Mission Line(int n = 10) {
  Mission m;
  m.start_p_W = {0, 0, 1};
  m.bounds_max_W = {20, 5, 3};
  m.planner_options_json = R"({"standoff_m": 1.5, "camera": {"max_range_m": 4.0}})";
  for (int i = 0; i < n; ++i) {
    Segment s;
    s.id = SegmentId(i / 5);
    if (i % 5 == 0) m.segments.push_back(s);
    Viewpoint v;
    v.id = ViewpointId(i);
    v.segment = SegmentId(i / 5);
    v.p_W = {1.0 + i, 1, 1};
    m.viewpoints.push_back(v);
  }
  return m;
}

void Relink(Mission* m) {
  m->legs.clear();
  Eigen::Vector3d p = m->start_p_W;
  ViewpointId from;
  m->stats.path_length_m = 0;
  for (const Viewpoint& v : m->viewpoints) {
    Leg l;
    l.from = from;
    l.to = v.id;
    l.path_W = {p, v.p_W};
    l.length_m = (v.p_W - p).norm();
    m->stats.path_length_m += l.length_m;
    m->legs.push_back(l);
    p = v.p_W;
    from = v.id;
  }
}

TEST(MissionDiffTest, IdenticalMissionsAreEquivalent) {
  Mission a = Line();
  Relink(&a);
  const MissionDiff d = DiffMissions(a, a);
  EXPECT_TRUE(d.equivalent());
  EXPECT_EQ(d.matches.size(), 10u);
  EXPECT_EQ(MissionDiffText(d, "a", "b"),
            "--- a\n+++ b\nequivalent: no change beyond the tolerances\n");
}

TEST(MissionDiffTest, MovesWithinTheToleranceAreNotChanges) {
  Mission a = Line(), b = Line();
  b.viewpoints[3].p_W.x() += 0.005;
  b.viewpoints[4].yaw_rad += 0.01;  // 0.57 deg
  Relink(&a);
  Relink(&b);
  b.stats.path_length_m = a.stats.path_length_m;
  MissionDiffOptions o;
  o.position_tolerance_m = 0.01;
  EXPECT_TRUE(DiffMissions(a, b, o).equivalent());
  o.position_tolerance_m = 0.001;
  const MissionDiff d = DiffMissions(a, b, o);
  EXPECT_FALSE(d.equivalent());
  EXPECT_EQ(d.moved_count(), 1);
}

TEST(MissionDiffTest, AddedRemovedAndRenumbered) {
  Mission a = Line(), b = Line();
  b.viewpoints.erase(b.viewpoints.begin() + 2);  // id 2 removed
  b.viewpoints[5].id = ViewpointId(60);          // id 6 renumbered, same pose
  Viewpoint extra;
  extra.id = ViewpointId(10);
  extra.segment = SegmentId(1);
  extra.p_W = {12, 1, 1};
  b.viewpoints.push_back(extra);  // id 10 added at the end
  Relink(&a);
  Relink(&b);
  const MissionDiff d = DiffMissions(a, b);
  ASSERT_EQ(d.removed.size(), 1u);
  EXPECT_EQ(d.removed[0].id, ViewpointId(2));
  ASSERT_EQ(d.added.size(), 1u);
  EXPECT_EQ(d.added[0].id, ViewpointId(10));
  EXPECT_EQ(d.renumbered_count(), 1);
  EXPECT_TRUE(d.order_moves.empty());
  ASSERT_EQ(d.coverage_losses.size(), 1u);  // segment 0: 5 -> 4 viewpoints
  EXPECT_EQ(d.coverage_losses[0].id, SegmentId(0));
}

TEST(MissionDiffTest, ABlockMovedIsOneMoveAndASwapIsOne) {
  Mission a = Line(20), b = Line(20);
  // Viewpoints 2..6 flown last.
  std::vector<Viewpoint> v = a.viewpoints;
  b.viewpoints.assign(v.begin(), v.begin() + 2);
  b.viewpoints.insert(b.viewpoints.end(), v.begin() + 7, v.end());
  b.viewpoints.insert(b.viewpoints.end(), v.begin() + 2, v.begin() + 7);
  Relink(&a);
  Relink(&b);
  MissionDiff d = DiffMissions(a, b);
  ASSERT_EQ(d.order_moves.size(), 1u);
  const OrderMove& mv = d.order_moves[0];
  ASSERT_EQ(mv.ids.size(), 5u);
  EXPECT_EQ(mv.ids.front(), ViewpointId(2));
  EXPECT_EQ(mv.old_first_index, 2);
  EXPECT_EQ(mv.new_first_index, 15);
  EXPECT_EQ(mv.new_after, ViewpointId(19));
  EXPECT_EQ(d.moved_count(), 0);
  // A swapped pair: one viewpoint moved by one place.
  b = a;
  std::swap(b.viewpoints[4], b.viewpoints[5]);
  Relink(&b);
  d = DiffMissions(a, b);
  ASSERT_EQ(d.order_moves.size(), 1u);
  EXPECT_EQ(d.order_moves[0].ids.size(), 1u);
  EXPECT_EQ(d.legs.new_pairs, 3);
  EXPECT_EQ(d.legs.gone_pairs, 3);
}

TEST(MissionDiffTest, OptionsProvenanceSegmentsAndCoverage) {
  Mission a = Line(), b = Line();
  b.planner_options_json = R"({"standoff_m": 1.8, "camera": {"max_range_m": 4.0}})";
  b.provenance.input_sha256 = std::string(64, 'b');
  b.limits.drone_radius_m = 0.35;
  b.viewpoints.erase(b.viewpoints.begin() + 7, b.viewpoints.begin() + 9);  // segment 1 loses 2
  b.segments[1].sample_count = 40;
  Relink(&a);
  Relink(&b);
  const MissionDiff d = DiffMissions(a, b);
  ASSERT_EQ(d.option_changes.size(), 2u);
  EXPECT_EQ(d.option_changes[0].path, "limits.drone_radius_m");
  EXPECT_EQ(d.option_changes[1].path, "planner_options.standoff_m");
  EXPECT_EQ(d.option_changes[1].old_value, "1.5");
  EXPECT_EQ(d.option_changes[1].new_value, "1.8");
  ASSERT_EQ(d.provenance_changes.size(), 1u);
  EXPECT_EQ(d.provenance_changes[0].path, "provenance.input_sha256");
  ASSERT_EQ(d.segment_changes.size(), 1u);
  EXPECT_EQ(d.segment_changes[0].details[0], "samples 0 -> 40");
  ASSERT_EQ(d.coverage_losses.size(), 1u);
  EXPECT_EQ(d.coverage_losses[0].id, SegmentId(1));
  EXPECT_EQ(d.coverage_losses[0].old_viewpoints, 5);
  EXPECT_EQ(d.coverage_losses[0].new_viewpoints, 3);
  const std::string text = MissionDiffText(d, "a", "b");
  EXPECT_NE(text.find("~ planner_options.standoff_m: 1.5 -> 1.8\n"), std::string::npos) << text;
  EXPECT_NE(text.find("! segment 1: viewpoints 5 -> 3, uncovered samples 0 -> 0\n"),
            std::string::npos)
      << text;
}

TEST(MissionDiffTest, JsonIsDeterministicAndNamesTheFormat) {
  Mission a = Line(), b = Line();
  b.viewpoints[1].p_W.y() += 0.5;
  Relink(&a);
  Relink(&b);
  const MissionDiff d1 = DiffMissions(a, b), d2 = DiffMissions(a, b);
  const std::string j = MissionDiffJson(d1, "a", "b", MissionDiffOptions());
  EXPECT_EQ(j, MissionDiffJson(d2, "a", "b", MissionDiffOptions()));
  EXPECT_EQ(j.rfind("{\n  \"format\": \"vantage.mission_diff\",\n  \"version\": 1,", 0), 0u);
  EXPECT_NE(j.find("\"viewpoints_moved\":1"), std::string::npos) << j;
}

TEST(MissionDiffTest, OptionsValidate) {
  MissionDiffOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.position_tolerance_m = -1;
  EXPECT_NE(o.Validate().message().find("position_tolerance_m"), std::string::npos);
  o = MissionDiffOptions();
  o.yaw_tolerance_rad = 4;
  EXPECT_NE(o.Validate().message().find("yaw_tolerance_rad"), std::string::npos);
}

}  // namespace
}  // namespace vantage
