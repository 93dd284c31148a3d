#include "core/flight/mpc_controller.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/common/angles.h"
#include "tests/flight/mpc_test_fields.h"

namespace vantage {
namespace {

using namespace mpc_test;

TEST(MpcControllerTest, TracksAReferenceWithinTolerance) {
  MpcControllerOptions options = TestOptions();
  ASSERT_TRUE(options.Validate().ok());
  MpcController mpc(options);
  const Eigen::Vector3d origin(0.0, 0.0, 1.0);
  KinematicState state;
  state.p_W = origin + Eigen::Vector3d(0.0, 0.3, 0.0);  // Starts 0.3 m off the line.
  const Trace trace = RunLoop(
      &mpc, state, 8.0, [&](double t) { return LineReference(t, options, origin, 1.0); }, nullptr,
      NoObstacles);
  for (const MpcSummary& s : trace.summaries) {
    EXPECT_EQ(s.outcome, MpcOutcome::kSolved) << s.status.ToString();
  }
  double worst = 0.0;
  for (const MpcSetpoint& s : trace.setpoints) {
    ASSERT_TRUE(AllFinite(s));
    if (s.t_s < 4.0) continue;
    const Eigen::Vector3d ref = origin + Eigen::Vector3d(s.t_s, 0.0, 0.0);
    worst = std::max(worst, (s.p_W - ref).norm());
  }
  EXPECT_LT(worst, 0.05);
}

TEST(MpcControllerTest, RespectsAccelerationBoundsAndSpeedLimit) {
  MpcControllerOptions options = TestOptions();
  options.max_accel_mps2 = 1.0;
  options.max_speed_mps = 1.5;
  MpcController mpc(options);
  const Eigen::Vector3d origin(0.0, 0.0, 1.0);
  // The reference runs at 2 m/s, a third over the speed limit, for 8 m.
  const Trace trace = RunLoop(
      &mpc, KinematicState{origin, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}, 8.0,
      [&](double t) { return LineReference(t, options, origin, 2.0, 8.0); }, nullptr, NoObstacles);
  double max_speed = 0.0;
  for (const MpcSetpoint& s : trace.setpoints) {
    ASSERT_TRUE(AllFinite(s));
    EXPECT_LE(s.a_W.cwiseAbs().maxCoeff(), options.max_accel_mps2 + 1e-9);
    max_speed = std::max(max_speed, s.v_W.norm());
  }
  EXPECT_LE(max_speed, options.max_speed_mps + 0.1);
  EXPECT_GT(max_speed, options.max_speed_mps - 0.1);  // It does go as fast as allowed.
  for (const MpcSummary& s : trace.summaries) EXPECT_LE(s.max_speed_excess_mps, 0.1);
}

// A walking person crosses the line at x = 5 around t = 5 s, when the drone gets there; the
// drone must keep out of the collision zone of the given shape.
void ExpectClearOfACrossingPerson(DynamicObstacleShape shape) {
  MpcControllerOptions options = TestOptions();
  options.dynamic_shape = shape;
  MpcController mpc(options);
  const Eigen::Vector3d origin(0.0, 0.0, 1.0);
  DynamicObstacleTrack person;
  person.track_id = 7;
  person.half_size_m = Eigen::Vector3d(0.25, 0.25, 0.9);
  person.velocity_W = Eigen::Vector3d(0.0, -1.0, 0.0);
  const Eigen::Vector3d person_start(5.0, 5.0, 1.0);
  auto person_at = [&](double t) {
    DynamicObstacleTrack track = person;
    track.center_W = person_start + person.velocity_W * t;
    return std::vector<DynamicObstacleTrack>{track};
  };
  // Without avoidance the drone would hit the person.
  const Eigen::Vector3d reference_at_5 = origin + Eigen::Vector3d(5.0, 0.0, 0.0);
  ASSERT_LT((reference_at_5 - person_at(5.0)[0].center_W).norm(), 0.1);

  const Trace trace = RunLoop(
      &mpc, KinematicState{origin, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}, 10.0,
      [&](double t) { return LineReference(t, options, origin, 1.0); }, nullptr, person_at);
  const Eigen::Vector3d hit_axes =
      person.half_size_m * std::sqrt(3.0) + Eigen::Vector3d::Constant(0.3);
  double min_margin = std::numeric_limits<double>::infinity();
  double min_box_distance = std::numeric_limits<double>::infinity();
  for (const MpcSetpoint& s : trace.setpoints) {
    ASSERT_TRUE(AllFinite(s));
    const Eigen::Vector3d c = person_at(s.t_s)[0].center_W;
    min_margin = std::min(min_margin, (s.p_W - c).cwiseQuotient(hit_axes).norm());
    min_box_distance = std::min(min_box_distance, DistanceToBox(s.p_W, c, person.half_size_m));
  }
  if (shape == DynamicObstacleShape::kEllipsoid) {
    EXPECT_GE(min_margin, 1.0);
  } else {
    EXPECT_GE(min_box_distance, options.collision_distance_m);
  }
  // And it still gets on with the job afterwards.
  EXPECT_GT(trace.setpoints.back().p_W.x(), 7.0);
}

TEST(MpcControllerTest, KeepsClearOfACrossingObstacleAtConstantVelocity) {
  ExpectClearOfACrossingPerson(DynamicObstacleShape::kBox);
}

TEST(MpcControllerTest, KeepsClearOfACrossingObstacleWithThePapersEllipsoid) {
  ExpectClearOfACrossingPerson(DynamicObstacleShape::kEllipsoid);
}

// A person (0.5 x 0.5 x 1.8 m) standing on the floor walks along +x at 0.5 m/s straight
// through a drone that holds `hold` for 12 s. Returns the setpoints and, per setpoint, the
// person's centre at that time.
struct PersonPassage {
  Trace trace;
  std::vector<Eigen::Vector3d> person_centers;
  Eigen::Vector3d person_half_size = Eigen::Vector3d(0.25, 0.25, 0.9);
};

// A person walks head-on through the place where the drone holds. Their track's box is reported
// `track_lift_m` above the floor (height noise), and `field` may hold a floor.
PersonPassage HoldWhileAPersonWalksThrough(const MpcControllerOptions& options,
                                           const Eigen::Vector3d& hold, double track_lift_m = 0.0,
                                           const DistanceField* field = nullptr) {
  MpcController mpc(options);
  PersonPassage out;
  DynamicObstacleTrack person;
  person.half_size_m = out.person_half_size;
  person.velocity_W = Eigen::Vector3d(0.5, 0.0, 0.0);
  const Eigen::Vector3d person_start(hold.x() - 3.0, hold.y() + 0.05, 0.9 + track_lift_m);
  auto person_at = [&](double t) {
    DynamicObstacleTrack track = person;
    track.center_W = person_start + person.velocity_W * t;
    return std::vector<DynamicObstacleTrack>{track};
  };
  out.trace = RunLoop(
      &mpc, KinematicState{hold, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}, 12.0,
      [&](double t) { return LineReference(t, options, hold, 0.0); }, field, person_at);
  for (const MpcSetpoint& s : out.trace.setpoints) {
    out.person_centers.push_back(person_at(s.t_s)[0].center_W);
  }
  return out;
}

// A drone holding 0.5 m above the floor while a person walks straight at it: with the box model
// it steps aside at its own height instead of diving towards the floor (the floor is not in the
// field here, so only the obstacle model decides the height).
TEST(MpcControllerTest, BoxModelDodgesAPersonSidewaysNotDownwards) {
  MpcControllerOptions options = TestOptions();
  options.dynamic_shape = DynamicObstacleShape::kBox;
  const PersonPassage p = HoldWhileAPersonWalksThrough(options, Eigen::Vector3d(0.0, 0.0, 0.5));
  double min_z = std::numeric_limits<double>::infinity();
  double min_box_distance = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < p.trace.setpoints.size(); ++i) {
    const MpcSetpoint& s = p.trace.setpoints[i];
    ASSERT_TRUE(AllFinite(s));
    min_z = std::min(min_z, s.p_W.z());
    min_box_distance =
        std::min(min_box_distance, DistanceToBox(s.p_W, p.person_centers[i], p.person_half_size));
  }
  EXPECT_GE(min_box_distance, options.collision_distance_m);
  EXPECT_GT(min_z, 0.45);
}

// Horizontal distance from p to the footprint of a box at c with half size `half`.
double FootprintDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& c,
                         const Eigen::Vector3d& half) {
  return ((p - c).head<2>().cwiseAbs() - half.head<2>()).cwiseMax(0.0).norm();
}

