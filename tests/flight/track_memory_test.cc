#include "core/flight/track_memory.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/flight/box_field.h"

namespace vantage {
namespace {

using testing::BoxField;

DynamicObstacleTrack Person(int id, double x, double y, double vx, double vy) {
  DynamicObstacleTrack t;
  t.track_id = id;
  t.center_W = Eigen::Vector3d(x, y, 0.9);
  t.velocity_W = Eigen::Vector3d(vx, vy, 0.0);
  return t;
}

// A corridor along x (walls at |y| = 0.9), closed at x = 10.
BoxField Corridor() {
  BoxField f;
  f.Add({-1.0, -1.0, 0.0}, {10.1, -0.9, 3.0});
  f.Add({-1.0, 0.9, 0.0}, {10.1, 1.0, 3.0});
  f.Add({10.0, -1.0, 0.0}, {10.1, 1.0, 3.0});
  return f;
}

// Updates the memory as the executor does, with the field's line of sight.
void Report(TrackMemory* memory, const BoxField& field, double t_s,
            const std::vector<DynamicObstacleTrack>& tracks, const Eigen::Vector3d& sensor_W) {
  memory->Update(
      t_s, tracks, sensor_W,
      [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return field.LineOfSight(a, b); },
      &field);
}

TEST(TrackMemoryTest, ReportedTracksArePredictedAtTheirVelocity) {
  const BoxField field = Corridor();
  TrackMemory memory;
  Report(&memory, field, 1.0, {Person(3, 2.0, 0.0, 1.0, 0.0)}, {0.0, 0.0, 1.0});
  const std::vector<DynamicObstacleTrack> at = memory.At(1.5, &field, false);
  ASSERT_EQ(at.size(), 1u);
  EXPECT_NEAR(at[0].center_W.x(), 2.5, 1e-12);
  EXPECT_EQ(memory.coasting_count(), 0);
}

TEST(TrackMemoryTest, AMissingTrackCoastsGrowsAndTurnsBackAtTheWall) {
  const BoxField field = Corridor();
  TrackMemoryOptions options;
  options.seen_empty_range_m = 0.0;  // Never seen empty here: the coast itself is tested.
  TrackMemory memory(options);
  Report(&memory, field, 0.0, {Person(3, 6.0, 0.0, 1.0, 0.0)}, {0.0, 0.0, 1.0});
  Report(&memory, field, 0.1, {Person(3, 6.1, 0.0, 1.0, 0.0)}, {0.0, 0.0, 1.0});
  Report(&memory, field, 0.2, {}, {0.0, 0.0, 1.0});  // Perception lost them.
  EXPECT_EQ(memory.size(), 1);
  EXPECT_EQ(memory.coasting_count(), 1);
  std::vector<DynamicObstacleTrack> at = memory.At(1.1, &field, true);
  ASSERT_EQ(at.size(), 1u);
  EXPECT_NEAR(at[0].center_W.x(), 7.1, 0.25);  // One more second at about 1 m/s.
  EXPECT_NEAR(at[0].half_size_m.x(), 0.25 + 0.3 * 1.0, 1e-9);
  // Five seconds on, the prediction has turned back at the end wall instead of walking
  // through it (or standing there): the person, unseen, may be coming back.
  at = memory.At(5.1, &field, true);
  ASSERT_EQ(at.size(), 1u);
  EXPECT_LT(at[0].center_W.x(), 10.0 - 0.25 + 1e-9);
  EXPECT_GT(at[0].center_W.x(), 8.0);
  EXPECT_LT(at[0].velocity_W.x(), -0.5);
  EXPECT_NEAR(at[0].half_size_m.x(), 0.25 + 1.5, 1e-9);  // Growth capped at max_growth_m.
}

TEST(TrackMemoryTest, ACoastingTrackIsDroppedOnlyWhenItsPlaceIsSeenEmpty) {
  BoxField field = Corridor();
  field.Add({3.0, -0.9, 0.0}, {3.2, 0.9, 3.0});  // A full wall between sensor and person.
  TrackMemory memory;
  Report(&memory, field, 0.0, {Person(1, 5.0, 0.0, 0.0, 0.0)}, {1.0, 0.0, 1.0});
  Report(&memory, field, 0.1, {}, {1.0, 0.0, 1.0});
  EXPECT_EQ(memory.size(), 1) << "behind a wall: not seen, so kept";
  // From the far side the place is in line of sight and empty.
  Report(&memory, field, 0.2, {}, {7.0, 0.0, 1.0});
  EXPECT_EQ(memory.size(), 0);
  EXPECT_EQ(memory.seen_empty_drops(), 1);
}

TEST(TrackMemoryTest, APersonHiddenBehindAnotherIsKept) {
  const BoxField field = Corridor();
  TrackMemory memory;
  Report(&memory, field, 0.0, {Person(1, 3.0, 0.0, 0.0, 0.0), Person(2, 6.0, 0.0, 0.0, 0.0)},
         {0.0, 0.0, 1.0});
  // Person 2 is now behind person 1 as seen from the sensor.
  Report(&memory, field, 0.1, {Person(1, 3.0, 0.0, 0.0, 0.0)}, {0.0, 0.0, 1.0});
  EXPECT_EQ(memory.size(), 2);
  EXPECT_EQ(memory.coasting_count(), 1);
  // Out of range of the empty-check: also kept.
  TrackMemoryOptions options;
  options.seen_empty_range_m = 2.0;
  TrackMemory far(options);
  Report(&far, field, 0.0, {Person(2, 6.0, 0.0, 0.0, 0.0)}, {0.0, 0.0, 1.0});
  Report(&far, field, 0.1, {}, {0.0, 0.0, 1.0});
  EXPECT_EQ(far.size(), 1);
}

TEST(TrackMemoryTest, AFlickeringTrackIsOnePersonThatNeverDisappears) {
  const BoxField field = Corridor();
  TrackMemory memory;
  // Person 2 is missing from every other report; person 1, reported, stands between them and
  // the sensor, so their place is never seen empty.
  for (int k = 0; k < 20; ++k) {
    const double t = 0.1 * k;
    std::vector<DynamicObstacleTrack> report = {Person(1, 3.0, 0.0, 0.0, 0.0)};
    if (k % 2 == 0) report.push_back(Person(2, 6.0 - 0.5 * t, 0.0, -0.5, 0.0));
    Report(&memory, field, t, report, {0.0, 0.0, 1.0});
    EXPECT_EQ(memory.size(), 2) << "at t = " << t;
  }
  // A new id near the coasting one is the same person seen again, not a second one.
  Report(&memory, field, 2.0, {Person(1, 3.0, 0.0, 0.0, 0.0)}, {0.0, 0.0, 1.0});
  Report(&memory, field, 2.1, {Person(1, 3.0, 0.0, 0.0, 0.0), Person(9, 5.0, 0.0, -0.5, 0.0)},
         {0.0, 0.0, 1.0});
  EXPECT_EQ(memory.size(), 2);
  EXPECT_EQ(memory.tracks().count(2), 0u);
  EXPECT_EQ(memory.tracks().count(9), 1u);
}

TEST(TrackMemoryTest, TracksNotSeenForTooLongAreForgotten) {
  const BoxField field = Corridor();
  TrackMemoryOptions options;
  options.max_coast_s = 5.0;
  options.seen_empty_range_m = 0.0;
  TrackMemory memory(options);
  Report(&memory, field, 0.0, {Person(4, 5.0, 0.0, 0.0, 0.0)}, {0.0, 0.0, 1.0});
  Report(&memory, field, 4.9, {}, {0.0, 0.0, 1.0});
  EXPECT_EQ(memory.size(), 1);
  Report(&memory, field, 5.1, {}, {0.0, 0.0, 1.0});
  EXPECT_EQ(memory.size(), 0);
  EXPECT_EQ(memory.age_drops(), 1);
}

TEST(TrackMemoryTest, FilteredVelocitiesAreLowPassed) {
  const BoxField field = Corridor();
  TrackMemory memory;
  Report(&memory, field, 0.0, {Person(1, 2.0, 0.0, 1.0, 0.0)}, {0.0, 0.0, 1.0});
  Report(&memory, field, 0.1, {Person(1, 2.1, 0.0, 1.0, 0.5)}, {0.0, 0.0, 1.0});
  const std::vector<DynamicObstacleTrack> raw = memory.At(0.1, &field, false);
  const std::vector<DynamicObstacleTrack> filtered = memory.At(0.1, &field, true);
  ASSERT_EQ(raw.size(), 1u);
  EXPECT_NEAR(raw[0].velocity_W.y(), 0.5, 1e-12);
  EXPECT_NEAR(filtered[0].velocity_W.y(), 0.5 * (1.0 - std::exp(-0.1)), 1e-9);
}

TEST(TrackMemoryTest, TheTrailKeepsWhereAPersonWalkedOverTrailSeconds) {
  const BoxField field = Corridor();
  TrackMemoryOptions options;
  options.trail_s = 10.0;
  options.trail_step_s = 0.5;
  TrackMemory memory(options);
  // Reports at 10 Hz of a person walking +x at 0.25 m/s for 20 s.
  for (int k = 0; k <= 200; ++k) {
    const double t = 0.1 * k;
    Report(&memory, field, t, {Person(3, 0.5 + 0.25 * t, 0.0, 0.25, 0.0)}, {0.0, 0.0, 1.0});
  }
  const RememberedTrack& m = memory.tracks().at(3);
  ASSERT_EQ(m.trail_W.size(), m.trail_t_s.size());
  // One point every 0.5 s over the last 10 s: t = 10.0, 10.5, ..., 20.0.
  ASSERT_EQ(m.trail_W.size(), 21u);
  EXPECT_NEAR(m.trail_t_s.front(), 10.0, 1e-9);
  EXPECT_NEAR(m.trail_t_s.back(), 20.0, 1e-9);
  EXPECT_NEAR(m.trail_W.front().x(), 3.0, 1e-9);
  EXPECT_NEAR(m.trail_W.back().x(), 5.5, 1e-9);
  // A person seen again under a new id keeps their trail (less what has grown too old).
  Report(&memory, field, 20.1, {}, {-30.0, 0.0, 1.0});  // Out of sight range: coasting.
  Report(&memory, field, 20.6, {Person(8, 5.65, 0.0, 0.25, 0.0)}, {0.0, 0.0, 1.0});
  ASSERT_EQ(memory.tracks().count(3), 0u);
  const RememberedTrack& heir = memory.tracks().at(8);
  ASSERT_EQ(heir.trail_W.size(), 20u);  // t = 11.0 .. 20.0, then 20.6.
  EXPECT_NEAR(heir.trail_t_s.front(), 11.0, 1e-9);
  EXPECT_NEAR(heir.trail_W.front().x(), 3.25, 1e-9);
  EXPECT_NEAR(heir.trail_W.back().x(), 5.65, 1e-9);
  // trail_s = 0 keeps none.
  options.trail_s = 0.0;
  TrackMemory none(options);
  Report(&none, field, 0.0, {Person(3, 0.5, 0.0, 0.5, 0.0)}, {0.0, 0.0, 1.0});
  EXPECT_TRUE(none.tracks().at(3).trail_W.empty());
}

TEST(TrackMemoryTest, ValidateNamesTheBrokenField) {
  EXPECT_TRUE(TrackMemoryOptions().Validate().ok());
  TrackMemoryOptions o;
  o.velocity_filter_s = 0.0;
  EXPECT_NE(o.Validate().message().find("velocity_filter_s"), std::string::npos);
  o = TrackMemoryOptions();
  o.max_coast_s = -1.0;
  EXPECT_NE(o.Validate().message().find("max_coast_s"), std::string::npos);
  o = TrackMemoryOptions();
  o.growth_mps = std::nan("");
  EXPECT_NE(o.Validate().message().find("growth_mps"), std::string::npos);
  o = TrackMemoryOptions();
  o.prediction_step_s = 0.0;
  EXPECT_NE(o.Validate().message().find("prediction_step_s"), std::string::npos);
  o = TrackMemoryOptions();
  o.trail_s = -1.0;
  EXPECT_NE(o.Validate().message().find("trail_s"), std::string::npos);
  o = TrackMemoryOptions();
  o.trail_step_s = 0.0;
  EXPECT_NE(o.Validate().message().find("trail_step_s"), std::string::npos);
}

}  // namespace
}  // namespace vantage
