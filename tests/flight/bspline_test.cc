#include "core/flight/bspline.h"

#include <cmath>

#include <gtest/gtest.h>

namespace vantage {
namespace {

Eigen::Matrix3Xd WavyControlPoints(int count) {
  Eigen::Matrix3Xd points(3, count);
  for (int i = 0; i < count; ++i) {
    points.col(i) = Eigen::Vector3d(0.5 * i, std::sin(0.7 * i), 1.0 + 0.2 * std::cos(1.3 * i));
  }
  return points;
}

TEST(UniformBSplineTest, CubicBasisMatrixIsTheClassicOne) {
  Eigen::MatrixXd expected(4, 4);
  expected << 1, 4, 1, 0, -3, 0, 3, 0, 3, -6, 3, 0, -1, 3, -3, 1;
  expected /= 6.0;
  EXPECT_LT((UniformBSpline::BasisMatrix(4) - expected).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(UniformBSplineTest, BasisWeightsArePartitionOfUnity) {
  for (int order = 2; order <= 6; ++order) {
    const UniformBSpline spline(order, WavyControlPoints(order + 4), 0.3);
    ASSERT_FALSE(spline.empty());
    for (double t = 0.0; t <= spline.duration_s(); t += 0.037) {
      int first = -1;
      Eigen::VectorXd w;
      spline.BasisWeights(t, 0, &first, &w);
      EXPECT_NEAR(w.sum(), 1.0, 1e-12) << "order " << order << " t " << t;
      EXPECT_GE(w.minCoeff(), -1e-12);
      // Derivative weights of a partition of unity sum to zero.
      spline.BasisWeights(t, 1, &first, &w);
      EXPECT_NEAR(w.sum(), 0.0, 1e-9);
    }
  }
}

TEST(UniformBSplineTest, DerivativesMatchFiniteDifferences) {
  for (int order = 3; order <= 5; ++order) {
    const UniformBSpline spline(order, WavyControlPoints(10), 0.4);
    const double h = 1e-5;
    for (double t = 0.05; t < spline.duration_s() - 0.05; t += 0.13) {
      for (int r = 1; r < order - 1; ++r) {
        const Eigen::Vector3d numeric =
            (spline.Evaluate(t + h, r - 1) - spline.Evaluate(t - h, r - 1)) / (2.0 * h);
        // Central differences are O(h) accurate where the next derivative jumps (knots).
        EXPECT_LT((spline.Evaluate(t, r) - numeric).norm(), 1e-4)
            << "order " << order << " derivative " << r << " t " << t;
      }
    }
  }
}

TEST(UniformBSplineTest, BoundaryControlPointsReproduceTheStates) {
  KinematicState start;
  start.p_W = Eigen::Vector3d(1.0, -2.0, 1.5);
  start.v_W = Eigen::Vector3d(0.5, 0.2, -0.1);
  start.a_W = Eigen::Vector3d(-0.3, 0.1, 0.05);
  KinematicState goal;
  goal.p_W = Eigen::Vector3d(6.0, 3.0, 1.0);
  goal.v_W = Eigen::Vector3d(0.1, 0.0, 0.0);
  for (int order = 4; order <= 6; ++order) {
    const double dt = 0.35;
    Eigen::Matrix3Xd points = WavyControlPoints(2 * (order - 1) + 3);
    points.leftCols(order - 1) = UniformBSpline::BoundaryControlPoints(order, dt, start, false);
    points.rightCols(order - 1) = UniformBSpline::BoundaryControlPoints(order, dt, goal, true);
    const UniformBSpline spline(order, points, dt);
    const double end = spline.duration_s();
    EXPECT_LT((spline.Position(0.0) - start.p_W).norm(), 1e-9) << "order " << order;
    EXPECT_LT((spline.Velocity(0.0) - start.v_W).norm(), 1e-9);
    EXPECT_LT((spline.Acceleration(0.0) - start.a_W).norm(), 1e-9);
    EXPECT_LT((spline.Position(end) - goal.p_W).norm(), 1e-9);
    EXPECT_LT((spline.Velocity(end) - goal.v_W).norm(), 1e-9);
    EXPECT_LT((spline.Acceleration(end) - goal.a_W).norm(), 1e-9);
  }
}

TEST(UniformBSplineTest, DerivativeBoundEnclosesTheCurve) {
  const UniformBSpline spline(4, WavyControlPoints(12), 0.25);
  for (int r = 0; r <= 2; ++r) {
    EXPECT_LE(spline.SampledDerivativeMax(r, 50), spline.DerivativeBound(r) + 1e-12);
  }
}

TEST(UniformBSplineTest, InvalidArgumentsGiveAnEmptySpline) {
  EXPECT_FALSE(UniformBSpline::Check(1, WavyControlPoints(5), 0.1).ok());
  EXPECT_FALSE(UniformBSpline::Check(4, WavyControlPoints(3), 0.1).ok());
  EXPECT_FALSE(UniformBSpline::Check(4, WavyControlPoints(5), 0.0).ok());
  const UniformBSpline spline(4, WavyControlPoints(3), 0.1);
  EXPECT_TRUE(spline.empty());
  EXPECT_EQ(spline.duration_s(), 0.0);
  EXPECT_TRUE(spline.Evaluate(0.5).isZero());
}

// A spline whose boundary points are fitted to rest states, with fast middle points.
UniformBSpline RestToRest(double dt, KinematicState* start, KinematicState* goal) {
  start->p_W = Eigen::Vector3d(0.0, 0.0, 1.0);
  goal->p_W = Eigen::Vector3d(8.0, 2.0, 1.0);
  Eigen::Matrix3Xd points(3, 12);
  for (int i = 0; i < 12; ++i) {
    points.col(i) = start->p_W + (goal->p_W - start->p_W) * (i / 11.0) +
                    Eigen::Vector3d(0.0, 0.8 * std::sin(0.9 * i), 0.0);
  }
  points.leftCols(3) = UniformBSpline::BoundaryControlPoints(4, dt, *start, false);
  points.rightCols(3) = UniformBSpline::BoundaryControlPoints(4, dt, *goal, true);
  return UniformBSpline(4, points, dt);
}

TEST(ReparametrizeTimeTest, SlowsDownUntilLimitsHold) {
  KinematicState start, goal;
  UniformBSpline spline = RestToRest(0.05, &start, &goal);
  ASSERT_GT(spline.SampledDerivativeMax(1, 16), 2.0);  // Far too fast at first.
  TimeReparametrizationOptions options;
  options.max_speed_mps = 1.2;
  options.max_accel_mps2 = 0.8;
  const TimeReparametrizationSummary summary = ReparametrizeTime(start, goal, options, &spline);
  ASSERT_TRUE(summary.status.ok()) << summary.status.ToString();
  EXPECT_GT(summary.final_knot_span_s, summary.initial_knot_span_s);
  // Check more densely than the reparametrization sampled.
  EXPECT_LE(spline.SampledDerivativeMax(1, 97), options.max_speed_mps * 1.005);
  EXPECT_LE(spline.SampledDerivativeMax(2, 97), options.max_accel_mps2 * 1.005);
  // The boundary states are kept.
  EXPECT_LT((spline.Position(0.0) - start.p_W).norm(), 1e-9);
  EXPECT_LT(spline.Velocity(0.0).norm(), 1e-9);
  EXPECT_LT((spline.Position(spline.duration_s()) - goal.p_W).norm(), 1e-9);
  EXPECT_LT(spline.Velocity(spline.duration_s()).norm(), 1e-9);
}

TEST(ReparametrizeTimeTest, SpeedsUpToTheTighterLimit) {
  KinematicState start, goal;
  UniformBSpline spline = RestToRest(3.0, &start, &goal);
  TimeReparametrizationOptions options;
  const TimeReparametrizationSummary summary = ReparametrizeTime(start, goal, options, &spline);
  ASSERT_TRUE(summary.status.ok()) << summary.status.ToString();
  EXPECT_LT(summary.final_knot_span_s, summary.initial_knot_span_s);
  const double speed_ratio = summary.max_speed_mps / options.max_speed_mps;
  const double accel_ratio = summary.max_accel_mps2 / options.max_accel_mps2;
  EXPECT_LE(std::max(speed_ratio, accel_ratio), 1.0);
  EXPECT_GE(std::max(speed_ratio, accel_ratio), 1.0 - 2.0 * options.tolerance);
}

TEST(ReparametrizeTimeTest, ReportsAStartStateBeyondTheLimits) {
  KinematicState start, goal;
  UniformBSpline spline = RestToRest(0.5, &start, &goal);
  start.v_W = Eigen::Vector3d(3.0, 0.0, 0.0);  // Faster than the 1 m/s limit.
  TimeReparametrizationOptions options;
  options.max_iterations = 5;
  const TimeReparametrizationSummary summary = ReparametrizeTime(start, goal, options, &spline);
  EXPECT_EQ(summary.status.code(), StatusCode::kInfeasible);
  EXPECT_NE(summary.status.message().find("start or goal"), std::string::npos);
}

// A start acceleration above the limit cannot be scaled away (the refit keeps it): the scaling
// must stop instead of stretching the duration without end (it once reached 1e26 s).
TEST(ReparametrizeTimeTest, StopsWhenTheBoundaryStateKeepsBreakingTheLimits) {
  KinematicState start, goal;
  UniformBSpline spline = RestToRest(0.5, &start, &goal);
  start.a_W = Eigen::Vector3d(1.0, 1.0, 1.0);  // Each axis at the 1 m/s^2 limit; the norm 1.73.
  TimeReparametrizationOptions options;
  options.max_iterations = 200;
  const TimeReparametrizationSummary summary = ReparametrizeTime(start, goal, options, &spline);
  EXPECT_EQ(summary.status.code(), StatusCode::kInfeasible);
  EXPECT_LT(summary.iterations, 20);
  EXPECT_LT(spline.duration_s(), 1e3);
  EXPECT_TRUE(std::isfinite(spline.duration_s()));
}

TEST(ReparametrizeTimeTest, ValidateNamesTheBrokenField) {
  TimeReparametrizationOptions options;
  options.max_accel_mps2 = -1.0;
  const Status status = options.Validate();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("max_accel_mps2"), std::string::npos);
}

}  // namespace
}  // namespace vantage