// A drone holding 2.1 m above the floor, 0.3 m above a walking person's head: the column model
// never lets the person pass beneath it; the drone steps aside horizontally.
TEST(MpcControllerTest, NeverHoversOverAPersonWalkingBeneath) {
  MpcControllerOptions options = TestOptions();
  ASSERT_TRUE(options.dynamic_floor_to_sky);
  const PersonPassage p = HoldWhileAPersonWalksThrough(options, Eigen::Vector3d(0.0, 0.0, 2.1));
  double min_footprint_distance = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < p.trace.setpoints.size(); ++i) {
    const MpcSetpoint& s = p.trace.setpoints[i];
    ASSERT_TRUE(AllFinite(s));
    min_footprint_distance = std::min(
        min_footprint_distance, FootprintDistance(s.p_W, p.person_centers[i], p.person_half_size));
  }
  EXPECT_GE(min_footprint_distance, options.collision_distance_m);
}

// The floor dive seen on floorplan1 (docs/flight-control.md): in the dead end of a corridor too
// narrow to step aside, a person walks at the drone, which holds 0.7 m above the floor, and
// their track's box floats 0.7 m above the floor (the detector's 0.11 m position and 0.23 m/s
// velocity noise is 3-D: 0.36 m at one sigma over the 1.5 s prediction). A box with a bottom
// face offered the space under it as an escape and sent the drone down to 0.43 m, into the
// floor's safety zone; the column stands on the floor, so the drone keeps its height.
TEST(MpcControllerTest, AFloatingTrackInANarrowCorridorDoesNotSendTheDroneDown) {
  MpcControllerOptions options = TestOptions();
  ASSERT_TRUE(options.dynamic_floor_to_sky);
  AnalyticField corridor;
  corridor.AddBox(Eigen::Vector3d(0.0, 0.0, -1.0), Eigen::Vector3d(20.0, 20.0, 1.0));  // Floor.
  corridor.AddBox(Eigen::Vector3d(0.0, 1.35, 1.5), Eigen::Vector3d(20.0, 0.5, 1.5));
  corridor.AddBox(Eigen::Vector3d(0.0, -1.35, 1.5), Eigen::Vector3d(20.0, 0.5, 1.5));
  corridor.AddBox(Eigen::Vector3d(1.3, 0.0, 1.5), Eigen::Vector3d(0.5, 1.0, 1.5));  // Dead end.
  const PersonPassage p =
      HoldWhileAPersonWalksThrough(options, Eigen::Vector3d(0.0, 0.0, 0.7), 0.7, &corridor);
  double min_z = std::numeric_limits<double>::infinity();
  for (const MpcSetpoint& s : p.trace.setpoints) {
    ASSERT_TRUE(AllFinite(s));
    min_z = std::min(min_z, s.p_W.z());
  }
  EXPECT_GT(min_z, 0.6);
}

