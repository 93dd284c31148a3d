#include "core/flight/give_way.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "tests/flight/box_field.h"

namespace vantage {
namespace {

using testing::BoxField;

// A corridor 1.4 m wide along x in [0, 12] (walls at |y| = 0.7, closed ends), optionally with
// an alcove 1.5 m wide and 1.8 m deep on the north side at x = 6 .. 7.5.
BoxField Corridor(bool alcove, bool with_gradient = false) {
  BoxField f(with_gradient);
  f.Add({-0.1, -0.8, 0.0}, {12.1, -0.7, 3.0});
  if (alcove) {
    f.Add({-0.1, 0.7, 0.0}, {6.0, 0.8, 3.0});
    f.Add({7.5, 0.7, 0.0}, {12.1, 0.8, 3.0});
    f.Add({5.9, 0.7, 0.0}, {6.0, 2.6, 3.0});
    f.Add({7.5, 0.7, 0.0}, {7.6, 2.6, 3.0});
    f.Add({5.9, 2.5, 0.0}, {7.6, 2.6, 3.0});
  } else {
    f.Add({-0.1, 0.7, 0.0}, {12.1, 0.8, 3.0});
  }
  f.Add({-0.1, -0.8, 0.0}, {0.0, 0.8, 3.0});
  f.Add({12.0, -0.8, 0.0}, {12.1, 0.8, 3.0});
  return f;
}

DynamicObstacleTrack Person(double x, double y, double vx, double vy) {
  DynamicObstacleTrack t;
  t.track_id = 7;
  t.center_W = Eigen::Vector3d(x, y, 0.9);
  t.velocity_W = Eigen::Vector3d(vx, vy, 0.0);
  return t;  // 0.5 x 0.5 x 1.8 m.
}

const Eigen::Vector3d kBoundsMin(0.0, -0.7, 0.0);
const Eigen::Vector3d kBoundsMax(12.0, 2.5, 3.0);

TEST(GiveWayTest, PredictionSlidesAlongASideWallInsteadOfStoppingAtIt) {
  // A person walking down the corridor with a little velocity noise towards the north wall:
  // with the wall's gradient the prediction turns along it and reaches the far end.
  const BoxField field = Corridor(false, true);
  const DynamicObstacleTrack person = Person(1.0, 0.3, 0.8, 0.1);
  const std::vector<Eigen::Vector3d> path = PredictTrackPath(person, &field, 20.0, 0.25);
  ASSERT_GT(path.size(), 2u);
  EXPECT_GT(path.back().x(), 10.5);  // Down to the end wall (x = 12), not stopped at x ~ 4.
  EXPECT_LT(path.back().y(), 0.7 - 0.25 + 0.05);
  for (const Eigen::Vector3d& c : path) EXPECT_GE(field.Distance(c, nullptr), 0.2);
  // Without a gradient it stops where it would enter the wall, as before.
  const BoxField flat = Corridor(false, false);
  EXPECT_LT(PredictTrackPath(person, &flat, 20.0, 0.25).back().x(), 4.0);
}

TEST(GiveWayTest, PredictionStopsShortOfTheWallThePersonWalksTowards) {
  const BoxField field = Corridor(false);
  const DynamicObstacleTrack t = Person(10.0, 0.0, 0.5, 0.0);
  const std::vector<Eigen::Vector3d> path = PredictTrackPath(t, &field, 10.0, 0.25);
  ASSERT_GE(path.size(), 2u);
  EXPECT_EQ(path.front(), t.center_W);
  // The end wall is at x = 12; the centre keeps half the footprint from it.
  EXPECT_LT(path.back().x(), 12.0 - 0.25 + 1e-9);
  EXPECT_GT(path.back().x(), 11.0);
  EXPECT_LT(path.size(), 41u);  // Stopped before the 10 s were up.
  // Without a field it walks on at constant velocity.
  EXPECT_NEAR(PredictTrackPath(t, nullptr, 10.0, 0.25).back().x(), 15.0, 1e-9);
}

TEST(GiveWayTest, ThePersonsColumnReachesFromTheFloorToTheSky) {
  const DynamicObstacleTrack t = Person(0.0, 0.0, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(DistanceToTrackColumn(t, t.center_W, {0.0, 0.0, 5.0}), 0.0);  // Above.
  EXPECT_NEAR(DistanceToTrackColumn(t, t.center_W, {1.25, 0.0, 1.0}), 1.0, 1e-12);
  EXPECT_NEAR(DistanceToTrackColumn(t, t.center_W, {1.25, 0.0, 9.0}), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(DistanceToTrackColumn(t, t.center_W, {0.0, 0.0, -0.5}), 0.0);  // Below.
  // A track whose box floats above the floor (height noise) still stands on it.
  DynamicObstacleTrack floating = t;
  floating.center_W.z() += 0.6;
  EXPECT_NEAR(DistanceToTrackColumn(floating, floating.center_W, {1.25, 0.0, 0.2}), 1.0, 1e-12);
}

TEST(GiveWayTest, AHeadOnMeetingInANarrowCorridorIsAConflict) {
  const BoxField field = Corridor(false);
  GiveWayOptions options;
  // The drone flies +x at 0.6 m/s from x = 3; the person walks -x at 0.5 m/s from x = 8.
  auto drone = [](double t) { return Eigen::Vector3d(3.0 + 0.6 * t, 0.0, 1.2); };
  const GiveWayConflict c =
      FindGiveWayConflict(options, drone, {Person(8.0, 0.0, -0.5, 0.0)}, &field);
  EXPECT_TRUE(c.conflict);
  EXPECT_EQ(c.track_index, 0);
  EXPECT_LT(c.min_distance_m, options.trigger_distance_m);
  EXPECT_GT(c.time_s, 0.0);
  EXPECT_LE(c.time_s, options.conflict_horizon_s);
}

TEST(GiveWayTest, NoConflictWhenWalkingAwayStandingStillInTheOpenOrDisabled) {
  const BoxField corridor = Corridor(false);
  GiveWayOptions options;
  auto hover = [](double) { return Eigen::Vector3d(3.0, 0.0, 1.2); };
  // Walking away along the corridor.
  EXPECT_FALSE(
      FindGiveWayConflict(options, hover, {Person(4.0, 0.0, 0.5, 0.0)}, &corridor).conflict);
  // Standing in the way: the MPC and the reference governor wait, there is nothing to flee.
  EXPECT_FALSE(
      FindGiveWayConflict(options, hover, {Person(4.0, 0.0, 0.0, 0.0)}, &corridor).conflict);
  // Coming towards the drone in a hall (no wall within 5 m): the MPC has room to avoid.
  BoxField hall;
  hall.Add({-20.0, -20.0, -0.1}, {20.0, 20.0, -0.1 + 1e-3});  // A floor far below.
  EXPECT_FALSE(FindGiveWayConflict(options, hover, {Person(6.0, 0.0, -0.5, 0.0)}, &hall).conflict);
  // Disabled.
  options.enabled = false;
  EXPECT_FALSE(
      FindGiveWayConflict(options, hover, {Person(6.0, 0.0, -0.5, 0.0)}, &corridor).conflict);
}

TEST(GiveWayTest, TheRefugeIsInTheAlcoveOffThePersonsWay) {
  const BoxField field = Corridor(true);
  GiveWayOptions options;
  const Eigen::Vector3d drone(5.0, 0.0, 1.2);
  const RefugeSearch r = FindRefuge(options, drone, {Person(11.0, 0.0, -0.5, 0.0)}, field, 0.45,
                                    kBoundsMin, kBoundsMax);
  ASSERT_TRUE(r.status.ok()) << r.status.ToString();
  EXPECT_FALSE(r.already_safe);
  EXPECT_FALSE(r.retreat);
  EXPECT_GT(r.p_W.x(), 6.0);
  EXPECT_LT(r.p_W.x(), 7.5);
  EXPECT_GE(r.p_W.y(), 0.25 + options.refuge_distance_m - 1e-9);
  EXPECT_DOUBLE_EQ(r.p_W.z(), drone.z());
  ASSERT_GE(r.path_W.size(), 2u);
  EXPECT_EQ(r.path_W.front(), drone);
  EXPECT_EQ(r.path_W.back(), r.p_W);
  for (const Eigen::Vector3d& p : r.path_W) EXPECT_GE(field.Distance(p, nullptr), 0.45 - 1e-9);
}

// People walk routes: a person who has just been in the alcove (their trail leads into it and
// back) may walk in again, so the alcove is no refuge from them while they are about.
TEST(GiveWayTest, AnAlcoveOnAPersonsTrailIsNoRefuge) {
  const BoxField field = Corridor(true);
  GiveWayOptions options;
  options.trails = true;
  const Eigen::Vector3d drone(5.0, 0.0, 1.2);
  const DynamicObstacleTrack person = Person(11.0, 0.0, -0.5, 0.0);
  PersonTrail trail;
  trail.now = person;
  for (double y = 0.0; y <= 2.0 + 1e-9; y += 0.25) trail.points_W.emplace_back(6.75, y, 0.9);
  for (double x = 6.75; x <= 11.0 + 1e-9; x += 0.25) trail.points_W.emplace_back(x, 0.0, 0.9);
  // The trail is within reach of the alcove: 4.25 m from the person now.
  EXPECT_LT(DistanceToNearbyTrails({trail}, Eigen::Vector3d(6.75, 1.8, 1.2), 6.0), 0.01);
  EXPECT_TRUE(std::isinf(DistanceToNearbyTrails({trail}, Eigen::Vector3d(6.75, 1.8, 1.2), 4.0)));
  const RefugeSearch r =
      FindRefuge(options, drone, {person}, field, 0.45, kBoundsMin, kBoundsMax, {trail});
  ASSERT_TRUE(r.status.ok()) << r.status.ToString();
  // Not in the alcove: only the retreat search is left, and it finds the drone safe where it
  // is for retreat_sweep_s.
  EXPECT_LT(r.p_W.y(), 0.7);
  EXPECT_TRUE(r.retreat || r.already_safe);
  // With the trail out of range (trail_range_m smaller than the person's distance), or trails
  // off (the default), the alcove is the refuge again.
  options.trail_range_m = 3.0;
  const RefugeSearch near =
      FindRefuge(options, drone, {person}, field, 0.45, kBoundsMin, kBoundsMax, {trail});
  ASSERT_TRUE(near.status.ok());
  EXPECT_GT(near.p_W.y(), 0.7);
  const RefugeSearch off =
      FindRefuge(GiveWayOptions(), drone, {person}, field, 0.45, kBoundsMin, kBoundsMax, {trail});
  ASSERT_TRUE(off.status.ok());
  EXPECT_GT(off.p_W.y(), 0.7);
}

TEST(GiveWayTest, AnAlcoveThePersonReachesFirstIsNoRefuge) {
  const BoxField field = Corridor(true);
  GiveWayOptions options;
  // The person is at the alcove, the drone 2 m short of it: it must not try to pass them.
  const RefugeSearch r = FindRefuge(options, {4.0, 0.0, 1.2}, {Person(7.0, 0.0, -0.5, 0.0)}, field,
                                    0.45, kBoundsMin, kBoundsMax);
  ASSERT_TRUE(r.status.ok()) << r.status.ToString();
  EXPECT_LT(r.p_W.x(), 4.0);  // It backs off down the corridor instead,
  EXPECT_LT(r.p_W.y(), 0.7);  // not into the alcove,
  EXPECT_TRUE(r.retreat);     // and says that it is only a retreat.
}

TEST(GiveWayTest, NoRefugeInAClosedCorridorEndAndNothingToDoWhenAlreadyClear) {
  const BoxField field = Corridor(false);
  GiveWayOptions options;
  // Backed into the west end with the person 1.5 m away and coming: nowhere to go.
  const RefugeSearch cornered = FindRefuge(options, {0.5, 0.0, 1.2}, {Person(2.5, 0.0, -0.5, 0.0)},
                                           field, 0.45, kBoundsMin, kBoundsMax);
  EXPECT_EQ(cornered.status.code(), StatusCode::kNotFound);
  EXPECT_FALSE(cornered.status.message().empty());
  // A person walking away at the far end: the drone is already clear of their path.
  const RefugeSearch clear = FindRefuge(options, {2.0, 0.0, 1.2}, {Person(8.0, 0.0, 0.5, 0.0)},
                                        field, 0.45, kBoundsMin, kBoundsMax);
  ASSERT_TRUE(clear.status.ok());
  EXPECT_TRUE(clear.already_safe);
}

// The people guard's cap: sqrt(2 * decel * (clearance - guard_clearance)).
TEST(GiveWayTest, TheGuardCapsTheClosingSpeedOnAStandingPerson) {
  const GiveWayOptions o;
  const double target = o.guard_clearance_m + o.guard_margin_m;
  const Eigen::Vector3d p(0.0, 0.0, 1.0);
  // The person's near face is at x = 1.75: 1.45 m of clearance beyond the 0.3 m radius.
  const std::vector<DynamicObstacleTrack> people = {Person(2.0, 0.0, 0.0, 0.0)};
  Eigen::Vector3d sp_p(0.2, 0.1, 1.0), sp_v(1.5, 0.4, 0.0), sp_a(1.0, 0.0, 0.0);
  const PeopleGuardResult g =
      GuardSetpointFromPeople(o, p, people, nullptr, 0.3, 0.5, 2.0, 3.0, &sp_p, &sp_v, &sp_a);
  ASSERT_TRUE(g.active);
  EXPECT_FALSE(g.evading);
  EXPECT_EQ(g.track_id, 7);
  EXPECT_NEAR(g.clearance_m, 1.45, 1e-9);
  const double cap = std::sqrt(2.0 * o.guard_decel_mps2 * (1.45 - target));
  EXPECT_NEAR(sp_v.x(), cap, 1e-9);
  EXPECT_NEAR(g.removed_mps, 1.5 - cap, 1e-9);
  EXPECT_DOUBLE_EQ(sp_v.y(), 0.4);  // Sideways motion is left alone.
  EXPECT_DOUBLE_EQ(sp_p.x(), 0.0);  // No position pull toward the person.
  EXPECT_DOUBLE_EQ(sp_p.y(), 0.1);
  EXPECT_DOUBLE_EQ(sp_a.x(), 0.0);

  // Slow enough already, or moving away, or the guard off: nothing changes.
  for (const Eigen::Vector3d& v :
       {Eigen::Vector3d(0.5, 0.0, 0.0), Eigen::Vector3d(-1.0, 0.0, 0.0)}) {
    Eigen::Vector3d pp = p, vv = v, aa = Eigen::Vector3d::Zero();
    EXPECT_FALSE(
        GuardSetpointFromPeople(o, p, people, nullptr, 0.3, 0.5, 2.0, 3.0, &pp, &vv, &aa).active);
    EXPECT_EQ(vv, v);
  }
  GiveWayOptions off = o;
  off.guard_enabled = false;
  Eigen::Vector3d pp = p, vv(1.5, 0.0, 0.0), aa = Eigen::Vector3d::Zero();
  EXPECT_FALSE(
      GuardSetpointFromPeople(off, p, people, nullptr, 0.3, 0.5, 2.0, 3.0, &pp, &vv, &aa).active);
}

// A standing person may start walking at the drone at any moment: a drone that hovers nearer
// than guard_clearance_m + guard_margin_m is backed away, gently, to that distance.
TEST(GiveWayTest, TheGuardBacksAwayToTheMarginFromAStandingPerson) {
  const GiveWayOptions o;
  const double target = o.guard_clearance_m + o.guard_margin_m;
  // Near face at x = 0.75: clearance 0.45 m, 0.45 m short of the target.
  const std::vector<DynamicObstacleTrack> people = {Person(1.0, 0.0, 0.0, 0.0)};
  const Eigen::Vector3d p(0.0, 0.0, 1.0);
  Eigen::Vector3d sp_p = p, sp_v = Eigen::Vector3d::Zero(), sp_a = Eigen::Vector3d::Zero();
  const PeopleGuardResult g =
      GuardSetpointFromPeople(o, p, people, nullptr, 0.3, 0.5, 1.0, 1.0, &sp_p, &sp_v, &sp_a);
  ASSERT_TRUE(g.active);
  EXPECT_TRUE(g.evading);
  EXPECT_NEAR(sp_v.x(), o.guard_restore_gain_hz * (0.45 - target), 1e-9);
  EXPECT_NEAR(sp_v.y(), 0.0, 1e-12);  // A standing person: nobody to step aside from.
}

// A person walking at the drone in a corridor too narrow to step aside: the drone backs away
// ahead of them faster than they walk (the evasion speed, above the 1 m/s cruise), unless a
// wall is right behind it, where it only stops closing.
TEST(GiveWayTest, TheGuardBacksAwayFromAnApproachingPersonUnlessAWallIsBehind) {
  const GiveWayOptions o;
  const BoxField corridor = Corridor(false);
  // At x = 4.3 the clearance is 4.75 - 4.3 - 0.3 = 0.15 m; the person walks at 1.4 m/s.
  const std::vector<DynamicObstacleTrack> people = {Person(5.0, 0.0, -1.4, 0.0)};
  Eigen::Vector3d sp_p(4.3, 0.0, 1.0), sp_v(0.0, 0.0, 0.0), sp_a(0.0, 0.0, 0.0);
  PeopleGuardResult g = GuardSetpointFromPeople(o, Eigen::Vector3d(4.3, 0.0, 1.0), people,
                                                &corridor, 0.3, 0.5, 1.0, 1.0, &sp_p, &sp_v, &sp_a);
  ASSERT_TRUE(g.active);
  EXPECT_TRUE(g.evading);
  // Neither side has 0.5 m of room 0.3 m off the centre line: no stepping aside.
  EXPECT_NEAR(sp_v.y(), 0.0, 1e-12);
  EXPECT_NEAR(sp_v.x(), -o.evasion_speed_mps, 1e-9);  // Capped at the evasion speed.
  EXPECT_LT(sp_v.x(), -1.4);                          // Faster than the person.
  // 1.2 m from the corridor's closed end at x = 0: no faster than it can stop from, at the
  // evasion deceleration, 0.3 m short of where it would come within 0.5 m of the end wall.
  const std::vector<DynamicObstacleTrack> coming = {Person(1.9, 0.0, -1.4, 0.0)};
  sp_p = Eigen::Vector3d(1.2, 0.0, 1.0);
  sp_v.setZero();
  g = GuardSetpointFromPeople(o, Eigen::Vector3d(1.2, 0.0, 1.0), coming, &corridor, 0.3, 0.5, 1.0,
                              1.0, &sp_p, &sp_v, &sp_a);
  ASSERT_TRUE(g.evading);
  EXPECT_LT(sp_v.x(), -1.0);
  EXPECT_LE(-sp_v.x(), std::sqrt(2.0 * o.evasion_accel_mps2 * (1.2 - 0.5 - 0.3)) + 1e-9);
  // Against the end wall: no room behind, so it only stops.
  const std::vector<DynamicObstacleTrack> near_end = {Person(1.2, 0.0, -0.8, 0.0)};
  sp_p = Eigen::Vector3d(0.5, 0.0, 1.0);
  sp_v = Eigen::Vector3d(0.3, 0.0, 0.0);
  sp_a.setZero();
  g = GuardSetpointFromPeople(o, Eigen::Vector3d(0.5, 0.0, 1.0), near_end, &corridor, 0.3, 0.5, 2.0,
                              3.0, &sp_p, &sp_v, &sp_a);
  ASSERT_TRUE(g.active);
  EXPECT_NEAR(sp_v.x(), 0.0, 1e-9);
  EXPECT_TRUE(sp_v.allFinite() && sp_p.allFinite() && sp_a.allFinite());

  GiveWayOptions bad = o;
  bad.guard_decel_mps2 = 0.0;
  EXPECT_NE(bad.Validate().message().find("guard_decel_mps2"), std::string::npos);
  bad = o;
  bad.guard_clearance_m = -0.1;
  EXPECT_NE(bad.Validate().message().find("guard_clearance_m"), std::string::npos);
  bad = o;
  bad.evasion_speed_mps = 1.2;  // Slower than the fastest person.
  EXPECT_NE(bad.Validate().message().find("evasion_speed_mps"), std::string::npos);
  bad = o;
  bad.guard_margin_m = -0.2;
  EXPECT_NE(bad.Validate().message().find("guard_margin_m"), std::string::npos);
}

// In the open, a person walking at the drone has it step out of the band they sweep, on the
// side it is on, as well as back away.
TEST(GiveWayTest, TheGuardStepsAsideFromAPersonWalkingAtTheDrone) {
  const GiveWayOptions o;
  // The person at x = 1.5 walks -x at 1.2 m/s; the drone is 0.2 m north of their line.
  const std::vector<DynamicObstacleTrack> people = {Person(1.5, 0.0, -1.2, 0.0)};
  const Eigen::Vector3d p(0.0, 0.2, 1.0);
  Eigen::Vector3d sp_p = p, sp_v(0.3, 0.0, 0.0), sp_a = Eigen::Vector3d::Zero();
  const PeopleGuardResult g =
      GuardSetpointFromPeople(o, p, people, nullptr, 0.3, 0.5, 1.0, 1.0, &sp_p, &sp_v, &sp_a);
  ASSERT_TRUE(g.active);
  EXPECT_TRUE(g.evading);
  EXPECT_GT(sp_v.y(), 0.5);  // North, the side it is on.
  // Not closing faster than the barrier allows while it steps aside: it keeps only
  // guard_clearance_m then (0.95 m of clearance now, the person closing at 1.2 m/s).
  EXPECT_LE(sp_v.x(),
            std::sqrt(2.0 * o.guard_decel_mps2 * (0.95 - o.guard_clearance_m)) - 1.2 + 1e-9);
  EXPECT_LE(sp_v.norm(), o.evasion_speed_mps + 1e-9);
  // Behind the person, or beside them outside the band: no stepping aside.
  for (const Eigen::Vector3d& q :
       {Eigen::Vector3d(4.0, 0.0, 1.0), Eigen::Vector3d(0.0, 2.0, 1.0)}) {
    Eigen::Vector3d pp = q, vv = Eigen::Vector3d::Zero(), aa = Eigen::Vector3d::Zero();
    GuardSetpointFromPeople(o, q, people, nullptr, 0.3, 0.5, 1.0, 1.0, &pp, &vv, &aa);
    EXPECT_NEAR(vv.y(), 0.0, 1e-12);
  }
}

// A person standing beside the walker's path must not hold the drone in it: while it steps
// aside from someone walking at it, the drone keeps only guard_clearance_m from everyone (the
// margin is for a person who may start walking at it). Before, the standing person's margin
// backed the drone into the walker's band (generated office 1001, t = 508 s: a contact).
TEST(GiveWayTest, AStandingPersonBesideTheWayDoesNotHoldTheDroneInAWalkersPath) {
  const GiveWayOptions o;
  DynamicObstacleTrack standing = Person(0.3, 1.9, 0.0, 0.0);
  standing.track_id = 8;
  const std::vector<DynamicObstacleTrack> people = {standing, Person(1.5, 0.0, -1.2, 0.0)};
  const Eigen::Vector3d p(0.0, 0.2, 1.0);
  // 1.15 m of clearance from the standing person: inside guard_clearance_m + guard_margin_m.
  const double c = (1.9 - 0.25) - 0.2 - 0.3;
  ASSERT_LT(c, o.guard_clearance_m + o.guard_margin_m);
  Eigen::Vector3d sp_p = p, sp_v(0.3, 0.0, 0.0), sp_a = Eigen::Vector3d::Zero();
  const PeopleGuardResult g =
      GuardSetpointFromPeople(o, p, people, nullptr, 0.3, 0.5, 1.0, 1.0, &sp_p, &sp_v, &sp_a);
  ASSERT_TRUE(g.active);
  EXPECT_TRUE(g.evading);
  EXPECT_GT(sp_v.y(), 0.5);  // Out of the walker's band, toward the standing person...
  // ...no faster than the barrier with guard_clearance_m allows.
  EXPECT_LE(sp_v.y(), std::sqrt(2.0 * o.guard_decel_mps2 * (c - o.guard_clearance_m)) + 1e-9);
  EXPECT_LE(sp_v.norm(), o.evasion_speed_mps + 1e-9);
  // Without the walker, the standing person's margin holds as before: the drone backs away.
  Eigen::Vector3d pp = p, vv = Eigen::Vector3d::Zero(), aa = Eigen::Vector3d::Zero();
  GuardSetpointFromPeople(o, p, {standing}, nullptr, 0.3, 0.5, 1.0, 1.0, &pp, &vv, &aa);
  EXPECT_LT(vv.y(), 0.0);
}

// Letting a walker by (guard_let_pass): pressed against the north wall of a 1.9 m corridor,
// out of the band of a person walking west along its south half, the drone is let stay where
// the person will pass it, at guard_pass_clearance_m. The plain barrier (guard_clearance_m
// plus the margin) backs it away along the wall, ahead of the person, toward the corridor's
// end.
TEST(GiveWayTest, LettingAWalkerByKeepsTheDroneBesideTheirPathInsteadOfAheadOfThem) {
  BoxField corridor(true);
  corridor.Add({-5.1, -1.05, 0.0}, {12.1, -0.95, 3.0});
  corridor.Add({-5.1, 0.95, 0.0}, {12.1, 1.05, 3.0});
  // The person's footprint spans y = -0.5 .. 0 and x = 1.25 .. 1.75; the drone at y = 0.62 is
  // 0.87 m off their line (the band: their half-width 0.25 + radius 0.3 + 0.05 = 0.6), 0.33 m
  // from the wall, with 1.1 m of clearance beyond its radius.
  const std::vector<DynamicObstacleTrack> people = {Person(1.5, -0.25, -1.0, 0.0)};
  const Eigen::Vector3d p(0.0, 0.62, 1.0);
  GiveWayOptions plain;
  GiveWayOptions let_pass;
  let_pass.guard_let_pass = true;
  auto guard = [&](const GiveWayOptions& o, const Eigen::Vector3d& q, const DistanceField* field,
                   const Eigen::Vector3d& v, Eigen::Vector3d* sp_v) {
    Eigen::Vector3d sp_p = q, sp_a = Eigen::Vector3d::Zero();
    *sp_v = v;
    return GuardSetpointFromPeople(o, q, people, field, 0.3, 0.3, 1.0, 1.0, &sp_p, sp_v, &sp_a);
  };
  Eigen::Vector3d v;
  PeopleGuardResult g = guard(plain, p, &corridor, Eigen::Vector3d::Zero(), &v);
  ASSERT_TRUE(g.active);
  EXPECT_TRUE(g.evading);
  EXPECT_LT(v.x(), -0.3);  // Backs away west, along the wall.
  g = guard(let_pass, p, &corridor, Eigen::Vector3d::Zero(), &v);
  EXPECT_FALSE(g.evading);
  EXPECT_NEAR(v.norm(), 0.0, 1e-12);  // Stays beside the person's path.
  // It still may not close on them faster than it could stop short of guard_pass_clearance_m.
  g = guard(let_pass, p, &corridor, Eigen::Vector3d(1.5, -0.7, 0.0), &v);
  EXPECT_TRUE(g.active);
  EXPECT_LT(v.norm(), 1.0);
  // Where there is room to go further out (no wall: it steps aside, north), or inside the band,
  // it is the plain guard's answer.
  for (const auto& [q, field] : std::vector<std::pair<Eigen::Vector3d, const DistanceField*>>{
           {p, nullptr}, {Eigen::Vector3d(0.0, 0.3, 1.0), &corridor}}) {
    Eigen::Vector3d a_v, b_v;
    guard(plain, q, field, Eigen::Vector3d::Zero(), &a_v);
    guard(let_pass, q, field, Eigen::Vector3d::Zero(), &b_v);
    EXPECT_EQ(a_v, b_v) << q.transpose();
    if (field == nullptr) {
      EXPECT_GT(a_v.y(), 0.1);
    }
  }
  GiveWayOptions bad;
  bad.guard_pass_clearance_m = 0.5;  // More than guard_clearance_m.
  EXPECT_NE(bad.Validate().message().find("guard_pass_clearance_m"), std::string::npos);
}

// With a wall right behind it, the drone backs away along the wall: the part of "straight
// away from the person" that points into the wall is dropped, the rest still opens the
// distance.
TEST(GiveWayTest, TheGuardBacksAwayAlongAWallBehindTheDrone) {
  const GiveWayOptions o;
  const BoxField corridor = Corridor(false, /*with_gradient=*/true);
  // 0.5 m from the south wall (y = -0.7); the person comes from the north-east.
  const Eigen::Vector3d p(5.0, -0.2, 1.0);
  const std::vector<DynamicObstacleTrack> people = {Person(5.6, 0.4, -0.7, -0.7)};
  Eigen::Vector3d sp_p = p, sp_v = Eigen::Vector3d::Zero(), sp_a = Eigen::Vector3d::Zero();
  const PeopleGuardResult g =
      GuardSetpointFromPeople(o, p, people, &corridor, 0.3, 0.5, 1.0, 1.0, &sp_p, &sp_v, &sp_a);
  ASSERT_TRUE(g.active);
  EXPECT_TRUE(g.evading);
  const Eigen::Vector3d to_person = Eigen::Vector3d(0.35, 0.35, 0.0).normalized();
  EXPECT_LT(sp_v.dot(to_person), -0.3);  // Opening the distance,
  EXPECT_GE(sp_v.y(), -1e-9);            // not into the wall behind,
  EXPECT_LT(sp_v.x(), -0.3);             // but along it.
}

TEST(GiveWayTest, AnEvasionStopsShortOfTheGeofence) {
  const Eigen::Vector3d min(0.0, 0.0, 0.0), max(10.0, 10.0, 3.0);
  // 0.5 m from the fence's west side: at 2.5 m/s^2 it stops in 0.45 m from 1.5 m/s.
  Eigen::Vector3d v(-1.8, 0.4, 0.0);
  EXPECT_TRUE(CapSpeedInsideFence({0.5, 5.0, 1.0}, min, max, 2.5, 0.05, &v));
  EXPECT_NEAR(v.x(), -1.5, 1e-9);
  EXPECT_NEAR(v.y(), 0.4, 1e-12);  // Other axes, with room, untouched.
  // Past the margin: no further out; inward is free.
  v = Eigen::Vector3d(0.0, 0.0, 0.5);
  EXPECT_TRUE(CapSpeedInsideFence({5.0, 5.0, 2.99}, min, max, 2.5, 0.05, &v));
  EXPECT_EQ(v.z(), 0.0);
  v = Eigen::Vector3d(0.0, 0.0, -0.5);
  EXPECT_FALSE(CapSpeedInsideFence({5.0, 5.0, 2.99}, min, max, 2.5, 0.05, &v));
  EXPECT_EQ(v.z(), -0.5);
}

TEST(GiveWayTest, ValidateNamesTheBrokenField) {
  EXPECT_TRUE(GiveWayOptions().Validate().ok());
  GiveWayOptions o;
  o.trigger_distance_m = -1.0;
  EXPECT_NE(o.Validate().message().find("trigger_distance_m"), std::string::npos);
  o = GiveWayOptions();
  o.refuge_distance_m = 0.5;  // Below the trigger distance.
  EXPECT_NE(o.Validate().message().find("refuge_distance_m"), std::string::npos);
  o = GiveWayOptions();
  o.sweep_s = 1.0;  // Shorter than the retreat sweep.
  EXPECT_NE(o.Validate().message().find("sweep_s"), std::string::npos);
  o = GiveWayOptions();
  o.search_radius_m = 1000.0;  // A grid of 25 million cells.
  EXPECT_NE(o.Validate().message().find("search_radius_m"), std::string::npos);
  o = GiveWayOptions();
  o.uncertainty_growth_mps = -0.1;
  EXPECT_NE(o.Validate().message().find("uncertainty_growth_mps"), std::string::npos);
  o = GiveWayOptions();
  o.evade_horizon_s = 0.0;
  EXPECT_NE(o.Validate().message().find("evade_horizon_s"), std::string::npos);
  o = GiveWayOptions();
  o.refuge_speed_mps = 0.0;
  EXPECT_NE(o.Validate().message().find("refuge_speed_mps"), std::string::npos);
}

}  // namespace
}  // namespace vantage
