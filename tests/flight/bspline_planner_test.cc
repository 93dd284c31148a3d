#include "core/flight/bspline_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace vantage {
namespace {

// Exact distance to a union of axis-aligned boxes and spheres, capped at 5 m. Inside a box
// the distance is 0 and the gradient points to the nearest face.
class AnalyticField final : public DistanceField {
 public:
  void AddBox(const Eigen::Vector3d& center, const Eigen::Vector3d& half) {
    boxes_.push_back({center, half});
  }
  void AddSphere(const Eigen::Vector3d& center, double radius) {
    spheres_.push_back({center, radius});
  }

  double Distance(const Eigen::Vector3d& p_W, Eigen::Vector3d* grad_W) const override {
    double best = kCap;
    Eigen::Vector3d best_grad = Eigen::Vector3d::Zero();
    for (const Box& b : boxes_) {
      const Eigen::Vector3d rel = p_W - b.center;
      const Eigen::Vector3d q = rel.cwiseAbs() - b.half;
      const Eigen::Vector3d outside = q.cwiseMax(0.0);
      const double d = outside.norm();
      Eigen::Vector3d g = Eigen::Vector3d::Zero();
      if (d > 0.0) {
        for (int a = 0; a < 3; ++a) g(a) = (rel(a) >= 0.0 ? 1.0 : -1.0) * outside(a) / d;
      } else {
        Eigen::Index axis = 0;
        q.maxCoeff(&axis);
        g(axis) = rel(axis) >= 0.0 ? 1.0 : -1.0;
      }
      if (d < best) {
        best = d;
        best_grad = g;
      }
    }
    for (const Sphere& s : spheres_) {
      const Eigen::Vector3d rel = p_W - s.center;
      const double r = rel.norm();
      const double d = std::max(0.0, r - s.radius);
      if (d < best) {
        best = d;
        best_grad = r > 0.0 ? Eigen::Vector3d(rel / r) : Eigen::Vector3d::UnitX();
      }
    }
    if (grad_W) *grad_W = best_grad;
    return best;
  }

