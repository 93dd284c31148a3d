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

namespace vantage {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Exact distance to a union of spheres and axis-aligned boxes (outside only), capped at 5 m.
class AnalyticField final : public DistanceField {
 public:
  void AddSphere(const Eigen::Vector3d& center, double radius) {
    spheres_.push_back({center, radius});
  }
  void AddBox(const Eigen::Vector3d& center, const Eigen::Vector3d& half) {
    boxes_.push_back({center, half});
  }
  double Distance(const Eigen::Vector3d& p_W, Eigen::Vector3d* grad_W) const override {
    double best = 5.0;
    Eigen::Vector3d best_grad = Eigen::Vector3d::Zero();
    for (const Sphere& s : spheres_) {
      const Eigen::Vector3d rel = p_W - s.center;
      const double r = rel.norm();
      const double d = std::max(0.0, r - s.radius);
      if (d < best) {
        best = d;
        best_grad = r > 0.0 ? Eigen::Vector3d(rel / r) : Eigen::Vector3d::UnitX();
      }
    }
    for (const Box& b : boxes_) {
      const Eigen::Vector3d rel = p_W - b.center;
      const Eigen::Vector3d outside = (rel.cwiseAbs() - b.half).cwiseMax(0.0);
      const double d = outside.norm();
      if (d < best) {
        best = d;
        best_grad.setZero();
        for (int a = 0; a < 3; ++a) {
          if (d > 0.0) best_grad(a) = (rel(a) >= 0.0 ? 1.0 : -1.0) * outside(a) / d;
        }
      }
    }
    if (grad_W) *grad_W = best_grad;
    return best;
  }