// A thin wall at x = 1.5 whose distance is right but whose gradient is zero, as the onboard
// field's is inside thick obstacles and where it is capped: the optimizer gets no warning.
class FlatGradientWall final : public DistanceField {
 public:
  double Distance(const Eigen::Vector3d& p_W, Eigen::Vector3d* grad_W) const override {
    if (grad_W != nullptr) grad_W->setZero();
    return std::min(2.0, std::max(0.0, std::abs(p_W.x() - 1.5) - 0.05));
  }
};

// Walls are hard. The static hinge is a soft penalty, and the push towards a wall can outweigh
// it: in the office flight the pull of a resumed leg and a person's safety zone took the drone
// into a wall at 1.1 m/s, on plans whose own check said they collide. Here the optimizer is
// given no gradient at all, and the reference runs through the wall: the controller must keep
// a plan that is still clear, or brake, and never send the drone into the wall.
TEST(MpcControllerTest, NeverUsesASolutionThatRunsIntoAWall) {
  MpcControllerOptions options = TestOptions();
  MpcController mpc(options);
  const FlatGradientWall field;
  const Eigen::Vector3d start(0.0, 0.0, 1.0);
  const Trace trace = RunLoop(
      &mpc, KinematicState{start, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}, 8.0,
      [&](double t) { return LineReference(t, options, start, 1.0, 4.5); }, &field, NoObstacles);
  double max_x = -std::numeric_limits<double>::infinity();
  for (const MpcSetpoint& s : trace.setpoints) {
    ASSERT_TRUE(AllFinite(s));
    max_x = std::max(max_x, s.p_W.x());
  }
  EXPECT_LT(max_x, 1.45 - options.collision_distance_m + 1e-3);
  int rejected = 0;
  for (const MpcSummary& s : trace.summaries) {
    rejected +=
        s.outcome != MpcOutcome::kSolved && s.fallback_reason == "solution into a static obstacle";
  }
  EXPECT_GT(rejected, 0);
}

