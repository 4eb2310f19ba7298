// The SQP on an MPC-like problem (a unicycle trajectory, dynamics as equality rows): cold solves
// agree with Ipopt, a warm start from the shifted solution converges in few iterations, and the
// real-time-iteration mode makes progress tick after tick.
#include "solvers/nlp/nlp_solver.hpp"
#include "solvers/nlp/problem_families.hpp"
#include "solvers/nlp/sqp_solver.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace telewalk::nlp {
namespace {

// The relative residuals of (x, y) on `problem`.
NlpResiduals residualsAt(NlpProblem& problem, const Eigen::VectorXd& x, const Eigen::VectorXd& y_g,
                         const Eigen::VectorXd& y_x) {
  NlpStructure s;
  EXPECT_EQ(readStructure(problem, s), "");
  NlpResidualWork work;
  NlpResiduals a, r;
  double f = 0.0;
  EXPECT_TRUE(computeNlpResiduals(problem, s, x, y_g, y_x, work, a, r, f));
  return r;
}
// How far from a KKT point: max(relative violations, relative stationarity).
double kktError(const NlpResiduals& r) { return std::max({r.constraint_violation, r.bound_violation, r.stationarity}); }

// The state the first control moves s_0 to (the plant the MPC would see), plus a disturbance.
void advance(UnicycleMpcProblem& problem, const Eigen::VectorXd& x, double disturbance) {
  const int s1 = UnicycleMpcProblem::stateIndex(1);
  problem.setInitialState(x(s1) + disturbance, x(s1 + 1) - disturbance, x(s1 + 2) + 2.0 * disturbance);
}

class UnicycleMpc : public ::testing::TestWithParam<bool> {};  // exact Hessian, or Gauss-Newton only

// The SQP's settings for the parameter: Gauss-Newton converges linearly, so it stops at 1e-6 (the
// default 1e-9 is for Newton steps).
SolverSettings sqpSettings(bool exact, SolverSettings extra = {}) {
  if (!exact) {
    extra["tolerance"] = 1e-6;
    extra["constraint_violation_tolerance"] = 1e-6;
  }
  return extra;
}

TEST_P(UnicycleMpc, ColdSolveAgreesWithIpopt) {
  UnicycleMpcParameters p;
  p.exact_hessian = GetParam();
  UnicycleMpcProblem problem(p);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(problem.dimensions().variables);
  auto sqp = makeNlpSolver("sqp", sqpSettings(GetParam()));
  auto ipopt = makeNlpSolver("ipopt");
  const NlpResult& a = sqp->solve(problem, x0);
  ASSERT_EQ(a.status, NlpStatus::Solved) << a.message;
  const NlpResult& b = ipopt->solve(problem, x0);
  ASSERT_EQ(b.status, NlpStatus::Solved) << b.message;
  EXPECT_NEAR(a.objective, b.objective, 1e-6 * std::abs(b.objective));
  EXPECT_LT((a.x - b.x).lpNorm<Eigen::Infinity>(), 1e-4);
  // Some control bound is active (the robot turns as fast as it may), so inequalities take part.
  EXPECT_GT(a.y_x.cwiseAbs().maxCoeff(), 1e-6);
}

TEST_P(UnicycleMpc, WarmStartFromTheShiftedSolutionConvergesInFewIterations) {
  UnicycleMpcParameters p;
  p.exact_hessian = GetParam();
  UnicycleMpcProblem problem(p);
  auto solver = makeNlpSolver("sqp", sqpSettings(GetParam()));
  const NlpResult& cold = solver->solve(problem, Eigen::VectorXd::Zero(problem.dimensions().variables));
  ASSERT_EQ(cold.status, NlpStatus::Solved) << cold.message;
  const int cold_iterations = cold.iterations;
  Eigen::VectorXd x = cold.x, y_g = cold.y_g, y_x = cold.y_x;
  for (int tick = 0; tick < 10; ++tick) {
    advance(problem, x, 0.002);
    UnicycleMpcProblem::shiftOneKnot(x);
    UnicycleMpcProblem::shiftOneKnot(y_x);
    UnicycleMpcProblem::shiftMultipliersOneKnot(y_g);
    const NlpResult& warm = solver->solve(problem, NlpInitialGuess{&x, &y_g, &y_x});
    ASSERT_EQ(warm.status, NlpStatus::Solved) << "tick " << tick << ": " << warm.message;
    if (GetParam()) {
      EXPECT_LE(warm.iterations, 4) << "tick " << tick;
      EXPECT_LT(warm.iterations, cold_iterations) << "tick " << tick;
    } else {
      // Gauss-Newton converges linearly on this problem (multipliers up to 14 on curved dynamics
      // rows): the warm start saves less.
      EXPECT_LE(warm.iterations, cold_iterations) << "tick " << tick;
    }
    x = warm.x;
    y_g = warm.y_g;
    y_x = warm.y_x;
  }
}

TEST_P(UnicycleMpc, RealTimeIterationsTrackTheConvergedSolution) {
  UnicycleMpcParameters p;
  p.exact_hessian = GetParam();
  UnicycleMpcProblem problem(p), reference_problem(p);
  auto full = makeNlpSolver("sqp", sqpSettings(GetParam()));
  auto rti = makeNlpSolver("sqp", sqpSettings(GetParam(), {{"real_time_iterations", std::int64_t{1}}}));
  const NlpResult& start = full->solve(problem, Eigen::VectorXd::Zero(problem.dimensions().variables));
  ASSERT_EQ(start.status, NlpStatus::Solved);
  Eigen::VectorXd x = start.x, y_g = start.y_g, y_x = start.y_x;
  for (int tick = 0; tick < 15; ++tick) {
    advance(problem, x, 0.01);  // a disturbance every tick: the shifted guess is never a solution
    UnicycleMpcProblem::shiftOneKnot(x);
    UnicycleMpcProblem::shiftOneKnot(y_x);
    UnicycleMpcProblem::shiftMultipliersOneKnot(y_g);
    const NlpResiduals before = residualsAt(problem, x, y_g, y_x);
    const NlpResult& r = rti->solve(problem, NlpInitialGuess{&x, &y_g, &y_x});
    ASSERT_TRUE(r.status == NlpStatus::RealTimeIteration || r.status == NlpStatus::Solved) << r.message;
    EXPECT_EQ(r.iterations, r.status == NlpStatus::Solved ? r.iterations : 1);
    const NlpResiduals after = residualsAt(problem, r.x, r.y_g, r.y_x);
    if (GetParam()) {
      // Newton steps: one cuts the KKT error tenfold.
      EXPECT_LT(kktError(after), 0.1 * kktError(before)) << "tick " << tick;
    } else {
      // Gauss-Newton converges linearly here (the dynamics' curvature is left out): the violation
      // (linear in the initial state, curved in the dynamics) still drops tenfold.
      EXPECT_LT(after.constraint_violation, 0.1 * before.constraint_violation) << "tick " << tick;
    }
    x = r.x;
    y_g = r.y_g;
    y_x = r.y_x;
  }
  // After the ticks, one RTI step per tick stays near the fully converged solution of the same problem.
  const NlpResult& converged = full->solve(problem, x);
  ASSERT_EQ(converged.status, NlpStatus::Solved);
  EXPECT_NEAR(rti->result().objective, converged.objective, 1e-2 * converged.objective);
  if (GetParam()) {
    EXPECT_LT((converged.x - x).lpNorm<Eigen::Infinity>(), 1e-2);
  }
}

INSTANTIATE_TEST_SUITE_P(SqpSolver, UnicycleMpc, ::testing::Values(true, false),
                         [](const auto& info) { return info.param ? "ExactHessian" : "GaussNewton"; });

}  // namespace
}  // namespace telewalk::nlp