 private:
  struct Sphere {
    Eigen::Vector3d center;
    double radius;
  };
  struct Box {
    Eigen::Vector3d center, half;
  };
  std::vector<Sphere> spheres_;
  std::vector<Box> boxes_;
};

class NanField final : public DistanceField {
 public:
  double Distance(const Eigen::Vector3d&, Eigen::Vector3d* grad_W) const override {
    if (grad_W) grad_W->setConstant(kNaN);
    return kNaN;
  }
};

// Straight line along +x at `speed` from `origin`, holding at x = length.
std::vector<MpcReferencePoint> LineReference(double t0, const MpcControllerOptions& options,
                                             const Eigen::Vector3d& origin, double speed,
                                             double length = 1e9, double yaw = 0.0) {
  std::vector<MpcReferencePoint> ref(options.horizon_steps + 1);
  for (int k = 0; k <= options.horizon_steps; ++k) {
    const double t = t0 + k * options.step_s;
    const double x = std::min(speed * t, length);
    ref[k].p_W = origin + Eigen::Vector3d(x, 0.0, 0.0);
    ref[k].v_W = speed * t < length ? Eigen::Vector3d(speed, 0.0, 0.0) : Eigen::Vector3d::Zero();
    ref[k].yaw_rad = yaw;
  }
  return ref;
}

struct Trace {
  std::vector<MpcSetpoint> setpoints;  // At 50 Hz.
  std::vector<MpcSummary> summaries;   // One per solve.
};

// Closed loop: solve at 10 Hz, the vehicle follows the setpoints exactly; setpoints sampled
// at 50 Hz. `obstacles_at(t)` gives the tracks as perception would report them at t.
Trace RunLoop(MpcController* mpc, KinematicState state, double duration_s,
              const std::function<std::vector<MpcReferencePoint>(double)>& reference,
              const DistanceField* field,
              const std::function<std::vector<DynamicObstacleTrack>(double)>& obstacles_at) {
  Trace trace;
  const double period = 0.1;
  for (int i = 0; i * period < duration_s; ++i) {
    const double t = i * period;
    trace.summaries.push_back(mpc->Solve(t, state, reference(t), field, obstacles_at(t)));
    for (int j = 0; j < 5; ++j) trace.setpoints.push_back(mpc->Sample(t + j * 0.02));
    const MpcSetpoint next = mpc->Sample(t + period);
    state.p_W = next.p_W;
    state.v_W = next.v_W;
  }
  return trace;
}

bool AllFinite(const MpcSetpoint& s) {
  return s.p_W.allFinite() && s.v_W.allFinite() && s.a_W.allFinite() && std::isfinite(s.yaw_rad);
}

std::vector<DynamicObstacleTrack> NoObstacles(double) { return {}; }

// Tests must not depend on the machine's speed: lift the wall-clock cap so that only the
// iteration cap ends a solve (the timeout test sets its own).
MpcControllerOptions TestOptions() {
  MpcControllerOptions options;
  options.max_solver_time_s = 100.0;
  return options;
}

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

// Distance from p to the axis-aligned box (c, half), 0 inside.
double DistanceToBox(const Eigen::Vector3d& p, const Eigen::Vector3d& c,
                     const Eigen::Vector3d& half) {
  return ((p - c).cwiseAbs() - half).cwiseMax(0.0).norm();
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

void ExpectJacobianMatchesNumericalDerivatives(DynamicObstacleShape shape) {
  MpcControllerOptions options = TestOptions();
  options.dynamic_shape = shape;
  options.horizon_steps = 12;
  options.max_speed_mps = 0.6;  // Make the speed hinge active.
  AnalyticField field;
  field.AddSphere(Eigen::Vector3d(0.6, 0.45, 1.0), 0.1);
  DynamicObstacleTrack track;
  // Clear of the sphere, so that the prediction is not held at it (see PredictCenters).
  track.center_W = Eigen::Vector3d(1.0, 0.3, 1.0);
  track.velocity_W = Eigen::Vector3d(0.0, -0.5, 0.0);
  const std::vector<DynamicObstacleTrack> obstacles = {track};
  KinematicState state;
  state.p_W = Eigen::Vector3d(0.0, 0.0, 1.0);
  state.v_W = Eigen::Vector3d(0.7, 0.1, 0.0);
  const auto reference = LineReference(0.0, options, state.p_W, 1.2);
  Eigen::VectorXd u(3 * options.horizon_steps);
  for (int i = 0; i < u.size(); ++i) u(i) = 0.8 * std::sin(1.7 * i + 0.3);

  Eigen::VectorXd r;
  Eigen::MatrixXd jac;
  double cost = 0.0;
  ASSERT_TRUE(
      EvaluateMpcResiduals(options, state, reference, &field, obstacles, u, &r, &jac, &cost));
  ASSERT_EQ(jac.cols(), u.size());

  // The condensed residuals give the plain objective of Eq. 3 plus the penalties.
  const int n = options.horizon_steps;
  const double dt = options.step_s;
  double direct = 0.0;
  Eigen::Vector3d p = state.p_W, v = state.v_W;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d a = u.segment<3>(3 * k);
    p += v * dt + 0.5 * dt * dt * a;
    v += dt * a;
    direct += options.weight_position * (p - reference[k + 1].p_W).squaredNorm() +
              options.weight_velocity * (v - reference[k + 1].v_W).squaredNorm() +
              options.weight_accel * a.squaredNorm();
    if (k > 0) {
      direct += options.weight_accel_change * (a - u.segment<3>(3 * (k - 1))).squaredNorm();
    }
    direct +=
        options.weight_speed_limit * std::pow(std::max(0.0, v.norm() - options.max_speed_mps), 2);
    direct +=
        options.weight_static *
        std::pow(std::max(0.0, options.static_safety_distance_m - field.Distance(p, nullptr)), 2);
    const Eigen::Vector3d c = track.PredictCenter((k + 1) * dt);
    if (shape == DynamicObstacleShape::kEllipsoid) {
      const Eigen::Vector3d axes = track.half_size_m * std::sqrt(3.0) +
                                   Eigen::Vector3d::Constant(options.dynamic_safety_distance_m);
      const double s = (p - c).cwiseQuotient(axes).norm();
      direct += options.weight_dynamic * std::pow(axes.minCoeff() * std::max(0.0, 1.0 - s), 2);
    } else {
      const double d = DistanceToBox(p, c, track.half_size_m);
      direct += options.weight_dynamic *
                std::pow(std::max(0.0, options.dynamic_safety_distance_m - d), 2);
    }
  }
  EXPECT_NEAR(cost, direct, 1e-8 * std::max(1.0, direct));

  // Every penalty group has an active row.
  const int hinge_start = 3 * n;
  EXPECT_GT(r.segment(hinge_start, n).cwiseAbs().maxCoeff(), 0.0);          // Speed.
  EXPECT_GT(r.segment(hinge_start + n, n).cwiseAbs().maxCoeff(), 0.0);      // Static.
  EXPECT_GT(r.segment(hinge_start + 2 * n, n).cwiseAbs().maxCoeff(), 0.0);  // Dynamic.
  const double h = 1e-6;
  for (int c = 0; c < u.size(); ++c) {
    Eigen::VectorXd up = u, um = u;
    up(c) += h;
    um(c) -= h;
    Eigen::VectorXd rp, rm;
    ASSERT_TRUE(
        EvaluateMpcResiduals(options, state, reference, &field, obstacles, up, &rp, nullptr));
    ASSERT_TRUE(
        EvaluateMpcResiduals(options, state, reference, &field, obstacles, um, &rm, nullptr));
    const Eigen::VectorXd numeric = (rp - rm) / (2.0 * h);
    EXPECT_LT((jac.col(c) - numeric).cwiseAbs().maxCoeff(), 1e-5) << "column " << c;
  }
}

TEST(MpcControllerTest, JacobianMatchesNumericalDerivatives) {
  ExpectJacobianMatchesNumericalDerivatives(DynamicObstacleShape::kBox);
}

TEST(MpcControllerTest, JacobianMatchesNumericalDerivativesWithThePapersEllipsoid) {
  ExpectJacobianMatchesNumericalDerivatives(DynamicObstacleShape::kEllipsoid);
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

TEST(MpcControllerTest, WarmStartFromTheShiftedSolutionNeedsNoMoreIterations) {
  MpcControllerOptions options = TestOptions();
  const Eigen::Vector3d origin(0.0, 0.0, 1.0);
  AnalyticField field;
  field.AddSphere(Eigen::Vector3d(2.0, 0.2, 1.0), 0.3);
  MpcController warm(options);
  KinematicState state;
  state.p_W = origin;
  ASSERT_EQ(warm.Solve(0.0, state, LineReference(0.0, options, origin, 1.0), &field, {}).outcome,
            MpcOutcome::kSolved);
  const MpcSetpoint next = warm.Sample(0.1);
  state.p_W = next.p_W;
  state.v_W = next.v_W;
  const auto reference = LineReference(0.1, options, origin, 1.0);
  const MpcSummary warm_summary = warm.Solve(0.1, state, reference, &field, {});
  MpcController cold(options);
  const MpcSummary cold_summary = cold.Solve(0.1, state, reference, &field, {});
  ASSERT_EQ(warm_summary.outcome, MpcOutcome::kSolved);
  ASSERT_EQ(cold_summary.outcome, MpcOutcome::kSolved);
  EXPECT_LE(warm_summary.iterations, cold_summary.iterations);
  EXPECT_LE(warm_summary.initial_cost, cold_summary.initial_cost);
  // And it ends at least as low (here the cold start, from the reference's feed-forward through
  // the pillar, stops in a worse local minimum).
  EXPECT_LE(warm_summary.final_cost, cold_summary.final_cost * (1.0 + 1e-9));
}

// The structured solver against Ceres, its reference, on random problems of the flight's kind:
// the drone outside the static safety distance, moving roughly along a reference in a random
// direction; a cold start (the reference's feed-forward) or a warm start (a previous solve
// shifted). Both minimise the same cost with the same stopping tests.
struct SolverComparison {
  int solved_both = 0;
  int within_1_percent = 0;
  int much_worse = 0;   // Structured more than 10 % above Ceres.
  int much_better = 0;  // Structured more than 10 % below Ceres.
  double geometric_mean_ratio = 1.0;
  double structured_iterations = 0.0;  // Means over the problems solved by both.
  double ceres_iterations = 0.0;
};

SolverComparison CompareSolvers(bool with_walls, bool with_people, int problems) {
  std::mt19937 rng(20261224);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  AnalyticField field;  // A corridor with pillars, boxes and a wall.
  for (int i = 0; i < 6; ++i) {
    field.AddSphere(Eigen::Vector3d(1.5 * i, 0.8 * unit(rng), 1.0), 0.25);
    field.AddBox(Eigen::Vector3d(1.5 * i + 0.7, 1.6, 1.0), Eigen::Vector3d(0.3, 0.2, 1.0));
  }
  field.AddBox(Eigen::Vector3d(4.0, -2.2, 1.0), Eigen::Vector3d(6.0, 0.2, 2.0));
  SolverComparison out;
  double log_ratio_sum = 0.0;
  for (int i = 0; i < problems; ++i) {
    MpcControllerOptions structured_options = TestOptions();
    structured_options.solver = MpcSolver::kStructured;
    MpcControllerOptions ceres_options = TestOptions();
    ceres_options.solver = MpcSolver::kCeres;
    MpcController structured(structured_options);
    MpcController ceres(ceres_options);
    Eigen::Vector3d origin;
    do {
      origin =
          Eigen::Vector3d(7.0 * (unit(rng) + 1.0) / 2.0, 0.9 * unit(rng), 1.0 + 0.4 * unit(rng));
    } while (field.Distance(origin, nullptr) < structured_options.static_safety_distance_m);
    const double heading = kPi * unit(rng);
    const double speed = 0.2 + 0.4 * (unit(rng) + 1.0);
    const Eigen::Vector3d dir(std::cos(heading), std::sin(heading), 0.0);
    KinematicState state;
    state.p_W = origin;
    state.v_W = speed * dir + 0.2 * Eigen::Vector3d(unit(rng), unit(rng), 0.2 * unit(rng));
    auto reference = [&](double t0) {
      std::vector<MpcReferencePoint> ref(structured_options.horizon_steps + 1);
      for (int k = 0; k < static_cast<int>(ref.size()); ++k) {
        const double t = t0 + k * structured_options.step_s;
        ref[k].p_W = origin + speed * t * dir;
        ref[k].v_W = speed * dir;
      }
      return ref;
    };
    std::vector<DynamicObstacleTrack> people;
    const int count = with_people ? static_cast<int>(rng() % 5) : 0;
    for (int j = 0; j < count; ++j) {
      DynamicObstacleTrack person;
      person.track_id = j;
      const double bearing = kPi * unit(rng);
      const double range = 2.75 + 1.25 * unit(rng);  // 1.5 to 4 m away.
      person.center_W = origin + range * Eigen::Vector3d(std::cos(bearing), std::sin(bearing), 0);
      person.center_W.z() = 0.9;
      person.velocity_W = Eigen::Vector3d(unit(rng), unit(rng), 0.0);
      person.half_size_m = Eigen::Vector3d(0.25, 0.25, 0.9);
      people.push_back(person);
    }
    const DistanceField* f = with_walls ? &field : nullptr;
    double t = 0.0;
    if (i % 2 == 1) {
      structured.Solve(0.0, state, reference(0.0), f, people);
      ceres.Solve(0.0, state, reference(0.0), f, people);
      t = 0.1;
    }
    const MpcSummary a = structured.Solve(t, state, reference(t), f, people);
    const MpcSummary b = ceres.Solve(t, state, reference(t), f, people);
    EXPECT_TRUE(std::isfinite(a.final_cost));
    EXPECT_LE(a.final_cost, a.initial_cost * (1.0 + 1e-12));  // A descent method.
    if (a.outcome != MpcOutcome::kSolved || b.outcome != MpcOutcome::kSolved) continue;
    ++out.solved_both;
    out.structured_iterations += a.iterations;
    out.ceres_iterations += b.iterations;
    const double ratio = a.final_cost / b.final_cost;
    log_ratio_sum += std::log(ratio);
    if (std::abs(ratio - 1.0) <= 0.01) ++out.within_1_percent;
    if (ratio > 1.1) ++out.much_worse;
    if (ratio < 1.0 / 1.1) ++out.much_better;
  }
  const int solved = std::max(1, out.solved_both);
  out.geometric_mean_ratio = std::exp(log_ratio_sum / solved);
  out.structured_iterations /= solved;
  out.ceres_iterations /= solved;
  std::printf(
      "walls %d, people %d: %d of %d solved by both; %d within 1 %%, %d more than 10 %% above "
      "Ceres, %d more than 10 %% below, geometric mean cost ratio %.4f; mean iterations %.2f "
      "(Ceres %.2f)\n",
      with_walls, with_people, out.solved_both, problems, out.within_1_percent, out.much_worse,
      out.much_better, out.geometric_mean_ratio, out.structured_iterations, out.ceres_iterations);
  return out;
}

// Tracking, speed limit and acceleration bounds only: a convex problem, one minimum, which
// both solvers must find.
TEST(MpcControllerTest, StructuredSolverFindsCeresMinimumOfTheConvexProblem) {
  const SolverComparison c = CompareSolvers(false, false, 300);
  EXPECT_EQ(c.solved_both, 300);
  EXPECT_GE(c.within_1_percent, 297);
  EXPECT_EQ(c.much_worse, 0);
  EXPECT_NEAR(c.geometric_mean_ratio, 1.0, 1e-3);
  EXPECT_LE(c.structured_iterations, c.ceres_iterations + 0.5);
}

// People add hinges and with them local minima: nearly always the same minimum, rarely a much
// worse one (7 of 300 when this was written, and 2 much better).
TEST(MpcControllerTest, StructuredSolverMatchesCeresAroundPeople) {
  const SolverComparison c = CompareSolvers(false, true, 300);
  EXPECT_GE(c.solved_both, 290);
  EXPECT_GE(c.within_1_percent, c.solved_both * 9 / 10);
  EXPECT_LE(c.much_worse, c.solved_both / 20);
  EXPECT_LT(c.geometric_mean_ratio, 1.01);
}

// Walls and pillars: the static hinge (weight 1e4) on a distance field with kinks makes the
// problem stiff; most solves end at the iteration cap, where the two solvers stand at different
// points of a long descent. Neither is better on the whole: the test bounds the mean ratio.
TEST(MpcControllerTest, StructuredSolverIsNoWorseThanCeresNearWalls) {
  const SolverComparison c = CompareSolvers(true, true, 300);
  EXPECT_GE(c.solved_both, 270);
  EXPECT_LT(c.geometric_mean_ratio, 1.02);
  EXPECT_LE(c.much_worse, c.much_better + c.solved_both / 10);
}

TEST(MpcControllerTest, SolverNamesRoundTripAndCeresIsTheDefault) {
  for (MpcSolver s : {MpcSolver::kStructured, MpcSolver::kCeres}) {
    MpcSolver parsed = s == MpcSolver::kCeres ? MpcSolver::kStructured : MpcSolver::kCeres;
    ASSERT_TRUE(ParseMpcSolver(MpcSolverName(s), &parsed));
    EXPECT_EQ(parsed, s);
  }
  MpcSolver solver = MpcSolver::kStructured;
  EXPECT_FALSE(ParseMpcSolver("lm", &solver));
  EXPECT_EQ(solver, MpcSolver::kStructured);
  EXPECT_EQ(MpcControllerOptions().solver, MpcSolver::kCeres);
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