TEST(MpcControllerTest, KeepsClearOfAStaticPillarOnTheReference) {
  MpcControllerOptions options = TestOptions();
  MpcController mpc(options);
  AnalyticField field;
  field.AddSphere(Eigen::Vector3d(4.0, 0.1, 1.0), 0.3);
  field.AddBox(Eigen::Vector3d(4.0, -1.6, 1.0), Eigen::Vector3d(3.0, 0.2, 1.5));  // Side wall.
  const Eigen::Vector3d origin(0.0, 0.0, 1.0);
  const Trace trace = RunLoop(
      &mpc, KinematicState{origin, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}, 9.0,
      [&](double t) { return LineReference(t, options, origin, 1.0); }, &field, NoObstacles);
  double min_clearance = std::numeric_limits<double>::infinity();
  for (const MpcSetpoint& s : trace.setpoints) {
    ASSERT_TRUE(AllFinite(s));
    min_clearance = std::min(min_clearance, field.Distance(s.p_W, nullptr));
  }
  EXPECT_GE(min_clearance, options.collision_distance_m);
  EXPECT_GT(trace.setpoints.back().p_W.x(), 6.0);
}

TEST(MpcControllerTest, TimeoutBrakesWithoutAPreviousPlanAndKeepsAClearOne) {
  MpcControllerOptions options = TestOptions();
  options.max_solver_time_s = 1e-9;  // Always runs out.
  MpcController mpc(options);
  KinematicState state;
  state.p_W = Eigen::Vector3d(0.0, 0.0, 1.0);
  state.v_W = Eigen::Vector3d(1.2, 0.0, 0.0);
  const auto ref0 = LineReference(0.0, options, state.p_W, 1.0);
  MpcSummary s = mpc.Solve(0.0, state, ref0, nullptr, {});
  EXPECT_EQ(s.status.code(), StatusCode::kTimeout);
  EXPECT_EQ(s.outcome, MpcOutcome::kBraking);
  EXPECT_FALSE(s.fallback_reason.empty());
  // The braking plan decelerates at the limit and stops; all setpoints finite and in bounds.
  for (double t = 0.0; t <= 3.0; t += 0.02) {
    const MpcSetpoint sp = mpc.Sample(t);
    ASSERT_TRUE(AllFinite(sp));
    EXPECT_LE(sp.a_W.norm(), options.max_accel_mps2 + 1e-9);
    EXPECT_LE(sp.v_W.x(), 1.2 + 1e-9);
    EXPECT_GE(sp.v_W.x(), -1e-9);
  }
  EXPECT_LT(mpc.Sample(3.0).v_W.norm(), 1e-9);

  // Next period, still timing out: the braking plan is clear, so it is kept.
  const MpcSetpoint at = mpc.Sample(0.1);
  state.p_W = at.p_W;
  state.v_W = at.v_W;
  s = mpc.Solve(0.1, state, LineReference(0.1, options, Eigen::Vector3d(0.0, 0.0, 1.0), 1.0),
                nullptr, {});
  EXPECT_EQ(s.outcome, MpcOutcome::kKeptPrevious);
  EXPECT_TRUE(s.collision_free);
  EXPECT_DOUBLE_EQ(mpc.plan_start_s(), 0.0);

  // An obstacle appears on the kept plan: brake afresh from the current state.
  AnalyticField field;
  field.AddSphere(mpc.Sample(0.8).p_W, 0.2);
  s = mpc.Solve(0.2, state, LineReference(0.2, options, Eigen::Vector3d(0.0, 0.0, 1.0), 1.0),
                &field, {});
  EXPECT_EQ(s.outcome, MpcOutcome::kBraking);
  EXPECT_DOUBLE_EQ(mpc.plan_start_s(), 0.2);
  EXPECT_TRUE(AllFinite(mpc.Sample(0.25)));
}

