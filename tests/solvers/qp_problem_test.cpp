// QpProblem::validate, computeResiduals on hand examples, status names.
#include "solvers/qp_problem.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace telewalk::qp {
namespace {

const double kInf = std::numeric_limits<double>::infinity();

QpProblem small() {
  QpProblem p(2, 1);
  p.H << 2, 0, 0, 4;
  p.g << -2, -4;
  p.A << 1, 1;
  p.lbA << -kInf;
  p.ubA << 1.0;
  p.lb << 0, 0;
  p.ub << 10, 10;
  return p;
}

TEST(QpProblem, ResizeAllocatesInfiniteBounds) {
  QpProblem p(3, 2);
  EXPECT_EQ(p.numVariables(), 3);
  EXPECT_EQ(p.numConstraints(), 2);
  EXPECT_TRUE(std::isinf(p.lb(0)) && p.lb(0) < 0);
  EXPECT_TRUE(std::isinf(p.ubA(1)) && p.ubA(1) > 0);
  EXPECT_EQ(p.validate(), "");
}

TEST(QpProblem, ValidateReportsEachReason) {
  EXPECT_EQ(small().validate(), "");
  {
    QpProblem p = small();
    p.H(0, 1) = std::nan("");
    EXPECT_NE(p.validate().find("H(0,1) is not finite"), std::string::npos) << p.validate();
  }
  {
    QpProblem p = small();
    p.g(1) = kInf;
    EXPECT_NE(p.validate().find("g(1) is not finite"), std::string::npos) << p.validate();
  }
  {
    QpProblem p = small();
    p.A(0, 0) = -kInf;
    EXPECT_NE(p.validate().find("A(0,0) is not finite"), std::string::npos) << p.validate();
  }
  {
    QpProblem p = small();
    p.lb(1) = 11;
    EXPECT_NE(p.validate().find("lb(1) = 11 > ub(1) = 10"), std::string::npos) << p.validate();
  }
  {
    QpProblem p = small();
    p.lbA(0) = 2;
    EXPECT_NE(p.validate().find("lbA(0) = 2 > ubA(0) = 1"), std::string::npos) << p.validate();
  }
  {
    QpProblem p = small();
    p.H(0, 1) = 1.0;
    EXPECT_NE(p.validate().find("H is not symmetric"), std::string::npos) << p.validate();
  }
  {
    QpProblem p = small();
    p.lbA.resize(3);
    EXPECT_NE(p.validate().find("lbA: expected 1 x 1, got 3 x 1"), std::string::npos) << p.validate();
  }
  {
    QpProblem p = small();
    p.H.resize(3, 3);
    p.H.setIdentity();
    EXPECT_NE(p.validate().find("H: expected 2 x 2"), std::string::npos) << p.validate();
  }
  {
    QpProblem p = small();
    p.ub(0) = std::nan("");
    EXPECT_NE(p.validate().find("NaN"), std::string::npos) << p.validate();
  }
}

TEST(QpProblem, ObjectiveIsHalfQuadraticPlusLinear) {
  const QpProblem p = small();
  Eigen::Vector2d x(1.0, 2.0);
  EXPECT_DOUBLE_EQ(p.objective(x), 0.5 * (2 * 1 + 4 * 4) + (-2 - 8));
}

// min (x0-1)^2 + 2(x1-1)^2 s.t. x0 + x1 <= 1, 0 <= x <= 10. Solution by hand: stationarity
// 2x0 - 2 + y = 0, 4x1 - 4 + y = 0, x0 + x1 = 1 -> x0 = 1/3... (x0 = 1 - y/2, x1 = 1 - y/4, sum 1
// -> y = 4/3, x = (1/3, 2/3)).
TEST(Residuals, HandExampleAtTheOptimumIsZero) {
  const QpProblem p = small();
  const Eigen::Vector2d x(1.0 / 3.0, 2.0 / 3.0);
  const Eigen::VectorXd yA = Eigen::VectorXd::Constant(1, 4.0 / 3.0);
  const Eigen::Vector2d yb(0.0, 0.0);
  const QpResiduals r = computeResiduals(p, x, yA, yb);
  EXPECT_LT(r.primal, 1e-15);
  EXPECT_LT(r.dual, 1e-14);
  EXPECT_LT(r.gap, 1e-14);
}

TEST(Residuals, HandExampleValues) {
  const QpProblem p = small();
  // x violates the row by 1 and the bound lb(0) = 0 by 0.5.
  const Eigen::Vector2d x(-0.5, 2.5);
  const Eigen::VectorXd yA = Eigen::VectorXd::Constant(1, 1.0);
  const Eigen::Vector2d yb(-1.0, 0.0);
  const QpResiduals r = computeResiduals(p, x, yA, yb);
  EXPECT_DOUBLE_EQ(r.primal, 1.0);
  // Hx + g + A'y + yb = (-1 - 2 + 1 - 1, 10 - 4 + 1 + 0) = (-3, 7)
  EXPECT_DOUBLE_EQ(r.dual, 7.0);
  // x'Hx + g'x + ubA*max(y,0) + lb*min(yb,0) = (0.5 + 25) + (1 - 10) + 1 + 0 = 17.5
  EXPECT_DOUBLE_EQ(r.gap, 17.5);
}

TEST(Residuals, AMultiplierOnAnInfiniteBoundIsDualInfeasibility) {
  QpProblem p = small();
  const Eigen::Vector2d x(0.0, 0.0);
  const Eigen::Vector2d yb(0.0, 0.0);
  const QpResiduals zero = computeResiduals(p, x, Eigen::VectorXd::Constant(1, 0.0), yb);
  EXPECT_TRUE(std::isfinite(zero.gap));
  // y_A < 0 would price the infinite lower bound: that multiplier is not in the dual, so its size
  // is a dual residual (at least |y| = 3) and the gap leaves it out (stays finite, as with y = 0).
  const QpResiduals wrong = computeResiduals(p, x, Eigen::VectorXd::Constant(1, -3.0), yb);
  EXPECT_GE(wrong.dual, 3.0);
  EXPECT_DOUBLE_EQ(wrong.gap, zero.gap);
  // 1e20 counts as infinite too.
  p.lbA(0) = -1e20;
  EXPECT_GE(computeResiduals(p, x, Eigen::VectorXd::Constant(1, -3.0), yb).dual, 3.0);
  EXPECT_TRUE(isInfiniteBound(1e20));
  EXPECT_FALSE(isInfiniteBound(9.9e19));
}

TEST(QpStatus, Names) {
  EXPECT_EQ(toString(QpStatus::Solved), "solved");
  EXPECT_EQ(toString(QpStatus::Infeasible), "infeasible");
  EXPECT_EQ(toString(QpStatus::DualInfeasible), "dual-infeasible");
  EXPECT_EQ(toString(QpStatus::IterationLimit), "iteration-limit");
  EXPECT_EQ(toString(QpStatus::TimeLimit), "time-limit");
  EXPECT_EQ(toString(QpStatus::NumericalFailure), "numerical-failure");
  EXPECT_EQ(toString(QpStatus::InvalidInput), "invalid-input");
  EXPECT_EQ(toString(QpStatus::NotSolved), "not-solved");
  QpResult r;
  EXPECT_EQ(r.status, QpStatus::NotSolved);
  EXPECT_EQ(r.iterations, -1);
  EXPECT_EQ(r.message, "solve was not called");
}

}  // namespace
}  // namespace telewalk::qp
