// The MPC's problem and its two solvers: the analytic Jacobian of EvaluateMpcResiduals against
// numerical derivatives, the structured solver against Ceres, warm starts.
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

}  // namespace
}  // namespace vantage