TEST(MpcControllerTest, BrakesAtTheBrakeDecelerationAndStopsShorter) {
  // The braking fallback uses brake_accel_mps2 (the airframe's), not the cruise's bound:
  // from 1.5 m/s it stops in v^2 / (2 a) = 0.45 m at 2.5 m/s^2 instead of 1.125 m at 1 m/s^2.
  for (const double brake : {0.0, 2.5}) {
    MpcControllerOptions options = TestOptions();
    options.max_accel_mps2 = 1.0;
    options.brake_accel_mps2 = brake;
    options.max_solver_time_s = 1e-9;  // Always runs out: the fallback brakes.
    MpcController mpc(options);
    KinematicState state;
    state.p_W = Eigen::Vector3d(0.0, 0.0, 1.0);
    state.v_W = Eigen::Vector3d(1.5, 0.0, 0.0);
    const MpcSummary s =
        mpc.Solve(0.0, state, LineReference(0.0, options, state.p_W, 1.0), nullptr, {});
    ASSERT_EQ(s.outcome, MpcOutcome::kBraking);
    const double decel = brake > 0.0 ? brake : options.max_accel_mps2;
    EXPECT_NEAR(mpc.Sample(0.05).a_W.x(), -decel, 1e-9) << brake;
    for (double t = 0.0; t <= 3.0; t += 0.02) {
      EXPECT_LE(mpc.Sample(t).a_W.norm(), decel + 1e-9);
    }
    const MpcSetpoint rest = mpc.Sample(3.0);
    EXPECT_LT(rest.v_W.norm(), 1e-9);
    // The discrete braking stops within one step's travel of the continuous distance.
    EXPECT_NEAR(rest.p_W.x(), 1.5 * 1.5 / (2.0 * decel), 1.5 * options.step_s) << brake;
  }
  MpcControllerOptions bad = TestOptions();
  bad.brake_accel_mps2 = -1.0;
  EXPECT_NE(bad.Validate().message().find("brake_accel_mps2"), std::string::npos);
}

TEST(MpcControllerTest, SolverFailureFromANanFieldBrakesWithoutNan) {
  MpcControllerOptions options = TestOptions();
  MpcController mpc(options);
  KinematicState state;
  state.p_W = Eigen::Vector3d(1.0, 2.0, 1.0);
  state.v_W = Eigen::Vector3d(0.0, 0.8, 0.0);
  const NanField field;
  const MpcSummary s =
      mpc.Solve(0.0, state, LineReference(0.0, options, state.p_W, 1.0), &field, {});
  EXPECT_EQ(s.outcome, MpcOutcome::kBraking);
  EXPECT_EQ(s.status.code(), StatusCode::kInternal);
  EXPECT_FALSE(s.fallback_reason.empty());
  for (double t = -0.1; t <= 4.0; t += 0.01) ASSERT_TRUE(AllFinite(mpc.Sample(t))) << t;
  EXPECT_LT(mpc.Sample(4.0).v_W.norm(), 1e-9);
}

TEST(MpcControllerTest, NonFiniteInputsBrakeWithoutNan) {
  MpcControllerOptions options = TestOptions();
  MpcController mpc(options);
  KinematicState state;
  state.p_W = Eigen::Vector3d(0.0, 0.0, 1.0);
  ASSERT_EQ(mpc.Solve(0.0, state, LineReference(0.0, options, state.p_W, 1.0), nullptr, {}).outcome,
            MpcOutcome::kSolved);
  KinematicState bad = state;
  bad.p_W.y() = kNaN;
  MpcSummary s = mpc.Solve(0.1, bad, LineReference(0.1, options, state.p_W, 1.0), nullptr, {});
  EXPECT_EQ(s.outcome, MpcOutcome::kBraking);
  EXPECT_EQ(s.status.code(), StatusCode::kInvalidArgument);
  for (double t = 0.1; t <= 3.0; t += 0.02) ASSERT_TRUE(AllFinite(mpc.Sample(t)));

  auto reference = LineReference(0.2, options, state.p_W, 1.0);
  reference[5].v_W.x() = kNaN;
  s = mpc.Solve(0.2, state, reference, nullptr, {});
  EXPECT_NE(s.outcome, MpcOutcome::kSolved);
  EXPECT_EQ(s.status.code(), StatusCode::kInvalidArgument);
  for (double t = 0.2; t <= 3.0; t += 0.02) ASSERT_TRUE(AllFinite(mpc.Sample(t)));
  EXPECT_TRUE(AllFinite(mpc.Sample(kNaN)));
}