 private:
  static constexpr double kCap = 5.0;
  struct Box {
    Eigen::Vector3d center, half;
  };
  struct Sphere {
    Eigen::Vector3d center;
    double radius;
  };
  std::vector<Box> boxes_;
  std::vector<Sphere> spheres_;
};

// Tests must not depend on the machine's speed: lift the wall-clock cap so that only the
// iteration cap ends the solve.
BsplinePlannerOptions TestOptions() {
  BsplinePlannerOptions options;
  options.max_solver_time_s = 100.0;
  return options;
}

KinematicState At(const Eigen::Vector3d& p) {
  KinematicState s;
  s.p_W = p;
  return s;
}

// A wall across the straight line from (0,0,1) to (10,0,1), and a guide path around it.
struct WallScene {
  AnalyticField field;
  KinematicState start = At(Eigen::Vector3d(0.0, 0.0, 1.0));
  KinematicState goal = At(Eigen::Vector3d(10.0, 0.0, 1.0));
  std::vector<Eigen::Vector3d> guide = {
      Eigen::Vector3d(0.0, 0.0, 1.0), Eigen::Vector3d(3.5, 2.3, 1.0),
      Eigen::Vector3d(6.5, 2.3, 1.0), Eigen::Vector3d(10.0, 0.0, 1.0)};
  WallScene() { field.AddBox(Eigen::Vector3d(5.0, 0.0, 1.0), Eigen::Vector3d(0.1, 1.5, 2.0)); }
};

TEST(BsplinePlannerTest, KeepsFixedPointsAndClearsAWallAcrossTheStraightLine) {
  WallScene scene;
  ASSERT_LT(scene.field.Distance(Eigen::Vector3d(5.0, 0.0, 1.0), nullptr), 1e-12);
  BsplinePlanner planner(TestOptions());
  UniformBSpline trajectory;
  const BsplinePlanSummary summary =
      planner.Plan(scene.start, scene.goal, scene.guide, scene.field, &trajectory);
  ASSERT_TRUE(summary.status.ok()) << summary.status.ToString();
  ASSERT_FALSE(trajectory.empty());
  EXPECT_TRUE(summary.collision_free);
  EXPECT_GE(summary.min_clearance_m, planner.options().collision_distance_m);
  EXPECT_GT(summary.iterations, 0);
  EXPECT_LE(summary.cost_total, summary.initial_cost_total);

  // The first and last k - 1 control points are exactly the boundary points of the states.
  const int k = trajectory.order();
  const double dt = trajectory.knot_span_s();
  const Eigen::Matrix3Xd head = UniformBSpline::BoundaryControlPoints(k, dt, scene.start, false);
  const Eigen::Matrix3Xd tail = UniformBSpline::BoundaryControlPoints(k, dt, scene.goal, true);
  EXPECT_LT((trajectory.control_points_W().leftCols(k - 1) - head).norm(), 1e-12);
  EXPECT_LT((trajectory.control_points_W().rightCols(k - 1) - tail).norm(), 1e-12);
  EXPECT_LT((trajectory.Position(0.0) - scene.start.p_W).norm(), 1e-9);
  EXPECT_LT((trajectory.Position(trajectory.duration_s()) - scene.goal.p_W).norm(), 1e-9);

  // Independent dense check: never within the drone radius of the wall.
  const ClearanceReport dense =
      CheckClearance(trajectory, scene.field, 0.0, trajectory.duration_s(), 0.3, 0.005);
  EXPECT_TRUE(dense.clear()) << "first violation at " << dense.first_violation_s;
  // The curve crosses x = 5 beside the wall, not through it.
  bool crossed = false;
  for (double t = 0.0; t <= trajectory.duration_s(); t += 0.01) {
    const Eigen::Vector3d p = trajectory.Position(t);
    if (std::abs(p.x() - 5.0) < 0.05) {
      crossed = true;
      EXPECT_GT(std::abs(p.y()), 1.5 + 0.3);
    }
  }
  EXPECT_TRUE(crossed);
}

TEST(BsplinePlannerTest, OtherOrdersKeepTheirBoundaryStatesAndClearance) {
  WallScene scene;
  scene.start.v_W = Eigen::Vector3d(0.3, 0.2, 0.0);
  for (int order : {3, 5}) {
    BsplinePlannerOptions options = TestOptions();
    options.order = order;
    const BsplinePlanner planner(options);
    UniformBSpline trajectory;
    const BsplinePlanSummary summary =
        planner.Plan(scene.start, scene.goal, scene.guide, scene.field, &trajectory);
    ASSERT_TRUE(summary.status.ok()) << "order " << order << ": " << summary.status.ToString();
    EXPECT_EQ(trajectory.order(), order);
    EXPECT_LT((trajectory.Position(0.0) - scene.start.p_W).norm(), 1e-9);
    EXPECT_LT((trajectory.Velocity(0.0) - scene.start.v_W).norm(), 1e-9);
    const double end = trajectory.duration_s();
    EXPECT_LT((trajectory.Position(end) - scene.goal.p_W).norm(), 1e-9);
    EXPECT_LT(trajectory.Velocity(end).norm(), 1e-9);
    EXPECT_TRUE(CheckClearance(trajectory, scene.field, 0.0, end, 0.3, 0.005).clear());
  }
}

TEST(BsplinePlannerTest, PushesTheCurveAwayFromAnObstacleNearTheGuide) {
  // The guide passes 0.35 m from a pillar: inside the 0.7 m safety distance.
  AnalyticField field;
  field.AddSphere(Eigen::Vector3d(4.0, 0.6, 1.0), 0.25);
  BsplinePlanner planner(TestOptions());
  const KinematicState start = At(Eigen::Vector3d(0.0, 0.0, 1.0));
  const KinematicState goal = At(Eigen::Vector3d(8.0, 0.0, 1.0));
  const UniformBSpline initial = planner.InitialSpline(start, goal, {});
  const ClearanceReport before =
      CheckClearance(initial, field, 0.0, initial.duration_s(), 0.0, 0.01);
  UniformBSpline trajectory;
  const BsplinePlanSummary summary = planner.Plan(start, goal, {}, field, &trajectory);
  ASSERT_TRUE(summary.status.ok()) << summary.status.ToString();
  EXPECT_GT(summary.min_clearance_m, before.min_clearance_m + 0.15);
  EXPECT_LT(summary.cost_static * planner.options().weight_static, summary.initial_cost_total);
}

TEST(BsplinePlannerTest, StraightLineInFreeSpaceStaysOnTheLine) {
  AnalyticField field;  // Empty: everything at the cap distance.
  BsplinePlanner planner(TestOptions());
  const KinematicState start = At(Eigen::Vector3d(1.0, 2.0, 1.5));
  const KinematicState goal = At(Eigen::Vector3d(9.0, 2.0, 1.5));
  UniformBSpline trajectory;
  const BsplinePlanSummary summary = planner.Plan(start, goal, {}, field, &trajectory);
  ASSERT_TRUE(summary.status.ok()) << summary.status.ToString();
  EXPECT_EQ(summary.cost_static, 0.0);
  for (double t = 0.0; t <= trajectory.duration_s(); t += 0.05) {
    const Eigen::Vector3d p = trajectory.Position(t);
    EXPECT_NEAR(p.y(), 2.0, 1e-6);
    EXPECT_NEAR(p.z(), 1.5, 1e-6);
  }
}

TEST(BsplinePlannerTest, RespectsLimitsAndKeepsAMovingStartState) {
  WallScene scene;
  scene.start.v_W = Eigen::Vector3d(0.6, 0.3, 0.0);
  scene.start.a_W = Eigen::Vector3d(0.2, -0.1, 0.0);
  BsplinePlannerOptions options = TestOptions();
  options.max_speed_mps = 1.5;
  options.max_accel_mps2 = 1.2;
  const BsplinePlanner planner(options);
  UniformBSpline trajectory;
  const BsplinePlanSummary summary =
      planner.Plan(scene.start, scene.goal, scene.guide, scene.field, &trajectory);
  ASSERT_TRUE(summary.status.ok()) << summary.status.ToString();
  EXPECT_LT((trajectory.Velocity(0.0) - scene.start.v_W).norm(), 1e-9);
  EXPECT_LT((trajectory.Acceleration(0.0) - scene.start.a_W).norm(), 1e-9);
  EXPECT_LE(trajectory.SampledDerivativeMax(1, 101), options.max_speed_mps * 1.005);
  EXPECT_LE(trajectory.SampledDerivativeMax(2, 101), options.max_accel_mps2 * 1.005);
  EXPECT_GT(summary.max_speed_mps, 0.5 * options.max_speed_mps);  // Not needlessly slow.
}

// A hop back past the start while the drone still moves (and accelerates) away from it: what a
// give-way to a refuge behind the drone asks for. Fixed start points at a knot span stretched by
// the time scaling used to hold the start velocity and acceleration over seconds, so the spline
// swung out 0.8 m the wrong way and took 15 s for 3 m (generated office-5002, issue 12). With the
// feasibility term the optimizer turns the drone round within its limits at the initial span;
// without it this case ended "rescaling did not converge".
TEST(BsplinePlannerTest, TurnsRoundWithinTheLimitsWhenTheStartMovesAwayFromTheGoal) {
  AnalyticField field;
  field.AddBox(Eigen::Vector3d(0.0, 0.0, -10.0), Eigen::Vector3d(1.0, 1.0, 1.0));  // Far away.
  KinematicState start = At(Eigen::Vector3d(0.0, 0.0, 1.0));
  start.v_W = Eigen::Vector3d(0.7, 0.0, 0.0);
  start.a_W = Eigen::Vector3d(0.8, 0.1, 0.0);
  const KinematicState goal = At(Eigen::Vector3d(-2.0, 1.0, 1.0));
  const BsplinePlanner planner(TestOptions());  // 1 m/s, 1 m/s^2.
  UniformBSpline trajectory;
  const BsplinePlanSummary summary = planner.Plan(start, goal, {}, field, &trajectory);
  ASSERT_TRUE(summary.status.ok()) << summary.status.ToString();
  EXPECT_LT((trajectory.Velocity(0.0) - start.v_W).norm(), 1e-9);
  EXPECT_LT((trajectory.Acceleration(0.0) - start.a_W).norm(), 1e-9);
  EXPECT_LE(trajectory.SampledDerivativeMax(1, 101), 1.005);
  EXPECT_LE(trajectory.SampledDerivativeMax(2, 101), 1.005);
  // Stopping from 0.7 m/s and then flying the 2.2 m rest to rest takes about 4.1 s at these
  // limits.
  EXPECT_LT(trajectory.duration_s(), 7.0);
  double furthest_x = 0.0;
  for (int i = 0; i <= 200; ++i) {
    furthest_x = std::max(furthest_x, trajectory.Position(trajectory.duration_s() * i / 200.0).x());
  }
  EXPECT_LT(furthest_x, 0.6);  // Braking at 1 m/s^2 from 0.7 m/s (0.8 m/s^2 on) needs ~0.4 m.
}

// A start moving fast, mostly away from a goal 0.7 m behind it (found by sampling moving starts
// in free space). The uniform time scaling alone stretched this spline to 11.3 s, overshot by
// 0.83 m and still ended beyond the acceleration limit; planned again with more, shorter spans
// it stops and comes back within the limits.
TEST(BsplinePlannerTest, PlansAgainWithShorterSpansWhenTheTimeScalingFails) {
  AnalyticField field;
  field.AddBox(Eigen::Vector3d(0.0, 0.0, -10.0), Eigen::Vector3d(1.0, 1.0, 1.0));  // Far away.
  KinematicState start = At(Eigen::Vector3d(0.0, 0.0, 1.0));
  start.v_W = Eigen::Vector3d(0.846, -0.352, 0.0);
  start.a_W = Eigen::Vector3d(0.004, -0.018, 0.0);
  const KinematicState goal = At(Eigen::Vector3d(-0.390, -0.568, 1.0));
  BsplinePlannerOptions no_retry = TestOptions();  // 1 m/s, 1 m/s^2.
  no_retry.retry_spacing_factor = 0.0;
  UniformBSpline first;
  const BsplinePlanSummary once = BsplinePlanner(no_retry).Plan(start, goal, {}, field, &first);
  EXPECT_EQ(once.status.code(), StatusCode::kInfeasible);
  EXPECT_TRUE(once.limits_exceeded);
  EXPECT_FALSE(once.retried);

  UniformBSpline trajectory;
  const BsplinePlanSummary summary =
      BsplinePlanner(TestOptions()).Plan(start, goal, {}, field, &trajectory);
  ASSERT_TRUE(summary.status.ok()) << summary.status.ToString();
  EXPECT_TRUE(summary.retried);
  EXPECT_LT((trajectory.Velocity(0.0) - start.v_W).norm(), 1e-9);
  EXPECT_LE(trajectory.SampledDerivativeMax(1, 101), 1.005);
  EXPECT_LE(trajectory.SampledDerivativeMax(2, 101), 1.005);
  // Stopping from 0.92 m/s (0.92 s, 0.42 m) and flying the 1.1 m back rest to rest (2.1 s)
  // takes about 3 s at these limits.
  EXPECT_LT(trajectory.duration_s(), 4.5);
  EXPECT_LT(trajectory.duration_s(), 0.5 * first.duration_s());
  double furthest_x = 0.0;
  for (int i = 0; i <= 200; ++i) {
    furthest_x = std::max(furthest_x, trajectory.Position(trajectory.duration_s() * i / 200.0).x());
  }
  EXPECT_LT(furthest_x, 0.6);
}

// Moving starts drawn at random in free space: speed 0-1 m/s in any direction, acceleration up
// to 0.5 m/s^2 in any direction, a goal 0.3-3.3 m away in any direction. Counted: plans left
// beyond the limits, and plans longer than twice the time to stop and then fly the rest at the
// limits. On GCC 12 these 1,000 starts give 71 and 4 without the retry, 13 and 0 with it
// (docs/flight-control.md, "Planning again with shorter spans").
TEST(BsplinePlannerTest, FewMovingStartsEndBeyondTheLimitsOrStretched) {
  AnalyticField field;
  field.AddBox(Eigen::Vector3d(0.0, 0.0, -10.0), Eigen::Vector3d(1.0, 1.0, 1.0));  // Far away.
  auto count = [&](double retry_spacing_factor, int* beyond, int* stretched) {
    BsplinePlannerOptions options = TestOptions();  // 1 m/s, 1 m/s^2.
    options.retry_spacing_factor = retry_spacing_factor;
    const BsplinePlanner planner(options);
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    *beyond = 0;
    *stretched = 0;
    for (int i = 0; i < 1000; ++i) {
      KinematicState start = At(Eigen::Vector3d(0.0, 0.0, 1.0));
      const double v_dir = 2.0 * M_PI * unit(rng), speed = unit(rng);
      start.v_W = speed * Eigen::Vector3d(std::cos(v_dir), std::sin(v_dir), 0.0);
      const double a_dir = 2.0 * M_PI * unit(rng);
      const double accel = unit(rng) < 0.5 ? 0.5 : 0.5 * unit(rng);
      start.a_W = accel * Eigen::Vector3d(std::cos(a_dir), std::sin(a_dir), 0.0);
      const double g_dir = 2.0 * M_PI * unit(rng), distance = 0.3 + 3.0 * unit(rng);
      const KinematicState goal =
          At(start.p_W + distance * Eigen::Vector3d(std::cos(g_dir), std::sin(g_dir), 0.0));
      UniformBSpline trajectory;
      const BsplinePlanSummary summary = planner.Plan(start, goal, {}, field, &trajectory);
      if (!summary.status.ok()) ++*beyond;
      const double rest_m = (goal.p_W - (start.p_W + 0.5 * speed * start.v_W)).norm();
      const double ideal_s = speed + (rest_m >= 1.0 ? rest_m + 1.0 : 2.0 * std::sqrt(rest_m));
      if (trajectory.duration_s() > 2.0 * ideal_s) ++*stretched;
    }
  };
  int beyond = 0, stretched = 0;
  count(0.5, &beyond, &stretched);
  EXPECT_LE(beyond, 30);  // 3 %.
  EXPECT_EQ(stretched, 0);
  int beyond_once = 0, stretched_once = 0;
  count(0.0, &beyond_once, &stretched_once);
  EXPECT_GT(beyond_once, 2 * beyond);
  EXPECT_GT(stretched_once, 0);
}

TEST(BsplinePlannerTest, InitialControlPointsLieOnTheGuide) {
  WallScene scene;
  BsplinePlanner planner(TestOptions());
  const UniformBSpline initial = planner.InitialSpline(scene.start, scene.goal, scene.guide);
  const int k = initial.order();
  for (int i = k - 1; i <= initial.num_control_points() - k; ++i) {
    const Eigen::Vector3d q = initial.control_points_W().col(i);
    double nearest = std::numeric_limits<double>::infinity();
    for (size_t s = 0; s + 1 < scene.guide.size(); ++s) {
      const Eigen::Vector3d a = scene.guide[s], b = scene.guide[s + 1];
      const double f = std::clamp((q - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      nearest = std::min(nearest, (a + f * (b - a) - q).norm());
    }
    EXPECT_LT(nearest, 1e-9) << "control point " << i;
    EXPECT_GT(scene.field.Distance(q, nullptr), 0.5);
  }
}

TEST(BsplinePlannerTest, CostGradientMatchesNumericalDerivative) {
  AnalyticField field;
  field.AddSphere(Eigen::Vector3d(3.0, 0.45, 1.0), 0.25);
  field.AddBox(Eigen::Vector3d(6.0, -0.9, 1.0), Eigen::Vector3d(0.5, 0.2, 1.0));
  BsplinePlanner planner(TestOptions());
  UniformBSpline spline = planner.InitialSpline(At(Eigen::Vector3d(0.0, 0.0, 1.0)),
                                                At(Eigen::Vector3d(9.0, 0.0, 1.0)), {});
  // Perturb the free points so that every term is active and nothing sits on a hinge kink.
  Eigen::Matrix3Xd points = spline.control_points_W();
  const int k = spline.order();
  for (int i = k - 1; i <= spline.num_control_points() - k; ++i) {
    points.col(i) += Eigen::Vector3d(0.03 * std::sin(i), 0.05 * std::cos(2.0 * i), 0.02 * (i % 3));
  }
  spline.set_control_points_W(points);
  Eigen::VectorXd gradient;
  const double cost = planner.EvaluateCost(spline, field, &gradient);
  ASSERT_GT(cost, 0.0);
  ASSERT_EQ(gradient.size(), 3 * (spline.num_control_points() - 2 * (k - 1)));
  const double h = 1e-6;
  for (int i = 0; i < gradient.size(); ++i) {
    Eigen::Matrix3Xd plus = points, minus = points;
    plus(i % 3, k - 1 + i / 3) += h;
    minus(i % 3, k - 1 + i / 3) -= h;
    UniformBSpline sp = spline, sm = spline;
    sp.set_control_points_W(plus);
    sm.set_control_points_W(minus);
    const double numeric =
        (planner.EvaluateCost(sp, field, nullptr) - planner.EvaluateCost(sm, field, nullptr)) /
        (2.0 * h);
    EXPECT_NEAR(gradient(i), numeric, 1e-4 * std::max(1.0, std::abs(numeric))) << "param " << i;
  }
}

TEST(BsplinePlannerTest, RejectsInvalidOptionsAndInput) {
  WallScene scene;
  BsplinePlannerOptions options;
  options.safety_distance_m = -1.0;
  UniformBSpline trajectory;
  BsplinePlanSummary summary =
      BsplinePlanner(options).Plan(scene.start, scene.goal, scene.guide, scene.field, &trajectory);
  EXPECT_EQ(summary.status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(summary.status.message().find("safety_distance_m"), std::string::npos);
  options = BsplinePlannerOptions();
  options.retry_spacing_factor = 1.0;
  EXPECT_NE(options.Validate().message().find("retry_spacing_factor"), std::string::npos);
  KinematicState bad = scene.start;
  bad.v_W.x() = std::numeric_limits<double>::quiet_NaN();
  summary =
      BsplinePlanner(TestOptions()).Plan(bad, scene.goal, scene.guide, scene.field, &trajectory);
  EXPECT_EQ(summary.status.code(), StatusCode::kInvalidArgument);
}

TEST(BsplinePlannerTest, ReportsACollisionWhenTheGuideRunsThroughAWall) {
  // A thick wall across the straight line and no guide: the optimizer starts inside the wall
  // and the summary must say that the result collides.
  AnalyticField field;
  field.AddBox(Eigen::Vector3d(5.0, 0.0, 1.0), Eigen::Vector3d(1.0, 6.0, 3.0));
  UniformBSpline trajectory;
  const BsplinePlanSummary summary =
      BsplinePlanner(TestOptions())
          .Plan(At(Eigen::Vector3d(0.0, 0.0, 1.0)), At(Eigen::Vector3d(10.0, 0.0, 1.0)), {}, field,
                &trajectory);
  EXPECT_EQ(summary.status.code(), StatusCode::kInfeasible);
  EXPECT_FALSE(summary.collision_free);
  EXPECT_LT(summary.min_clearance_m, 0.3);
}

TEST(CheckReplanTest, TriggersOnGoalChangeAndCollisionAhead) {
  WallScene scene;
  BsplinePlanner planner(TestOptions());
  UniformBSpline trajectory;
  ASSERT_TRUE(
      planner.Plan(scene.start, scene.goal, scene.guide, scene.field, &trajectory).status.ok());
  const ReplanOptions options;
  ASSERT_TRUE(options.Validate().ok());

  ReplanDecision d = CheckReplan(UniformBSpline(), 0.0, scene.goal.p_W, scene.field, options);
  EXPECT_TRUE(d.replan);
  EXPECT_EQ(d.reason, ReplanReason::kNoTrajectory);

  d = CheckReplan(trajectory, 0.0, scene.goal.p_W, scene.field, options);
  EXPECT_FALSE(d.replan) << ReplanReasonName(d.reason);
  EXPECT_EQ(d.reason, ReplanReason::kNone);

  d = CheckReplan(trajectory, 0.0, scene.goal.p_W + Eigen::Vector3d(0.0, 0.5, 0.0), scene.field,
                  options);
  EXPECT_TRUE(d.replan);
  EXPECT_EQ(d.reason, ReplanReason::kGoalChanged);

  // A new obstacle appears on the trajectory 2 s ahead.
  const double t_now = 1.0;
  AnalyticField changed = scene.field;
  changed.AddSphere(trajectory.Position(t_now + 2.0), 0.2);
  d = CheckReplan(trajectory, t_now, scene.goal.p_W, changed, options);
  EXPECT_TRUE(d.replan);
  EXPECT_EQ(d.reason, ReplanReason::kCollisionAhead);
  EXPECT_GT(d.collision_time_s, t_now);
  EXPECT_LE(d.collision_time_s, t_now + 2.0);
  // The same obstacle beyond the lookahead does not trigger.
  ReplanOptions short_look = options;
  short_look.lookahead_s = 1.0;
  d = CheckReplan(trajectory, t_now, scene.goal.p_W, changed, short_look);
  EXPECT_FALSE(d.replan);
}

}  // namespace
}  // namespace vantage
