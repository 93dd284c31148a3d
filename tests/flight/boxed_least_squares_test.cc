#include "core/flight/boxed_least_squares.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>
#include <Eigen/Cholesky>

namespace vantage {
namespace {

// No nonlinear rows.
bool NoRows(const Eigen::VectorXd&, Eigen::VectorXd* r, Eigen::MatrixXd* jacobian) {
  r->resize(0);
  jacobian->resize(0, 0);
  return true;
}

Eigen::MatrixXd RandomUpper(int n, unsigned seed) {
  std::srand(seed);
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(2 * n, n);
  const Eigen::MatrixXd normal = a.transpose() * a + Eigen::MatrixXd::Identity(n, n);
  return normal.llt().matrixU();
}

TEST(BoxedLeastSquaresTest, LinearProblemInsideTheBoxEndsAtItsExactMinimum) {
  const int n = 12;
  const Eigen::MatrixXd upper = RandomUpper(n, 3);
  const Eigen::MatrixXd normal = upper.transpose() * upper;
  const Eigen::VectorXd expected = Eigen::VectorXd::LinSpaced(n, -0.5, 0.5);
  const Eigen::VectorXd offset = -upper * expected;  // Minimum at `expected`, cost 0.
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  const BoxedLeastSquaresSummary s =
      SolveBoxedLeastSquares(upper, normal, offset, 1.0, NoRows, {}, &x);
  EXPECT_EQ(s.termination, BoxedLeastSquaresTermination::kConverged) << s.message;
  EXPECT_LT((x - expected).lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_LT(s.final_cost, 1e-10);
  EXPECT_GT(s.initial_cost, s.final_cost);
  EXPECT_GE(s.successful_steps, 1);
  EXPECT_LE(s.successful_steps, s.iterations);
}

TEST(BoxedLeastSquaresTest, SeparableProblemEndsAtTheClampedMinimum) {
  // Diagonal U: each coordinate is its own parabola, so the boxed minimum is the clamped one.
  const int n = 6;
  const Eigen::VectorXd diagonal = Eigen::VectorXd::LinSpaced(n, 1.0, 3.0);
  const Eigen::MatrixXd upper = diagonal.asDiagonal();
  const Eigen::MatrixXd normal = upper.transpose() * upper;
  Eigen::VectorXd target(n);
  target << -3.0, -1.5, -0.2, 0.4, 1.2, 5.0;
  const Eigen::VectorXd offset = -diagonal.cwiseProduct(target);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  const BoxedLeastSquaresSummary s =
      SolveBoxedLeastSquares(upper, normal, offset, 1.0, NoRows, {}, &x);
  EXPECT_EQ(s.termination, BoxedLeastSquaresTermination::kConverged) << s.message;
  const Eigen::VectorXd clamped = target.cwiseMax(-1.0).cwiseMin(1.0);
  EXPECT_LT((x - clamped).lpNorm<Eigen::Infinity>(), 1e-6);
}

TEST(BoxedLeastSquaresTest, HingeRowMovesTheMinimumWhereItIsActive) {
  // min (x - 2)^2 + w max(0, x - 1)^2 has its minimum at (2 + w) / (1 + w), inside the hinge.
  const double w = 9.0;
  const Eigen::MatrixXd upper = Eigen::MatrixXd::Identity(1, 1);
  const Eigen::MatrixXd normal = upper;
  const Eigen::VectorXd offset = Eigen::VectorXd::Constant(1, -2.0);
  const NonlinearRows hinge = [w](const Eigen::VectorXd& x, Eigen::VectorXd* r,
                                  Eigen::MatrixXd* jacobian) {
    if (x(0) <= 1.0) {
      r->resize(0);
      jacobian->resize(0, 1);
      return true;
    }
    *r = Eigen::VectorXd::Constant(1, std::sqrt(w) * (x(0) - 1.0));
    *jacobian = Eigen::MatrixXd::Constant(1, 1, std::sqrt(w));
    return true;
  };
  Eigen::VectorXd x = Eigen::VectorXd::Zero(1);
  BoxedLeastSquaresOptions options;
  options.max_iterations = 50;
  const BoxedLeastSquaresSummary s =
      SolveBoxedLeastSquares(upper, normal, offset, 10.0, hinge, options, &x);
  EXPECT_EQ(s.termination, BoxedLeastSquaresTermination::kConverged) << s.message;
  EXPECT_NEAR(x(0), (2.0 + w) / (1.0 + w), 1e-4);
}

TEST(BoxedLeastSquaresTest, RowsThatCannotBeEvaluatedRejectTheStep) {
  // h fails beyond x = 0.5: the solver must stay where it can evaluate and still descend.
  const Eigen::MatrixXd upper = Eigen::MatrixXd::Identity(1, 1);
  const Eigen::VectorXd offset = Eigen::VectorXd::Constant(1, -2.0);
  const NonlinearRows fails_beyond = [](const Eigen::VectorXd& x, Eigen::VectorXd* r,
                                        Eigen::MatrixXd* jacobian) {
    r->resize(0);
    jacobian->resize(0, 1);
    return x(0) <= 0.5;
  };
  Eigen::VectorXd x = Eigen::VectorXd::Zero(1);
  const BoxedLeastSquaresSummary s =
      SolveBoxedLeastSquares(upper, upper, offset, 10.0, fails_beyond, {}, &x);
  EXPECT_NE(s.termination, BoxedLeastSquaresTermination::kFailure);
  EXPECT_LE(x(0), 0.5);
  EXPECT_GT(x(0), 0.0);
  EXPECT_LT(s.final_cost, s.initial_cost);
}

TEST(BoxedLeastSquaresTest, ZeroIterationsReturnTheCleanedStart) {
  const Eigen::MatrixXd upper = Eigen::MatrixXd::Identity(3, 3);
  Eigen::VectorXd x(3);
  x << 5.0, std::numeric_limits<double>::quiet_NaN(), -0.5;
  BoxedLeastSquaresOptions options;
  options.max_iterations = 0;
  const BoxedLeastSquaresSummary s =
      SolveBoxedLeastSquares(upper, upper, Eigen::VectorXd::Ones(3), 1.0, NoRows, options, &x);
  EXPECT_EQ(s.termination, BoxedLeastSquaresTermination::kNoConvergence);
  EXPECT_EQ(s.iterations, 0);
  EXPECT_DOUBLE_EQ(x(0), 1.0);  // Clamped.
  EXPECT_DOUBLE_EQ(x(1), 0.0);  // Not finite: replaced by 0.
  EXPECT_DOUBLE_EQ(x(2), -0.5);
  EXPECT_DOUBLE_EQ(s.final_cost, s.initial_cost);
}

TEST(BoxedLeastSquaresTest, BadInputFailsAndNamesTheProblem) {
  const Eigen::MatrixXd upper = Eigen::MatrixXd::Identity(2, 2);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(2);
  BoxedLeastSquaresOptions options;
  options.min_relative_decrease = 1.5;
  BoxedLeastSquaresSummary s =
      SolveBoxedLeastSquares(upper, upper, Eigen::VectorXd::Ones(2), 1.0, NoRows, options, &x);
  EXPECT_EQ(s.termination, BoxedLeastSquaresTermination::kFailure);
  EXPECT_NE(s.message.find("min_relative_decrease"), std::string::npos);
  s = SolveBoxedLeastSquares(upper, upper, Eigen::VectorXd::Ones(3), 1.0, NoRows, {}, &x);
  EXPECT_EQ(s.termination, BoxedLeastSquaresTermination::kFailure);
  const NonlinearRows nan_rows = [](const Eigen::VectorXd&, Eigen::VectorXd* r,
                                    Eigen::MatrixXd* jacobian) {
    *r = Eigen::VectorXd::Constant(1, std::numeric_limits<double>::quiet_NaN());
    *jacobian = Eigen::MatrixXd::Zero(1, 2);
    return true;
  };
  s = SolveBoxedLeastSquares(upper, upper, Eigen::VectorXd::Ones(2), 1.0, nan_rows, {}, &x);
  EXPECT_EQ(s.termination, BoxedLeastSquaresTermination::kFailure);
  EXPECT_TRUE(x.allFinite());
}

}  // namespace
}  // namespace vantage