TEST(MpcControllerTest, SampleInterpolatesTheSolvedTrajectoryAndYaw) {
  MpcControllerOptions options = TestOptions();
  MpcController mpc(options);
  EXPECT_TRUE(AllFinite(mpc.Sample(0.0)));  // No plan yet: a zero setpoint.
  KinematicState state;
  state.p_W = Eigen::Vector3d(0.0, 0.0, 1.0);
  // The reference yaw crosses the +-pi seam every step.
  auto reference = LineReference(0.0, options, state.p_W, 0.5);
  for (size_t k = 0; k < reference.size(); ++k) {
    reference[k].yaw_rad = (k % 2 == 0) ? 3.1 : -3.1;
  }
  ASSERT_EQ(mpc.Solve(0.0, state, reference, nullptr, {}).outcome, MpcOutcome::kSolved);
  ASSERT_EQ(mpc.plan_positions().size(), static_cast<size_t>(options.horizon_steps + 1));
  for (int k = 0; k < options.horizon_steps; ++k) {
    const MpcSetpoint s = mpc.Sample(k * options.step_s);
    EXPECT_LT((s.p_W - mpc.plan_positions()[k]).norm(), 1e-9);
    EXPECT_LT((s.a_W - mpc.plan_controls()[k]).norm(), 1e-12);
    const MpcSetpoint mid = mpc.Sample((k + 0.5) * options.step_s);
    EXPECT_GT(std::abs(mid.yaw_rad), 3.1 - 1e-9);  // Through pi, not through 0.
  }
  // Velocity is the derivative of position between steps.
  const double t = 0.73, h = 1e-6;
  const Eigen::Vector3d numeric = (mpc.Sample(t + h).p_W - mpc.Sample(t - h).p_W) / (2.0 * h);
  EXPECT_LT((mpc.Sample(t).v_W - numeric).norm(), 1e-6);
}

TEST(MpcControllerTest, SampleReferenceFollowsTheSpline) {
  Eigen::Matrix3Xd points(3, 8);
  for (int i = 0; i < 8; ++i) points.col(i) = Eigen::Vector3d(0.5 * i, 0.1 * i * i, 1.0);
  const UniformBSpline spline(4, points, 0.5);
  const auto ref = SampleReference(spline, 0.3, 20, 0.1, 1.0);
  ASSERT_EQ(ref.size(), 21u);
  for (int k = 0; k <= 20; ++k) {
    const double tk = 0.3 + 0.1 * k;
    EXPECT_LT((ref[k].p_W - spline.Position(tk)).norm(), 1e-12);
    if (tk <= spline.duration_s()) {
      EXPECT_LT((ref[k].v_W - spline.Velocity(tk)).norm(), 1e-12);
    } else {
      EXPECT_TRUE(ref[k].v_W.isZero());
    }
    EXPECT_EQ(ref[k].yaw_rad, 1.0);
  }
}

TEST(MpcControllerTest, InvalidOptionsBrakeWithTheDefaults) {
  MpcControllerOptions options = TestOptions();
  options.step_s = 0.0;  // Would divide by zero.
  MpcController mpc(options);
  KinematicState state;
  state.p_W = Eigen::Vector3d(0.0, 0.0, 1.0);
  state.v_W = Eigen::Vector3d(1.0, 0.0, 0.0);
  const MpcSummary s = mpc.Solve(0.0, state, {}, nullptr, {});
  EXPECT_EQ(s.status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.status.message().find("step_s"), std::string::npos);
  EXPECT_EQ(s.outcome, MpcOutcome::kBraking);
  EXPECT_TRUE(mpc.options().Validate().ok());
  for (double t = 0.0; t <= 2.0; t += 0.02) ASSERT_TRUE(AllFinite(mpc.Sample(t)));
  EXPECT_LT(mpc.Sample(2.0).v_W.norm(), 1e-9);
}

TEST(MpcControllerTest, ValidateNamesTheBrokenField) {
  MpcControllerOptions options = TestOptions();
  options.weight_dynamic = -2.0;
  const Status status = options.Validate();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("weight_dynamic"), std::string::npos);
  options = MpcControllerOptions();
  options.horizon_steps = 1;
  EXPECT_NE(options.Validate().message().find("horizon_steps"), std::string::npos);
}

}  // namespace
}  // namespace vantage
