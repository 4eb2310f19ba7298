// The active-set solver on generated problems with known solutions, degenerate, infeasible,
// unbounded and invalid problems.
#include "solvers/active_set_solver.hpp"
#include "tests/solvers/qp_generators.hpp"

#include <gtest/gtest.h>

namespace telewalk::qp {
namespace {

using testing::KnownQpSpec;
using testing::makeKnownQp;
const double kInf = std::numeric_limits<double>::infinity();

void expectMatches(const QpResult& r, const testing::KnownQp& k, double tol, bool check_x = true) {
  ASSERT_EQ(r.status, QpStatus::Solved) << r.message;
  if (check_x) {
    EXPECT_LE((r.x - k.x).cwiseAbs().maxCoeff(), tol);
  }
  EXPECT_NEAR(r.objective, k.objective, tol * std::max(1.0, std::abs(k.objective)));
  EXPECT_LE(r.residuals.primal, tol);
  EXPECT_LE(r.residuals.dual, tol);
  EXPECT_LE(r.residuals.gap, tol);
}

TEST(ActiveSet, PositiveDefiniteFamily) {
  std::mt19937 rng(42);
  ActiveSetSolver solver;
  for (int t = 0; t < 300; ++t) {
    KnownQpSpec spec;
    spec.n = 3 + t % 40;
    spec.m_eq = t % std::min(6, spec.n);
    spec.m_ineq = t % 12;
    spec.active_fraction = 0.2 + 0.1 * (t % 6);
    const auto k = makeKnownQp(rng, spec);
    solver.resetWarmStart();
    SCOPED_TRACE("problem " + std::to_string(t));
    expectMatches(solver.solve(k.problem), k, 1e-9);
    if (::testing::Test::HasFailure()) return;
  }
}

TEST(ActiveSet, EqualityOnly) {
  std::mt19937 rng(7);
  ActiveSetSolver solver;
  for (int t = 0; t < 50; ++t) {
    KnownQpSpec spec;
    spec.n = 5 + t % 30;
    spec.m_eq = 1 + t % 5;
    spec.m_ineq = 0;
    spec.bounded_fraction = 0.0;
    const auto k = makeKnownQp(rng, spec);
    expectMatches(solver.solve(k.problem), k, 1e-9);
  }
}

TEST(ActiveSet, UnconstrainedAndEmpty) {
  QpProblem p(3, 0);
  p.H.setIdentity();
  p.g << 1, -2, 3;
  ActiveSetSolver solver;
  const auto& r = solver.solve(p);
  ASSERT_EQ(r.status, QpStatus::Solved) << r.message;
  EXPECT_LE((r.x - Eigen::Vector3d(-1, 2, -3)).norm(), 1e-14);
}

TEST(ActiveSet, DegenerateDuplicateAndZeroRows) {
  std::mt19937 rng(11);
  ActiveSetSolver solver;
  for (int t = 0; t < 100; ++t) {
    KnownQpSpec spec;
    spec.n = 6 + t % 20;
    spec.m_eq = t % 4;
    spec.m_ineq = 3 + t % 8;
    spec.active_fraction = 0.6;
    spec.duplicate_rows = 1 + t % 3;
    spec.zero_rows = t % 3;
    const auto k = makeKnownQp(rng, spec);
    solver.resetWarmStart();
    SCOPED_TRACE("problem " + std::to_string(t));
    // The split of a multiplier between duplicate rows is not unique: check x, objective, residuals.
    expectMatches(solver.solve(k.problem), k, 1e-9);
    if (::testing::Test::HasFailure()) return;
  }
}

TEST(ActiveSet, DependentConsistentEqualityIsSkipped) {
  // x0 + x1 = 1 twice and 2x0 + 2x1 = 2: min x0^2 + x1^2 -> x = (0.5, 0.5).
  QpProblem p(2, 3);
  p.H.setIdentity();
  p.A << 1, 1, 1, 1, 2, 2;
  p.lbA << 1, 1, 2;
  p.ubA = p.lbA;
  ActiveSetSolver solver;
  const auto& r = solver.solve(p);
  ASSERT_EQ(r.status, QpStatus::Solved) << r.message;
  EXPECT_NEAR(r.x(0), 0.5, 1e-12);
  EXPECT_NEAR(r.x(1), 0.5, 1e-12);
  EXPECT_LE(r.residuals.dual, 1e-12);
}

TEST(ActiveSet, InfeasibleProblems) {
  ActiveSetSolver solver;
  {  // inconsistent dependent equalities
    QpProblem p(2, 2);
    p.H.setIdentity();
    p.A << 1, 1, 2, 2;
    p.lbA << 1, 3;
    p.ubA = p.lbA;
    EXPECT_EQ(solver.solve(p).status, QpStatus::Infeasible) << solver.result().message;
  }
  {  // a'x >= 1 and a'x <= 0 on two rows
    QpProblem p(3, 2);
    p.H.setIdentity();
    p.A << 1, 2, 3, 1, 2, 3;
    p.lbA << 1, -kInf;
    p.ubA << kInf, 0;
    EXPECT_EQ(solver.solve(p).status, QpStatus::Infeasible) << solver.result().message;
  }
  {  // equality out of reach of the bounds
    QpProblem p(2, 1);
    p.H.setIdentity();
    p.A << 1, 1;
    p.lbA << 10;
    p.ubA << 10;
    p.lb << 0, 0;
    p.ub << 1, 1;
    EXPECT_EQ(solver.solve(p).status, QpStatus::Infeasible) << solver.result().message;
  }
  {  // zero row whose bounds exclude 0
    QpProblem p(2, 1);
    p.H.setIdentity();
    p.lbA << 1;
    EXPECT_EQ(solver.solve(p).status, QpStatus::Infeasible) << solver.result().message;
  }
  // Random infeasible family: a known feasible problem plus a row contradicting a combination.
  std::mt19937 rng(5);
  for (int t = 0; t < 50; ++t) {
    KnownQpSpec spec;
    spec.n = 5 + t % 15;
    spec.m_eq = 1 + t % 3;
    spec.m_ineq = 4;
    const QpProblem q = testing::makeContradictoryQp(rng, spec);  // a'x >= 1 and -a'x >= 0
    solver.resetWarmStart();
    EXPECT_EQ(solver.solve(q).status, QpStatus::Infeasible) << "problem " << t << ": " << solver.result().message;
  }
}

TEST(ActiveSet, SemidefiniteHessianUsesProximalLoop) {
  std::mt19937 rng(3);
  ActiveSetSolver solver;
  for (int t = 0; t < 40; ++t) {
    KnownQpSpec spec;
    spec.n = 4 + t % 12;
    spec.psd_rank = spec.n / 2;
    spec.m_eq = 1;
    spec.m_ineq = spec.n;
    spec.bounded_fraction = 1.0;
    spec.active_fraction = 0.5;
    const auto k = makeKnownQp(rng, spec);
    solver.resetWarmStart();
    const auto& r = solver.solve(k.problem);
    SCOPED_TRACE("problem " + std::to_string(t));
    EXPECT_TRUE(solver.usedProximal());
    // x* need not be unique for semidefinite H: objective and residuals.
    expectMatches(r, k, 1e-6, false);
    EXPECT_LE(r.residuals.primal, 1e-9);
    if (::testing::Test::HasFailure()) return;
  }
}

TEST(ActiveSet, LinearProgramAndUnbounded) {
  ActiveSetSolver solver;
  {  // LP: min -x0 - x1 s.t. x0 + 2 x1 <= 4, 0 <= x <= 3 -> x = (3, 0.5), objective -3.5
    QpProblem p(2, 1);
    p.g << -1, -1;
    p.A << 1, 2;
    p.ubA << 4;
    p.lb << 0, 0;
    p.ub << 3, 3;
    const auto& r = solver.solve(p);
    ASSERT_EQ(r.status, QpStatus::Solved) << r.message;
    EXPECT_NEAR(r.x(0), 3.0, 1e-8);
    EXPECT_NEAR(r.x(1), 0.5, 1e-8);
  }
  {  // min x0^2 - x1 with x1 unbounded above: dual infeasible
    QpProblem p(2, 0);
    p.H(0, 0) = 2.0;
    p.g << 0, -1;
    p.lb << -1, 0;
    solver.resetWarmStart();
    EXPECT_EQ(solver.solve(p).status, QpStatus::DualInfeasible) << solver.result().message;
  }
  {  // unbounded along a row direction: min -x0 - x1 s.t. x0 - x1 = 0
    QpProblem p(2, 1);
    p.g << -1, -1;
    p.A << 1, -1;
    p.lbA << 0;
    p.ubA << 0;
    solver.resetWarmStart();
    EXPECT_EQ(solver.solve(p).status, QpStatus::DualInfeasible) << solver.result().message;
  }
}

TEST(ActiveSet, InvalidInputsGiveReasons) {
  ActiveSetSolver solver;
  QpProblem good(2, 1);
  good.H.setIdentity();
  good.A << 1, 1;
  good.ubA << 1;
  ASSERT_EQ(solver.solve(good).status, QpStatus::Solved);
  auto expectInvalid = [&](QpProblem p, const std::string& fragment) {
    const auto& r = solver.solve(p);
    EXPECT_EQ(r.status, QpStatus::InvalidInput);
    EXPECT_NE(r.message.find(fragment), std::string::npos) << r.message;
  };
  QpProblem p = good;
  p.H(1, 1) = std::nan("");
  expectInvalid(p, "H(1,1) is not finite");
  p = good;
  p.g(0) = kInf;
  expectInvalid(p, "g(0) is not finite");
  p = good;
  p.A(0, 1) = std::nan("");
  expectInvalid(p, "A(0,1) is not finite");
  p = good;
  p.lb << 1, 0;
  p.ub << 0, 1;
  expectInvalid(p, "lb(0) = 1 > ub(0) = 0");
  p = good;
  p.lbA << 2;
  expectInvalid(p, "lbA(0) = 2 > ubA(0) = 1");
  p = good;
  p.H(0, 1) = 0.5;
  expectInvalid(p, "not symmetric");
  p = good;
  p.g.resize(3);
  expectInvalid(p, "expected");
  p = good;
  p.H << 1, 0, 0, -1;  // indefinite
  expectInvalid(p, "not positive semidefinite");
  // After invalid inputs the solver still works.
  EXPECT_EQ(solver.solve(good).status, QpStatus::Solved);
}

TEST(ActiveSet, IterationLimitIsReported) {
  std::mt19937 rng(9);
  KnownQpSpec spec;
  spec.n = 30;
  spec.m_ineq = 20;
  spec.active_fraction = 0.8;
  const auto k = makeKnownQp(rng, spec);
  ActiveSetSolver::Options o;
  o.max_iterations = 2;
  ActiveSetSolver solver(o);
  EXPECT_EQ(solver.solve(k.problem).status, QpStatus::IterationLimit);
}

TEST(ActiveSet, TimeLimitIsReported) {
  std::mt19937 rng(9);
  KnownQpSpec spec;
  spec.n = 30;
  spec.m_ineq = 20;
  spec.active_fraction = 0.8;
  const auto k = makeKnownQp(rng, spec);
  ActiveSetSolver::Options o;
  o.time_limit_s = 1e-9;
  ActiveSetSolver solver(o);
  const auto& r = solver.solve(k.problem);
  EXPECT_EQ(r.status, QpStatus::TimeLimit) << r.message;
  EXPECT_EQ(r.x.size(), 30);
}

TEST(ActiveSet, SolveTimeAndIterationsAreFilled) {
  std::mt19937 rng(1);
  const auto k = makeKnownQp(rng, KnownQpSpec{});
  ActiveSetSolver solver;
  const auto& r = solver.solve(k.problem);
  EXPECT_GT(r.solve_time_s, 0.0);
  EXPECT_GE(r.iterations, 0);
  EXPECT_EQ(r.message, "solved");
}

}  // namespace
}  // namespace telewalk::qp
