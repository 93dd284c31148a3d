#include "core/planning/global_planner.h"

#include <gtest/gtest.h>

#include "core/geometry/camera_view.h"
#include "core/planning/free_space.h"
#include "tests/planning/test_worlds.h"

namespace vantage {
namespace {

PlannerOptions RoomOptions() {
  PlannerOptions o;
  o.start_p_W = Eigen::Vector3d(3, 2, 1);
  return o;
}

TEST(GlobalPlannerTest, RoomIsCoveredFromInsideOnly) {
  ReferenceSurface room = testing::Room(6, 4, 2.5);
  Mission m;
  std::vector<Eigen::Vector3d> obstacles;
  const PlanSummary s = PlanMission(room, RoomOptions(), nullptr, &m, &obstacles);
  ASSERT_TRUE(s.status.ok()) << s.status.ToString();
  EXPECT_GE(m.stats.predicted_coverage, 0.99);
  // Four inner faces are the targets; the outer faces and wall ends are not.
  EXPECT_GT(m.stats.unreachable_samples, 0);
  for (const Segment& seg : m.segments) {
    const Eigen::Vector3d to_centre = Eigen::Vector3d(3, 2, seg.center_W.z()) - seg.center_W;
    EXPECT_GT(seg.normal_W.dot(to_centre), 0.0) << "segment " << seg.id << " faces outwards";
  }
  // Viewpoints inside the room, looking at a wall, and legs as long as their polylines.
  ASSERT_FALSE(m.viewpoints.empty());
  for (const Viewpoint& v : m.viewpoints) {
    EXPECT_GT(v.p_W.x(), 0.5);
    EXPECT_LT(v.p_W.x(), 5.5);
    EXPECT_GT(v.p_W.y(), 0.5);
    EXPECT_LT(v.p_W.y(), 3.5);
  }
  ASSERT_EQ(m.legs.size(), m.viewpoints.size());
  EXPECT_FALSE(m.legs[0].from.is_valid());  // the first leg starts at the start pose
  EXPECT_EQ(m.legs[0].to, m.viewpoints[0].id);
  double total = 0;
  for (const Leg& l : m.legs) total += l.length_m;
  EXPECT_NEAR(total, m.stats.path_length_m, 1e-9);
}

TEST(GlobalPlannerTest, SameInputGivesTheSameMission) {
  ReferenceSurface room = testing::Room(6, 4, 2.5);
  Mission a, b;
  ASSERT_TRUE(PlanMission(room, RoomOptions(), nullptr, &a, nullptr).status.ok());
  ASSERT_TRUE(PlanMission(room, RoomOptions(), nullptr, &b, nullptr).status.ok());
  ASSERT_EQ(a.viewpoints.size(), b.viewpoints.size());
  for (size_t i = 0; i < a.viewpoints.size(); ++i) {
    EXPECT_EQ(a.viewpoints[i].id, b.viewpoints[i].id);
    EXPECT_EQ(a.viewpoints[i].p_W, b.viewpoints[i].p_W);
  }
}

TEST(GlobalPlannerTest, PartitionWallIsInspectedOnBothSidesAndNeverCrossed) {
  // Two rooms joined by a 1.6 m door in a partition at x = 4.
  ReferenceSurface world = testing::Room(8, 4, 2.5);
  testing::AddBox(&world, {3.925, 0, 0}, {4.075, 1.2, 2.5});
  testing::AddBox(&world, {3.925, 2.8, 0}, {4.075, 4, 2.5});
  Mission m;
  PlannerOptions o = RoomOptions();
  o.start_p_W = Eigen::Vector3d(2, 2, 1);
  const PlanSummary s = PlanMission(world, o, nullptr, &m, nullptr);
  ASSERT_TRUE(s.status.ok()) << s.status.ToString();
  EXPECT_GE(m.stats.predicted_coverage, 0.98);
  int facing_west = 0, facing_east = 0;
  for (const Segment& seg : m.segments) {
    if (std::abs(seg.center_W.x() - 4.0) < 0.1 && seg.area_m2 > 1.0) {
      (seg.normal_W.x() < 0 ? facing_west : facing_east)++;
    }
  }
  EXPECT_GE(facing_west, 1);
  EXPECT_GE(facing_east, 1);
  // No leg passes through the partition: crossings of x = 4 happen in the door (1.2 < y < 2.8).
  for (const Leg& l : m.legs) {
    for (size_t k = 1; k < l.path_W.size(); ++k) {
      const Eigen::Vector3d a = l.path_W[k - 1], b = l.path_W[k];
      if ((a.x() - 4.0) * (b.x() - 4.0) < 0) {
        const double t = (4.0 - a.x()) / (b.x() - a.x());
        const double y = a.y() + t * (b.y() - a.y());
        EXPECT_GT(y, 1.2 + 0.3);
        EXPECT_LT(y, 2.8 - 0.3);
      }
    }
  }
  EXPECT_EQ(m.stats.legs_through_walls, 0);
}

// Two long rooms side by side with a door in the middle of the partition. The start is at the
// west end of the lower room. The shortest straight-line tour sweeps the lower room west to
// east and jumps to the east end of the upper room, through the partition; the geodesic one
// must use the door. The baseline's straight legs are counted, not hidden.
TEST(GlobalPlannerTest, StraightLineBaselineCountsLegsThroughWalls) {
  ReferenceSurface world = testing::Room(12, 6, 2.5);
  testing::AddBox(&world, {0, 2.925, 0}, {5.3, 3.075, 2.5});
  testing::AddBox(&world, {6.7, 2.925, 0}, {12, 3.075, 2.5});
  PlannerOptions o = PlannerOptions::PaperBaseline();
  o.start_p_W = Eigen::Vector3d(1, 1.5, 1);
  Mission m;
  ASSERT_TRUE(PlanMission(world, o, nullptr, &m, nullptr).status.ok());
  EXPECT_GT(m.stats.legs_through_walls, 0);
  // The same world with geodesic costs: no leg passes through the partition.
  PlannerOptions geodesic = o;
  geodesic.cost_model = CostModel::kGeodesic;
  Mission g;
  ASSERT_TRUE(PlanMission(world, geodesic, nullptr, &g, nullptr).status.ok());
  EXPECT_EQ(g.stats.legs_through_walls, 0);
}

TEST(GlobalPlannerTest, InvalidOptionsAreReported) {
  PlannerOptions o = RoomOptions();
  o.standoff_m = -1;
  Mission m;
  const PlanSummary s = PlanMission(testing::Room(6, 4, 2.5), o, nullptr, &m, nullptr);
  EXPECT_FALSE(s.status.ok());
  EXPECT_NE(s.status.message().find("standoff_m"), std::string::npos);
}

}  // namespace
}  // namespace vantage
